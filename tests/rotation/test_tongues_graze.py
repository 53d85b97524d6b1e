"""GR tongue edges of the capsule (eta_in = 5): the 1:0 | 0:1 boundary past the fold edges' ends.

Truth, independent of the grazing curve (its eps-held orbits carried to min |alpha| = 0): (1) a
one-parameter cycle continuation in gamma at the fixed k_e of a curve point, from an orbit found by
integration there, ends GRAZING at that point's gamma (within 1e-6); (2) long integrations (scipy's
DOP853, not the shooting's integrator) just below and just above the point wind 1:0 (theta turns,
phi does not) and 0:1 (phi turns, theta does not).
"""
import numpy as np
import pytest

from bifurc import load_model
from bifurc.continuation import BranchStatus, ContinuationOptions
from bifurc.integrate import integrate
from bifurc.periodic import CycleGuess, CycleProblem, cycle_from_integration, solve_cycle
from bifurc.periodic.continuation import CycleContinuationProblem
from bifurc.periodic.segments import continue_cycle_adaptive
from bifurc.rotation.graze_edges import GrazeSeed, graze_edge

X0 = (0.3, 0.3, 0.0)


@pytest.fixture(scope="module")
def edge():
    m = load_model("capsule")
    e, found = graze_edge(m, {"eta_in": 5.0}, "k_e", (0.0, 10.0), "gamma", (0.015, 0.4),
                          GrazeSeed(10.0, 0.305, 1, X0), max_points=4, ds=0.5, ds_max=0.5)
    return m, e, found


def _graze_at(m, k_e, gamma, toward):
    p = {"eta_in": 5.0, "k_e": k_e, "gamma": gamma}
    orb, _ = cycle_from_integration(CycleProblem(m, p), list(X0), 1000.0)
    pr = CycleProblem(m, p, orb.winding)
    orb = solve_cycle(pr, CycleGuess(orb.x0, orb.period))
    lim = dict(lam_max=gamma + 0.05) if toward > 0 else dict(lam_min=gamma - 0.05)
    br, _ = continue_cycle_adaptive(CycleContinuationProblem(pr, "gamma", orb), options=ContinuationOptions(
        direction=toward, ds=0.002, ds_max=0.005, max_points=200, **lim))
    assert br.status is BranchStatus.GRAZING, br.message
    return br.special_points[-1].data


def _turns(m, k_e, gamma, t_end=3000.0):
    """Turns of theta and phi over the second half of a long integration from X0 (scipy's DOP853 through
    bifurc.integrate, not the shooting's Taylor integrator)."""
    tr = integrate(m, list(X0), t_end, {"eta_in": 5.0, "k_e": k_e, "gamma": gamma}, method="dop853", rtol=1e-9,
                   atol=1e-11, t_eval=[t_end / 2, t_end])
    d = (tr.x[-1] - tr.x[0]) / (2 * np.pi)
    return abs(d[1]), abs(d[2])


def test_gr_edge_from_k_e_10_is_the_one_parameter_graze_and_separates_the_windings(edge):
    m, e, found = edge
    assert e.kind == "GR" and found["before"] == (1, 0) and found["after"] == (0, 1)
    assert found["at"][1] == pytest.approx(0.31479, abs=5e-5)  # the k_e = 10 staircase's direct transition
    P = e.points
    assert len(P) >= 3 and np.all(np.diff(P[:, 0]) > 0) and np.all(np.diff(P[:, 1]) > 0)
    assert P[-1, 0] == pytest.approx(10.0) and P[0, 0] < 9.0
    assert any(d["type"] == "bound" for d in e.ends)
    # an interior point where the transition is direct (k_e > 9; below ~9 the 1:0 orbit's graze lies
    # inside the 1:1 region, [0.2417, 0.2805] at k_e = 8, and an integration from X0 settles on 1:1)
    k_e, gamma = P[int(np.argmin(np.abs(P[:, 0] - 9.5)))]
    assert 9.0 < k_e < 10.0
    below = _graze_at(m, k_e, gamma - 0.01, 1)   # the 1:0 orbit continued up to its graze
    above = _graze_at(m, k_e, gamma + 0.01, -1)  # the 0:1 orbit continued down to its graze
    assert below["lam_star"] == pytest.approx(gamma, abs=1e-6)
    assert above["lam_star"] == pytest.approx(gamma, abs=1e-6)
    assert below["winding_before"] == {"theta": -1, "phi": 0} and above["winding_before"] == {"theta": 0, "phi": -1}
    th, ph = _turns(m, k_e, gamma - 0.003)
    assert th > 20 and ph < 1  # 1:0: theta tumbles (a turn per ~40 time units), phi swings
    th, ph = _turns(m, k_e, gamma + 0.003)
    assert ph > 20 and th < 1  # 0:1


def test_gr_edge_in_the_map_json_and_png(edge, tmp_path):
    from types import SimpleNamespace

    from bifurc.rotation.plots import plot_tongues
    from bifurc.rotation.tongues import meet_fold_edges
    m, e, found = edge
    d = e.to_dict()
    assert d["type"] == "GR" and len(d["points"]) == len(e.points) and len(d["ends"]) == 2
    tm = SimpleNamespace(x="k_e", y="gamma", x_range=(0.0, 10.0), y_range=(0.015, 0.4), tongues=[], at=1.0,
                         seeds=(1.0,), grazes=[{"edge": e, "seed": found}])
    meet_fold_edges(e, [], (10.0, 0.385))  # no fold edges: nothing to meet, the ends unchanged
    assert all(x["type"] != "meets fold edge" for x in e.ends)
    out = plot_tongues(tm, tmp_path / "t.png")
    assert (tmp_path / "t.png").stat().st_size > 1000 and out == tmp_path / "t.png"


def test_meet_fold_edges_names_the_fold_end_a_gr_end_reaches():
    from types import SimpleNamespace

    from bifurc.rotation.edge_ends import end_doc
    from bifurc.rotation.tongues import FoldCurve, meet_fold_edges
    fold = FoldCurve(np.array([[1.0, 0.1], [5.41, 0.2087]]), [], "LPC")
    far = FoldCurve(np.array([[1.0, 0.3], [3.0, 0.35]]), [], "LPC")
    t = SimpleNamespace(p=1, q=1, edges=[far, fold])
    gr = FoldCurve(np.array([[5.4105, 0.2088], [8.0, 0.28]]),
                   [end_doc("gr", "backward", "max_points", (5.4105, 0.2088), "m"),
                    end_doc("gr", "forward", "bound", (8.0, 0.28), "b")], "GR", kind="GR")
    meet_fold_edges(gr, [t], (10.0, 0.385))
    assert gr.ends[0]["type"] == "meets fold edge" and "1:1 upper" in gr.ends[0]["message"]
    assert gr.ends[1]["type"] == "bound"  # a bound stays a bound
    gr2 = FoldCurve(gr.points, [end_doc("gr", "backward", "max_points", (6.5, 0.25), "m")], "GR", kind="GR")
    meet_fold_edges(gr2, [t], (10.0, 0.385))
    assert gr2.ends[0]["type"] == "max_points"  # 0.11 of the plane away: not met
