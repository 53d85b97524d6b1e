"""The end point of a branch on an end of its parameter range, found when the step there fails.

A range that ends on a model's parameter bound (``mu = {max = 2}`` and
``--range -1:2``) cannot be crossed: the pseudo-arclength corrector of a step
whose prediction lies past the bound evaluates the model out of its bounds and
fails, shorter steps approach the bound without reaching it, and the branch
ended at the minimum step with a domain error one ``ds_min`` short of it. The
point on the bound is a correction with the parameter held there.
"""
from __future__ import annotations

import numpy as np


def point_on_range_end(walker, zP, tP, h):
    """The branch's point on ``lam_min`` or ``lam_max`` inside a failed step, or None.

    Parameters
    ----------
    walker : bifurc.continuation.engine._Walker
        The walker whose step from ``zP`` failed.
    zP, tP : ndarray, shape (n+1,)
        The last point ``(u, lam)`` and its unit tangent (weighted norm).
    h : float
        The failed step's length (arclength).

    Returns
    -------
    (sigma, PointData) or None
        The arclength along the step where the prediction crosses the range
        end and the point corrected there with ``lam`` held on it, when the
        step's prediction crosses an end of the range and that correction
        converges inside the domain; else None.
    """
    o = walker.o
    lam_P, lam_Q = zP[-1], zP[-1] + h * tP[-1]
    for bound in (o.lam_max, o.lam_min):
        if np.isfinite(bound) and (lam_P - bound) * (lam_Q - bound) <= 0 and lam_P != bound:
            sig = h * (bound - lam_P) / (lam_Q - lam_P)
            z0 = zP + sig * tP
            z0[-1] = bound
            e = np.zeros_like(zP)
            e[-1] = 1.0 / walker.w[-1]  # the border w e . (z - z0) = 0 holds lam on the bound
            z, res = walker.correct(z0, e)
            if res.converged and not walker.valid(z) and abs(z[-1] - bound) <= 1e-12 * (1.0 + abs(bound)):
                return sig, walker.make_point(z, tP, res)
    return None
