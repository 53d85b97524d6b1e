"""Continuation of cycles: LPC, PD, NS against the paper, independent shooting solves and integrations."""
import numpy as np
import pytest

from bifurc import load_model
from bifurc.periodic import (CycleContinuationProblem, CycleGuess, CycleProblem, continue_cycle,
                             continue_cycle_curve, guess_from_integration, solve_cycle, solve_from_hopf,
                             switch_at_pd)
from bifurc.periodic.continuation import start_at_hopf



def _orbit(model, params, transient=500):
    probe = CycleProblem(model, params)
    g = guess_from_integration(probe, transient=transient)
    pr = CycleProblem(model, probe.p, g.winding)
    o = solve_cycle(pr, g)
    assert o.converged, o.message
    return pr, o


def _max_mod(model, pr, o, **params):
    r = solve_cycle(pr.with_params({**model.param_dict(pr.p), **params}), CycleGuess(o.x0, o.period))
    assert r.converged, r.message
    return r


@pytest.fixture(scope="module")
def capsule():
    return load_model("capsule")


def test_capsule_ns_is_the_tt_sw_boundary(capsule):
    """k_e = 1, gamma = 1.2: the 0:1 orbit loses stability in a torus bifurcation at the paper's eta = 5.7484."""
    pr, o = _orbit(capsule, {"eta_in": 5.7, "gamma": 1.2, "k_e": 1.0})
    br = continue_cycle(pr, o, "eta_in", lam_range=(5.7, 5.8), direction=1)
    ns, = br.points_of("NS")
    assert ns.lam == pytest.approx(5.7484, abs=1e-4)
    assert np.abs(ns.data["multipliers"]) == pytest.approx([1.0, 1.0], abs=1e-8)
    assert 0 < ns.data["angle"] < np.pi and ns.data["period"] > 0
    # located to 1e-8 in eta: independent solves just either side straddle |mu| = 1
    lo = _max_mod(capsule, pr, o, eta_in=ns.lam - 2e-8)
    hi = _max_mod(capsule, pr, o, eta_in=ns.lam + 2e-8)
    assert np.max(np.abs(lo.multipliers)) < 1 < np.max(np.abs(hi.multipliers))
    assert br.stable[0] and not br.stable[-1]


def test_capsule_lpc_at_gamma_tt(capsule):
    """eta_in = 5: the tank-treading (0:1) orbit exists above a fold of cycles at gamma_tt = 0.068."""
    pr, o = _orbit(capsule, {"eta_in": 5.0, "gamma": 0.1, "k_e": 1.0}, transient=1000)
    assert o.winding == {"theta": 0, "phi": -1}
    br = continue_cycle(pr, o, "gamma", lam_range=(0.03, 0.1), direction=-1)
    lpc, = br.points_of("LPC")
    assert lpc.lam == pytest.approx(0.068, abs=1e-3)
    assert min(br.lam) >= lpc.lam - 1e-9  # no orbit of the branch below the fold
    assert np.min(np.abs(lpc.data["multipliers"] - 1)) < 1e-4  # a second multiplier 1 at the fold
    # the branch comes back unstable (a multiplier > 1) after the fold
    assert br.stable[0] and not br.stable[-1]


def test_capsule_ns_curve(capsule):
    pr, o = _orbit(capsule, {"eta_in": 5.74, "gamma": 1.2, "k_e": 1.0})
    br = continue_cycle(pr, o, "eta_in", lam_range=(5.74, 5.76), direction=1)
    ns, = br.points_of("NS")
    base = CycleContinuationProblem(pr, "eta_in", o)
    cur = continue_cycle_curve(base, ns, "gamma", second_range=(1.15, 1.25), max_points=12)
    assert len(cur) >= 3 and cur.kind == "NS curve"
    eta, gam = cur.param("eta_in"), cur.param("gamma")
    assert np.interp(1.2, gam[np.argsort(gam)], eta[np.argsort(gam)]) == pytest.approx(ns.lam, abs=1e-6)
    for i in (0, len(cur) - 1):  # independent solves at curve points: a pair on the unit circle
        r = _max_mod(capsule, pr, o, eta_in=eta[i], gamma=gam[i])
        assert np.max(np.abs(r.multipliers)) == pytest.approx(1.0, abs=1e-6)


