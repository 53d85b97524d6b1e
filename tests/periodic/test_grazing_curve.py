"""The vesicle's SW/TB boundary in (eta_in, gamma) as a GR curve (issue 11, item 1).

Truth: (1) one-parameter GR ends of our own at fixed gamma (cycle continuation in eta_in from a
swinging orbit found by integration, its end located by the branch's own minima of alpha); (2) long
scipy integrations (DOP853, not the shooting's integrator) on both sides of curve points: theta
swings before the graze and winds after it.
"""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from bifurc import load_model
from bifurc.continuation import BranchStatus, ContinuationOptions
from bifurc.periodic import CycleProblem, cycle_from_integration
from bifurc.periodic.continuation import CycleContinuationProblem
from bifurc.periodic.grazing_curve import continue_grazing_curve
from bifurc.periodic.segments import continue_cycle_adaptive


def _graze_end(m, gamma, eta_start):
    pr = CycleProblem(m, {"eta_in": eta_start, "gamma": gamma})
    orb, _ = cycle_from_integration(pr, None, 500.0)
    assert orb.converged and orb.winding == {"theta": 0}
    prob = CycleContinuationProblem(pr, "eta_in", orb)
    br, fin = continue_cycle_adaptive(prob, options=ContinuationOptions(direction=1, lam_max=6.5, ds=0.01,
                                                                        ds_max=0.05, max_points=150))
    assert br.status is BranchStatus.GRAZING, br.message
    return br, fin


def _theta(m, eta, gamma, t_end=600.0):
    p = m.param_vector({"eta_in": eta, "gamma": gamma})
    # the raw field: DOP853's trial stages of a step it then rejects may probe states outside the
    # domain (|alpha| 0.398 on a trajectory that stays below 0.34), where m.rhs raises; the
    # trajectory itself is checked to stay inside
    f, pl = m.numeric.raw("f"), p.tolist()
    s = solve_ivp(lambda t, x: f(x.tolist(), pl), (0, t_end), [0.3, 0.3], rtol=1e-9, atol=1e-11, method="DOP853",
                  t_eval=np.linspace(t_end / 2, t_end, 20001))
    assert s.success and not any(m.domain_violation(x, p) for x in s.y.T)
    return s.y[1]


def test_vesicle_grazing_curve_matches_one_parameter_ends_and_simulation():
    m = load_model("vesicle")
    br, fin = _graze_end(m, 1.0, 5.8)
    gr = br.special_points[-1]
    curve = continue_grazing_curve(fin, gr, "gamma", second_range=(0.8, 1.25), max_points=3, ds=0.3,
                                   ds_max=0.3)  # gamma 0.971 .. 1.035
    assert curve.kind == "grazing curve" and len(curve) >= 5
    g, e = curve.lam, curve.meta["graze_first"]
    assert np.all(np.isfinite(e))
    i0 = int(np.argmin(np.abs(g - 1.0)))
    assert e[i0] == pytest.approx(gr.data["lam_star"], abs=3e-8)
    # the boundary moves: eta_in* increases with gamma here
    assert np.all(np.diff(e[np.argsort(g)]) > 0)
    assert np.ptp(g) > 0.05
    for i in (0, len(curve) - 1):  # the curve's two ends: one-parameter ends at their gamma (measured 6e-9, 7e-11)
        gam = float(g[i])
        b1, _ = _graze_end(m, gam, float(e[i]) - 0.1)
        assert float(b1.special_points[-1].data["lam_star"]) == pytest.approx(float(e[i]), abs=3e-8)
    i = len(curve) - 1
    gam, eta = float(g[i]), float(e[i])
    before, after = _theta(m, eta - 0.004, gam), _theta(m, eta + 0.004, gam)
    assert np.ptp(before) < np.pi / 2  # swinging
    assert abs(after[-1] - after[0]) > 5 * np.pi  # winding (tumbling)


