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

__all__ = ["lp_test", "bp_test", "locate_zero", "counts_explained", "start_crossing"]


def lp_test(Ju, Jlam, tangent) -> float:
    """Limit-point test: the ``lam`` component of the unit tangent."""
    return float(tangent[-1])


def bp_test(Ju, Jlam, tangent) -> float:
    """Branch-point test: ``det [[F_u, F_lam], [t^T]]`` (shape (n+1, n+1))."""
    A = np.vstack([np.column_stack([Ju, Jlam]), tangent[None, :]])
    return float(np.linalg.det(A))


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
    x, gx, payload = None, None, None
    for _ in range(max_iter):
        if abs(b - a) <= xtol:
            break
        x = (a * gb - b * ga) / (gb - ga) if gb != ga else 0.5 * (a + b)
        lo, hi = min(a, b), max(a, b)
        if not (lo < x < hi):  # keep strictly inside (regula falsi can stall at an end)
            x = 0.5 * (a + b)
        gx, payload_x = g(x)
        if gx is None:
            # cannot evaluate exactly there (e.g. a singular corrector at the
            # special point itself): try beside it, inside the bracket
            for dx in (1e-3, -1e-3, 1e-1, -1e-1):
                x2 = x + dx * (b - a)
                if lo < x2 < hi:
                    gx, payload_x = g(x2)
                    if gx is not None:
                        x = x2
                        break
            if gx is None:
                return x, None, payload, False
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