def test_rossler_period_doubling_and_switch(rossler):
    pr, o = _orbit(rossler, {"c": 2.5}, transient=300)
    br = continue_cycle(pr, o, "c", lam_range=(2.5, 3.5), direction=1)
    pd, = br.points_of("PD")
    assert pd.data["multiplier"].real == pytest.approx(-1.0, abs=1e-8)
    lo = _max_mod(rossler, pr, o, c=pd.lam - 1e-8)
    hi = _max_mod(rossler, pr, o, c=pd.lam + 1e-8)
    assert lo.multipliers[0].real > -1 > hi.multipliers[0].real  # located to 1e-8 in c
    # the doubled family: born with period 2 T_PD, and at c = 3.5 it is the attractor a long
    # integration finds (period two: the detected return takes about twice the single period)
    dbl = switch_at_pd(pr, br, pd, "c", lam_min=2.5, lam_max=3.5)
    # issue 10 item 7: each doubled orbit once (the pitchfork's two sides are the same orbits
    # shifted by T): no two points share (c, period)
    key = np.round(np.column_stack([dbl.lam, dbl.u[:, -1]]), 9)
    assert len(np.unique(key, axis=0)) == len(dbl)
    i0 = np.argmin(np.abs(dbl.lam - pd.lam))
    assert dbl.u[i0, -1] == pytest.approx(2 * pd.data["period"], rel=1e-3)
    assert dbl.lam.max() == pytest.approx(3.5)
    i = int(np.argmax(dbl.lam))
    g = guess_from_integration(CycleProblem(rossler, {"c": 3.5}), transient=500, return_tol=1e-3)
    assert g.period == pytest.approx(dbl.u[i, -1], rel=1e-3)
    single_T = br.u[np.argmax(br.lam), -1]
    assert abs(dbl.u[i, -1] - 2 * single_T) > 1e-2  # a new orbit, not the old one twice


def test_doubled_family_adapts_its_segments(rossler):
    """switch_at_pd(adapt=True): the doubled family's segments adapt along it (a policy that asks for
    more than its two at growth 4 re-meshes it to four), and it has the same next doubling and end as
    on its fixed mesh; its orbits close after 2T under scipy (independent of bifurc)."""
    from scipy.integrate import solve_ivp

    from bifurc.periodic.segments import SegmentPolicy
    pr, o = _orbit(rossler, {"c": 2.5}, transient=300)
    br = continue_cycle(pr, o, "c", lam_range=(2.5, 3.5), direction=1)
    pd, = br.points_of("PD")
    kw = dict(lam_min=2.5, lam_max=4.5, max_points=400)
    fixed = switch_at_pd(pr, br, pd, "c", **kw)
    moved = switch_at_pd(pr, br, pd, "c", adapt=True, policy=SegmentPolicy(max_growth=4.0, target_growth=3.0), **kw)
    assert moved.meta["segments"][0] == 2 and max(moved.meta["segments"]) > 2
    assert moved.u.shape[1] == 3 * max(moved.meta["segments"]) + 1
    pd2, = fixed.points_of("PD")
    qd2, = moved.points_of("PD")
    assert abs(qd2.lam - pd2.lam) < 1e-10 and abs(qd2.u[-1] - pd2.u[-1]) < 1e-8
    assert moved.lam.max() == pytest.approx(fixed.lam.max(), abs=1e-9)
    # the default policy keeps the two segments of the doubled mesh here, and the fixed mesh's points
    same = switch_at_pd(pr, br, pd, "c", adapt=True, **kw)
    assert same.meta["segments"] == [2] and np.allclose(same.lam, fixed.lam, atol=1e-9)
    p = rossler.param_vector(dict(zip(rossler.param_names, moved.params[-1])))
    x0, T = moved.u[-1, :3], moved.u[-1, -1]
    sol = solve_ivp(lambda t, y: rossler.rhs(y, p), (0, T), x0, method="DOP853", rtol=1e-12, atol=1e-12)
    assert np.max(np.abs(sol.y[:, -1] - x0)) < 1e-7


