"""The corrector of cycle steps (bifurc.periodic.corrector): chord steps on plain flows with Jacobian rows
taken from the accepted points, then the exact Jacobian. Checked against exact Newton on the same step
(the second method), against shooting solves at the points' own parameters, and on Jacobians that are
linear in z (where the interpolation is exact)."""
import numpy as np
import pytest

from bifurc.continuation import ContinuationOptions, PointData, continuation
from bifurc.newton import NewtonOptions, newton
from bifurc.periodic import CycleGuess, solve_cycle
from bifurc.periodic.continuation import CycleContinuationProblem
from bifurc.periodic.corrector import approximate_rows, chord_correct
from bifurc.periodic.shooting import ShootingOptions
from periodic.test_predictor import _branch  # the capsule's NS branch, eta_in in [5.7, 5.8] (tests/conftest.py)


def _point(z, A):
    n = len(z) - 1
    return PointData(np.asarray(z[:-1], float), float(z[-1]), np.zeros(n), A[:, :n].copy(), A[:, n].copy(),
                     np.zeros(n + 1))


def test_rows_are_exact_where_the_jacobian_is_linear_in_z():
    rng = np.random.default_rng(3)
    n = 4
    A0, A1 = rng.normal(size=(n, n + 1)), rng.normal(size=(n, n + 1))
    d = rng.normal(size=n + 1)

    def jac(z):  # linear along d: what interpolation and extrapolation along a segment reproduce
        return A0 + float(d @ z) * A1
    zP = rng.normal(size=n + 1)
    zQ = zP + 0.1 * d / np.linalg.norm(d)
    P, Q = _point(zP, jac(zP)), _point(zQ, jac(zQ))
    for a in (0.3, 0.8):  # inside the step P -> Q
        z = zP + a * (zQ - zP)
        assert approximate_rows(z, [P], (Q, 0.1)) == pytest.approx(jac(z), abs=1e-13)
    z = zQ + 0.7 * (zQ - zP)  # past the last point, along the last two
    assert approximate_rows(z, [P, Q]) == pytest.approx(jac(z), abs=1e-13)
    assert np.array_equal(approximate_rows(z, [Q]), jac(zQ))  # one point: its own
    assert approximate_rows(z, []) is None


def test_rows_past_three_points_are_exact_where_the_jacobian_is_quadratic():
    rng = np.random.default_rng(4)
    n = 3
    A0, A1, A2 = (rng.normal(size=(n, n + 1)) for _ in range(3))
    e = rng.normal(size=n + 1)
    e /= np.linalg.norm(e)
    z0 = rng.normal(size=n + 1)

    def jac(s):  # quadratic in the distance s along a line: what the three-point extrapolation reproduces
        return A0 + s * A1 + s * s * A2
    pts = [_point(z0 + s * e, jac(s)) for s in (0.0, 0.07, 0.12)]  # unequal steps, as a walk has them
    for s in (0.15, 0.2):
        assert approximate_rows(z0 + s * e, pts) == pytest.approx(jac(s), abs=1e-12)
    assert approximate_rows(z0 + 0.2 * e, pts, rows=2) == pytest.approx(jac(0.2)[:2], abs=1e-12)


class _Counted(CycleContinuationProblem):
    """Counts the variational evaluations (residual and exact Jacobian) and the plain ones."""
    variational = plain = 0

    def _evaluate(self, u, lam):
        type(self).variational += 1
        return super()._evaluate(u, lam)

    def plain_residual(self, z, z_pred, wt, **kw):
        type(self).plain += 1
        return super().plain_residual(z, z_pred, wt, **kw)


class _Exact(_Counted):
    """The engine's own corrector: Newton with the exact Jacobian at every iterate."""
    corrector = None
    variational = plain = 0


class _Chord(_Counted):
    variational = plain = 0


