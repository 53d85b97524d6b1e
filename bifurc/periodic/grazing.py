"""Cycle families that graze the boundary of their coordinate chart (GR points).

The capsule and the fluid vesicle are written in polar-like coordinates: the
deformation ``alpha`` and the angle ``theta`` (and ``phi``) of the shape, with
a coordinate singularity at ``alpha = 0`` that trajectories do not cross
(``../shared/MODEL.md``, "Where it is hard"). A family of swinging orbits whose
minimum of ``alpha`` goes to 0 does not collapse: the orbit grazes
``alpha = 0``, where ``theta`` jumps by about ``+-pi/2``, and beyond it the
motion tumbles (``theta`` winds). In shooting coordinates the family cannot
go on with its winding; today it ends at the minimum step or with a spurious
"collapsed" domain message.

:func:`grazing_end` reads the tail of a cycle branch: the minimum over the
orbit of the chart coordinate (``|alpha|``) decreases monotonically towards 0;
a power law ``min alpha = C |p* - p|^k`` fitted on the tail gives the grazing
parameter ``p*`` and the exponent ``k`` (1 for a transversal passage).
:func:`mark_grazing_ends` ends such a branch with status ``GRAZING`` and a
special point ``GR`` whose data has the minimum of alpha, ``p*``, ``k`` and the
windings on both sides (before: the branch's; after: a long integration just
beyond ``p*``).

Which coordinate bounds the chart: ``model.chart_boundary`` (a state name)
where the model declares it, else :data:`CHART_BOUNDARIES` by model name.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..continuation.branch import BranchStatus, SpecialPoint
from ..errors import IntegrationError

__all__ = ["CHART_BOUNDARIES", "chart_boundary", "orbit_minimum", "GrazingEnd", "grazing_end",
           "mark_grazing_ends"]

#: models whose chart has a boundary at ``state = 0`` (the symmetry of MODEL.md joins its two sides)
CHART_BOUNDARIES = {"vesicle": "alpha", "capsule": "alpha"}


def chart_boundary(model) -> int | None:
    """Index of the state whose zero bounds the model's chart, or None."""
    name = getattr(model, "chart_boundary", None) or CHART_BOUNDARIES.get(model.name)
    if name is None or name not in model.state_names:
        return None
    return model.state_index(name)


def orbit_minimum(problem, u, lam, index: int, samples: int = 4000) -> float:
    """``min |x_index|`` over the orbit ``u`` of a CycleContinuationProblem (sampled per segment)."""
    from .segments import _sample
    X, T = problem.sys.unpack(np.asarray(u, float))
    xs = _sample(problem, u, lam, np.linspace(0.0, T, samples, endpoint=False))
    return float(np.min(np.abs(xs[:, index])))


@dataclass
class GrazingEnd:
    """A cycle family that grazes its chart's boundary (plain data).

    Attributes
    ----------
    lam_star : float
        Extrapolated parameter of the graze.
    exponent, coefficient : float
        ``min |x_b| ~ coefficient * |lam_star - lam|^exponent`` on the tail.
    minimum : float
        ``min |x_b|`` over the last orbit; ``lam_end`` its parameter.
    coordinate : str
        The chart coordinate ``x_b``.
    winding_before, winding_after : dict
        Windings of the angles per period: the branch's; from a long integration beyond ``lam_star``
        (None where it could not be measured).
    """

    lam_star: float
    exponent: float
    coefficient: float
    minimum: float
    lam_end: float
    coordinate: str
    winding_before: dict
    winding_after: dict | None


def _power_fit(lam, m):
    """``m = C (s (p* - lam))^k``: (p*, k, C) by a scan over p* beyond the last point."""
    s = float(np.sign(lam[-1] - lam[0]))
    gap = abs(lam[-1] - lam[-2])
    best = None
    for q in np.linspace(np.log(1e-4 * gap), np.log(100 * abs(lam[-1] - lam[0]) + gap), 400):
        d = s * (lam[-1] - lam) + np.exp(q)
        A = np.column_stack([np.log(d), np.ones_like(d)])
        (k, lc), *_ = np.linalg.lstsq(A, np.log(m), rcond=None)
        r = float(np.sum((A @ [k, lc] - np.log(m)) ** 2))
        if best is None or r < best[0]:
            best = (r, lam[-1] + s * np.exp(q), k, np.exp(lc))
    return best[1], best[2], best[3]


