"""Second derivatives of the flow (Backend.flow_second) against closed forms, against central
differences of flow_jacobian (with their O(h^2) convergence), and heyoka against scipy."""
import numpy as np
import pytest
import sympy as sp

import bifurc
from bifurc.backends import HAVE_HEYOKA, SECOND_ORDER_BACKENDS, FlowSecond, get_backend

BACKENDS = ["heyoka", "scipy"] if HAVE_HEYOKA else ["scipy"]
TOL = {"heyoka": {"tol": 1e-15}, "scipy": {"rtol": 1e-12, "atol": 1e-14}}

# x' = a x + b x^2 (Bernoulli): x(t) = a x0 E / (a + b x0 (1 - E)), E = exp(a t).
BERNOULLI = """
name = "bernoulli_test"
kind = "flow"
[states]
x = 0.3
[parameters]
a = 0.7
b = -1.1
[equations]
x = "a*x + b*x**2"
"""

# A linear flow x' = a x - w y, y' = w x + a y: Phi = e^{a t} R(w t), and no second derivative in x.
LINEAR = """
name = "linear_rot_test"
kind = "flow"
[states]
x = 1.0
y = 0.0
[parameters]
a = -0.3
w = 1.7
[equations]
x = "a*x - w*y"
y = "w*x + a*y"
"""


def _toml(tmp_path_factory, name, text):
    path = tmp_path_factory.mktemp("m2") / f"{name}.toml"
    path.write_text(text)
    return bifurc.load_model(str(path))


@pytest.fixture(scope="module")
def bernoulli(tmp_path_factory):
    return _toml(tmp_path_factory, "bernoulli_test", BERNOULLI)


@pytest.fixture(scope="module")
def linear(tmp_path_factory):
    return _toml(tmp_path_factory, "linear_rot_test", LINEAR)


@pytest.mark.parametrize("name", BACKENDS)
def test_scalar_closed_form(bernoulli, name):
    """Every derivative of x(t; x0, a, b) against sympy's derivatives of the closed form."""
    x0s, a, b, t = sp.symbols("x0 a b t")
    E = sp.exp(a * t)
    sol = a * x0s * E / (a + b * x0s * (1 - E))
    vals = {x0s: 0.3, a: 0.7, b: -1.1, t: 2.5}
    ev = lambda e: float(e.subs(vals))
    r = get_backend(bernoulli, name).flow_second([0.3], 2.5, [0.7, -1.1], **TOL[name])
    assert isinstance(r, FlowSecond) and r.params == (0, 1) and r.nsteps > 0
    assert r.x[0] == pytest.approx(ev(sol), rel=1e-11)
    assert r.Phi[0, 0] == pytest.approx(ev(sp.diff(sol, x0s)), rel=1e-10)
    assert r.Phi_p[0] == pytest.approx([ev(sp.diff(sol, a)), ev(sp.diff(sol, b))], rel=1e-9)
    assert r.Phi_xx[0, 0, 0] == pytest.approx(ev(sp.diff(sol, x0s, 2)), rel=1e-9)
    assert r.Phi_xp[0, 0] == pytest.approx([ev(sp.diff(sol, x0s, a)), ev(sp.diff(sol, x0s, b))], rel=1e-9)
    # one parameter only: the same numbers, in its column
    r1 = get_backend(bernoulli, name).flow_second([0.3], 2.5, [0.7, -1.1], params=[1], **TOL[name])
    assert r1.Phi_xp.shape == (1, 1, 1) and r1.Phi_xp[0, 0, 0] == pytest.approx(r.Phi_xp[0, 0, 1], rel=1e-10)
    # the parameters in another order: the columns follow
    r2 = get_backend(bernoulli, name).flow_second([0.3], 2.5, [0.7, -1.1], params=(1, 0), **TOL[name])
    assert r2.params == (1, 0)
    np.testing.assert_allclose(r2.Phi_p, r.Phi_p[:, ::-1], rtol=1e-12)
    np.testing.assert_allclose(r2.Phi_xp, r.Phi_xp[:, :, ::-1], rtol=1e-12)


