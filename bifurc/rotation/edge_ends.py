"""Where a traced tongue edge ends: cusps of the fold curve, singular orbits, and the engine's own ends.

A tongue edge is a fold curve (LPC of the ``p:q`` cycle, LP of the map's
period-``q`` point) in a parameter plane ``(x, y)``, traced by pseudo-arclength
continuation in ``(orbit, x, y)``. Its ends, in the order they are checked:

- *cusp*: the curve's tangent in the plane passes through zero, so that
  both ``dx/ds`` and ``dy/ds`` change sign at one point (a cusp of the fold
  curve, a codimension-two point: three ``p:q`` orbits coexist in the wedge
  between the two branches that meet there). Past a cusp the locked orbit
  meets no fold: the curve traced beyond it is the other branch, the edge of
  the wedge, not of the tongue (:func:`cusps`). A smooth turn of the curve
  in ``x`` alone (``dy/ds`` keeps its sign) is not a cusp.
- *codimension-two point* found by the curve's own test functions (LPPD, LPNS,
  CP ...): the fold stops being a saddle-node of an attracting orbit.
- *bound*: the curve left the plane.
- *singular orbit*: the corrector stalled (the minimum step, or the points
  spent in ever smaller steps) while the orbit came close to a singularity of
  its angle coordinates, where an angle's rate grows without bound (the
  capsule's ``alpha = 0``: an orbit through it changes its winding type, its
  angles each jumping by half a turn, so the fold continues as one of an orbit
  with another winding, :func:`orbit_singularity`).
- else *corrector failed* or *max_points*.

Each end is a plain dict ``{"edge", "direction", "type", "at": [x, y], "message"}``.
"""
from __future__ import annotations

import numpy as np

__all__ = ["cusps", "orbit_singularity", "is_singular", "end_doc", "END_TYPES"]

END_TYPES = ("cusp", "codimension-two point", "bound", "singular orbit", "tongue closes", "tongue tip",
             "corrector failed", "max_points", "no curve", "meets fold edge")


#: cos of the turn at a vertex beyond which one coordinate's reversal alone marks a cusp
_REVERSAL = 0.9


def _sign_changes(d):
    """Indices ``k`` (vertices) where the increments ``d[k-1]`` and ``d[k]`` have opposite signs."""
    return {k for k in range(1, len(d)) if d[k - 1] * d[k] < 0}


def _vertex_extremum(s, v, k):
    """``s`` of the extremum of the parabola through ``(s, v)`` at ``k - 1, k, k + 1``."""
    a, b, c = k - 1, k, k + 1
    S, V = s[[a, b, c]], v[[a, b, c]]
    A = np.vstack([S ** 2, S, np.ones(3)]).T
    try:
        c2, c1, _ = np.linalg.solve(A, V)
    except np.linalg.LinAlgError:
        return float(s[k])
    return float(-c1 / (2 * c2)) if c2 != 0 else float(s[k])


