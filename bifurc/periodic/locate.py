"""A bracketed zero of a test function along a continuation step of cycles, in few evaluations.

Every evaluation of a test function on a branch of cycles is a corrected orbit
(one or two variational integrations). The engine's Illinois regula falsi
(:func:`bifurc.continuation.tests.locate_zero`) keeps one end of the bracket
while its estimates converge, so that after the zero is found to a few ulps it
still spends one or two evaluations on moving that end across. Here
(Dekker's method with Brent's safeguards):

- the next point is the inverse quadratic through the last three points
  (Brent; the secant through the last two where there are not three distinct
  ones, regula falsi at the start), kept between the best point and the
  bracket's midpoint, else the midpoint;
- a step shorter than ``xtol / 2`` is lengthened to ``xtol / 2`` towards the
  other end, so that the bracket closes around a converged estimate at once;
  where the last step cut ``|g|`` tenfold (the secant converging superlinearly),
  such a step instead ends the search at the best point: the zero lies within
  ``xtol / 2`` of it (the closing evaluation would move it by that much at most);
- a bracket that has not halved in three evaluations is bisected (superlinear
  where the function is smooth, never slower than bisection by more than that).

Same contract as :func:`~bifurc.continuation.tests.locate_zero` (the engine
calls it through a problem's ``locate_zero`` attribute), the same handling
of an end that is the zero and of points where ``g`` cannot be evaluated.

References
----------
R. P. Brent, Algorithms for Minimization without Derivatives (Prentice-Hall
1973), ch. 4.
"""
from __future__ import annotations

from typing import Callable

from ..continuation.tests import evaluate_beside, zero_end

__all__ = ["locate_zero_secant"]


def locate_zero_secant(g: Callable, a: float, b: float, ga: float, gb: float, *, xtol: float = 1e-12,
                       max_iter: int = 60):
    """Zero of a scalar function bracketed by ``[a, b]`` (secant with bisection safeguards).

    Parameters
    ----------
    g : callable ``x -> (value, payload)``
        ``value`` is a float, or None where ``g`` cannot be evaluated (the
        points beside it in the bracket are tried).
    a, b : float
        Bracket; ``ga * gb < 0`` (or one of them 0).
    ga, gb : float
        Values at ``a`` and ``b``.
    xtol : float
        Stop when the bracket is shorter than ``xtol``, ``g`` is exactly 0, or the secant's
        next step after a tenfold cut of ``|g|`` is shorter than ``xtol / 2``.
    max_iter : int
        Evaluations at most.

    Returns
    -------
    x, value, payload, converged : float, float, object, bool
        The evaluated point nearest the zero (smallest ``|g|``; payload None
        when no evaluation succeeded).
    """
    done, x, gx, payload = zero_end(g, a, b, ga, gb)  # as locate_zero: an end that is the zero
    if done:
        return x, gx, payload, True
    x = None
    # b: the best point (smallest |g|), a: the other end of the bracket, c: the point before b;
    # pa, pb: their payloads (None at the ends given, which were not evaluated here)
    pa = pb = None
    if abs(ga) < abs(gb):
        a, b, ga, gb = b, a, gb, ga
    c, gc = a, ga
    widths = [abs(b - a)]
    for _ in range(max_iter):
        if abs(b - a) <= xtol:
            break
        m = 0.5 * (a + b)
        if c != a and c != b and ga != gc and gb != gc and ga != gb:
            # three distinct points: inverse quadratic interpolation (Brent), of order 1.84 instead of
            # the secant's 1.62 (a located cycle point costs one corrected orbit less, sometimes two)
            s = (a * gb * gc / ((ga - gb) * (ga - gc)) + b * ga * gc / ((gb - ga) * (gb - gc))
                 + c * ga * gb / ((gc - ga) * (gc - gb)))
        elif gb != gc and c != b:
            s = b - gb * (b - c) / (gb - gc)
        else:
            s = (a * gb - b * ga) / (gb - ga)
        if len(widths) > 3 and widths[-1] > 0.5 * widths[-4]:
            s = m  # three evaluations without halving the bracket
        elif not min(b, m) <= s <= max(b, m):
            s = m
        step = 0.5 * xtol
        if abs(s - b) < step:
            if pb is not None and c != b and s != m and abs(gb) <= 0.1 * abs(gc):
                # The secant through the last two points, the second of which cut |g| tenfold
                # (superlinear: g is smooth here), puts the zero within xtol / 2 of b: b is
                # returned as converged, one evaluation (a corrected orbit) sooner than the
                # bracket's closure, which would move it by xtol / 2 at most.
                return b, gb, pb, True
            s = b + (step if a > b else -step)
        gs, pl = g(s)
        if gs is None:
            s2, gs, pl = evaluate_beside(g, s, a, b)
            if gs is None:
                return s, None, payload, False
            s = s2
        if gs == 0.0:
            return s, gs, pl, True
        c, gc = b, gb
        if gs * gb < 0:
            a, ga, pa = b, gb, pb
        b, gb, pb = s, gs, pl
        if abs(ga) < abs(gb) and pa is not None:
            a, b, ga, gb, pa, pb = b, a, gb, ga, pb, pa
        widths.append(abs(b - a))
        x, gx, payload = b, gb, pb
    return x, gx, payload, bool(payload is not None and abs(b - a) <= xtol)
