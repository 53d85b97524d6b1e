"""Newton's starts on continuation steps of cycles (bifurc.periodic.predictor): their order on a curve
known in closed form, and a cycle branch computed with them against one computed from the tangent
predictor and against independent shooting solves, in fewer evaluations."""
import numpy as np
import pytest

from bifurc.continuation import PointData
from bifurc.periodic import CycleGuess, solve_cycle
from bifurc.periodic.continuation import CycleContinuationProblem
from bifurc.periodic.predictor import extrapolated_start, interpolated_start


def _helix(s):
    """A curve parametrised by arclength in R^3 (a helix of radius 1, pitch 1/sqrt(2)); its unit tangent."""
    c = 1 / np.sqrt(2)
    return np.array([np.cos(c * s), np.sin(c * s), c * s]), np.array([-c * np.sin(c * s), c * np.cos(c * s), c])


def _on_step(s0, h):
    """The exact point of the step of length h from s0 (the curve met by the hyperplane
    t(s0).(z - z_pred) = 0), the predictor, the tangent at s0 and the arclength of the point."""
    from scipy.optimize import brentq
    z0, t0 = _helix(s0)
    zp = z0 + h * t0
    r = brentq(lambda s: t0 @ (_helix(s)[0] - zp), s0, s0 + 2 * h, xtol=1e-15)
    return _helix(r)[0], zp, t0, r


@pytest.mark.parametrize("h", [0.2, 0.1])
def test_extrapolation_is_fourth_order_and_on_the_hyperplane(h):
    s = np.array([-2 * h, -h, 0.0])
    zs = [_helix(v)[0] for v in s]
    exact, zp, t0, _ = _on_step(0.0, h)
    w = np.ones(3)
    start = extrapolated_start(zs, s, t0, h, w)
    assert abs(t0 @ (start - zp)) < 1e-15
    err, err_tangent = np.linalg.norm(start - exact), np.linalg.norm(zp - exact)
    assert err < 0.05 * err_tangent
    # order 4: the error falls like h^4 (the tangent's like h^2)
    start2 = extrapolated_start([_helix(v)[0] for v in s / 2], s / 2, t0, h / 2, w)
    err2 = np.linalg.norm(start2 - _on_step(0.0, h / 2)[0])
    assert err / err2 == pytest.approx(16, rel=0.2)
    # two points: the quadratic, order 3
    q = extrapolated_start(zs[1:], s[1:], t0, h, w)
    q2 = extrapolated_start([_helix(v)[0] for v in s[1:] / 2], s[1:] / 2, t0, h / 2, w)
    assert np.linalg.norm(q - exact) / np.linalg.norm(q2 - _on_step(0.0, h / 2)[0]) == pytest.approx(8, rel=0.25)


def test_extrapolation_declines_where_it_cannot_help():
    z, t = _helix(0.0)
    assert extrapolated_start([z], [0.0], t, 0.1, np.ones(3)) is None
    # a step more than four baselines long
    assert extrapolated_start([_helix(-0.01)[0], z], [-0.01, 0.0], t, 0.1, np.ones(3)) is None


def test_hermite_start_inside_a_step_is_fourth_order_and_on_the_hyperplane():
    def error(h, frac):
        zP, tP = _helix(0.0)
        zQ, tQ = _helix(_on_step(0.0, h)[3])  # the step's end, with its own tangent
        exact, zp, _, _ = _on_step(0.0, frac * h)
        start = interpolated_start(zP, tP, zQ, tQ, h, frac * h, np.ones(3))
        assert abs(tP @ (start - zp)) < 1e-15
        assert np.linalg.norm(start - exact) < 0.05 * np.linalg.norm(zp - exact)  # far nearer than the line
        return np.linalg.norm(start - exact)
    for frac in (0.3, 0.5, 0.8):
        assert error(0.4, frac) / error(0.2, frac) == pytest.approx(16, rel=0.25)


class _Counted(CycleContinuationProblem):
    evaluations = 0

    def _evaluate(self, u, lam):
        type(self).evaluations += 1
        return super()._evaluate(u, lam)


class _Tangent(_Counted):
    """Newton from the engine's tangent predictor (the hook off)."""
    newton_start = None
    evaluations = 0


class _Curved(_Counted):
    evaluations = 0


def _branch(cls, pr, o):
    from bifurc.continuation import ContinuationOptions, continuation
    prob = cls(pr, "eta_in", o)
    return continuation(prob, options=ContinuationOptions(direction=1, ds=0.01, ds_max=0.05, lam_min=5.7,
                                                          lam_max=5.8, max_points=100))


def test_curved_starts_give_the_same_branch_in_fewer_evaluations(capsule_orbit):
    m, pr, o = capsule_orbit
    ref, new = _branch(_Tangent, pr, o), _branch(_Curved, pr, o)
    assert len(new) == len(ref)
    assert new.lam == pytest.approx(ref.lam, abs=1e-9)
    assert new.u[:, -1] == pytest.approx(ref.u[:, -1], abs=1e-9)  # periods
    ns_ref, = ref.points_of("NS")
    ns, = new.points_of("NS")
    assert ns.lam == pytest.approx(ns_ref.lam, abs=1e-10)
    assert ns.lam == pytest.approx(5.7484, abs=1e-4)  # the paper's TT-SW boundary
    assert _Curved.evaluations <= 0.85 * _Tangent.evaluations
    # independent truth: each point's orbit solved by shooting at its parameters has its period (to the
    # engine's Newton tolerance, 1e-10, on the residual: the first step, the same in both, is 1.6e-10 off)
    for i in range(1, len(new), max(1, len(new) // 4)):
        r = solve_cycle(pr.with_params(new.params[i]), CycleGuess(new.u[i, :3], new.u[i, -1]))
        assert r.converged, r.message
        assert r.period == pytest.approx(new.u[i, -1], abs=5e-10)
        assert np.sort(np.abs(r.multipliers)) == pytest.approx(np.sort(np.abs(new.eigenvalues[i])), abs=1e-9)


def test_point_on_footing_moves_the_orbit_onto_the_current_section(capsule_orbit):
    m, pr, o = capsule_orbit
    prob = CycleContinuationProblem(pr, "eta_in", o)
    c, x_ref = prob.phase
    # the same orbit started a time tau later: back on the section to O(tau^2)
    for tau in (1e-3, 1e-4):
        x = prob.sys.backend.flow(o.x0, tau, pr.p, **prob.sys.tol)
        pt = PointData(np.append(x, o.period), prob.lam0, None, None, None, None)
        z = prob.point_on_footing(pt)
        assert abs(c @ (z[:3] - x_ref)) < 10 * tau ** 2
        assert np.linalg.norm(z[:3] - o.x0) < 10 * tau ** 2
        assert z[3:] == pytest.approx([o.period, prob.lam0], abs=0)
