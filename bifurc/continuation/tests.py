"""Test functions of the engine and location of their zeros.

The engine's generic test functions need nothing but the extended Jacobian:

- limit point (LP): the parameter component of the unit tangent, which
  changes sign where the branch turns back in ``lam``;
- branch point (BP): ``det [[F_u, F_lam], [t^T]]``, which changes sign where
  two branches cross (Allgower & Georg, *Numerical Continuation Methods*,
  1990, ch. 8; Govaerts, *Numerical Methods for Bifurcations of Dynamical
  Equilibria*, 2000, sec. 3.5).

Zeros are located by the Illinois variant of regula falsi on the arclength
``sigma`` of the step (superlinear, never leaves the bracket).

The eigenvalue-count check (:func:`counts_explained`) is what keeps the
engine from stepping over a special point whose test function happens not to
change sign over a step (two zeros in one step, or a Hopf point just beyond a
fold while the eigenvalues are still real).
"""
from __future__ import annotations

from typing import Callable

import numpy as np

from .. import small_linalg

__all__ = ["lp_test", "bp_test", "locate_zero", "counts_explained", "start_crossing", "refine_branch_point",
           "refine_bp", "refined_data"]


def lp_test(Ju, Jlam, tangent) -> float:
    """Limit-point test: the ``lam`` component of the unit tangent."""
    return float(tangent[-1])


def bp_test(Ju, Jlam, tangent) -> float:
    """Branch-point test: ``det [[F_u, F_lam], [t^T]]`` (shape (n+1, n+1))."""
    n = len(tangent) - 1
    A = np.empty((n + 1, n + 1))
    A[:n, :n] = Ju
    A[:n, n] = np.asarray(Jlam, float).reshape(-1)
    A[n] = tangent
    return float(small_linalg.det(A))


def zero_end(g: Callable, a: float, b: float, ga: float, gb: float):
    """``(done, end, value, payload)`` for a bracket with an end given as the zero (``ga`` or ``gb``
    exactly 0, e.g. a branch that starts on a parameter bound): that end evaluated by ``g``, ``done``
    when it is the zero there too, so a root finder returns it at once (regula falsi takes ~35
    halvings towards a zero end). ``(False, None, None, None)`` when neither end is 0."""
    for end, g_end in ((a, ga), (b, gb)):
        if g_end == 0.0:
            gx, payload = g(end)
            return gx == 0.0, end, gx, payload
    return False, None, None, None


def evaluate_beside(g: Callable, x: float, a: float, b: float):
    """``(x2, value, payload)`` of ``g`` beside a point ``x`` where it could not be evaluated (e.g. a
    singular corrector at the special point itself): at ``x + d (b - a)``, d = ±1e-3 then ±1e-1,
    strictly inside the bracket; ``(x, None, None)`` when none of them can be evaluated either."""
    lo, hi = min(a, b), max(a, b)
    for dx in (1e-3, -1e-3, 1e-1, -1e-1):
        x2 = x + dx * (b - a)
        if lo < x2 < hi:
            gx, payload = g(x2)
            if gx is not None:
                return x2, gx, payload
    return x, None, None


def locate_zero(g: Callable, a: float, b: float, ga: float, gb: float, *, xtol: float = 1e-12,
                max_iter: int = 60):
    """Zero of a scalar function bracketed by ``[a, b]`` (Illinois regula falsi).

    Parameters
    ----------
    g : callable ``x -> (value, payload)``
        ``value`` is a float, or None where ``g`` cannot be evaluated (the
        bracket is then halved towards ``a``).
    a, b : float
        Bracket; ``ga * gb < 0``.
    ga, gb : float
        Values at ``a`` and ``b``.
    xtol : float
        Stop when the bracket is shorter than ``xtol`` or ``g`` is exactly 0.
    max_iter : int

    Returns
    -------
    x, value, payload, converged : float, float, object, bool
        The last evaluated point inside the bracket (payload None when no
        evaluation succeeded).
    """
    done, x, gx, payload = zero_end(g, a, b, ga, gb)
    if done:
        return x, gx, payload, True
    x = None
    for _ in range(max_iter):
        if abs(b - a) <= xtol:
            break
        x = (a * gb - b * ga) / (gb - ga) if gb != ga else 0.5 * (a + b)
        lo, hi = min(a, b), max(a, b)
        if not (lo < x < hi):  # keep strictly inside (regula falsi can stall at an end)
            x = 0.5 * (a + b)
        gx, payload_x = g(x)
        if gx is None:
            x2, gx, payload_x = evaluate_beside(g, x, a, b)
            if gx is None:
                return x, None, payload, False
            x = x2
        payload = payload_x
        if gx == 0.0:
            return x, gx, payload, True
        if gx * gb < 0:
            a, ga = b, gb
        else:
            ga *= 0.5  # Illinois: the retained end's value is halved so both ends move
        b, gb = x, gx
    return x, gx, payload, bool(payload is not None and abs(b - a) <= xtol)