def test_chord_steps_give_the_exact_newton_branch_with_fewer_variational_flows(capsule_orbit):
    _, pr, o = capsule_orbit
    ref, new = _branch(_Exact, pr, o), _branch(_Chord, pr, o)
    assert _Exact.plain == 0 and _Chord.plain > 0
    assert len(new) == len(ref)  # the same steps: the same points
    assert new.lam == pytest.approx(ref.lam, abs=1e-10)
    assert new.u == pytest.approx(ref.u, abs=1e-9)
    assert new.eigenvalues == pytest.approx(ref.eigenvalues, abs=1e-9)
    ns_ref, = ref.points_of("NS")
    ns, = new.points_of("NS")
    assert ns.lam == pytest.approx(ns_ref.lam, abs=1e-10)
    assert _Chord.variational <= 0.7 * _Exact.variational
    # independent truth: every point's orbit solved again by shooting (to 1e-13) at its own parameters;
    # the chord's points are at least as accurate as exact Newton's (which stops at a residual of 1e-10)
    tight = ShootingOptions(newton=NewtonOptions(tol=1e-13, step_tol=1e-12, max_iter=30))
    for i in range(1, len(new)):
        r = solve_cycle(pr.with_params(new.params[i]), CycleGuess(new.u[i, :3], new.u[i, -1]), options=tight)
        assert r.converged, r.message
        mu = np.sort_complex(r.multipliers)
        err_new = np.max(np.abs(np.sort_complex(new.eigenvalues[i]) - mu))
        err_ref = np.max(np.abs(np.sort_complex(ref.eigenvalues[i]) - mu))
        assert err_new <= max(err_ref, 1e-11)
        assert r.period == pytest.approx(new.u[i, -1], abs=1e-10)


def _step(pr, o):
    """A continuation step: two accepted points, the augmented residual of the step past them, its start."""
    prob = CycleContinuationProblem(pr, "eta_in", o)
    br = continuation(prob, options=ContinuationOptions(direction=1, ds=0.01, ds_max=0.01, lam_min=5.7,
                                                        lam_max=5.8, max_points=3, detect=False))
    pts = []
    for i in range(2):
        z = np.append(br.u[i], br.lam[i])
        F, Ju, Jl = prob.residual_jacobian(br.u[i], br.lam[i])
        pts.append(PointData(z[:-1], z[-1], F, Ju, Jl, br.meta["tangent"][i]))
    t = pts[1].tangent
    z_pred = pts[1].z + 0.01 * t
    wt = t  # unit weights

    def fun_jac(z):
        F, Ju, Jl = prob.residual_jacobian(z[:-1], z[-1])
        return np.append(F, wt @ (z - z_pred)), np.vstack([np.column_stack([Ju, Jl]), wt])
    return prob, pts, z_pred, wt, fun_jac


def test_the_point_returned_carries_its_exact_jacobian(capsule_orbit):
    _, pr, o = capsule_orbit
    prob, pts, z_pred, wt, fun_jac = _step(pr, o)
    opts = NewtonOptions(tol=1e-10, step_tol=1e-7, max_iter=10)
    ref = newton(None, None, z_pred, NewtonOptions(tol=1e-13, step_tol=1e-12, max_iter=20), fun_jac=fun_jac)
    res = chord_correct(prob, fun_jac, z_pred, z_pred, wt, opts, pts)
    assert ref.converged and res.converged
    assert res.x == pytest.approx(ref.x, abs=1e-11)
    G, J = fun_jac(res.x)
    assert np.array_equal(res.jacobian, J)  # evaluated at the point returned, not approximated
    assert np.max(np.abs(G)) <= 1e-2 * opts.tol


def test_wrong_rows_fall_back_to_exact_newton(capsule_orbit):
    _, pr, o = capsule_orbit
    prob, pts, z_pred, wt, fun_jac = _step(pr, o)
    bad = [PointData(p.u, p.lam, p.F, 3.0 * p.Ju + 1.0, -p.Jlam, p.tangent) for p in pts]
    opts = NewtonOptions(tol=1e-10, step_tol=1e-7, max_iter=10)
    ref = newton(None, None, z_pred, NewtonOptions(tol=1e-13, step_tol=1e-12, max_iter=20), fun_jac=fun_jac)
    res = chord_correct(prob, fun_jac, z_pred, z_pred, wt, opts, bad)
    assert res.converged, res.message
    assert res.x == pytest.approx(ref.x, abs=1e-11)
    assert np.array_equal(res.jacobian, fun_jac(res.x)[1])


def test_a_subclass_with_its_own_residual_gets_exact_newton(capsule_orbit):
    """plain_residual knows the shooting residual only: a subclass that changes residual_jacobian is
    corrected by exact Newton (no plain flow), to the same point."""
    _, pr, o = capsule_orbit

    class Own(_Counted):
        variational = plain = 0

        def residual_jacobian(self, u, lam):
            return super().residual_jacobian(u, lam)
    prob, pts, z_pred, wt, fun_jac = _step(pr, o)
    own = Own(pr, "eta_in", o)
    own.phase = prob.phase
    opts = NewtonOptions(tol=1e-10, step_tol=1e-7, max_iter=10)
    res = own.corrector(fun_jac, z_pred, z_pred, wt, opts, pts)
    ref = newton(None, None, z_pred, opts, fun_jac=fun_jac)
    assert Own.plain == 0 and res.converged
    np.testing.assert_array_equal(res.x, ref.x)