def test_brusselator_family_from_hopf():
    m = load_model("brusselator")
    pr, o, phase, d = start_at_hopf(m, {"A": 1.0, "B": 2.0}, "B", [1.0, 2.0])
    assert d == 1 and o.period == pytest.approx(2 * np.pi, rel=1e-4)  # supercritical: cycles for B > 2
    br = continue_cycle(pr, o, "B", phase=phase, lam_range=(1.9, 2.3), direction=d)
    assert br.lam.max() == pytest.approx(2.3)
    i = int(np.argmin(np.abs(br.lam - 2.1)))
    ref = solve_from_hopf(CycleProblem(m, {"A": 1.0, "B": br.lam[i]}), [1.0, br.lam[i]])
    assert br.u[i, -1] == pytest.approx(ref.period, rel=1e-10)
    # independent of bifurc: the continued orbit closes under scipy on the hand-written Brusselator
    from scipy.integrate import solve_ivp
    A, B = 1.0, br.lam[i]
    sol = solve_ivp(lambda t, u: [A - (B + 1) * u[0] + u[0] ** 2 * u[1], B * u[0] - u[0] ** 2 * u[1]],
                    (0, br.u[i, -1]), br.u[i, :2], method="DOP853", rtol=1e-12, atol=1e-13)
    assert np.abs(sol.y[:, -1] - br.u[i, :2]).max() < 1e-8
    assert np.hypot(*(br.u[i, :2] - [1.0, B])) > 0.1  # a real orbit, not the equilibrium
    assert not br.points_of("LPC") and not br.points_of("PD") and not br.points_of("NS")


def test_capsule_one_two_tongue_edges(capsule):
    """eta_in = 5, k_e = 1: the paper's 1:2 locking at gamma = 0.05 (theta turns once while phi turns
    twice). Its family is a loop of node and saddle orbits joined at two folds: the tongue's edges.
    Every LPC has a multiplier 1 (turns of the phase section's intersection are not reported).
    The loop is closed modulo the angle periods: the engine ends it (CLOSED) when it is back at the
    first orbit, after one turn (two LPCs, not four), well before max_points."""
    from bifurc.continuation import BranchStatus
    from bifurc.periodic import cycle_from_integration
    o, _ = cycle_from_integration(CycleProblem(capsule, {"eta_in": 5.0, "gamma": 0.05, "k_e": 1.0}),
                                  transient=1000)
    assert o.converged and o.winding == {"theta": -1, "phi": -2} and o.stable
    pr = CycleProblem(capsule, o.p, o.winding)
    br = continue_cycle(pr, o, "gamma", lam_range=(0.03, 0.07), ds_max=0.5, max_points=100, direction=1)
    lpcs = sorted(sp.lam for sp in br.points_of("LPC"))
    assert len(lpcs) == 2
    assert lpcs[0] < 0.05 < lpcs[1] and lpcs[1] - lpcs[0] < 0.005
    for sp in br.points_of("LPC"):
        assert np.min(np.abs(sp.data["multipliers"] - 1)) < 1e-5
    assert br.stable[0] and not br.stable.all()  # node orbits, then saddle orbits after the first fold
    assert br.status is BranchStatus.CLOSED and len(br) < 60
    # the last step crossed gamma = 0.05 upwards near the first orbit on the torus (independent integration)
    assert br.lam[-2] < 0.05 < br.lam[-1]
    w = (0.05 - br.lam[-2]) / (br.lam[-1] - br.lam[-2])
    # period interpolated to gamma = 0.05 is the first orbit's (the steps are ~3e-4 in gamma, the
    # period changes by ~0.3 per step: linear interpolation is good to ~1e-4)
    assert br.stable[-1] and (1 - w) * br.u[-2, -1] + w * br.u[-1, -1] == pytest.approx(o.period, rel=5e-4)
    # the last orbit closes after its period with winding (-1, -2) under scipy on MODEL.md's equations
    from scipy.integrate import solve_ivp

    from model.test_capsule_equations import capsule_by_hand
    P = {"eta_in": 5.0, "gamma": br.lam[-1], "k_e": 1.0}
    sol = solve_ivp(lambda t, y: capsule_by_hand(y, **P), (0, br.u[-1, -1]), br.u[-1, :3], method="DOP853",
                    rtol=1e-12, atol=1e-12)
    assert sol.y[:, -1] - br.u[-1, :3] == pytest.approx([0.0, -np.pi, -2 * np.pi], abs=1e-7)
    # the crossing of gamma = 0.05 is on the first orbit on the torus: distance with the angles
    # reduced by plain numpy modulo pi (linear interpolation between points: ~1e-3)
    xs = pr.get_backend().trajectory(o.x0, (0.0, o.period), o.p, t_eval=np.linspace(0, o.period, 4001)).x
    x_cross = (1 - w) * br.u[-2, :3] + w * br.u[-1, :3]
    d = xs - x_cross
    d[:, 1:] = (d[:, 1:] + np.pi / 2) % np.pi - np.pi / 2
    assert np.min(np.linalg.norm(d, axis=1)) < 5e-3
    assert np.linalg.norm(x_cross - o.x0) > 1.0  # on the lifts it is elsewhere: the engine's own test is blind


