"""Run: a return map at a Poincaré section (or of a map's iterates) and its fixed points."""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from .common import model_of, params_of, state_vector
from .._checks import is_integer

__all__ = ["ReturnMapRun", "compute_return_map", "save_return_map", "orbit_groups", "minimal_period", "map_graph"]


def orbit_groups(model, fixed_points) -> list:
    """Which fixed points of ``f^k`` lie on one orbit of ``f``: a group number per point (0, 1, ...).

    Point ``j`` joins the group of an earlier point ``i`` when it is, modulo the angles' periods, one of
    the points of ``i``'s orbit (``fixed_points[i].orbit``, its ``k`` iterates).
    """
    from ..maps.fixed_points import same_point
    groups = []
    for j, fp in enumerate(fixed_points):
        g = next((groups[i] for i in range(j) if any(same_point(model, fp.x, row)
                                                     for row in np.atleast_2d(fixed_points[i].orbit))), None)
        groups.append(max(groups, default=-1) + 1 if g is None else g)
    return groups


def minimal_period(model, fp) -> int:
    """The least ``m`` (a divisor of ``fp.period``) with ``f^m(x) = x`` along ``fp.orbit`` (its ``k`` iterates):
    a fixed point of ``f`` found as one of ``f^2`` has minimal period 1."""
    from ..maps.fixed_points import same_point
    k = int(fp.period)
    orbit = np.atleast_2d(fp.orbit)
    return next((m for m in range(1, k) if k % m == 0 and len(orbit) > m and same_point(model, orbit[m], orbit[0])),
                k)


@dataclass
class ReturnMapRun:
    """A return map and the fixed points refined from it.

    Attributes
    ----------
    model : Model
    params : dict
    section : str or None
        The section (None for maps).
    coord : str
    return_map : ReturnMap
        ``pairs (k, 2)``, ``values``, ``lifts``, ``crossings``, ``period``, ``status``, ``message``.
    fixed_points : list
        Fixed points of the Poincaré map (or the map) of the requested period.
    fixed_values : list of float
        ``coord`` at each fixed point.
    orbits : list of int
        The orbit each fixed point belongs to (:func:`orbit_groups`: the points of one periodic orbit
        share a number).
    graph : (ndarray, ndarray) or None
        A 1-D map's graph ``(u, f(u))`` over one period (or the range of the iterates), ``f(u)``
        reduced like the values (NaN where it wraps), for a cobweb; None otherwise.
    wall_s : float
    """

    model: object
    params: dict
    section: object
    coord: str
    return_map: object
    fixed_points: list = field(default_factory=list)
    fixed_values: list = field(default_factory=list)
    wall_s: float = 0.0
    orbits: list = field(default_factory=list)
    graph: tuple | None = None


