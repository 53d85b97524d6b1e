"""The run layer's step control of cycles (bifurc.run.cycles): branches and curves of cycles end
exactly on their range's bound (``CORRECT_ON_BOUND``; the root finder on the step's arclength, before,
stopped 6e-15 to 4e-13 from it on these runs).

Truth: the orbit solved alone at the bound's parameter value (single shooting from the end's orbit).
"""
from bifurc import run
from bifurc.run import cycles as run_cycles


def _on(value, bound):
    """Whether ``value`` is ``bound`` to round-off (the root finder's ends were 6e-15 to 4e-13 off)."""
    return abs(value - bound) <= 1e-15 * (1.0 + abs(bound))


def _brusselator_cycles():
    return run.continue_cycles("brusselator", "B", (1.5, 2.3), params={"A": 1.0, "B": 1.5},
                               start=run.CycleStart(from_hopf=True))


def test_a_cycle_branch_ends_on_its_bound_with_fewer_flows(count_flows, monkeypatch):
    res = _brusselator_cycles()
    br = res.branches[-1]
    on_bound = len(count_flows)
    ep = [sp for sp in br.special_points if sp.kind == "EP" and abs(sp.lam - 2.3) < 1e-3]
    assert ep and _on(ep[0].lam, 2.3)
    assert _on(br.lam[-1], 2.3) or _on(br.lam[0], 2.3)
    end = ep[0]
    alone = run.find_cycle("brusselator", {"A": 1.0, "B": 2.3},
                           run.CycleStart(guess=list(end.state) + [float(end.data["period"])]))
    assert alone.orbit.converged and abs(alone.orbit.period - end.data["period"]) < 1e-9
    # the root finder on the step's arclength instead: the same end to its tolerance, more flows
    count_flows.clear()
    monkeypatch.setattr(run_cycles, "CORRECT_ON_BOUND", False)
    br0 = _brusselator_cycles().branches[-1]
    ep0 = [sp for sp in br0.special_points if sp.kind == "EP" and abs(sp.lam - 2.3) < 1e-3]
    assert abs(ep0[0].lam - 2.3) < 1e-6 and abs(ep0[0].data["period"] - end.data["period"]) < 1e-6
    assert on_bound < len(count_flows)


def test_a_curve_of_cycles_ends_on_the_bounds_of_its_second_range():
    res = run.continue_cycles("rossler", "c", (2.5, 3.2), params={"c": 2.5},
                              start=run.CycleStart(from_integration=300),
                              second=run.SecondParameter("a", (0.19, 0.21)),
                              steps=run.Steps(max_points=40))
    curve = res.branches[-1]
    a = curve.param("a")
    assert curve.kind == "PD curve"
    ends = sorted([a[0], a[-1]])
    assert _on(ends[0], 0.19) and _on(ends[1], 0.21), ends
    # and the cycle branch the curve started from, at c = 3.2
    assert any(_on(sp.lam, 3.2) for sp in res.branches[0].special_points if sp.kind == "EP")
