"""The engine's step control by the branch's turning (``target_turn``) and its limit on steps out of
the range (``bound_overshoot``), on closed forms: a circle of radius R, whose tangent turns by
arclength / R, and its points on a bound of lam.
"""
import math

import numpy as np
import pytest

from bifurc.continuation import PALC, BranchStatus, ContinuationOptions, ZeroProblem, continuation
from bifurc.continuation.engine import result, start_walk, step

R = 2.0


class Circle(ZeroProblem):
    """u^2 + lam^2 = R^2 from (R, 0)."""
    n = 1
    u0 = [R]
    lam0 = 0.0

    def residual(self, u, lam):
        return np.array([u[0] ** 2 + lam ** 2 - R ** 2])

    def jacobian(self, u, lam):
        return np.array([[2 * u[0]]]), np.array([2 * lam])


def _walk(options):
    """The branch and the engine's counts of corrections and rejected steps."""
    prob = Circle()
    state = start_walk(prob, PALC(lam_weight=1.0), options, prob.u0, prob.lam0)
    while not state.done:
        step(prob, state)
    return result(prob, state), state.corrections, state.rejected


def _central_angles(branch):
    """The angle at the circle's centre between consecutive points: the turning of the tangent."""
    phi = np.unwrap(np.arctan2(branch.lam, branch.u[:, 0]))
    return np.abs(np.diff(phi))


def test_steps_turn_by_the_target_angle():
    target = 0.2
    opts = ContinuationOptions(ds=0.05, ds_max=10.0, grow=4.0, max_points=400, target_turn=target)
    b, corrections, rejected = _walk(opts)
    assert b.status is BranchStatus.CLOSED
    assert np.allclose(b.u[:, 0] ** 2 + b.lam ** 2, R ** 2, atol=1e-9)
    turns = _central_angles(b)
    # after the first steps (growing by 4 from 0.05) every step turns by the target: the length is
    # the target over the last step's turning per arclength (1 / R on a circle)
    grown = turns[3:-1]
    assert np.all(np.abs(grown - target) <= 1e-3 * target), grown
    assert abs(len(b) - 2 * math.pi / target) <= 4, len(b)
    assert rejected == 0
    # without it the same growth settles where the corrector's iterations stop it, a turn twice as large
    b0, _, _ = _walk(ContinuationOptions(ds=0.05, ds_max=10.0, grow=4.0, max_points=400))
    assert b0.status is BranchStatus.CLOSED and _central_angles(b0)[3:-1].min() > 2 * target


def test_a_sharp_step_is_retried_at_the_length_its_turning_allows():
    # the first step (0.9 R, along the vertical tangent) lands asin(0.9) = 1.12 rad on: rejected by
    # max_angle, retried at 0.2 / 1.12 of it (at least an eighth), not at half (which turns by asin(0.45))
    first = math.asin(0.9)
    opts = ContinuationOptions(ds=0.9 * R, ds_max=R, max_points=2, target_turn=0.2, direction=1)
    b, corrections, rejected = _walk(opts)
    assert rejected == 1, rejected
    assert _central_angles(b)[0] == pytest.approx(math.asin(0.9 * 0.2 / first), rel=1e-9)
    b0, _, rejected0 = _walk(ContinuationOptions(ds=0.9 * R, ds_max=R, max_points=2, direction=1))
    assert rejected0 == 1 and _central_angles(b0)[0] == pytest.approx(math.asin(0.45), rel=1e-9)


def test_a_step_out_of_the_range_is_cut_near_the_bound():
    # from (R, 0) up to lam_max = 1/2: a first step of 3 R predicts past the circle (the corrector
    # fails at 3 R and 1.5 R; at 0.75 R it turns too sharply); limited to 1.25 times the arclength
    # to the bound it crosses the bound at once and ends on it, at u = sqrt(R^2 - 1/4)
    opts = ContinuationOptions(ds=3 * R, ds_max=3 * R, lam_max=0.5, correct_on_bound=True, bound_overshoot=1.25)
    b, corrections, rejected = _walk(opts)
    assert b.status is BranchStatus.BOUNDARY
    assert b.lam[-1] == pytest.approx(0.5, abs=1e-12)
    assert b.u[-1, 0] == pytest.approx(math.sqrt(R ** 2 - 0.25), abs=1e-10)
    assert len(b) == 2 and rejected == 0
    b0, corrections0, rejected0 = _walk(ContinuationOptions(ds=3 * R, ds_max=3 * R, lam_max=0.5, correct_on_bound=True))
    assert b0.lam[-1] == pytest.approx(0.5, abs=1e-12)
    assert b0.u[-1, 0] == pytest.approx(math.sqrt(R ** 2 - 0.25), abs=1e-10)
    assert rejected0 >= 2 and corrections0 > corrections


def test_a_start_on_the_bound_heading_out_ends_there():
    opts = ContinuationOptions(ds=1.0, ds_max=1.0, lam_max=0.0, correct_on_bound=True, bound_overshoot=1.25)
    b = continuation(Circle(), PALC(lam_weight=1.0), opts)
    assert b.status is BranchStatus.BOUNDARY and b.lam[-1] == pytest.approx(0.0, abs=1e-12)
    assert b.u[-1, 0] == pytest.approx(R, abs=1e-10)


@pytest.mark.parametrize("field, bad", [("target_turn", 0.0), ("target_turn", 4.0), ("target_turn", True),
                                        ("target_turn", "0.2"), ("bound_overshoot", 1.0),
                                        ("bound_overshoot", np.inf), ("bound_overshoot", False)])
def test_options_are_validated(field, bad):
    with pytest.raises(ValueError, match=f"{field} = {bad!r}"):
        ContinuationOptions(**{field: bad})