def compute_return_map(model, coord: str, *, params=None, section=None, x0=None, n: int = 2000,
                       transient: float = 0.0, trajectories: int = 1, workers: int = 1, lo=None,
                       integrator=None, fixed_points: int = 3, period: int = 1, progress=None) -> ReturnMapRun:
    """The return map ``u_n -> u_{n+1}`` of ``coord``: at ``section`` for a flow, of the iterates for a map.

    Parameters
    ----------
    model : Model or str
    coord : str
        A state, output or expression.
    section : str
        Flows: the section (grammar of :mod:`bifurc.maps.sections`); maps: None.
    x0 : array (n,), optional
    n : int
        Crossings (flows) or iterates (maps), at least 2.
    transient : float
        Time (flows) or iterations (maps, an integer) discarded first.
    trajectories, workers : int
        Flows: trajectories integrated together (heyoka batch) and processes.
    lo : float, optional
        Angles are reduced into ``[lo, lo + period)``.
    integrator : mapping, optional
        :class:`~bifurc.maps.IntegratorOptions` fields (``method``, ``tol``, ``rtol``, ``atol``).
    fixed_points : int
        Newton refinements tried from the crossings nearest the diagonal (0: none).
    period : int
        The iterate of the map whose fixed points are sought.
    """
    from ..maps import (IntegratorOptions, PoincareMap, PoincareOptions, ReturnMapOptions, map_return_map,
                        map_return_map_fixed_points, return_map, return_map_fixed_points, coordinate_values)
    model = model_of(model)
    params = params_of(model, params)
    from ..maps.options import MAX_COUNT
    x0 = None if x0 is None else state_vector(model, x0, "--x0")
    if n < 2:
        raise ValueError(f"--n {n}: expected at least 2 crossings (one pair)")
    if n > MAX_COUNT:
        raise ValueError(f"--n {n}: expected at most {MAX_COUNT} {'values' if model.kind == 'map' else 'crossings'} "
                         "(maps.options.MAX_COUNT: each is kept in memory)")
    if not (is_integer(period) and period >= 1):
        raise ValueError(f"--period {period}: expected an integer >= 1")
    t0 = time.perf_counter()
    if model.kind == "map":
        if section:
            raise ValueError(f"model {model.name!r} is a map: it is its own return map; drop --section")
        given = [f for f, v in (("--trajectories", trajectories != 1), ("--workers", workers != 1),
                                ("--method/--tol/--rtol/--atol", any(v not in (None, "taylor")
                                                                     for v in dict(integrator or {}).values())))
                 if v]
        if given:
            raise ValueError(f"{', '.join(given)}: model {model.name!r} is a map, whose iterates are not "
                             "integrated; drop them")
        if transient != int(transient) or transient < 0:
            raise ValueError(f"--transient {transient}: a map's transient is a number of iterations")
        if n + transient > MAX_COUNT:
            raise ValueError(f"--n {n} with --transient {transient:g}: expected at most {MAX_COUNT} iterations "
                             "in all (maps.options.MAX_COUNT: each is kept in memory)")
        rm = map_return_map(model, coord, x0, n, params, transient=int(transient), lo=lo)
        fps = map_return_map_fixed_points(rm, model, params, period, fixed_points) if fixed_points else []
    else:
        if not section:
            raise ValueError(f"model {model.name!r} is a flow: --section is required "
                             "(e.g. --section \"theta=0,alpha>0.2\")")
        from ..maps.options import MAX_TRAJECTORIES
        from .integrate import check_integrator
        if not 1 <= trajectories <= MAX_TRAJECTORIES:  # (ReturnMapOptions' own message names its fields)
            raise ValueError(f"--trajectories {trajectories}: expected an integer from 1 to {MAX_TRAJECTORIES}")
        if not 1 <= workers <= trajectories:
            raise ValueError(f"--workers {workers}: expected at most --trajectories {trajectories} (each "
                             "process integrates a share of the trajectories)")
        check_integrator(**{"method": "taylor", **dict(integrator or {})}, allow_rk4=False)
        integ = IntegratorOptions(**dict(integrator or {}))
        opts = ReturnMapOptions(n=n, transient=transient, integrator=integ, trajectories=trajectories,
                                workers=workers)
        rm = return_map(model, section, coord, x0, params, opts, lo=lo, progress=progress)
        fps = []
        if fixed_points > 0:
            pmap = PoincareMap(model, rm.crossings.section, params, PoincareOptions(integrator=integ))
            fps = return_map_fixed_points(rm, pmap, period, fixed_points)
    us = list(coordinate_values(model, coord, [fp.x for fp in fps], params, rm.lo)[0]) if fps else []
    graph = map_graph(model, params, rm) if model.kind == "map" and model.n_states == 1 \
        and coord == model.state_names[0] else None
    return ReturnMapRun(model, params, section or None, coord, rm, fps, [float(u) for u in us],
                        time.perf_counter() - t0, orbit_groups(model, fps), graph)


def map_graph(model, params, rm, samples: int = 801):
    """``(u, f(u))`` of a 1-D map over ``[lo, lo + period)`` (angles) or the iterates' range, ``f(u)``
    reduced like the return map's values, NaN where the reduction jumps (so a line is not drawn across)."""
    from ..maps.poincare import wrap
    if rm.period:
        u = np.linspace(rm.lo, rm.lo + rm.period, samples)
    else:
        v = rm.values[np.isfinite(rm.values)]
        if not len(v):
            return None
        a, b = float(v.min()), float(v.max())
        pad = 0.05 * (b - a) + 1e-12
        u = np.linspace(a - pad, b + pad, samples)
    p = model.param_dict(params)
    fu = np.array([model.rhs([x], p)[0] if model.domain_violation([x], model.param_vector(p)) is None
                   else np.nan for x in u], float)
    if rm.period:
        fu = wrap(fu, rm.period, rm.lo)
        jump = np.abs(np.diff(fu)) > rm.period / 2
        fu[1:][jump] = np.nan
    return u, fu


def save_return_map(run: ReturnMapRun, folder) -> dict:
    """``return_map.csv`` (``n, trajectory, t_n, u_n, u_n1``), ``return_map.npz`` and ``return_map.png``
    in ``folder`` (one set, see :class:`~bifurc.run.save.OutputFolder`); returns ``{"csv", "npz", "png"}``."""
    from ..plot import plot_return_map
    from .save import OutputFolder
    rm = run.return_map
    cr = rm.crossings
    pairs, t = rm.pairs, cr.t
    traj = cr.trajectory if cr.trajectory is not None else np.zeros(len(t), int)
    with OutputFolder(folder) as out:
        csv, npz, png = (out.path(f"return_map.{s}") for s in ("csv", "npz", "png"))
        first = np.nonzero(traj[1:] == traj[:-1])[0]  # index of u_n of each pair
        c = run.coord
        table = np.column_stack([first, traj[first], t[first], pairs]) if len(pairs) else np.zeros((0, 5))
        np.savetxt(csv, table, delimiter=",", header=f"n,trajectory,t_n,{c}_n,{c}_n1", comments="",
                   fmt=["%d", "%d", "%.17g", "%.17g", "%.17g"])
        np.savez(npz, pairs=pairs, values=rm.values, lifts=rm.lifts, t=t, x=cr.x, trajectory=traj,
                 state_names=np.array(list(run.model.state_names)), section=np.array(run.section or ""),
                 coord=np.array(c))
        plot_return_map(run, png)
    return {"csv": str(csv), "npz": str(npz), "png": str(png)}
