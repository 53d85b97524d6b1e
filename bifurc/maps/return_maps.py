"""Return maps ``u_n -> u_{n+1}`` of a coordinate at section crossings.

:func:`return_map` pairs the values of a coordinate or an auxiliary output at
the counted crossings of :func:`~bifurc.maps.crossings.section_crossings`,
angles taken modulo their period; :func:`diagonal_candidates` picks the
fixed-point guesses of such a map.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..angles import modulo as wrap
from ..model import load_model
from ..model.expr import parse_expression
from .crossings import Crossings, section_crossings
from .options import ReturnMapOptions
from .sections import _names, infer_period
from ..results import Status

__all__ = ["ReturnMap", "return_map", "make_return_map", "coordinate_function", "coordinate_values",
           "diagonal_candidates", "check_lo", "wrap"]


@dataclass
class ReturnMap:
    """A return map ``u_n -> u_{n+1}`` of a coordinate at section crossings (plain data).

    Attributes
    ----------
    coord : str
        The coordinate (a state, an output or an expression).
    period : float or None
        Period the values are reduced by (None: not an angle).
    values : numpy.ndarray, shape (k,)
        ``u_n``, reduced into ``[lo, lo + period)`` when periodic.
    pairs : numpy.ndarray, shape (k - B, 2)
        ``(u_n, u_{n+1})`` of consecutive crossings of one trajectory (``B``
        trajectories).
    lifts : numpy.ndarray, shape (k,)
        ``u_n`` unreduced.
    crossings : Crossings
        For a map: its orbit (``t`` = iteration number, ``section`` None).
    status, message : str
        From the crossings.
    lo : float or None
        Lower end of the reduction interval.
    """

    coord: str
    period: float | None
    values: np.ndarray
    pairs: np.ndarray
    lifts: np.ndarray
    crossings: Crossings
    status: Status
    message: str
    lo: float | None = None

    def __post_init__(self):
        self.status = Status(self.status)  # a code or an old message string reads as the one enum


def coordinate_function(model, coord: str):
    """``(raw g(x_list, p_list) -> (1,), period or None)`` for a state, output or expression."""
    names = _names(model)
    expr = names[coord] if coord in names else parse_expression(coord, names)
    if getattr(expr, "is_number", False) or not hasattr(expr, "free_symbols"):
        raise ValueError(f"coord = {coord!r} does not depend on the state")
    return model.numeric.function([expr]), infer_period(model, expr)


def check_lo(lo):
    """``lo`` as a float: None or a finite number, else ValueError naming it."""
    if lo is None:
        return None
    try:
        v = float(lo)
    except (TypeError, ValueError):
        raise ValueError(f"lo = {lo!r}; expected a finite number (or None for -period/2)") from None
    if not np.isfinite(v):
        raise ValueError(f"lo = {lo!r}; expected a finite number (or None for -period/2)")
    return v


def coordinate_values(model, coord, X, params=None, lo=None):
    """Values of a coordinate at states ``X`` (k, n): ``(reduced (k,), lifts (k,), period, lo)``.

    ``coord`` is a state, an output or an expression; a periodic one is
    reduced into ``[lo, lo + period)`` (default ``lo = -period/2``).
    """
    model = load_model(model)
    lo = check_lo(lo)
    g, period = coordinate_function(model, coord)
    pl = model.param_vector(params).tolist()
    u = np.array([g(x, pl)[0] for x in np.atleast_2d(np.asarray(X, float)).tolist()], float)
    if period is not None and lo is None:
        lo = -period / 2
    return wrap(u, period, lo), u, period, lo


def diagonal_candidates(rmap, k=1, max_candidates=4) -> list:
    """Indices ``n`` of a return map's values where ``u_{n+k} = u_n`` is nearest (fixed-point guesses).

    ``d_n = u_{n+k} - u_n`` (reduced into ``[-P/2, P/2)`` for a periodic
    coordinate; never across two trajectories): the ``n`` where ``d``
    changes sign between neighbours in ``u_n``, and the ``n`` of the smallest
    ``|d_n|``; at most ``max_candidates``, by increasing ``|d_n|``.
    """
    u = rmap.values
    k = int(k)
    if len(u) <= k:
        return []
    d = u[k:] - u[:-k]
    if rmap.period is not None:
        d = wrap(d, rmap.period)
    traj = rmap.crossings.trajectory
    d = np.where(traj[k:] == traj[:-k], d, np.inf)  # never pair crossings of two trajectories
    if not np.isfinite(d).any():
        return []
    order = np.argsort(u[:-k])
    cand = {int(order[np.argmin(np.abs(d[order]))])}
    ds = d[order]
    for i in np.nonzero(np.sign(ds[:-1]) * np.sign(ds[1:]) < 0)[0]:
        a, b = order[i], order[i + 1]
        if np.isfinite(d[a]) and np.isfinite(d[b]):
            cand.add(int(a if abs(d[a]) <= abs(d[b]) else b))
    return sorted(cand, key=lambda i: abs(d[i]))[:max(1, int(max_candidates))]


def return_map(model, section, coord, x0=None, params=None,
               options: ReturnMapOptions = ReturnMapOptions(), lo=None, progress=None) -> ReturnMap:
    """The return map of ``coord`` at the counted crossings of ``section``.

    Parameters
    ----------
    model : Model or str
    section : Section or str
    coord : str
        A state name, an output name (e.g. the capsule's ``psi``) or an expression.
    x0, params, options
        As in :func:`section_crossings`.
    lo : float, optional
        Lower end of the reduction interval of a periodic coordinate
        (default ``-period/2``).
    progress : callable, optional
        ``progress(k)`` with the crossings each chunk added (see :func:`section_crossings`).

    Returns
    -------
    ReturnMap
    """
    model = load_model(model)
    lo = check_lo(lo)  # a bad lo or coordinate fails before the integration
    coordinate_function(model, coord)
    cr = section_crossings(model, section, x0, params, options, progress=progress)
    v, u, period, lo = coordinate_values(model, coord, cr.x.reshape(-1, model.n_states), params, lo)
    return make_return_map(coord, period, lo, v, u, cr)


def make_return_map(coord, period, lo, values, lifts, crossings) -> "ReturnMap":
    """Assemble a :class:`ReturnMap` (pairs within each trajectory)."""
    v = np.asarray(values, float)
    same = crossings.trajectory[1:] == crossings.trajectory[:-1]
    pairs = np.column_stack([v[:-1][same], v[1:][same]]) if len(v) > 1 else np.zeros((0, 2))
    return ReturnMap(coord, period, v, pairs, np.asarray(lifts, float), crossings, crossings.status,
                     crossings.message, lo)


