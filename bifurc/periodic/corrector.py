"""The corrector of a continuation step of cycles: chord steps on plain flows, one variational flow.

Each Newton iteration of the engine's corrector evaluates the shooting residual with its exact
Jacobian, which integrates the variational equations of every segment: for the capsule with its
parameter sensitivities 30 equations instead of 3, and (its variational part limits the Taylor
steps) 4-10 times the cost of the plain flow. A step from a good start (:mod:`~bifurc.periodic.
predictor`) converges in one iteration, so every point cost two variational evaluations: at
the start, and at the corrected point, whose Jacobian gives its tangent and multipliers.

Here (:func:`chord_correct`) the first one is replaced by plain flows: Newton-like steps with
the residual of the plain flow and an approximate Jacobian, whose rows of the matching
conditions are taken from the points the walk accepted (the exact Jacobians of their last
iterations): interpolated inside a step ``P -> Q`` (locating a special point), extrapolated
along the branch past its last point (the quadratic through the last three points: the chord
steps then contract ~1e-4 a step on the capsule, 3e-3 with the line through two), or that
point's where it is the walk's only one; the column of the period is exact (``f`` at the segment ends), the rows of the phase and
of the arclength are exact (linear), and Broyden's update improves the rest after each step.
The steps go on while they contract, until the residual is a hundredth of the tolerance; the
variational evaluation at that point gives the exact Jacobian of the point the step returns
(what the tangent, the multipliers and the test functions read), and confirms the residual.
Where the steps stall (a poor approximation, near a fold) or the confirmation misses,
:func:`bifurc.newton.newton` goes on from the best point with exact Jacobians, as before.

The engine grows or shrinks the next step by the iterations a correction reports: a step the
chord steps converged counts one iteration (what one Newton iteration from the curved predictor
takes), and exact iterations count as such, so that the branch takes the steps it took with
exact Newton.

References
----------
C. T. Kelley, Iterative Methods for Linear and Nonlinear Equations (SIAM 1995), ch. 5 (chord
method) and 7 (Broyden's method); E. L. Allgower and K. Georg, Introduction to Numerical
Continuation Methods (SIAM 2003), sec. 7.1 (updating the Jacobian along a branch).
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from .. import small_linalg
from ..errors import IntegrationError
from ..newton import NewtonResult, NewtonStatus, _amax, _finite, newton

__all__ = ["chord_correct", "approximate_rows", "CHORD_STEPS", "CHORD_RATE", "CHORD_TARGET"]

#: Plain-flow steps at most before the exact Jacobian takes over.
CHORD_STEPS = 8
#: A step must divide the residual by at least this factor (else exact Newton goes on).
CHORD_RATE = 0.25
#: The chord steps stop at a residual of this fraction of the corrector's tolerance (the point
#: returned is then as accurate as one exact Newton iteration from the predicted start makes it).
CHORD_TARGET = 1e-2


def approximate_rows(z, points, end=None, rows=None):
    """The Jacobian ``[dF/du, dF/dlam]`` at ``z`` approximated from accepted points.

    Parameters
    ----------
    z : ndarray (n + 1,)
        Where the Jacobian is wanted (``[u, lam]``).
    points : sequence of PointData
        The walk's accepted points (their ``Ju``, ``Jlam`` exact, of the same shape as at ``z``).
    end : (PointData, float) or None
        ``(Q, h)`` when ``z`` lies inside the step from ``points[-1]`` to ``Q``.
    rows : int, optional
        Only the first ``rows`` rows (default all ``n``; :func:`chord_correct` takes the matching rows).

    Returns
    -------
    ndarray (rows, n + 1) or None
        Linear in ``z`` along the segment ``P -> Q`` (inside a step); past the last point, the
        quadratic through the last three (linear through two) in the distance along their chords;
        the last point's rows where it is the only one; None without one.
    """
    if not points:
        return None
    P = points[-1]
    A = _stacked(P, rows)
    Q = end[0] if end is not None else (points[-2] if len(points) >= 2 else None)
    if Q is None or np.shape(Q.Ju) != np.shape(P.Ju):
        return A
    zP = P.z
    d = Q.z - zP
    dd = float(d @ d)
    if not dd > 0:
        return A
    a = float((z - zP) @ d) / dd  # z's position along P -> Q (inside a step: 0..1; past P: negative)
    AQ = _stacked(Q, rows)
    R = points[-3] if end is None and len(points) >= 3 else None
    if R is not None and np.shape(R.Ju) == np.shape(P.Ju):
        # past the last point: the quadratic through the last three (an error of order h^3, not h^2),
        # in the distance along the branch's chords (t = 0 at P, -1 at Q = points[-2])
        e = R.z - Q.z
        b = -1.0 - math.sqrt(float(e @ e) / dd)  # R's position
        t = -a
        if b < -1.0:
            wP = (t + 1.0) * (t - b) / -b  # Lagrange weights of the nodes 0 (P), -1 (Q), b (R)
            wQ = t * (t - b) / (1.0 + b)
            wR = t * (t + 1.0) / (b * (b + 1.0))
            return wP * A + wQ * AQ + wR * _stacked(R, rows)
    return A + a * (AQ - A)


def _stacked(pt, rows):
    """``[Ju | Jlam]`` of a point, its first ``rows`` rows (np.column_stack's numbers, without its overhead)."""
    Ju = pt.Ju if rows is None else pt.Ju[:rows]
    out = np.empty((Ju.shape[0], Ju.shape[1] + 1))
    out[:, :-1] = Ju
    out[:, -1] = pt.Jlam if rows is None else pt.Jlam[:rows]
    return out


def chord_correct(problem, fun_jac, z0, z_pred, wt, options, points, end=None) -> NewtonResult:
    """Solve ``[F(z); wt . (z - z_pred)] = 0`` from ``z0``: chord steps on plain flows, then the exact Jacobian.

    Parameters
    ----------
    problem : CycleContinuationProblem
        Gives the plain residual (:meth:`~bifurc.periodic.continuation.CycleContinuationProblem.plain_residual`)
        and the exact period column.
    fun_jac : callable ``z -> (G, J)``
        The engine's augmented residual and its exact Jacobian (variational flows).
    z0, z_pred : ndarray (n + 1,)
        Newton's start and the predicted point that anchors the arclength hyperplane.
    wt : ndarray (n + 1,)
        The hyperplane's normal (weighted tangent).
    options : NewtonOptions
        The corrector's: ``tol`` is what the returned point satisfies.
    points, end
        The walk's accepted points and the step's end (see :func:`approximate_rows`).

    Returns
    -------
    NewtonResult
        As :func:`~bifurc.newton.newton`'s, with ``jacobian`` exact at ``x`` when converged;
        ``iterations``: 1 for the chord steps (as one Newton iteration from the predicted start:
        the engine's step control reads it), plus the exact iterations after them.
    """
    z0 = np.asarray(z0, float)
    n = problem.n  # unknowns u; the system has n + 1 equations in (u, lam)
    m = n - 1      # matching rows
    A = approximate_rows(z0, points, end, rows=m)
    if A is None or A.shape != (m, n + 1):
        return newton(None, None, z0, options, fun_jac=fun_jac)
    J = np.zeros((n + 1, n + 1))
    J[:m] = A
    J[m, :problem.n_states] = problem.phase[0]
    J[n] = wt
    target = CHORD_TARGET * options.tol
    x, hist, steps = z0.copy(), [], 0
    best = None  # (r, x) of the smallest plain residual
    G_prev = dx = None
    while True:
        try:
            G, T_col = problem.plain_residual(x, z_pred, wt, period_column=G_prev is None)
        except IntegrationError:
            break
        r = _amax(G)
        if not math.isfinite(r):
            break
        hist.append(r)
        rate = r / best[0] if best is not None else None
        if best is None or r < best[0]:
            best = (r, x)
        if rate is not None and rate > CHORD_RATE:
            break  # not contracting: exact Newton from the best point
        if r <= target or steps == CHORD_STEPS:
            break
        if G_prev is None:
            J[:m, n - 1] = T_col  # the period's column, exact at the start
        else:  # Broyden's update (rows of the matching; the others are exact and linear)
            J[:m] -= np.outer((G - G_prev + J @ dx)[:m], dx) / float(dx @ dx)  # step s = -dx
        try:
            dx = small_linalg.solve(J, G)
        except np.linalg.LinAlgError:
            break
        if not _finite(dx):
            break
        G_prev = G
        x = x - dx
        steps += 1
        if rate is not None and rate * r <= target:
            # the steps contract at ``rate`` (Broyden's faster): this one lands below the target, and
            # the exact evaluation there confirms it (no plain flow only to see it)
            best = (rate * r, x)
            break
    x = z0 if best is None else best[1]
    try:
        F, Jx = fun_jac(x)
    except IntegrationError:
        return newton(None, None, x, options, fun_jac=fun_jac)
    F = np.asarray(F, float)
    r = _amax(F) if _finite(F) else np.inf
    if r <= target and _finite(Jx):
        return NewtonResult(x, NewtonStatus.CONVERGED, r, min(steps, 1), Jx, hist + [r])
    # Exact Newton from here (its first evaluation is the one just made), to a hundredth of the
    # tolerance where it gets there, else (round-off) where the tolerance is met and it stalls.
    first = [x.tobytes(), (F, Jx)]  # newton() starts from a copy of x: known by its bytes

    def cached(z):
        if first[0] is not None and z.tobytes() == first[0]:
            first[0] = None
            return first[1]
        return fun_jac(z)
    opts = replace(options, tol=target, noise=max(options.noise, options.tol))
    res = newton(None, None, x, opts, fun_jac=cached)
    if not res.converged and res.residual <= options.tol and res.jacobian is not None \
            and res.status is NewtonStatus.MAX_ITERATIONS:
        res = replace(res, status=NewtonStatus.CONVERGED)
    return replace(res, iterations=res.iterations + min(steps, 1), history=hist + res.history)