def counts_explained(before, after, events) -> bool:
    """Whether the change of eigenvalue counts over a step is explained by its special points.

    Parameters
    ----------
    before, after : tuple (n_unstable, n_stable)
        Counts at the two ends of the step.
    events : list of (crossing, counts_at_event)
        In the order they lie on the step. ``crossing`` is the number of
        eigenvalues on the stability boundary at the event;
        ``counts_at_event`` counts the others.

    Returns
    -------
    bool
        True when every event moves exactly its critical eigenvalues from one
        side to the other and the walk ends at ``after``.
    """
    cur = tuple(before)
    for c, (nu, ns) in events:
        if c <= 0:
            continue
        one, other = (nu + c, ns), (nu, ns + c)
        if cur == one:
            cur = other
        elif cur == other:
            cur = one
        else:
            return False
    return cur == tuple(after)


def start_crossing(previous, point, start):
    """Where the step ``previous -> point`` crosses the starting ``lam`` the way the start left it.

    For problems whose branches are closed loops modulo symmetries
    (:meth:`~bifurc.continuation.problem.ZeroProblem.closes`): the unknowns
    ``u`` interpolated linearly at ``lam = start.lam``, or None when the step
    does not cross it, or crosses it the other way.
    """
    t0 = float(start.tangent[-1])
    g0, g1 = previous.lam - start.lam, point.lam - start.lam
    if t0 == 0 or g0 == g1 or g0 * g1 > 0 or (g1 - g0) * t0 <= 0 or g0 == 0:
        return None
    w = g0 / (g0 - g1)
    return (1 - w) * np.asarray(previous.u, float) + w * np.asarray(point.u, float)


def step_passes_start(problem, model, previous, point, start, solutions, step) -> bool:
    """Whether the step ``previous -> point`` passes through one of ``solutions`` the way the start left it.

    For problems whose branches are closed loops modulo angle periods
    (:meth:`~bifurc.continuation.problem.ZeroProblem.closes`). ``solutions``
    (k, n) are solutions at ``lam = start.lam`` that count as the start (the
    start, or every point of its periodic orbit). One counts when, lifted
    next to the step, it lies within a quarter step of the step's chord in
    ``u`` and the branch's tangent there (oriented along the step) moves
    ``lam`` the way the start's did. Unlike the interpolated crossing of
    ``lam0`` (:func:`start_crossing`) this holds when the step also passes
    a fold (a coarse step along a tongue's loop of periodic points), where
    the crossing seen from the step's ends goes the other way or not at all.
    """
    lam0, t0 = float(start.lam), float(start.tangent[-1])
    if t0 == 0 or not min(previous.lam, point.lam) - step <= lam0 <= max(previous.lam, point.lam) + step:
        return False  # (asked at every step of such a branch: the cheap test first)
    from ..angles import lift_difference
    uP, uQ = np.asarray(previous.u, float), np.asarray(point.u, float)
    chord = uQ - uP
    for y in np.atleast_2d(np.asarray(solutions, float)):
        d = lift_difference(model, y, uP)[0]  # y lifted next to the step, relative to its start
        c = float(np.clip(d @ chord / max(chord @ chord, 1e-300), 0.0, 1.0))
        if np.linalg.norm(d - c * chord) >= 0.25 * step:
            continue
        _, Ju, Jl = problem.residual_jacobian(uP + d, lam0)
        A = np.column_stack([np.asarray(Ju, float), np.asarray(Jl, float).reshape(-1)])
        t = np.linalg.svd(A)[2][-1]
        if t @ np.append(chord, point.lam - previous.lam) < 0:
            t = -t
        if t[-1] * t0 > 0:
            return True
    return False


def _bp_system(problem, z):
    u, lam = z[:-1], z[-1]
    F, Ju, Jl = problem.residual_jacobian(u, lam)
    return np.asarray(F, float), np.column_stack([Ju, Jl])


