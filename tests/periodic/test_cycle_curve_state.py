"""The adaptive data of a cycle curve (moving phase section, borders) saved and restored.

Truth: the residual and Jacobian of the curve at a fixed (u, lam) depend on the phase section
and the borders only; after a walk has moved both, set_state of the state saved before the walk
gives bitwise the residual and Jacobian from before.
"""
import pickle

import numpy as np

from bifurc.continuation import ContinuationOptions, continuation
from bifurc.continuation.curves import curve_problem
from bifurc.periodic import CycleContinuationProblem, CycleProblem, continue_cycle, guess_from_integration, solve_cycle


def test_cycle_curve_state_round_trip(rossler):
    probe = CycleProblem(rossler, {"c": 2.5})
    g = guess_from_integration(probe, transient=300)
    pr = CycleProblem(rossler, probe.p, g.winding)
    o = solve_cycle(pr, g)
    br = continue_cycle(pr, o, "c", lam_range=(2.5, 3.2), direction=1)
    pd, = br.points_of("PD")
    cp = curve_problem(CycleContinuationProblem(pr, "c", o), pd, "a")
    state = pickle.loads(pickle.dumps(cp.get_state()))  # plain, picklable data
    F0, J0, L0 = cp.residual_jacobian(cp.u0, cp.lam0)
    # a walk moves the section and the borders (reset() is only called at the start of a walk)
    curve = continuation(cp, options=ContinuationOptions(direction=1, ds=0.005, ds_max=0.005, max_points=3,
                                                         lam_min=0.19, lam_max=0.21))
    assert len(curve) >= 3
    moved = cp.get_state()
    assert not np.array_equal(moved["phase"][1], state["phase"][1])
    assert not np.array_equal(moved["borders"]["b"], state["borders"]["b"])
    assert not np.array_equal(cp.residual_jacobian(cp.u0, cp.lam0)[0], F0)
    cp.set_state(state)
    F1, J1, L1 = cp.residual_jacobian(cp.u0, cp.lam0)
    assert np.array_equal(F0, F1) and np.array_equal(J0, J1) and np.array_equal(L0, L1)
