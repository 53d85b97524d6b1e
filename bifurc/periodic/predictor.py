"""Where Newton starts on a continuation step of cycles: curves through the points already known.

Each evaluation of a cycle problem integrates the orbit with its variational
equations, so every Newton iteration saved is a flow saved. The engine's
predictor ``z_P + h t_P`` also anchors the step's hyperplane
``w t_P . (z - z_P - h t_P) = 0``; the corrected point is the solution on that
hyperplane whatever Newton starts from. A start on a curve through the
branch's points is nearer that solution than the tangent line:

- :func:`extrapolated_start`: the cubic through the last three points (the
  quadratic through two) with the last tangent, an error of order ``h^4``
  instead of ``h^2`` where the branch is smooth;
- :func:`interpolated_start`: inside a step ``P -> Q`` (locating a special
  point), the cubic Hermite interpolant of both ends and their tangents.

Both are moved onto the hyperplane (along ``w t_P``), so Newton's first
residual has no arclength part. The extrapolation falls back to the
quadratic, then to the tangent line, where the higher terms do not decrease
(a step much longer than the baseline, or past a sharp turn).
"""
from __future__ import annotations

import numpy as np

__all__ = ["extrapolated_start", "interpolated_start", "onto_hyperplane"]


def onto_hyperplane(z, z_pred, wt) -> np.ndarray:
    """``z`` moved along ``wt`` onto the hyperplane ``wt . (z - z_pred) = 0``."""
    d = z - z_pred
    return z - (wt @ d) / (wt @ wt) * wt


def extrapolated_start(zs, s, tP, h: float, w):
    """Start of the step of length ``h`` from ``zs[-1]`` along the unit tangent ``tP``.

    Parameters
    ----------
    zs : sequence of ndarray (m,)
        The last two or three points ``(u, lam)``, oldest first, as the
        problem represents them now (the last one is ``z_P``).
    s : sequence of float
        Their arclengths (increasing).
    tP : ndarray (m,)
        Unit tangent at ``z_P`` (in the weighted norm).
    h : float
        The step.
    w : ndarray (m,)
        Weights of the arclength norm.

    Returns
    -------
    ndarray (m,) or None
        On the step's hyperplane; None where no curve is better than the
        tangent line (fewer than two points, or terms that grow).
    """
    if len(zs) < 2:
        return None
    zP = np.asarray(zs[-1], float)
    s1 = float(s[-1] - s[-2])
    if not (s1 > 0 and h <= 4 * s1):
        return None
    # z(-r) = zP - r tP + a2 r^2 - a3 r^3 through the earlier points
    e1 = np.asarray(zs[-2], float) - zP + s1 * tP
    quad = (h / s1) ** 2 * e1
    d = quad
    if len(zs) >= 3 and s[-2] - s[-3] > 0:
        s2 = float(s[-1] - s[-3])
        e2 = np.asarray(zs[-3], float) - zP + s2 * tP
        det = s1 * s1 * s2 * s2 * (s1 - s2)
        a2 = (s1 ** 3 * e2 - s2 ** 3 * e1) / det
        a3 = (s1 ** 2 * e2 - s2 ** 2 * e1) / det
        if np.linalg.norm(h ** 3 * a3) < 0.5 * np.linalg.norm(h * h * a2):
            d = h * h * a2 + h ** 3 * a3
    if not np.linalg.norm(d) < 0.5 * h:  # the curve bends more than the step is long: no better
        return None
    wt = np.asarray(w, float) * tP
    z_pred = zP + h * tP
    return onto_hyperplane(z_pred + d, z_pred, wt)


def interpolated_start(zP, tP, zQ, tQ, h: float, sigma: float, w):
    """Start of the correction at arclength ``sigma`` of the step ``P -> Q`` (length ``h``).

    The cubic Hermite interpolant of ``z_P, t_P`` (at 0) and ``z_Q, t_Q``
    (at ``h``), moved onto the hyperplane through ``z_P + sigma t_P`` normal to
    ``w t_P``. Arguments as :func:`extrapolated_start`; ``zQ, tQ`` on the same
    footing as ``zP`` (the step's end before the problem moved it).
    """
    th = float(sigma) / float(h)
    h00, h10 = 2 * th ** 3 - 3 * th ** 2 + 1, th ** 3 - 2 * th ** 2 + th
    h01, h11 = -2 * th ** 3 + 3 * th ** 2, th ** 3 - th ** 2
    z = h00 * zP + h10 * h * tP + h01 * zQ + h11 * h * tQ
    wt = np.asarray(w, float) * tP
    return onto_hyperplane(z, zP + sigma * tP, wt)