def test_coupled_phases_locking_edges_closed_form():
    """Kuramoto pair: psi = th2 - th1 obeys psi' = (w2 - w1) - 2K sin psi; locked (1:1) orbits exist for
    |w2 - w1| <= 2K with period 2 pi / ((w1 + w2)/2) and multiplier exp(-2K cos psi* T); the locking
    edges w2 = w1 +- 2K are folds of cycles."""
    m = load_model("coupled_phases")
    w1, w2, K = 1.0, 1.2, 0.5
    pr = CycleProblem(m, {"omega1": w1, "omega2": w2, "K": K}, {"th1": 1, "th2": 1})
    o = solve_cycle(pr, CycleGuess([0.0, 0.2], 5.0))
    T = 2 * np.pi / ((w1 + w2) / 2)
    psi = np.arcsin((w2 - w1) / (2 * K))
    assert o.period == pytest.approx(T, rel=1e-12)
    assert o.multipliers[0].real == pytest.approx(np.exp(-2 * K * np.cos(psi) * T), rel=1e-8)
    up = continue_cycle(pr, o, "omega2", lam_range=(-1.0, 3.0), direction=1, ds_max=0.2, max_points=80)
    down = continue_cycle(pr, o, "omega2", lam_range=(-1.0, 3.0), direction=-1, ds_max=0.2, max_points=80)
    (hi,), (lo,) = up.points_of("LPC")[:1], down.points_of("LPC")[:1]
    assert hi.lam == pytest.approx(w1 + 2 * K, abs=1e-8)
    assert lo.lam == pytest.approx(w1 - 2 * K, abs=1e-8)


def test_rossler_pd_with_multiple_shooting(rossler):
    from bifurc.periodic import MultipleShooting, cycle_from_integration
    pr = CycleProblem(rossler, {"c": 2.5})
    o, _ = cycle_from_integration(pr, transient=300, method=MultipleShooting(3))
    assert o.converged and o.mesh.shape == (3, 3)
    br = continue_cycle(pr, o, "c", lam_range=(2.5, 3.0), direction=1)
    pd, = br.points_of("PD")
    single = continue_cycle(pr, solve_cycle(pr, CycleGuess(o.x0, o.period)), "c", lam_range=(2.5, 3.0),
                            direction=1).points_of("PD")[0]
    assert pd.lam == pytest.approx(single.lam, abs=1e-8)  # two discretisations, one PD
    dbl = switch_at_pd(pr, br, pd, "c", lam_min=2.5, lam_max=3.0)
    assert dbl.u.shape[1] == 2 * 3 * 3 + 1 and dbl.lam.max() == pytest.approx(3.0)
    assert not dbl.special_points or all(sp.kind == "EP" for sp in dbl.special_points)
