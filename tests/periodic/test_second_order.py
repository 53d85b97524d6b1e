"""Exact gradients of the LPC / PD defining functions (bifurc.periodic.second_order) against
central and forward differences of g, and an LPC curve traced with exact gradients against the
forward-difference one."""
import numpy as np
import pytest

from bifurc import load_model
from bifurc.continuation import SpecialPoint
from bifurc.periodic import (CycleContinuationProblem, CycleGuess, CycleProblem, MultipleShooting,
                             SingleShooting, continue_cycle, continue_cycle_curve, guess_from_integration,
                             solve_cycle)
from bifurc.periodic.codim2 import CycleCurveProblem

# van der Pol with a frequency parameter, so that it has two parameters.
VDP2 = """
name = "vdp2_test"
kind = "flow"
[states]
x = 2.0
y = 0.0
[parameters]
mu = 1.0
w = 1.0
[equations]
x = "y"
y = "mu*(1 - x**2)*y - w**2*x"
"""


@pytest.fixture(scope="module")
def vdp2(tmp_path_factory):
    path = tmp_path_factory.mktemp("m") / "vdp2_test.toml"
    path.write_text(VDP2)
    return load_model(str(path))


def _curve_problem(model, params, guess, first, second, kind, method, backend="heyoka"):
    pr = CycleProblem(model, params, backend=backend)
    o = solve_cycle(pr, guess_from_integration(pr, transient=100) if guess is None else guess, method)
    assert o.converged, o.message
    base = CycleContinuationProblem(pr, first, o, integrator=None)
    base_u = np.append(o.mesh.reshape(-1), o.period)
    # Any orbit will do as the "special point": the gradient is exact everywhere, not only at g = 0.
    sp = SpecialPoint(kind, base_u, float(pr.p[model.param_index(first)]), o.x0.copy(), pr.p.copy())
    return {g: CycleCurveProblem(base, sp, second, kind, gradient=g) for g in ("exact", "fd")}, base_u


def _g_of(prob, z):
    return prob._g(prob._eval(z[:-1], z[-1]))


CASES = [
    ("brusselator", {"A": 1.0, "B": 2.4}, None, "B", "A", SingleShooting()),
    ("brusselator", {"A": 1.0, "B": 2.4}, None, "B", "A", MultipleShooting(3)),
    ("vdp2", {"mu": 1.0, "w": 1.2}, CycleGuess([2.0, 0.0], 5.5), "mu", "w", SingleShooting()),
]


@pytest.mark.parametrize("kind", ["LPC", "PD"])
@pytest.mark.parametrize("case", range(len(CASES)))
def test_exact_gradient_against_differences(kind, case, vdp2):
    name, params, guess, first, second, method = CASES[case]
    model = vdp2 if name == "vdp2" else load_model(name)
    probs, base_u = _curve_problem(model, params, guess, first, second, kind, method)
    ex, fd = probs["exact"], probs["fd"]
    rng = np.random.default_rng(case)
    z0 = np.concatenate((ex.u0, [ex.lam0]))
    for z in (z0, z0 + 1e-3 * rng.standard_normal(len(z0))):  # on the orbit and off it
        F, J, Jl = ex.residual_jacobian(z[:-1], z[-1])
        Ff, Jf, Jlf = fd.residual_jacobian(z[:-1], z[-1])
        exact = np.append(J[-1], Jl[-1])
        fwd = np.append(Jf[-1], Jlf[-1])
        assert F[-1] == pytest.approx(Ff[-1], abs=1e-13)
        np.testing.assert_allclose(J[:-1], Jf[:-1], atol=1e-12)  # the shooting rows are unchanged
        h = 1e-5
        central = np.array([(_g_of(ex, z + h * e) - _g_of(ex, z - h * e)) / (2 * h) for e in np.eye(len(z))])
        scale = np.max(np.abs(central))
        assert np.max(np.abs(exact - central)) < 1e-7 * scale
        assert np.max(np.abs(fwd - exact)) < 1e-4 * scale  # forward differences: O(h) off
        # ... and the exact gradient is the closer one to the central differences
        assert np.max(np.abs(exact - central)) < np.max(np.abs(fwd - central))


@pytest.mark.parametrize("method", [SingleShooting(), MultipleShooting(3)])
def test_exact_ns_gradient_against_differences(method, rossler):
    """NS: g = prod (mu_i mu_j - 1) of the reduced factors; its gradient includes the derivative of
    the completion of the flow direction. Against central differences, on the orbit and off it."""
    probs, _ = _curve_problem(rossler, {"c": 2.5}, None, "c", "a", "NS", method)
    ex, fd = probs["exact"], probs["fd"]
    z0 = np.concatenate((ex.u0, [ex.lam0]))
    rng = np.random.default_rng(1)
    for z in (z0, z0 + 1e-3 * rng.standard_normal(len(z0))):
        _, J, Jl = ex.residual_jacobian(z[:-1], z[-1])
        _, Jf, Jlf = fd.residual_jacobian(z[:-1], z[-1])
        exact, fwd = np.append(J[-1], Jl[-1]), np.append(Jf[-1], Jlf[-1])
        h = 1e-5
        central = np.array([(_g_of(ex, z + h * e) - _g_of(ex, z - h * e)) / (2 * h) for e in np.eye(len(z))])
        scale = np.max(np.abs(central))
        err, err_fd = np.max(np.abs(exact - central)), np.max(np.abs(fwd - central))
        assert err < 1e-5 * scale
        assert err < 0.05 * err_fd  # forward differences are O(h) off; the exact gradient is not


