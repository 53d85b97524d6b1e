"""The model metadata cache and the generated mixed derivatives (issue 14).

Truth: a model loaded from its metadata must equal the model built from its file
(names, defaults, bounds, key, expressions); ``NumericModel.mixed`` must equal
central finite differences of the generated Jacobian over the parameters; a cached
model must load without importing sympy (checked in a fresh process).
"""
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from bifurc.model import registry
from bifurc.model.registry import _build, _load_cached

ROOT = Path(__file__).resolve().parents[2]

TOML = """\
name = "cached_toy"
[states]
x = 1.0
y = 0.5
[parameters]
a = {default = 1.5, min = 0.0, description = "rate"}
b = 2.0
[angles]
y = "2*pi"
[equations]
x = "a - x + x**2*sin(y)"
y = "b*x - y**3"
[domain]
"x > -5" = "x + 5 > 0"
"""


def _fields(m):
    return (m.name, m.kind, m.state_names, m.param_names, [(p.default, p.bounds, p.strict, p.description)
                                                           for p in m.parameters],
            m.constants, m.angles, m.domain_descriptions, m.key, m.x0.tolist())


def test_metadata_model_equals_full_model(tmp_path, monkeypatch):
    monkeypatch.setenv("BIFURC_CACHE", str(tmp_path / "cache"))
    path = tmp_path / "toy.toml"
    path.write_text(TOML)
    full = _build(path)
    first = _load_cached(path)  # builds and writes the metadata
    assert first._build is None and registry._meta_path(path).exists()
    lazy = _load_cached(path)
    assert lazy._build is not None  # from metadata: sympy side not built yet
    assert _fields(lazy) == _fields(full)
    p = lazy.param_vector({"a": 0.7})
    assert np.array_equal(p, full.param_vector({"a": 0.7}))
    with pytest.raises(Exception, match="out of bounds"):
        lazy.param_vector({"a": -1.0})
    x = np.array([0.3, 1.1])
    assert np.array_equal(lazy.rhs(x, p), full.rhs(x, p))
    # first symbolic access builds the expressions from the file
    assert [sp.srepr(e) for e in lazy.equations] == [sp.srepr(e) for e in full.equations]
    assert lazy._build is None
    assert [d.description for d in lazy.domain] == ["x > -5"]


def test_metadata_follows_the_file(tmp_path, monkeypatch):
    monkeypatch.setenv("BIFURC_CACHE", str(tmp_path / "cache"))
    path = tmp_path / "toy.toml"
    path.write_text(TOML)
    _load_cached(path)
    path.write_text(TOML.replace("b = 2.0", "b = 3.0").replace("b*x", "b*x + 1"))
    m = _load_cached(path)
    assert m.defaults["b"] == 3.0
    x, p = np.array([0.3, 1.1]), m.param_vector()
    assert m.rhs(x, p)[1] == pytest.approx(3.0 * 0.3 + 1 - 1.1**3, rel=1e-15)


def test_checks_of_a_python_model_survive_the_cache(tmp_path, monkeypatch):
    """capsule's f3 check is a function of its file: a model from metadata still refuses eta_mb without f3."""
    monkeypatch.setenv("BIFURC_CACHE", str(tmp_path / "cache"))
    path = Path(registry.models_dir()) / "capsule.py"
    _load_cached(path)
    lazy = _load_cached(path)
    assert lazy._build is not None and len(lazy.parameter_checks) == 1
    with pytest.raises(Exception, match="f3"):
        lazy.param_vector({"eta_mb": 1.0})
    assert lazy.param_vector({"eta_mb": 1.0, "f3": 0.5})[4] == 1.0


def test_cached_model_loads_without_sympy(tmp_path):
    env = dict(os.environ, BIFURC_CACHE=str(tmp_path), PYTHONPATH=str(ROOT))
    code = ("import sys, bifurc; m = bifurc.load_model('capsule'); m.param_vector({'eta_in': 5});"
            "m.rhs([0.3, 0.1, 0.2], {'eta_in': 5}); print('sympy' in sys.modules)")
    runs = [subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, cwd=ROOT)
            for _ in range(2)]
    for r in runs:
        assert r.returncode == 0, r.stderr
    assert runs[0].stdout.strip() == "True"  # the first load builds the model (and its code)
    assert runs[1].stdout.strip() == "False"