def refine_branch_point(problem, z, *, tol: float = 1e-12, max_iter: int = 30, fd_step: float = 1e-7):
    """A simple branch point near ``z`` by Newton on a regular extended system.

    Unknowns ``(z, beta, p)`` (``z = (u, lam)`` of shape (n + 1,), ``p`` of
    shape (n,)), equations ``F(z) + beta p = 0``, ``F_z(z)^T p = 0``,
    ``p . p = 1`` (2 n + 2 of each): regular at a simple branch point, where
    ``beta = 0`` and ``p`` spans the left null space of ``F_z`` (Govaerts,
    *Numerical Methods for Bifurcations of Dynamical Equilibria*, 2000,
    sec. 3.5; MatCont's BP locator). Secant location on the branch cannot do
    this: the corrector's bordered Jacobian is singular at the branch point
    itself, so the test function is located only to the step size there.

    The Newton Jacobian of ``F_z^T p`` is by central differences of ``F_z``
    (the zero problem gives no second derivatives); it sets the convergence
    rate only, the residual being exact.

    Parameters
    ----------
    problem : ZeroProblem
    z : ndarray, shape (n + 1,)
        A point near the branch point (the secant's best).

    Returns
    -------
    ndarray, shape (n + 1,), or None
        The branch point, or None when Newton did not converge to one
        (``|beta|`` and the residual below ``tol``).
    """
    z = np.asarray(z, float).copy()
    n = len(z) - 1
    F, Fz = _bp_system(problem, z)
    U, _, _ = np.linalg.svd(Fz)
    y = np.concatenate([z, [0.0], U[:, -1]])

    def G(y):
        zz, beta, p = y[:n + 1], y[n + 1], y[n + 2:]
        F, Fz = _bp_system(problem, zz)
        return np.concatenate([F + beta * p, Fz.T @ p, [p @ p - 1.0]]), F, Fz

    for _ in range(max_iter):
        r, F, Fz = G(y)
        if not np.all(np.isfinite(r)):
            return None
        p = y[n + 2:]
        J = np.zeros((2 * n + 2, 2 * n + 2))
        J[:n, :n + 1], J[:n, n + 1], J[:n, n + 2:] = Fz, p, y[n + 1] * np.eye(n)
        J[n:2 * n + 1, n + 2:] = Fz.T
        J[2 * n + 1, n + 2:] = 2 * p
        for j in range(n + 1):  # d(F_z^T p)/dz_j by central differences of F_z
            h = fd_step * (1.0 + abs(y[j]))
            e = np.zeros(n + 1)
            e[j] = h
            J[n:2 * n + 1, j] = (_bp_system(problem, y[:n + 1] + e)[1] - _bp_system(problem, y[:n + 1] - e)[1]).T @ p / (2 * h)
        try:
            dy = np.linalg.solve(J, -r)
        except np.linalg.LinAlgError:
            return None
        y = y + dy
        if np.max(np.abs(dy[:n + 1])) <= tol * (1.0 + np.max(np.abs(y[:n + 1]))):
            r, F, _ = G(y)
            if np.max(np.abs(F)) <= 1e3 * tol * (1.0 + np.max(np.abs(y[:n + 1]))) and abs(y[n + 1]) <= 1e3 * tol:
                return y[:n + 1]
            return None
    return None


def refine_bp(problem, kind, point):
    """``refine_special`` of a problem for ``BP``: :func:`refine_branch_point` from the located point.

    A refined point more than ``0.1 (1 + |z|)`` from the located one is rejected (Newton went to
    another branch point). Remembers it for :func:`refined_data`.
    """
    problem._refined_bp = None
    if kind != "BP":
        return None
    z0 = np.append(np.asarray(point.u, float), float(point.lam))
    z = refine_branch_point(problem, z0)
    if z is None or np.linalg.norm(z - z0) > 0.1 * (1.0 + np.linalg.norm(z0)):
        return None
    # the direction of the branch being followed, for branch switching: the secant point's
    # tangent projected on the null plane at the branch point (the tangent the engine computes
    # at the branch point itself is any vector of that plane)
    _, Fz = _bp_system(problem, z)
    N = np.linalg.svd(Fz)[2][-2:].T
    t = N @ (N.T @ np.asarray(point.tangent, float))
    problem._refined_bp = (z, t / np.linalg.norm(t))
    return z[:-1], float(z[-1])


def refined_data(problem, kind, point) -> dict:
    """``{"located": True, "refined": True, "tangent"}`` when ``point`` is the branch point :func:`refine_bp` found.

    ``tangent``: the followed branch's direction there (see :func:`refine_bp`).
    """
    ref = getattr(problem, "_refined_bp", None)
    if kind == "BP" and ref is not None and np.array_equal(np.append(point.u, point.lam), ref[0]):
        return {"located": True, "refined": True, "tangent": ref[1].copy()}
    return {}
