"""CycleContinuationProblem.flow_at_mesh (the flow directions a cycle branch's steps share) against the
drifting circle's field written out by hand, for meshes and parameters it has and has not seen."""
import numpy as np
import pytest

from bifurc.periodic import CycleGuess, CycleProblem, MultipleShooting, solve_cycle
from bifurc.periodic.continuation import CycleContinuationProblem


def _field(x, y, a):  # conftest.CIRCLE's equations
    r2 = (x - a) ** 2 + y ** 2
    return np.array([-y + (x - a) * (1 - r2), (x - a) + y * (1 - r2)])


@pytest.fixture(scope="module")
def problem(circle):
    pr = CycleProblem(circle, {"a": 0.0})
    orbit = solve_cycle(pr, CycleGuess(np.array([1.0, 0.0]), 2 * np.pi), MultipleShooting(3))
    assert orbit.converged, orbit.message
    return CycleContinuationProblem(pr, "a", orbit)


def test_flow_at_mesh_is_the_field_at_every_mesh_point(problem):
    rng = np.random.default_rng(5)
    for _ in range(3 * problem.FLOWS_KEPT):  # more orbits than it keeps: old ones are evaluated again
        u, lam = rng.normal(size=problem.n), float(rng.normal())
        for _again in range(2):
            fs = problem.flow_at_mesh(u, lam)
            X = u[:-1].reshape(problem.N, 2)
            assert len(fs) == problem.N
            for x, v in zip(X, fs):
                assert v == pytest.approx(_field(x[0], x[1], lam), rel=1e-14, abs=1e-14)
                assert not v.flags.writeable  # shared between the callers: none may change it
    assert len(problem._flows) <= problem.FLOWS_KEPT


def test_flow_at_mesh_is_not_served_for_a_changed_mesh_or_parameter(problem):
    u = problem.u0.copy()
    f0 = problem.flow_at_mesh(u, 0.0)[0].copy()
    u[0] += 0.25  # the same array, changed in place
    assert problem.flow_at_mesh(u, 0.0)[0] == pytest.approx(_field(u[0], u[1], 0.0), rel=1e-14)
    assert problem.flow_at_mesh(problem.u0, 0.3)[0] == pytest.approx(_field(u[0] - 0.25, u[1], 0.3), rel=1e-14)
    assert problem.flow_at_mesh(problem.u0, 0.0)[0] == pytest.approx(f0, rel=0, abs=0)
