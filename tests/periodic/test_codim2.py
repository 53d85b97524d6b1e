"""LPC and PD curves against independent one-parameter continuations at points of the curve."""
import numpy as np
import pytest

from bifurc import load_model
from bifurc.periodic import (CycleContinuationProblem, CycleGuess, CycleProblem, continue_cycle,
                             continue_cycle_curve, guess_from_integration, solve_cycle)


def _family(model, params, param, lam_range, direction, transient=500):
    probe = CycleProblem(model, params)
    g = guess_from_integration(probe, transient=transient)
    pr = CycleProblem(model, probe.p, g.winding)
    o = solve_cycle(pr, g)
    return pr, o, continue_cycle(pr, o, param, lam_range=lam_range, direction=direction)


def test_capsule_lpc_curve_boundary_of_tank_treading():
    m = load_model("capsule")
    pr, o, br = _family(m, {"eta_in": 5.0, "gamma": 0.1, "k_e": 1.0}, "gamma", (0.03, 0.1), -1, 1000)
    lpc, = br.points_of("LPC")
    cur = continue_cycle_curve(CycleContinuationProblem(pr, "gamma", o), lpc, "eta_in",
                               second_range=(4.99, 5.03), max_points=12)
    assert cur.kind == "LPC curve" and cur.param("eta_in").max() == pytest.approx(5.03)
    j = int(np.argmax(cur.param("eta_in")))
    eta, gam = cur.param("eta_in")[j], cur.param("gamma")[j]
    pr2 = CycleProblem(m, {"eta_in": eta, "gamma": 0.1, "k_e": 1.0}, o.winding)
    o2 = solve_cycle(pr2, CycleGuess(o.x0, o.period))
    b2 = continue_cycle(pr2, o2, "gamma", lam_range=(0.03, 0.1), direction=-1)
    assert b2.points_of("LPC")[0].lam == pytest.approx(gam, abs=1e-8)


def test_rossler_pd_curve(rossler):
    m = rossler
    pr, o, br = _family(m, {"c": 2.5}, "c", (2.5, 3.2), 1, 300)
    pd, = br.points_of("PD")
    cur = continue_cycle_curve(CycleContinuationProblem(pr, "c", o), pd, "a", second_range=(0.19, 0.21),
                               max_points=8)
    assert len(cur) >= 3
    j = int(np.argmin(cur.param("a")))
    a, c = cur.param("a")[j], cur.param("c")[j]
    pr2 = CycleProblem(m, {"a": a, "c": 2.5}, o.winding)
    o2 = solve_cycle(pr2, CycleGuess(o.x0, o.period))
    b2 = continue_cycle(pr2, o2, "c", lam_range=(2.5, 3.2), direction=1)
    assert b2.points_of("PD")[0].lam == pytest.approx(c, abs=1e-8)


def test_curve_arguments_validate():
    m = load_model("capsule")
    pr, o, br = _family(m, {"eta_in": 5.7, "gamma": 1.2, "k_e": 1.0}, "eta_in", (5.7, 5.8), 1)
    ns, = br.points_of("NS")
    base = CycleContinuationProblem(pr, "eta_in", o)
    with pytest.raises(ValueError, match="first one"):
        continue_cycle_curve(base, ns, "eta_in")
    from bifurc.periodic.codim2 import CycleCurveProblem
    with pytest.raises(ValueError, match="curve kind"):
        CycleCurveProblem(base, ns, "gamma", "HB")


def test_capsule_ns_curve_strong_resonances():
    """Along the TT/SW boundary (NS curve of the 0:1 orbit) the critical pair exp(+-i theta) passes
    theta = 2 pi/3 (R3) and pi/2 (R4); independent solves at the located points have that pair."""
    m = load_model("capsule")
    pr, o, br = _family(m, {"eta_in": 5.5, "gamma": 0.85, "k_e": 1.0}, "eta_in", (5.5, 5.7), 1)
    ns, = br.points_of("NS")
    cur = continue_cycle_curve(CycleContinuationProblem(pr, "eta_in", o), ns, "gamma",
                               second_range=(0.74, 0.95), ds_max=0.1, max_points=30)
    kinds = [sp.kind for sp in cur.special_points if sp.kind != "EP"]
    assert sorted(kinds) == ["R3", "R4"]
    for sp in cur.special_points:
        if sp.kind == "EP":
            continue
        theta = {"R3": 2 * np.pi / 3, "R4": np.pi / 2}[sp.kind]
        eta, gam = sp.params[m.param_index("eta_in")], sp.params[m.param_index("gamma")]
        r = solve_cycle(CycleProblem(m, {"eta_in": eta, "gamma": gam, "k_e": 1.0}, o.winding),
                        CycleGuess(o.x0, o.period))
        assert np.abs(r.multipliers) == pytest.approx([1.0, 1.0], abs=1e-7)
        assert abs(np.angle(r.multipliers[0])) == pytest.approx(theta, abs=1e-7)


def test_a_curves_flows_differentiate_in_its_two_parameters_only(rossler):
    """Every variational flow of a cycle curve (its Jacobians, the directional second derivatives,
    Phi-only flows) is that of the curve's two parameters (c, a) of Rossler's three: one compiled
    integrator; the directional derivatives of the subset's sensitivities are those of the
    all-parameter system's columns (forward differences of both, to the difference's own error)."""
    from bifurc.periodic.second_order import along_direction
    m = rossler
    pr, o, br = _family(m, {"c": 2.5}, "c", (2.5, 3.2), 1, 300)
    pd, = br.points_of("PD")
    base = CycleContinuationProblem(pr, "c", o)
    backend = base.sys.backend
    ia, ic = m.param_index("a"), m.param_index("c")
    seen = []
    real = type(backend).flow_jacobian

    def recording(self, x0, t_span, p, *, with_params=False, params=None, **kw):
        seen.append(tuple(sorted(self._param_indices(params))) if params is not None or with_params
                    else self._default_set)
        return real(self, x0, t_span, p, with_params=with_params, params=params, **kw)

    type(backend).flow_jacobian = recording
    try:
        cur = continue_cycle_curve(base, pd, "a", second_range=(0.19, 0.21), max_points=4)
    finally:
        type(backend).flow_jacobian = real
    assert len(cur) >= 3 and seen
    assert set(seen) == {tuple(sorted((ic, ia)))}, set(seen)
    # the subset's difference along a direction against the all-parameter system's columns
    X, T = base.sys.unpack(np.asarray(pd.u, float))
    x, h, p = X[0], T / base.N, np.asarray(pd.params, float)
    v = np.array([0.3, -1.0, 0.5])
    _, Phi2, dp2 = backend.flow_jacobian(x, h, p, with_params=True, params=(ic, ia), **base.sys.tol)
    _, Phi3, dp3 = backend.flow_jacobian(x, h, p, with_params=True, **base.sys.tol)
    Dx2, Dp2 = along_direction(base.sys, x, h, p, (ic, ia), Phi2, dp2, v)
    Dx3, Dp3 = along_direction(base.sys, x, h, p, tuple(range(m.n_params)), Phi3, dp3, v)
    scale = np.max(np.abs(Dx3))
    assert np.max(np.abs(Dx2 - Dx3)) < 1e-5 * scale
    assert np.max(np.abs(Dp2 - Dp3[:, [ic, ia]])) < 1e-5 * max(1.0, np.max(np.abs(Dp3)))
