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
