"""Progress of long runs (issue 10 item 19): a callback after each point; a tqdm bar on stderr."""
import io

import numpy as np

from bifurc import run


def test_the_callback_sees_every_point_of_the_branch():
    seen = []
    res = run.continue_equilibria("brusselator", "B", (0.5, 3.0), params={"A": 1, "B": 1},
                                  start=run.EquilibriumStart([1, 1]), progress=lambda lab, lam: seen.append(lam))
    b = res.branches[0]
    # the engine merges the two directions into one branch: every point but the start was reported
    assert len(seen) >= len(b) - 1 and set(np.round(seen, 12)) <= set(np.round(b.lam, 12))


def test_the_bar_shows_the_branch_and_the_parameter_value():
    s = io.StringIO()
    with run.ProgressBar("B", delay=0, stream=s) as bar:
        for v in (0.5, 0.75, 1.25):
            bar("equilibrium in B", v)
    out = s.getvalue()
    assert "equilibrium in B:" in out and "B = 1.25" in out and "3point" in out.replace(" ", "")
    s = io.StringIO()
    with run.ProgressBar("B", delay=3600, stream=s) as bar:  # a fast run prints nothing
        bar("equilibrium in B", 0.5)
    assert s.getvalue() == ""


def test_the_problem_is_left_as_it_was():
    from bifurc.continuation.equilibria import EquilibriumProblem
    from bifurc.model import load_model
    from bifurc.run.progress import watch
    p = EquilibriumProblem(load_model("brusselator"), "B", {"A": 1, "B": 1}, [1, 1])
    with watch(p, lambda *a: None, "x"):
        assert "update" in vars(p)
    assert "update" not in vars(p) and type(p).update is EquilibriumProblem.update
