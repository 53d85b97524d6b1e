"""Issue 10 item 21: points at given values (AUTO's UZR) and a stop value (UZSTOP).

Truth: the Brusselator's equilibrium is (A, B/A) at every B; a cycle's period at a UZ point of
the period is checked by solving that cycle again, alone, at the UZ point's B.
"""
import json

import numpy as np
import pytest

import bifurc
from bifurc import run
from bifurc.cli.main import main
from bifurc.continuation import ContinuationOptions, UserPoint, continuation
from bifurc.continuation.equilibria import EquilibriumProblem
from bifurc.results import Status


def test_engine_user_points_and_stop():
    m = bifurc.load_model("brusselator")
    prob = EquilibriumProblem(m, "B", {"A": 1.5, "B": 1.0}, [1.5, 1.0])
    opts = ContinuationOptions(direction=0, lam_min=0.5, lam_max=4.0,
                               user_points=(UserPoint("B", 1.7), UserPoint("B", 2.9), UserPoint("B", 3.5, stop=True)))
    br = continuation(prob, options=opts)
    uz = [sp for sp in br.special_points if sp.kind == "UZ"]
    assert [round(sp.lam, 12) for sp in uz] == [1.7, 2.9, 3.5]
    for sp in uz:
        assert np.allclose(sp.state, [1.5, sp.lam / 1.5], atol=1e-10)
    assert br.status == Status.USER_STOP and abs(br.lam[-1] - 3.5) < 1e-10
    hb, = br.points_of("HB")
    assert abs(hb.lam - (1 + 1.5 ** 2)) < 1e-9      # the branch went on past the UZ points
    with pytest.raises(ValueError, match="expected one of B, A"):
        continuation(prob, options=ContinuationOptions(user_points=(UserPoint("Q", 1.0),)))


def test_cycles_at_a_period_value():
    res = run.continue_cycles("brusselator", "B", (1.5, 2.5), params={"A": 1.0, "B": 1.5},
                              start=run.CycleStart(from_hopf=True), steps=run.Steps(at=(("period", 6.4),)))
    br = res.branches[1]
    uz, = [sp for sp in br.special_points if sp.kind == "UZ"]
    B = float(uz.lam)
    assert 2.0 < B < 2.5
    # the same cycle found alone at that B, from a guess on the UZ orbit
    alone = run.find_cycle("brusselator", {"A": 1.0, "B": B},
                           run.CycleStart(guess=list(uz.state) + [6.3]))
    assert alone.orbit.converged and abs(alone.orbit.period - 6.4) < 1e-7


def test_cli_at_and_stop_at(capsys):
    rc = main(["continue", "brusselator", "--set", "A=1,B=1", "--vary", "B", "--range", "0.5:3", "--start", "1,1",
               "--at", "B=1.5,2.5", "--stop-at", "B=2.8", "--json", "--no-progress"])
    assert rc == 0
    doc = json.loads(capsys.readouterr().out)
    uz = [sp for sp in doc["special_points"] if sp["type"] == "UZ"]
    assert [round(sp["params"]["B"], 10) for sp in uz] == [1.5, 2.5, 2.8]
    assert "USER_STOP" in [b["status"] for b in doc["branches"]]
    with pytest.raises(SystemExit) as e:
        main(["continue", "brusselator", "--vary", "B", "--range", "0.5:3", "--at", "B"])
    assert e.value.code == 2


@pytest.mark.parametrize("direction, stop", [(1, 3.75), (-1, 0.55)])
def test_a_stop_value_inside_the_step_that_reaches_the_bound_ends_the_branch_there(direction, stop):
    """A stop value between the last point and the range's bound (the step that leaves the range
    passes it first) ends the branch at the stop value, as one further from the bound does; the bound
    is not reached. Truth: the Brusselator's equilibrium (A, B/A) at the stop value."""
    m = bifurc.load_model("brusselator")
    prob = EquilibriumProblem(m, "B", {"A": 1.5, "B": 2.0}, [1.5, 2.0 / 1.5])
    # steps of ~0.33 in B from B = 2: ... 3.664 -> 3.997 (past 3.8) and 1.002 -> 0.669 -> 0.336 (past 0.5)
    opts = ContinuationOptions(direction=direction, lam_min=0.5, lam_max=3.8, ds=0.4, ds_max=0.4,
                               user_points=(UserPoint("B", stop, stop=True),))
    br = continuation(prob, options=opts)
    assert br.status == Status.USER_STOP, br.message
    assert abs(br.lam[-1] - stop) < 1e-10 and np.allclose(br.state[-1], [1.5, stop / 1.5], atol=1e-10)
    assert [sp.kind for sp in br.special_points if sp.kind in ("UZ", "EP")][-1] == "UZ"
    assert all(abs(sp.lam - stop) > 1e-3 for sp in br.special_points if sp.kind == "EP")
