"""Integer powers in the heyoka translation: heyoka's ``pow(b, 3.0)`` has a Taylor recursion that
divides by ``b`` (NaN where ``b`` is exactly 0); bifurc writes ``b**k``, ``k >= 3``, as squares
and products. Checked against the closed form of ``x' = x**k``."""
import numpy as np
import pytest

import bifurc


def _model(tmp_path, k):
    path = tmp_path / f"pow{k}.toml"
    path.write_text(f'name = "pow{k}"\nkind = "flow"\n[states]\nx = 0.0\n[parameters]\na = 1.0\n'
                    f'[equations]\nx = "a*x**{k}"\n')
    return bifurc.load_model(str(path))


@pytest.mark.parametrize("k", [3, 4, 5, 6, 7])
def test_power_from_zero_and_closed_form(tmp_path, k):
    m = _model(tmp_path, k)
    assert np.all(bifurc.integrate(m, [0.0], 5.0, {"a": 1.0}).x[-1] == 0.0)  # was NaN
    x0, t = 0.5, 1.0  # x(t) = (x0^(1-k) - (k-1) a t)^(1/(1-k)), a = -1 (decaying)
    exact = (x0 ** (1 - k) + (k - 1) * t) ** (1.0 / (1 - k))
    x = bifurc.integrate(m, [x0], t, {"a": -1.0}).x[-1][0]
    assert abs(x - exact) < 1e-13


def test_cached_integrator_key_needs_no_sympy(tmp_path):
    """The translation's version in the cache key must not import the translation (it imports
    sympy: 0.39 s of a cached run)."""
    import os
    import subprocess
    import sys
    code = ("import sys, bifurc; m = bifurc.load_model('lorenz'); bifurc.integrate(m, [1.0, 1.0, 1.0], 1.0); "
            "print('sympy' in sys.modules)")
    env = dict(os.environ, BIFURC_CACHE=str(tmp_path))
    for expected in ("True", "False"):  # the first run builds (sympy), the second loads
        out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)
        assert out.returncode == 0, out.stderr
        assert out.stdout.strip().splitlines()[-1] == expected
