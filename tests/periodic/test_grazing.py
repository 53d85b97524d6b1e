"""Swinging vesicle orbits that graze alpha = 0 (issue 11, item 1).

Truth: long integrations of our own (scipy DOP853 on the model's right-hand side, not the
shooting or its integrator) on both sides of the located graze: theta swings (bounded, range
below pi/2) before it and winds (one half-turn per period, theta modulo pi) after it. The
exponent of min alpha ~ |eta* - eta|^k is measured on the branch (k = 0.97); separate long
integrations (not in the test: 25 s each) gave min alpha 5.27e-3, 2.67e-3, 1.30e-3 at
eta* - 0.008, 0.004, 0.002, i.e. k = 0.98 and 1.04.
"""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from bifurc import load_model
from bifurc.continuation import BranchStatus, ContinuationOptions
from bifurc.periodic import CycleProblem, cycle_from_integration
from bifurc.periodic.continuation import CycleContinuationProblem
from bifurc.periodic.grazing import chart_boundary, grazing_end
from bifurc.periodic.segments import continue_cycle_adaptive


def _attractor(model, eta, t_end=700.0):
    p = model.param_vector({"eta_in": eta, "gamma": 1.0})
    s = solve_ivp(lambda t, x: model.rhs(x, p), (0, t_end), [0.3, 0.3], rtol=1e-9, atol=1e-11, method="DOP853",
                  t_eval=np.linspace(t_end / 2, t_end, 40001))
    return s.y  # alpha, theta on the second half


def test_vesicle_swinging_family_ends_at_the_graze_where_tumbling_begins():
    m = load_model("vesicle")
    pr = CycleProblem(m, {"eta_in": 5.8, "gamma": 1.0})
    orb, _ = cycle_from_integration(pr, None, 500.0)
    assert orb.converged and orb.winding == {"theta": 0}
    prob = CycleContinuationProblem(pr, "eta_in", orb)
    br, fin = continue_cycle_adaptive(prob, options=ContinuationOptions(direction=1, lam_max=6.2, ds=0.01,
                                                                        ds_max=0.05, max_points=120))
    # the reproducer ended "left the domain ... the orbit collapsed onto an equilibrium" here
    assert br.status is BranchStatus.GRAZING, br.message
    gr = br.special_points[-1]
    assert gr.kind == "GR" and gr.data["coordinate"] == "alpha"
    ps = gr.data["lam_star"]
    assert 5.9093 < ps < 5.9100 and gr.data["minimum"] < 1e-3
    assert gr.data["exponent"] == pytest.approx(1.0, abs=0.1)  # a transversal passage: linear
    assert gr.data["winding_before"] == {"theta": 0} and abs(gr.data["winding_after"]["theta"]) == 1
    # independent: swinging before, winding after
    a, th = _attractor(m, ps - 0.003)
    assert np.ptp(th) < np.pi / 2 and np.min(np.abs(a)) > 5e-4
    a, th = _attractor(m, ps + 0.003)
    T = gr.data["period"]
    half_turns = (th[-1] - th[0]) / np.pi
    assert abs(abs(half_turns) - 350.0 / T) < 2.0  # one half-turn of theta per period (theta mod pi)


def test_chart_boundary_and_no_graze_elsewhere():
    assert chart_boundary(load_model("vesicle")) == 0
    assert chart_boundary(load_model("vanderpol")) is None
    m = load_model("vanderpol")
    from bifurc.periodic import CycleGuess, solve_cycle
    from bifurc.periodic.continuation import continue_cycle
    pr = CycleProblem(m, {"mu": 1.0})
    o = solve_cycle(pr, CycleGuess(np.array([2.0, 0.0]), 6.66))
    br = continue_cycle(pr, o, "mu", direction=1, max_points=10, ds_max=0.2)
    prob = CycleContinuationProblem(pr, "mu", o)
    assert grazing_end(prob, br) is None


def test_vesicle_family_continued_through_the_graze_with_the_new_winding():
    from bifurc.periodic.grazing import continue_through_graze
    m = load_model("vesicle")
    pr = CycleProblem(m, {"eta_in": 5.8, "gamma": 1.0})
    orb, _ = cycle_from_integration(pr, None, 500.0)
    prob = CycleContinuationProblem(pr, "eta_in", orb)
    opts = ContinuationOptions(direction=1, lam_min=5.56, lam_max=6.2, ds=0.01, ds_max=0.05, max_points=120)
    br, fin = continue_cycle_adaptive(prob, options=opts)
    assert br.status is BranchStatus.GRAZING
    full = continue_through_graze(fin, br, opts)
    assert full.status is BranchStatus.BOUNDARY and full.lam[-1] == pytest.approx(6.2)
    k = len(br)
    w = full.meta["winding"]
    assert w[k - 1] == {"theta": 0} and abs(w[k]["theta"]) == 1 and w[-1] == w[k]
    # the family is continuous modulo pi across the graze: parameter and period
    assert abs(full.lam[k] - full.lam[k - 1]) < 1e-3
    assert abs(full.u[k, -1] - full.u[k - 1, -1]) < 1e-3 * full.u[k, -1]
    # independent: the tumbling period from a long integration (time per half-turn of theta)
    j = int(np.argmin(np.abs(full.lam - 6.0)))
    a, th = _attractor(m, full.lam[j])
    t = np.linspace(350.0, 700.0, 40001)
    turns = np.abs(th - th[0]) / np.pi
    i = np.searchsorted(turns, np.floor(turns[-1]))
    T_int = (t[i] - t[0]) / np.floor(turns[-1])  # whole half-turns over the time they took
    assert T_int == pytest.approx(full.u[j, -1], rel=2e-3)


def test_walk_stalled_at_the_graze_is_a_graze():
    """k_e = 100, gamma = 3: the tank-treading orbit continued in eta_in from 3 stalls at the minimum
    step at eta_in = 5.4116887 with min |alpha| = 1.9e-7 (it fell from 5.2e-7 over the last 8 points,
    steps of 1e-7): the end used to be 'corrector failed' because the tail's minimum had not fallen
    tenfold. The graze is independent truth from a second walk (from eta_in = 5.2, by run.continue_cycles)
    that reaches min |alpha| = 3e-11 at eta_in* = 5.41169541."""
    from bifurc import load_model
    from bifurc.periodic import CycleGuess, CycleProblem, continue_cycle, solve_cycle
    from bifurc.scan.classify import ClassifyOptions
    from bifurc.scan.modes import capsule_modes
    m = load_model("capsule")
    params = {"k_e": 100.0, "gamma": 3.0, "eta_in": 3.0}
    a = capsule_modes(m, params, options=ClassifyOptions(transient=200.0, T=300.0)).attractors[0]
    pr = CycleProblem(m, params, a.evidence["winding"])
    br = continue_cycle(pr, solve_cycle(pr, CycleGuess(a.x, a.evidence["period"])), "eta_in", lam_range=(1.0, 10.0),
                        ds=0.02, ds_max=0.1, max_points=200)
    assert br.status is BranchStatus.GRAZING, br.message
    gr = [s for s in br.special_points if s.kind == "GR"][0]
    assert abs(gr.data["lam_star"] - 5.41169541) < 1e-6
    assert gr.data["winding_after"] == {"theta": -1, "phi": 0}