def cusps(s, xy):
    """Cusps of a plane curve given in arclength order: both coordinates turn at one vertex.

    Parameters
    ----------
    s : array_like, shape (k,)
        The continuation's pseudo-arclength of each point (increasing).
    xy : array_like, shape (k, 2)

    Returns
    -------
    list of (int, ndarray (2,))
        The vertex index of each cusp (the points ``<= index`` lie on one side)
        and its location: the parabolas ``x(s)``, ``y(s)`` through the three
        points about the vertex, evaluated at the mean of their extrema.
        A turn of ``x`` and one of ``y`` at neighbouring vertices (the cusp falls
        between two points) count as one cusp; a cusp whose tangent lies along an
        axis turns one coordinate only (the other stalls there without turning):
        it counts where the secants into and out of the vertex point nearly
        opposite ways (cos < -0.9), which a smooth turn at the engine's step
        angles does not do.
    """
    s = np.asarray(s, float)
    xy = np.asarray(xy, float)
    if len(s) < 3:
        return []
    dx, dy = np.diff(xy[:, 0]), np.diff(xy[:, 1])
    tx, ty = _sign_changes(dx), _sign_changes(dy)
    d = np.column_stack([dx, dy])
    nd = np.linalg.norm(d, axis=1)

    def reverses(k):  # the secants into and out of vertex k point (nearly) opposite ways
        return nd[k - 1] > 0 and nd[k] > 0 and d[k - 1] @ d[k] < -_REVERSAL * nd[k - 1] * nd[k]
    out = []
    for k in sorted(tx | ty):
        near = [j for j in (k, k - 1, k + 1) if j in (ty if k in tx else tx)]
        one = not near
        if near:
            j = near[0]
        elif reverses(k):  # a cusp whose tangent is along an axis: the other coordinate only stalls
            j = k
        else:
            continue
        if out and abs(out[-1][0] - k) <= 1:
            continue
        c = 0 if k in tx else 1  # the coordinate that turns at k
        if one:  # only that one has an extremum there: the stalling one's parabola says nothing
            sc = _vertex_extremum(s, xy[:, c], k)
        else:
            sc = 0.5 * (_vertex_extremum(s, xy[:, c], k) + _vertex_extremum(s, xy[:, 1 - c], j))
        sc = float(np.clip(sc, s[max(min(k, j) - 1, 0)], s[min(max(k, j) + 1, len(s) - 1)]))
        m = min(max(k, j), len(s) - 2)
        P = []
        for col in (0, 1):
            S, V = s[m - 1:m + 2], xy[m - 1:m + 2, col]
            P.append(float(np.polyval(np.polyfit(S, V, 2), sc)))
        out.append((min(k, j), np.array(P)))
    return out


def orbit_singularity(model, u, p):
    """How close the periodic orbit ``u = [x_0 .. x_{N-1}, T, ...]`` comes to a singularity of its angles.

    Returns
    -------
    dict
        ``rate_ratio``: the largest ``|d theta_k/dt|`` on the orbit over its time
        average, per angle; ``min_abs``, ``max_abs``: the least and largest ``|x_j|``
        of each non-angle state on the orbit (the capsule's ``alpha``), by name.
        Empty if the orbit could not be integrated.
    """
    from ..backends import get_backend
    from ..errors import IntegrationError
    n = model.n_states
    x0 = np.asarray(u[:n], float)
    N = (len(u) - 2) // n if len(u) > n + 1 else 1
    T = float(u[N * n])
    try:
        # the integrator's own steps, not a uniform grid: they crowd where the rates peak (a passage
        # near alpha = 0 lasts ~alpha / rate, far shorter than any affordable grid spacing)
        tr = get_backend(model).trajectory(x0, (0.0, T), np.asarray(p, float))
    except IntegrationError:
        return {}
    X, t = np.asarray(tr.x), np.asarray(tr.t)
    F = np.array([model.rhs(x, p) for x in X])
    out = {"rate_ratio": {}, "min_abs": {}, "max_abs": {}}
    for i, name in enumerate(model.state_names):
        if model.angle_mask[i]:
            mean = np.trapezoid(np.abs(F[:, i]), t) / T  # time average (the steps crowd at the peaks)
            out["rate_ratio"][name] = float(np.max(np.abs(F[:, i])) / mean) if mean > 0 else float("inf")
        else:
            out["min_abs"][name] = float(np.min(np.abs(X[:, i])))
            out["max_abs"][name] = float(np.max(np.abs(X[:, i])))
    return out


def is_singular(sing: dict, rate: float = 30.0, radius: float = 1e-2) -> bool:
    """Whether :func:`orbit_singularity`'s numbers put the orbit at a singularity of its angles:
    an angle's rate peaking above ``rate`` times its mean, or a non-angle state (a polar radius such
    as the capsule's alpha) coming within ``radius`` of its largest size from zero."""
    if not sing:
        return False
    if max(sing["rate_ratio"].values(), default=0.0) > rate:
        return True
    return any(sing["min_abs"][k] < radius * sing["max_abs"][k] for k in sing["min_abs"] if sing["max_abs"][k] > 0)


def end_doc(edge, direction, kind, at, message) -> dict:
    """One end of an edge curve (plain data)."""
    if kind not in END_TYPES:
        raise ValueError(f"end type {kind!r}; expected one of {END_TYPES}")
    return {"edge": edge, "direction": direction, "type": kind,
            "at": None if at is None else [float(at[0]), float(at[1])], "message": message}