def _cli_json(argv, capsys):
    import json

    from bifurc.cli.main import main
    assert main(argv + ["--no-progress", "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_cli_through_graze_one_branch_with_both_windings(capsys):
    d = _cli_json(["continue", "vesicle", "--cycle", "--set", "eta_in=5.8,gamma=1", "--vary", "eta_in",
                   "--range", "5.79:6.0", "--from-integration", "500", "--through-graze"], capsys)
    b = d["branches"][-1]
    assert b["status"] == "BOUNDARY"
    w = [p["winding"] for p in b["points"]]
    k = next(i for i, x in enumerate(w) if x != {"theta": 0})
    assert w[0] == {"theta": 0} and all(x == {"theta": -1} for x in w[k:])  # one switch, at the graze
    eta = [p["params"]["eta_in"] for p in b["points"]]
    gr = [s for s in d["special_points"] if s["type"] == "GR"]
    assert len(gr) == 1 and eta[k - 1] <= gr[0]["params"]["eta_in"] + 1e-8 < eta[k] + 1e-8
    assert eta[-1] == pytest.approx(6.0)


def test_cli_curve_gr(capsys):
    d = _cli_json(["continue", "vesicle", "--cycle", "--set", "eta_in=5.8,gamma=1", "--vary", "eta_in",
                   "--range", "5.79:6.2", "--from-integration", "500", "--second", "gamma", "--range", "0.99:1.01",
                   "--curve", "GR", "--ds", "0.01"], capsys)
    b = d["branches"][-1]
    assert b["kind"] == "grazing curve" and b["status"] == "BOUNDARY"
    at1 = min(b["points"], key=lambda p: abs(p["params"]["gamma"] - 1.0))
    gr = next(s for s in d["special_points"] if s["type"] == "GR")
    assert at1["params"]["gamma"] == pytest.approx(1.0, abs=1e-9)
    assert at1["params"]["eta_in"] == pytest.approx(gr["data"]["lam_star"], abs=3e-8)


def test_cli_curve_gr_from_a_labelled_gr_point(tmp_path, capsys):
    out = str(tmp_path / "run")
    d = _cli_json(["continue", "vesicle", "--cycle", "--set", "eta_in=5.8,gamma=1", "--vary", "eta_in",
                   "--range", "5.79:6.2", "--from-integration", "500", "--out", out], capsys)
    gr = next(s for s in d["special_points"] if s["type"] == "GR")
    d = _cli_json(["continue", "vesicle", "--from", out, "--label", str(gr["label"]), "--vary", "eta_in",
                   "--range", "5.79:6.2", "--second", "gamma", "--range", "0.995:1.005", "--curve", "GR",
                   "--ds", "0.01", "--out", out], capsys)
    b = d["branches"][-1]
    assert b["kind"] == "grazing curve" and len(d["branches"]) == 2  # it joined the saved diagram
    at1 = min(b["points"], key=lambda p: abs(p["params"]["gamma"] - 1.0))
    assert at1["params"]["eta_in"] == pytest.approx(gr["data"]["lam_star"], abs=3e-8)


def test_ctrl_c_while_rows_are_carried_to_the_graze_keeps_the_curve(monkeypatch):
    """Ctrl-C while the curve's rows were carried to the graze (~0.2 s a row: most of a GR curve's time)
    lost the whole curve ('bifurc continue vesicle --cycle ... --curve GR' printed only 'bifurc:
    interrupted'), and Ctrl-C during the walk still carried every row before stopping. Now the rows
    carried so far are kept (the same numbers as an uninterrupted run's), the others NaN, the curve
    ``INTERRUPTED``; after a walk interrupted nothing is carried."""
    import bifurc.continuation.engine as engine
    from bifurc.periodic.grazing_curve import GrazingCurveProblem
    m = load_model("vesicle")
    br, fin = _graze_end(m, 1.0, 5.8)
    gr = br.special_points[-1]
    kw = dict(second_range=(0.8, 1.25), max_points=3, ds=0.3, ds_max=0.3)
    ref = continue_grazing_curve(fin, gr, "gamma", **kw)
    assert ref.status is not BranchStatus.INTERRUPTED and np.all(np.isfinite(ref.meta["graze_first"]))
    i0 = int(np.argmin(np.abs(ref.lam - 1.0)))
    stop = i0 + 2  # the row at gamma = 1 is carried before Ctrl-C
    assert stop < len(ref)
    real = GrazingCurveProblem.at_graze
    calls = []

    def at_graze(self, *a, **k):
        calls.append(1)
        if len(calls) == stop + 1:
            raise KeyboardInterrupt()
        return real(self, *a, **k)

    monkeypatch.setattr(GrazingCurveProblem, "at_graze", at_graze)
    cut = continue_grazing_curve(fin, gr, "gamma", **kw)
    assert cut.status is BranchStatus.INTERRUPTED and len(cut) == len(ref)
    e = cut.meta["graze_first"]
    assert np.array_equal(e[:stop], ref.meta["graze_first"][:stop]) and np.all(np.isnan(e[stop:]))
    # the kept row at gamma = 1 is the one-parameter graze of the branch
    assert e[i0] == pytest.approx(gr.data["lam_star"], abs=3e-8)
    assert any(f"{stop} of {len(cut)} carried" in w for w in cut.warnings), cut.warnings

    # Ctrl-C in the walk: the points so far, none carried
    calls.clear()
    advance = engine._Walker.advance
    steps = []

    def advance_cut(self, walk, counters):
        steps.append(1)
        if len(steps) == 2:
            raise KeyboardInterrupt()
        return advance(self, walk, counters)

    monkeypatch.setattr(engine._Walker, "advance", advance_cut)
    walk_cut = continue_grazing_curve(fin, gr, "gamma", **kw)
    assert BranchStatus.INTERRUPTED in (walk_cut.status, walk_cut.status_backward)
    assert not calls and np.all(np.isnan(walk_cut.meta["graze_first"]))
