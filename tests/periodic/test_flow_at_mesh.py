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


def test_an_evaluation_kept_across_a_moved_section_is_the_fresh_one_on_it(circle):
    """residual_jacobian keeps the flows' rows under (u, lam) alone: on a section moved since, the same
    point is given without integrating, equal to a problem that never saw it, with the phase row
    c . (x_0 - x_ref) and [c, 0 ...] written out by hand."""
    pr = CycleProblem(circle, {"a": 0.0})
    orbit = solve_cycle(pr, CycleGuess(np.array([1.0, 0.0]), 2 * np.pi), MultipleShooting(2))
    calls = []

    class Counted(CycleContinuationProblem):
        def _evaluate(self, u, lam):
            calls.append(lam)
            return super()._evaluate(u, lam)
    kept = Counted(pr, "a", orbit)
    u = kept.u0 + 0.01
    kept.residual_jacobian(u, 0.1)
    section = (np.array([0.6, 0.8]), np.array([0.9, 0.1]))
    kept.phase = section
    F, J, Jl = kept.residual_jacobian(u, 0.1)
    assert calls == [0.1]  # the second evaluation integrated nothing
    fresh = Counted(pr, "a", orbit, phase=section)
    F2, J2, Jl2 = fresh.residual_jacobian(u, 0.1)
    assert calls == [0.1, 0.1]
    np.testing.assert_array_equal(F, F2)
    np.testing.assert_array_equal(J, J2)
    np.testing.assert_array_equal(Jl, Jl2)
    assert F[-1] == pytest.approx(section[0] @ (u[:2] - section[1]), rel=1e-15)
    assert list(J[-1]) == [0.6, 0.8] + [0.0] * (len(u) - 2)
    F[-1] = J[0, 0] = 99.0  # the caller's copies: the kept ones stay as they were
    F3, J3, _ = kept.residual_jacobian(u, 0.1)
    np.testing.assert_array_equal(F3, F2)
    np.testing.assert_array_equal(J3, J2)