@pytest.mark.parametrize("name", BACKENDS)
def test_linear_flow_has_no_second_derivative(linear, name):
    a, w, t = -0.3, 1.7, 2.2
    R = np.array([[np.cos(w * t), -np.sin(w * t)], [np.sin(w * t), np.cos(w * t)]])
    dR = t * np.array([[-np.sin(w * t), -np.cos(w * t)], [np.cos(w * t), -np.sin(w * t)]])  # dR(w t)/dw
    x0 = np.array([0.8, -0.4])
    r = get_backend(linear, name).flow_second(x0, t, [a, w], **TOL[name])
    Phi = np.exp(a * t) * R
    np.testing.assert_allclose(r.Phi, Phi, atol=1e-12)
    np.testing.assert_allclose(r.x, Phi @ x0, atol=1e-12)
    assert np.max(np.abs(r.Phi_xx)) < 1e-13
    # dPhi/da = t Phi and dPhi/dw = e^{a t} dR/dw (a and w commute)
    np.testing.assert_allclose(r.Phi_xp[:, :, 0], t * Phi, atol=1e-11)
    np.testing.assert_allclose(r.Phi_xp[:, :, 1], np.exp(a * t) * dR, atol=1e-11)


def _central(fun, z, h):
    """Central differences of a matrix-valued ``fun`` of the vector ``z``, stacked on a last axis."""
    cols = []
    for e in np.eye(len(z)):
        cols.append((fun(z + h * e) - fun(z - h * e)) / (2 * h))
    return np.stack(cols, axis=-1)


@pytest.mark.parametrize("name", BACKENDS)
def test_against_central_differences_with_second_order_convergence(name):
    """The FD error falls like h^2 towards the exact tensor (it is the truncation error of
    the central difference, h^2/6 times a third derivative)."""
    m = bifurc.load_model("brusselator")
    be = get_backend(m, name)
    x0, p, T = np.array([1.2, 2.1]), np.array([1.0, 3.0]), 3.0
    r = be.flow_second(x0, T, p, **TOL[name])
    hy = get_backend(m, BACKENDS[0])  # the most accurate flow_jacobian for the differences
    tol = TOL[BACKENDS[0]]
    errs_x, errs_p = [], []
    for h in (4e-2, 2e-2, 1e-2):
        fd_x = _central(lambda z: hy.flow_jacobian(z, T, p, **tol)[1], x0, h)
        fd_p = _central(lambda q: hy.flow_jacobian(x0, T, q, **tol)[1], p, h)
        errs_x.append(np.max(np.abs(fd_x - r.Phi_xx)))
        errs_p.append(np.max(np.abs(fd_p - r.Phi_xp)))
    for errs in (errs_x, errs_p):
        rates = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
        assert np.all(np.abs(rates - 2.0) < 0.15), (errs, rates)
    # and at a small step the difference is at the level of the rounding of the differences
    fd_x = _central(lambda z: hy.flow_jacobian(z, T, p, **tol)[1], x0, 1e-5)
    assert np.max(np.abs(fd_x - r.Phi_xx)) < 1e-7 * np.max(np.abs(r.Phi_xx))


@pytest.mark.skipif(not HAVE_HEYOKA, reason="heyoka not installed")
def test_heyoka_and_scipy_agree():
    m = bifurc.load_model("vanderpol")
    x0, p, T = np.array([1.5, -0.3]), m.param_vector(), 4.0
    a = get_backend(m, "heyoka").flow_second(x0, T, p, **TOL["heyoka"])
    b = get_backend(m, "scipy").flow_second(x0, T, p, **TOL["scipy"])
    for f in ("x", "Phi", "Phi_p", "Phi_xx", "Phi_xp"):
        A, B = getattr(a, f), getattr(b, f)
        assert A.shape == B.shape
        assert np.max(np.abs(A - B)) < 1e-9 * max(1.0, np.max(np.abs(A))), f
    # the first derivatives are those of flow_jacobian
    xf, Phi, dp = get_backend(m, "heyoka").flow_jacobian(x0, T, p, with_params=True, tol=1e-15)
    np.testing.assert_allclose(a.Phi, Phi, atol=1e-12)
    np.testing.assert_allclose(a.Phi_p, dp, atol=1e-12)


def test_rk4_refuses_naming_the_backends_that_have_it():
    m = bifurc.load_model("vanderpol")
    with pytest.raises(NotImplementedError) as exc:
        get_backend(m, "rk4").flow_second([1.0, 0.0], 1.0, m.param_vector())
    for name in SECOND_ORDER_BACKENDS:
        assert name in str(exc.value)


@pytest.mark.parametrize("bad", [[5], [0, 0], [0.5], "mu", [True]])
def test_bad_parameter_indices(bad):
    m = bifurc.load_model("vanderpol")
    with pytest.raises(ValueError, match="params"):
        get_backend(m, "scipy").flow_second([1.0, 0.0], 1.0, m.param_vector(), params=bad)
