"""The one status enum: codes, messages, JSON, and that every result uses it."""
import json

import numpy as np
import pytest

from bifurc.continuation import BranchStatus
from bifurc.newton import NewtonOptions, NewtonStatus, newton
from bifurc.results import Status


def test_members_are_their_codes_and_carry_messages():
    assert Status.CONVERGED == "converged" and f"{Status.MAX_ITERATIONS}" == "max_iterations"
    assert Status.MAX_ITERATIONS.message == "maximum number of iterations reached"
    assert json.loads(json.dumps({"s": Status.NO_CROSSING})) == {"s": "no_crossing"}
    assert len({m.value for m in Status}) == len(Status)  # no two members share a code


def test_old_strings_read_back_as_members():
    # the free strings of earlier versions: Newton's message, shooting's lower-cased name
    assert Status("maximum number of iterations reached") is Status("max_iterations") is Status.MAX_ITERATIONS
    assert Status("MAX_POINTS") is Status.MAX_POINTS
    with pytest.raises(ValueError):
        Status("no such status")


def test_aliases_are_the_one_enum():
    assert BranchStatus is Status and NewtonStatus is Status
    assert BranchStatus.CLOSED.ok and not Status.MIN_STEP.ok and Status.SUCCESS.ok


def test_newton_and_result_objects_share_the_vocabulary():
    # x^2 + 1 = 0 has no real root: Newton runs out of iterations (or finds no descent)
    r = newton(lambda x: np.array([x[0] ** 2 + 1]), lambda x: np.array([[2 * x[0]]]), np.array([0.3]),
               NewtonOptions(max_iter=3, damping=False))
    assert r.status is Status.MAX_ITERATIONS and r.message.startswith("maximum number of iterations")
    from bifurc.maps.iterate import MapOrbit
    from bifurc.periodic.cycles import PeriodicOrbit
    orb = MapOrbit(np.zeros((1, 1)), "success", "", {})
    assert orb.status is Status.SUCCESS and orb.ok
    po = PeriodicOrbit(np.zeros(2), 1.0, {}, {}, np.zeros(0), np.zeros((1, 2)), 0.0, 0,
                       "maximum number of iterations reached", "", "single shooting")
    assert po.status is Status.MAX_ITERATIONS and not po.converged
