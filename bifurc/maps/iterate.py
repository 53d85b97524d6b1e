"""Iterating maps given as models (``model.kind == "map"``).

The model's equations give the next state, ``x_{k+1} = f(x_k, p)``. Angle
states are iterated as lifts (the circle map's ``x`` is not reduced modulo 1),
so that windings ``x_k - x_0 = m P`` can be read off the orbit.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model import load_model
from ..results import Status
from .._checks import is_integer
from .options import MAX_COUNT

__all__ = ["MapOrbit", "iterate_map", "map_jacobian_product", "map_return_map"]


@dataclass
class MapOrbit:
    """An orbit of a map (plain data).

    Attributes
    ----------
    x : numpy.ndarray, shape (k + 1, n)
        ``x_0 .. x_k`` after the transient (lifts); ``x[0]`` is the state
        reached after ``transient`` iterations.
    status : str
        ``"success"``, or ``"domain"`` / ``"not_finite"`` when an iterate
        left the domain or became non-finite (the orbit stops before it),
        or ``"interrupted"``.
    message : str
    params : dict
    """

    x: np.ndarray
    status: Status
    message: str
    params: dict

    def __post_init__(self):
        self.status = Status(self.status)  # a code or an old message string reads as the one enum

    @property
    def ok(self) -> bool:
        return self.status == Status.SUCCESS


def _check_map(model):
    if model.kind != "map":
        raise ValueError(f"model {model.name!r} is a {model.kind}, not a map (kind = \"map\"); "
                         "integrate flows with bifurc.integrate")


def iterate_map(model, x0=None, n=100, params=None, transient=0) -> MapOrbit:
    """Iterate a map ``n`` times from ``x0`` after ``transient`` discarded iterations.

    Parameters
    ----------
    model : Model or str
        A map (``kind == "map"``).
    x0 : array_like, shape (n_states,), optional
        Start (default: the model's).
    n : int
        Iterations kept.
    params : dict, optional
    transient : int
        Iterations discarded first.

    Returns
    -------
    MapOrbit
        Never contains a state outside the domain or non-finite: the orbit
        ends at the last valid iterate, with a status that says why.
    """
    model = load_model(model)
    _check_map(model)
    for name, v in (("n", n), ("transient", transient)):
        if not (is_integer(v) and v >= 0):
            raise ValueError(f"{name} = {v!r}; expected an integer >= 0")
    if n + transient > MAX_COUNT:  # every iterate is kept: more would exhaust the memory
        raise ValueError(f"n + transient = {n} + {transient}: expected at most {MAX_COUNT} iterations "
                         "(maps.options.MAX_COUNT)")
    p = model.param_vector(params)
    x = model.x0 if x0 is None else np.asarray(x0, float)
    if x.shape != (model.n_states,):
        raise ValueError(f"x0 has shape {x.shape}; expected ({model.n_states},)")
    f = model.numeric.raw("f")
    pl = p.tolist()
    why = model.domain_violation(x, p)
    if why:
        raise ValueError(f"x0 = {x.tolist()} is not valid: {why}")
    out = [x]
    status, message = Status.SUCCESS, ""
    xl = x.tolist()
    try:
        for k in range(transient + n):
            y = f(xl, pl)
            why = model.domain_violation(y, p)
            if why:
                status = Status.NOT_FINITE if "finite" in why else Status.DOMAIN
                message = f"iterate {k + 1} from x = {xl}: {why}"
                break
            out.append(y)
            xl = y.tolist()
    except KeyboardInterrupt:
        status, message = Status.INTERRUPTED, "interrupted by the user"
    out = out[transient:]
    xs = np.asarray(out, float).reshape(-1, model.n_states)
    if status == Status.SUCCESS:
        message = f"{len(xs) - 1} iterations after a transient of {transient}"
    return MapOrbit(xs, status, message, model.param_dict(p))


def map_jacobian_product(model, x0, p, k=1):
    """``f^k(x0)`` and ``D(f^k)(x0) = J(x_{k-1}) ... J(x_0)``.

    Parameters
    ----------
    model : Model
    x0 : array_like, shape (n,)
    p : numpy.ndarray
        Full parameter vector.
    k : int

    Returns
    -------
    xs : numpy.ndarray, shape (k + 1, n)
        The orbit ``x_0 .. x_k``.
    D : numpy.ndarray, shape (n, n)
    """
    f, J = model.numeric.raw("f"), model.numeric.raw("J")
    pl = np.asarray(p, float).tolist()
    x = np.asarray(x0, float)
    xs = [x]
    D = np.eye(model.n_states)
    for _ in range(int(k)):
        xl = x.tolist()
        D = J(xl, pl) @ D
        x = f(xl, pl)
        xs.append(x)
    return np.asarray(xs), D


def map_return_map(model, coord, x0=None, n=100, params=None, transient=0, lo=None):
    """The return map ``u_k -> u_{k+1}`` of a coordinate along an orbit of a map.

    Parameters
    ----------
    model : Model or str
        A map.
    coord : str
        A state, an output or an expression.
    x0, params, transient
        As in :func:`iterate_map`.
    n : int
        Number of values (``n - 1`` pairs).
    lo : float, optional
        Lower end of the reduction interval of a periodic coordinate (default ``-period/2``).

    Returns
    -------
    ReturnMap
        Its ``crossings`` hold the orbit (``t`` = iteration number after the
        transient, ``section`` None).
    """
    from .crossings import Crossings
    from .return_maps import check_lo, coordinate_values, make_return_map
    model = load_model(model)
    _check_map(model)
    lo = check_lo(lo)
    if not (is_integer(n) and n >= 1):
        raise ValueError(f"n = {n!r}; expected an integer >= 1")
    orb = iterate_map(model, x0, n - 1, params, transient=transient)
    v, u, period, lo = coordinate_values(model, coord, orb.x, params, lo)
    k = len(orb.x)
    last = orb.x[-1] if k else np.full(model.n_states, np.nan)
    cr = Crossings(np.arange(k, dtype=float), orb.x, np.zeros(k, int), orb.status, orb.message,
                   float(max(k - 1, 0)), last, None, orb.params, k, np.array([max(k - 1, 0)], float), last[None])
    return make_return_map(coord, period, lo, v, u, cr)
