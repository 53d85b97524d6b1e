"""The capsule's periodic-orbit boundaries are traced: TT/SW is the TT orbit's torus (NS) curve, the
Sync SW 0:2:1 tongue's edge a fold of cycles (LPC).

Truth: MODEL.md's values at k_e = 1, gamma = 1.2 (TT below eta_in = 5.7484; Sync SW 0:2:1 from
6.094), and, at other points of each traced curve, an independent one-parameter cycle
continuation in eta_in at that point's gamma, whose NS (LPC) must lie within 1e-6.
"""
import numpy as np
import pytest

import bifurc
from bifurc.periodic import CycleGuess, CycleProblem, solve_cycle
from bifurc.periodic.continuation import continue_cycle
from bifurc.scan.boundaries import continue_two, locate_on_edge
from bifurc.scan.modes import capsule_modes

M = bifurc.load_model("capsule")
BASE = M.param_dict(M.param_vector({"k_e": 1.0, "gamma": 1.2}))


def _record(eta, gamma=1.2):
    cl = capsule_modes(M, {**BASE, "eta_in": eta, "gamma": gamma})
    return {"params": {"eta_in": eta, "gamma": gamma}, "label": cl.label,
            "evidence": {"attractors": [a.to_dict() for a in cl.attractors]}}


def _kind_along_eta(att, gamma, kind, lo, hi):
    """The ``kind`` points of the orbit ``att`` continued in eta_in at ``gamma`` (independent run)."""
    ev = att["evidence"]
    p = {**BASE, "eta_in": att["eta"], "gamma": gamma}
    pr = CycleProblem(M, p, ev["winding"])
    orb = solve_cycle(pr, CycleGuess(np.asarray(att["state"], float), float(ev["period"])))
    assert orb.converged
    br = continue_cycle(pr, orb, "eta_in", lam_range=(lo, hi), ds=0.005, ds_max=0.02, max_points=200)
    return [s.lam for s in br.special_points if s.kind == kind]


@pytest.mark.parametrize("a, b, labels, kind, paper", [
    (5.7, 5.8, ("TT", "SW"), "NS", 5.7484),
    (6.0, 6.1, ("SW", "Sync SW 0:2:1"), "LPC", 6.094),
])
def test_capsule_boundary_is_its_cycle_bifurcation_curve(a, b, labels, kind, paper):
    ra, rb = _record(a), _record(b)
    assert (ra["label"], rb["label"]) == labels
    prob, sp = locate_on_edge(M, BASE, "eta_in", a, b, ra, rb)
    assert prob is not None, sp
    assert sp.kind == kind and abs(sp.lam - paper) < 6e-4  # MODEL.md's values, to their digits
    # gamma within 1.18-1.22, where eta_in = 6.1 stays inside the 0:2:1 tongue (its independent check's start)
    cur = continue_two(prob, sp, "gamma", first_range=(5.4, 6.4), second_range=(1.18, 1.22), ds=0.004,
                       ds_max=0.02)
    eta, gam = cur.param("eta_in"), cur.param("gamma")
    assert gam.min() < 1.185 and gam.max() > 1.215
    # the orbit on the side that bifurcates, continued again at other gammas of the curve
    side = ra if labels[0] in ("TT", "SW") and kind == "NS" else rb
    att = dict(next(x for x in side["evidence"]["attractors"] if "period" in x["evidence"]), eta=side["params"]["eta_in"])
    for k in (0, len(eta) - 1):
        lo, hi = sorted((eta[k], att["eta"]))
        lams = _kind_along_eta(att, gam[k], kind, lo - 0.01, hi + 0.01)
        assert lams and min(abs(l - eta[k]) for l in lams) < 1e-6, (gam[k], eta[k], lams)