@pytest.mark.parametrize("name,i1,i2", [("vesicle", 0, 1), ("capsule", 2, 0)])
def test_mixed_derivatives_match_finite_differences(name, i1, i2):
    import bifurc
    m = bifurc.load_model(name)
    x = m.x0 + 0.01
    p = m.param_vector({"eta_in": 4.0, "gamma": 0.7})
    n = m.n_states
    g = np.asarray(m.numeric.mixed(i1, i2)(x.tolist(), p.tolist())).reshape(2, n, n)
    for k, i in enumerate((i1, i2)):
        h = 1e-6 * max(1.0, abs(p[i]))
        pp, pm = p.copy(), p.copy()
        pp[i] += h
        pm[i] -= h
        fd = (m.numeric.J(x, pp) - m.numeric.J(x, pm)) / (2 * h)
        assert np.allclose(g[k], fd, rtol=1e-6, atol=1e-7)
    with pytest.raises(ValueError, match="parameter index"):
        m.numeric.mixed(0, m.n_params)


def test_cached_cli_run_imports_neither_sympy_nor_networkx_nor_matplotlib():
    """A CLI continuation whose model, code and integrator are cached needs none of them (issue 14)."""
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    argv = ("continue vesicle --set gamma=0.5,eta_in=1 --vary eta_in --range 1:3 "
            "--start-from-integration 50 --json").split()
    code = ("import sys; from bifurc.cli.main import main; sys.stdout = open('/dev/null', 'w'); "
            f"rc = main({argv!r}); sys.stdout = sys.__stdout__; "
            "print(rc, *[m in sys.modules for m in ('sympy', 'networkx', 'matplotlib')])")
    for _ in range(2):  # the first fills the caches
        r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, cwd=ROOT)
        assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["0", "False", "False", "False"], r.stdout


def _central(fun, v, i, h):
    vp, vm = v.copy(), v.copy()
    vp[i] += h
    vm[i] -= h
    return (np.asarray(fun(vp)) - np.asarray(fun(vm))) / (2 * h)


@pytest.mark.parametrize("name,i1,i2", [("vesicle", 0, 1), ("capsule", 2, 0)])
def test_fused_functions_match_finite_differences(name, i1, i2):
    """NumericModel.fused: f, J, Jp (and d2, the mixed derivatives) in one array, each part equal to
    the separate generated function and to central differences of the function it differentiates."""
    import bifurc
    m = bifurc.load_model(name)
    num = m.numeric
    x = m.x0 + 0.01
    p = m.param_vector({"eta_in": 4.0, "gamma": 0.7})
    n, mp = m.n_states, m.n_params
    a = np.asarray(num.fused()(x.tolist(), p.tolist()))
    assert a.shape == (n + n * n + n * mp,)
    f, J, Jp = a[:n], a[n:n + n * n].reshape(n, n), a[n + n * n:].reshape(n, mp)
    assert np.allclose(f, num.f(x, p), rtol=1e-13, atol=1e-14)
    for j in range(n):
        h = 1e-6 * max(1.0, abs(x[j]))
        assert np.allclose(J[:, j], _central(lambda v: num.f(v, p), x, j, h), rtol=1e-6, atol=1e-7)
    for k in range(mp):
        h = 1e-6 * max(1.0, abs(p[k]))
        assert np.allclose(Jp[:, k], _central(lambda v: num.f(x, v), p, k, h), rtol=1e-6, atol=1e-7)
    b = np.asarray(num.fused((i1, i2))(x.tolist(), p.tolist()))
    cuts = np.cumsum([n, n * n, 2 * n, n ** 3])
    assert b.shape == (cuts[-1] + 2 * n * n,)
    f2, J2, Jp2, d2, Jpp = np.split(b, cuts)
    assert np.allclose(f2, f, rtol=1e-13, atol=1e-14) and np.allclose(J2.reshape(n, n), J, rtol=1e-13, atol=1e-14)
    assert np.allclose(Jp2.reshape(n, 2), Jp[:, [i1, i2]], rtol=1e-13, atol=1e-14)
    d2 = d2.reshape(n, n, n)  # d2[i, j, k] = d J[i, j] / d x_k
    for k in range(n):
        h = 1e-6 * max(1.0, abs(x[k]))
        assert np.allclose(d2[:, :, k], _central(lambda v: num.J(v, p), x, k, h), rtol=1e-6, atol=1e-7)
    Jpp = Jpp.reshape(2, n, n)
    for q, i in enumerate((i1, i2)):
        h = 1e-6 * max(1.0, abs(p[i]))
        assert np.allclose(Jpp[q], _central(lambda v: num.J(x, v), p, i, h), rtol=1e-6, atol=1e-7)
    with pytest.raises(ValueError, match="parameter index"):
        num.fused((0, mp))
