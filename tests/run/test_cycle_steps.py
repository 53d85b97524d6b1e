"""The run layer's step control of cycles (bifurc.run.cycles, bifurc.run.options): branches and curves
of cycles end exactly on their range's bound (``CORRECT_ON_BOUND``; the root finder on the step's
arclength, before, stopped 6e-15 to 4e-13 from it on these runs), and branches step up to at least
``CYCLE_DS_MAX_MIN``.

Truth: the orbit solved alone at the bound's parameter value (single shooting from the end's orbit);
FitzHugh-Nagumo's Hopf point in closed form; tor's special points at short steps.
"""
import pytest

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


def test_the_canard_family_reaches_its_second_hopf_point_with_the_default_steps():
    """FitzHugh-Nagumo's cycles from its first Hopf point in I grow through a canard explosion (period
    up to ~70) and shrink into the second Hopf point, where the equilibrium's trace 1 - v^2 - 0.064
    vanishes: v = sqrt(0.936), I = w - v + v^3 / 3 with w = (v + 0.7) / 0.8. At the branches' least
    default step before (0.05 of arclength) the family stopped at 2000 points short of it."""
    import math
    res = run.continue_cycles("fitzhugh_nagumo", "I", (0.2, 1.6), params={"I": 0.2},
                              start=run.CycleStart(from_hopf=True))
    br = res.branches[-1]
    assert br.status.name == "HOPF", br.message
    v = math.sqrt(1 - 0.08 * 0.8)
    i_hopf = (v + 0.7) / 0.8 - v + v ** 3 / 3
    hb, = [sp for sp in br.special_points if sp.kind == "HB"]
    assert abs(hb.lam - i_hopf) < 1e-8
    assert len([sp for sp in br.special_points if sp.kind == "LPC"]) == 2  # the canard's two folds
    assert len(br) < 1000


def _tor_cycles(steps):
    return run.continue_cycles("tor", "rn", (-0.7, -0.4), params={"rn": -0.6}, steps=steps, orbit_profiles=False,
                               start=run.CycleStart(from_integration=1000, x0=[0.1, 0.1, 0.1])).branches[-1]


def test_the_tor_demos_special_points_at_the_default_steps_are_those_of_short_steps():
    """AUTO's demo tor: PD, NS, LPC and the Hopf end within 0.03 of each other in rn; at the default
    steps (CYCLE_DS_MAX_MIN) the same points to 1e-9 as at a fixed ds_max 0.04, in fewer points (at
    0.05, see the next test)."""
    cycles = _tor_cycles
    short, default = cycles(run.Steps(ds_max=0.04)), cycles(run.Steps())
    kinds = sorted((sp.kind, sp.lam) for sp in short.special_points)
    got = sorted((sp.kind, sp.lam) for sp in default.special_points)
    assert [k for k, _ in got] == [k for k, _ in kinds] and {"PD", "NS", "LPC", "HB"} <= {k for k, _ in got}
    assert all(abs(a - b) < 1e-9 for (_, a), (_, b) in zip(got, kinds))
    assert len(default) < 0.7 * len(short)


@pytest.mark.xfail(strict=True, reason="tor's family has a singular point of its shooting system at rn = -0.58703 "
                   "(BP with a fold of the walk): some step sequences (ds_max 0.02 and 0.05 here, 0.03 before the "
                   "turning control) reach it in short steps and walk the family back the way it came")
def test_the_tor_family_is_not_walked_back_at_its_singular_point():
    br = _tor_cycles(run.Steps(ds_max=0.05))
    kinds = [sp.kind for sp in br.special_points]
    assert "HB" in kinds and "BP" not in kinds, kinds


@pytest.mark.parametrize("mu0", [1e-3, 1e-6])
def test_a_start_one_step_from_its_hopf_point_keeps_the_hopf_point(mu0):
    """Stuart-Landau cycles started a first step (half ds_max, 0.2) from their Hopf point: the backward
    walk ends there at once (status HOPF, naming it), and the merge of the two walks dropped its HB point
    with the one-point backward walk. Truth in closed form: r = sqrt(mu), T = 2 pi / (omega - c mu), the
    Hopf point at mu = 0 with omega = 1."""
    import math
    c = 0.5
    res = run.continue_cycles("stuart_landau", "mu", (-0.5, 1.5), params={"mu": mu0, "c": c}, orbit_profiles=False,
                              start=run.CycleStart(guess=[math.sqrt(mu0), 0.0, 2 * math.pi / (1 - c * mu0)]))
    br = res.branches[-1]
    assert br.status_backward.name == "HOPF" and br.status.name == "BOUNDARY"
    hb, = br.points_of("HB")
    assert abs(hb.lam) < 1e-12 and abs(hb.data["omega"] - 1.0) < 1e-10 and hb.index == 0
    assert all(abs(T - 2 * math.pi / (1 - c * m)) < 1e-9 for T, m in zip(br.u[:, -1], br.lam))