def test_capsule_period_doubling_boundary_is_its_pd_curve():
    """k_e = 8, eta_in = 5: the TB orbit period-doubles near gamma = 0.24 (issue 12); the boundary
    between 'TB with no TT' and 'PD TB with no TT' is that PD point's curve in (eta_in, gamma)."""
    base = M.param_dict(M.param_vector({"k_e": 8.0, "eta_in": 5.0}))

    def rec(g):
        cl = capsule_modes(M, {**base, "gamma": g})
        return {"params": {"eta_in": 5.0, "gamma": g}, "label": cl.label,
                "evidence": {"attractors": [a.to_dict() for a in cl.attractors]}}

    ra, rb = rec(0.23), rec(0.24)
    assert (ra["label"], rb["label"]) == ("TB with no TT", "PD TB with no TT")
    prob, sp = locate_on_edge(M, base, "gamma", 0.23, 0.24, ra, rb)
    assert prob is not None, sp
    assert sp.kind == "PD" and 0.23 < sp.lam < 0.24
    cur = continue_two(prob, sp, "eta_in", first_range=(0.2, 0.3), second_range=(4.9, 5.1), ds=0.004, ds_max=0.02)
    eta, gam = cur.param("eta_in"), cur.param("gamma")
    assert eta.min() < 4.92 and eta.max() > 5.08
    att = next(x for x in ra["evidence"]["attractors"] if "period" in x["evidence"])
    for k in (0, len(eta) - 1):
        # independent: the TB orbit at (eta_k, gamma = 0.23) continued in gamma
        p = {**base, "eta_in": eta[k], "gamma": 0.23}
        pr = CycleProblem(M, p, att["evidence"]["winding"])
        orb = solve_cycle(pr, CycleGuess(np.asarray(att["state"], float), float(att["evidence"]["period"])))
        assert orb.converged
        br = continue_cycle(pr, orb, "gamma", lam_range=(0.225, gam[k] + 0.005), ds=0.002, ds_max=0.005,
                            max_points=100)
        lams = [s.lam for s in br.special_points if s.kind == "PD"]
        assert lams and min(abs(l - gam[k]) for l in lams) < 1e-6, (eta[k], gam[k], lams)


def test_a_special_point_on_a_remeshed_branch_comes_with_a_problem_on_its_mesh(monkeypatch):
    """A branch of :func:`continue_cycle` that re-meshes on its way carries every row on its most
    segments, its special points' too; locate_on_edge returned them with the problem of the orbit it
    started from (one segment), and the curve from them failed ('cannot reshape array of size 6 into
    shape (1,3)'). Here the branch's rows are re-meshed to two segments (segments.remesh) and the
    capsule's SW / Sync SW 0:2:1 boundary is found and followed as on one: its LPC at MODEL.md's
    6.094, and the curve in gamma the one-segment curve (its eta_in at three gammas to 1e-5, the
    interpolation's error between points)."""
    import bifurc.periodic.continuation as PC
    from bifurc.continuation import SpecialPoint
    from bifurc.periodic.segments import remesh
    ra, rb = _record(6.0), _record(6.1)
    prob1, sp1 = locate_on_edge(M, BASE, "eta_in", 6.0, 6.1, ra, rb)
    one = continue_two(prob1, sp1, "gamma", first_range=(5.4, 6.4), second_range=(1.18, 1.22), ds=0.004,
                       ds_max=0.02)
    real = PC.continue_cycle

    def on_two_segments(problem, orbit, param, **kw):
        br = real(problem, orbit, param, **kw)
        cp = PC.CycleContinuationProblem(problem, param, orbit)
        two = lambda u, lam: remesh(cp, np.asarray(u, float), float(lam), 2, fastest=False)  # noqa: E731
        br.u = np.array([two(u, lam) for u, lam in zip(br.u, br.lam)])
        br.special_points = [SpecialPoint(s.kind, two(s.u, s.lam), s.lam, s.state, s.params, s.index, s.data)
                             for s in br.special_points]
        return br
    monkeypatch.setattr(PC, "continue_cycle", on_two_segments)
    prob, sp = locate_on_edge(M, BASE, "eta_in", 6.0, 6.1, ra, rb)
    assert prob.N == 2 and len(sp.u) == 2 * M.n_states + 1
    assert sp.kind == "LPC" and abs(sp.lam - sp1.lam) < 1e-9 and abs(sp.lam - 6.094) < 6e-4
    cur = continue_two(prob, sp, "gamma", first_range=(5.4, 6.4), second_range=(1.18, 1.22), ds=0.004,
                       ds_max=0.02)

    def eta_at(curve, g):  # the fold's eta_in at gamma = g, interpolated between the curve's points
        gam, eta = curve.param("gamma"), curve.param("eta_in")
        i = np.argsort(gam)
        return np.interp(g, gam[i], eta[i])
    assert cur.param("gamma").min() < 1.185 and cur.param("gamma").max() > 1.215
    for g in (1.19, 1.2, 1.21):
        assert abs(eta_at(cur, g) - eta_at(one, g)) < 1e-5, g
