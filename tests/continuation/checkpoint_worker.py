"""Subprocess of tests/continuation/test_checkpoint.py: run one continuation with checkpoints.

``python checkpoint_worker.py CASE CHECKPOINT OUT KILL_AFTER [resume]``

Runs case CASE (see :data:`CASES`) with a checkpoint every 3 points at
CHECKPOINT. With KILL_AFTER = k > 0 the process ends by ``os._exit(17)`` in
the middle of the step that accepts the k-th point (from the problem's
``update``, which the engine calls on every accepted point), as a killed run
would: no cleanup, no final checkpoint. With ``resume`` it continues from
CHECKPOINT. The branch is written to OUT (a pickle of plain arrays).
"""
import os
import pickle
import sys

import sympy as sp

from bifurc import load_model
from bifurc.continuation import ContinuationOptions, EquilibriumProblem, continuation
from bifurc.continuation.checkpoint import CheckpointOptions
from bifurc.continuation.codim2 import FoldCurveProblem
from bifurc.model import Model
from bifurc.periodic import CycleContinuationProblem, CycleProblem, solve_from_hopf


def cusp():
    x, b1, b2 = sp.symbols("x b1 b2", real=True)
    return Model("cusp", {"x": 1.0}, {"b1": 0.0, "b2": 1.0}, {"x": b1 + b2 * x - x ** 3})


def cusp_equilibria(b2=1.0):
    """x' = b1 + b2 x - x^3 in b1, both ways: two folds (LP) at b1 = -+2 (b2/3)^(3/2)."""
    prob = EquilibriumProblem(cusp(), "b1", {"b1": 0.0, "b2": b2}, [1.0])
    return prob, ContinuationOptions(direction=0, lam_min=-1.0, lam_max=1.0, ds=0.02, ds_max=0.1, max_points=60)


def brusselator_equilibria():
    """Brusselator equilibrium (1, B) in B: Hopf point at B = 2."""
    prob = EquilibriumProblem(load_model("brusselator"), "B", {"A": 1.0, "B": 1.0}, [1.0, 1.0])
    return prob, ContinuationOptions(direction=1, lam_min=0.5, lam_max=3.5, ds=0.05, ds_max=0.2, max_points=40)


def brusselator_cycles():
    """Brusselator cycles from B = 2.05, both ways, with the moving phase section."""
    m = load_model("brusselator")
    pr = CycleProblem(m, {"A": 1.0, "B": 2.05})
    prob = CycleContinuationProblem(pr, "B", solve_from_hopf(pr, [1.0, 2.05]))
    return prob, ContinuationOptions(direction=0, lam_min=2.0, lam_max=2.6, ds=0.01, ds_max=0.05, max_points=8)


def cusp_fold_curve():
    """The cusp's fold curve 27 b1^2 = 4 b2^3 in (b1, b2), both ways through the cusp point."""
    m = cusp()
    lp_b1 = -2 / 3 ** 1.5
    x_lp = 1 / 3 ** 0.5
    prob = FoldCurveProblem(m, "b1", "b2", {"b1": lp_b1, "b2": 1.0}, [x_lp], (-1, 1))
    return prob, ContinuationOptions(direction=0, lam_min=-0.5, lam_max=1.3, ds=0.02, ds_max=0.1, max_points=40)


CASES = {"cusp": cusp_equilibria, "brusselator": brusselator_equilibria, "cycles": brusselator_cycles,
         "fold_curve": cusp_fold_curve}


def branch_data(br):
    """The numbers of a branch, as plain data."""
    return {"u": br.u, "lam": br.lam, "s": br.s, "tangent": br.meta["tangent"],
            "eigenvalues": br.eigenvalues, "status": br.status.name, "message": br.message,
            "status_backward": None if br.status_backward is None else br.status_backward.name,
            "warnings": list(br.warnings),
            "special": [(sp.kind, sp.index, sp.lam, sp.u) for sp in br.special_points]}


def main(case, path, out, kill_after, resume=False):
    prob, opts = CASES[case]()
    opts = ContinuationOptions(**{**opts.__dict__, "checkpoint": CheckpointOptions(path, every=3)})
    if kill_after > 0:
        update, calls = prob.update, [0]

        def killing_update(point):
            calls[0] += 1
            if calls[0] >= kill_after:
                os._exit(17)
            return update(point)

        prob.update = killing_update  # the instance's method: the problem's class is unchanged
    br = continuation(prob, options=opts, resume=path if resume else None)
    with open(out, "wb") as fh:
        pickle.dump(branch_data(br), fh)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4]), len(sys.argv) > 5 and sys.argv[5] == "resume")