def test_scipy_backend_gives_the_same_gradient():
    m = load_model("brusselator")
    args = ({"A": 1.0, "B": 2.4}, None, "B", "A", "LPC", SingleShooting())
    hy, _ = _curve_problem(m, *args)
    sc, _ = _curve_problem(m, *args, backend="scipy")
    z = np.concatenate((hy["exact"].u0, [hy["exact"].lam0]))
    _, J1, l1 = hy["exact"].residual_jacobian(z[:-1], z[-1])
    _, J2, l2 = sc["exact"].residual_jacobian(z[:-1], z[-1])
    g1, g2 = np.append(J1[-1], l1[-1]), np.append(J2[-1], l2[-1])
    assert np.max(np.abs(g1 - g2)) < 1e-7 * np.max(np.abs(g1))


def test_gradient_option_validates(vdp2):
    probs, _ = _curve_problem(vdp2, {"mu": 1.0, "w": 1.2}, CycleGuess([2.0, 0.0], 5.5), "mu", "w", "LPC",
                              SingleShooting())
    p = probs["exact"]
    sp = SpecialPoint("LPC", p.u0[:-1], 1.0, p.u0[:2], p.p_fixed)
    with pytest.raises(ValueError, match="gradient"):
        CycleCurveProblem(p.base, sp, "w", "LPC", gradient="analytic")


def test_capsule_lpc_curve_exact_matches_fd():
    """The 1:2 tongue's fold of cycles in (gamma, eta_in), traced both ways: the same points."""
    m = load_model("capsule")
    probe = CycleProblem(m, {"eta_in": 5.0, "gamma": 0.1, "k_e": 1.0})
    g = guess_from_integration(probe, transient=1000)
    pr = CycleProblem(m, probe.p, g.winding)
    o = solve_cycle(pr, g)
    br = continue_cycle(pr, o, "gamma", lam_range=(0.03, 0.1), direction=-1)
    lpc, = br.points_of("LPC")
    curves = {gr: continue_cycle_curve(CycleContinuationProblem(pr, "gamma", o), lpc, "eta_in",
                                       second_range=(4.99, 5.03), max_points=8, gradient=gr)
              for gr in ("exact", "fd")}
    ex, fd = curves["exact"], curves["fd"]
    assert len(ex) >= 6
    eta_f, gam_f = fd.param("eta_in"), fd.param("gamma")
    # every exact point on the FD curve (its points are converged to 1e-10; interpolation between
    # points a step ~0.005 apart is the larger error, so compare only where the steps coincide)
    common = [i for i, e in enumerate(ex.param("eta_in")) if np.min(np.abs(eta_f - e)) < 1e-9]
    assert len(common) >= 3
    for i in common:
        j = int(np.argmin(np.abs(eta_f - ex.param("eta_in")[i])))
        assert ex.param("gamma")[i] == pytest.approx(gam_f[j], abs=1e-9)


@pytest.mark.parametrize("v", [[0.3, -1.2, 0.7, 2.0], [1.0, 0.5, 0.0, 0.0], [-0.4, 0.0, 1.1, 0.0]])
def test_completion_is_floquets_and_its_derivative_the_differences(v):
    """``_completion`` returns :func:`floquet._complete`'s matrix and its derivative: against central
    differences of ``_complete`` along each column of a random ``dvs``. The last two flow directions
    lie in coordinate planes (an orbit with x_n = 0: the double-Hopf normal form's cycles), where
    the completion from a QR of [v/|v|, I] had a singular triangular factor."""
    from bifurc.periodic.floquet import _complete
    from bifurc.periodic.second_order import _completion
    v = np.array(v)
    dvs = np.random.default_rng(3).normal(size=(4, 3))
    Q, dQ = _completion(v, dvs)
    assert np.allclose(Q, _complete(v, 4), atol=1e-15, rtol=0)
    assert np.allclose(Q.T @ Q, np.eye(4), atol=1e-14)
    h = 1e-6
    for q in range(3):
        fd = (_complete(v + h * dvs[:, q], 4) - _complete(v - h * dvs[:, q], 4)) / (2 * h)
        assert np.abs(dQ[q] - fd).max() < 1e-8, q