def _winding_after(problem, u, lam_after, periods: float = 30.0):
    """Angle windings per period of a long integration at ``lam_after`` from the orbit's ``x_0``."""
    X, T = problem.sys.unpack(np.asarray(u, float))
    p = problem._p(lam_after)
    model = problem.model
    try:
        tr = problem.sys.backend.trajectory(X[0], (0.0, periods * T), p,
                                            t_eval=np.linspace(periods * T / 2, periods * T, 2000), **problem.sys.tol)
    except IntegrationError:
        return None
    if len(tr.t) < 2000:
        return None
    out = {}
    span = (tr.t[-1] - tr.t[0]) / T
    for i, (name, P) in enumerate(zip(model.state_names, model.periods)):
        if np.isfinite(P) and P > 0:
            out[name] = int(np.round((tr.x[-1, i] - tr.x[0, i]) / P / span))
    return out


def grazing_end(problem, branch, end: int = 1, tail: int = 8):
    """The graze of the chart boundary that one end of a cycle branch approaches, or None.

    Parameters
    ----------
    problem : CycleContinuationProblem
    branch : Branch
    end : int
        ``1`` forward (last rows), ``-1`` backward (first rows).
    tail : int
        Points read.

    Returns
    -------
    GrazingEnd or None
        None unless the model has a chart boundary and ``min |x_b|`` over the orbit decreases
        monotonically along the tail to below a tenth of its value at the tail's start and below
        5 % of the orbit's range in ``x_b``.
    """
    ib = chart_boundary(problem.model)
    if ib is None or len(branch) < tail:
        return None
    idx = np.arange(len(branch) - tail, len(branch)) if end == 1 else np.arange(tail - 1, -1, -1)
    lam = np.asarray(branch.lam[idx], float)
    if not np.all(np.diff(lam) * (lam[-1] - lam[0]) > 0):
        return None
    try:
        m = np.array([orbit_minimum(problem, branch.u[j], branch.lam[j], ib) for j in idx])
    except IntegrationError:
        return None
    X, _ = problem.sys.unpack(np.asarray(branch.u[idx[-1]], float))
    if not (np.all(np.diff(m) < 0) and m[-1] < 0.1 * m[0] and m[-1] > 0):
        return None
    lam_star, k, C = _power_fit(lam, m)
    s = np.sign(lam[-1] - lam[0])
    after = _winding_after(problem, branch.u[idx[-1]], lam_star + s * max(abs(lam_star - lam[-1]), 1e-3))
    return GrazingEnd(float(lam_star), float(k), float(C), float(m[-1]), float(lam[-1]),
                      problem.model.state_names[ib], dict(problem.cycle.winding_map), after)


def mark_grazing_ends(problem, branch, tail: int = 8):
    """End ``branch`` with status ``GRAZING`` and a ``GR`` point where an end grazes the chart boundary.

    Ends whose status is the minimum step or the domain are read by :func:`grazing_end`. The ``GR``
    point sits on the last orbit, with data ``lam_star``, ``minimum`` (of ``|x_b|`` there),
    ``coordinate``, ``exponent``, ``coefficient``, ``winding_before``, ``winding_after``, ``period``
    and ``previous_status``. Returns ``branch`` (changed in place).
    """
    ends = [(1, "status", "message")]
    if branch.status_backward is not None:
        ends.append((-1, "status_backward", "message_backward"))
    for end, st, msg in ends:
        if getattr(branch, st) not in (BranchStatus.MIN_STEP, BranchStatus.DOMAIN):
            continue
        g = grazing_end(problem, branch, end, tail)
        if g is None:
            continue
        i = len(branch) - 1 if end == 1 else 0
        data = {"lam_star": g.lam_star, "minimum": g.minimum, "coordinate": g.coordinate, "exponent": g.exponent,
                "coefficient": g.coefficient, "winding_before": g.winding_before, "winding_after": g.winding_after,
                "period": float(branch.u[i, -1]), "previous_status": getattr(branch, st).name,
                "previous_message": getattr(branch, msg)}
        sp = SpecialPoint("GR", np.asarray(branch.u[i], float).copy(), float(branch.lam[i]),
                          np.asarray(branch.state[i], float).copy(), np.asarray(branch.params[i], float).copy(),
                          i, data)
        if end == 1:
            branch.special_points.append(sp)
        else:
            branch.special_points.insert(0, sp)
        setattr(branch, st, BranchStatus.GRAZING)
        setattr(branch, msg, f"the orbit grazes {g.coordinate} = 0 at {branch.param_name}* = {g.lam_star:.10g} "
                             f"(min |{g.coordinate}| = {g.minimum:.3g} at {branch.param_name} = {g.lam_end:.10g}, "
                             f"~ |{branch.param_name}* - {branch.param_name}|^{g.exponent:.3g}); winding "
                             f"{g.winding_before} before, {g.winding_after} after")
    return branch
