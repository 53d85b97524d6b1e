"""Tongue edges that are no folds: where the locked orbit grazes its chart boundary (``GR`` curves).

Past the fold edges' ends (:mod:`bifurc.rotation.edge_ends`: "singular
orbit"), a locked ``p:q`` region of the capsule is bounded by orbits through
``alpha = 0``: there the orbit's winding changes (``theta`` and ``phi`` each
jump by half a turn), so the ratio the flow shows switches without a fold
(at ``k_e = 10``, ``eta_in = 5``: the 1:0 orbit turns into the 0:1 orbit at
``gamma = 0.31480``). Such an edge is the orbit's grazing curve
(:func:`bifurc.periodic.grazing_curve.continue_grazing_curve`).

:func:`graze_edge` starts it from a :class:`GrazeSeed`: the orbit found by
integration at ``(x, y)``, continued in ``y`` (one-parameter cycle
continuation, which ends ``GRAZING`` at the located graze) the way the seed
says, and the ``GR`` point followed in ``(y, x)``. The result is a
:class:`~bifurc.rotation.tongues.FoldCurve` of kind ``"GR"`` whose points are
the grazes themselves (each curve orbit carried to ``min |alpha| = 0``).
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from .edge_curve import FoldCurve
from .edge_ends import end_doc

__all__ = ["GrazeSeed", "graze_edge", "ratio_of"]


@dataclass(frozen=True)
class GrazeSeed:
    """Where a ``GR`` edge is started (validated).

    Parameters
    ----------
    x, y : float
        The point of the plane where the locked orbit is found by integration (inside its region).
    toward : {1, -1}
        The way ``y`` is continued from there to the graze (the edge above or below the point).
    x0 : tuple of float, optional
        Initial state of the integration (default: the model's ``x0``).
    transient : float
        Integration time before the orbit is taken.
    """

    x: float
    y: float
    toward: int
    x0: tuple | None = None
    transient: float = 1000.0

    def __post_init__(self):
        if self.toward not in (1, -1):
            raise ValueError(f"GrazeSeed.toward = {self.toward!r}; expected 1 (up in y) or -1 (down)")
        for name in ("x", "y", "transient"):
            v = getattr(self, name)
            if not np.isfinite(v):
                raise ValueError(f"GrazeSeed.{name} = {v!r}; expected a finite number")
        if self.transient <= 0:
            raise ValueError(f"GrazeSeed.transient = {self.transient!r}; expected a positive time")


def ratio_of(winding, angles) -> tuple:
    """``(p, q)``: the turns of the two ``angles`` per period of an orbit of ``winding`` (a dict)."""
    a, b = angles
    return abs(int(winding.get(a, 0))), abs(int(winding.get(b, 0)))


def graze_edge(model, params, x: str, x_range, y: str, y_range, seed: GrazeSeed, *, angles=("theta", "phi"),
               max_points: int = 40, ds: float = 0.2, ds_max: float = 0.4, eps: float = 1e-3):
    """The ``GR`` edge through the graze that the seed's orbit reaches in ``y``.

    Parameters
    ----------
    model : Model
        With a chart boundary (``model.chart_boundary``, the capsule's ``alpha``).
    params : dict
        The other parameters.
    x, y : str
        The edge's continuation parameter and the one-parameter continuation's.
    x_range, y_range : (float, float)
        The plane: the curve ends at its bounds.
    seed : GrazeSeed
    angles : (str, str)
        The angles whose turns name the ratios before and after the graze.
    max_points : int
        Points of the curve (both ways together).
    ds, ds_max : float
        Arclength steps of the curve (parameter units).
    eps : float
        The curve's held minimum of ``|alpha|`` (:func:`~bifurc.periodic.grazing_curve.continue_grazing_curve`).

    Returns
    -------
    (FoldCurve, dict)
        The curve (kind ``"GR"``, points ``(x, y)`` of the graze in ``x`` order, ends classified) and the
        seed's graze: ``{"at": [x, y*], "before": (p, q), "after": (p, q), "minimum", "cpu_seconds"}``
        (the one-parameter end).

    Raises
    ------
    ValueError
        The seed's orbit does not converge, or its continuation in ``y`` ends other than at a graze.
    KeyboardInterrupt
        Ctrl-C in either continuation (whose engine ends the walk instead of raising).
    """
    from ..continuation import BranchStatus, ContinuationOptions
    from ..continuation.branch import not_interrupted
    from ..periodic import CycleGuess, CycleProblem, cycle_from_integration, solve_cycle
    from ..periodic.continuation import CycleContinuationProblem
    from ..periodic.segments import continue_cycle_adaptive
    from ..periodic.grazing_curve import continue_grazing_curve
    c0, w0 = time.process_time(), time.perf_counter()
    p = {**model.param_dict(params), x: float(seed.x), y: float(seed.y)}
    orb, _ = cycle_from_integration(CycleProblem(model, p), None if seed.x0 is None else list(seed.x0),
                                    seed.transient)
    if not orb.converged:
        raise ValueError(f"GR seed at ({x}, {y}) = ({seed.x:g}, {seed.y:g}): no periodic orbit ({orb.message})")
    pr = CycleProblem(model, p, orb.winding)  # the continuation lifts the angles by the orbit's winding
    orb = solve_cycle(pr, CycleGuess(orb.x0, orb.period))
    if not orb.converged:
        raise ValueError(f"GR seed at ({x}, {y}) = ({seed.x:g}, {seed.y:g}): the orbit of winding {orb.winding} "
                         f"did not converge again ({orb.message})")
    lam = (seed.y, y_range[1]) if seed.toward > 0 else (y_range[0], seed.y)
    # steps in arclength of (orbit, y): the period changes ~50x faster than gamma near the capsule's grazes.
    # Shooting segments adapt on the way (the orbit grows unstable towards the graze): the final problem
    # has the mesh of the branch's rows and of its GR point
    prob, opts = CycleContinuationProblem(pr, y, orb), ContinuationOptions(
        direction=seed.toward, lam_min=lam[0], lam_max=lam[1], ds=0.01, ds_max=0.05, max_points=300)
    br, prob = continue_cycle_adaptive(prob, options=opts)
    not_interrupted(br)  # Ctrl-C: stop the map (tongues() keeps what finished), not 'ended INTERRUPTED'
    gr = [s for s in br.special_points if s.kind == "GR"]
    if br.status is not BranchStatus.GRAZING or not gr:
        raise ValueError(f"GR seed at ({x}, {y}) = ({seed.x:g}, {seed.y:g}): the {orb.winding} orbit continued "
                         f"in {y} ended {br.status.name} ({br.message}), not at a graze")
    sp = gr[-1]
    found = {"at": [float(seed.x), float(sp.data["lam_star"])], "before": ratio_of(sp.data["winding_before"], angles),
             "after": ratio_of(sp.data["winding_after"], angles), "minimum": float(sp.data["minimum"]),
             "cpu_seconds": time.process_time() - c0}
    cur = not_interrupted(continue_grazing_curve(prob, sp, x, eps=eps, first_range=y_range,
                                                 second_range=x_range, max_points=max_points, ds=ds, ds_max=ds_max))
    e = _as_edge(cur, x, y, found)
    e.seconds, e.cpu_seconds = time.perf_counter() - w0, time.process_time() - c0
    return e, found


def _as_edge(cur, x, y, found):
    """The grazing curve as an edge: the graze points in ``x`` order, each end classified."""
    from ..results import Status
    xs, ys = cur.param(x), np.asarray(cur.meta["graze_first"], float)
    ok = np.isfinite(ys)
    order = np.argsort(cur.s, kind="stable")
    order = order[ok[order]]
    P = np.column_stack([xs[order], ys[order]])
    keep = np.ones(len(P), bool)
    keep[1:] = np.any(np.abs(np.diff(P, axis=0)) > 1e-12, axis=1)  # the engine repeats a point at a bound
    P = P[keep]
    name = f"{found['before'][0]}:{found['before'][1]} -> {found['after'][0]}:{found['after'][1]}"
    lost = ""
    if not ok.all():  # rows whose orbit could not be carried to the graze itself: left out of the edge
        bad = xs[~ok]
        lost = (f"; {int((~ok).sum())} of {len(ok)} rows (x in [{bad.min():.5g}, {bad.max():.5g}]) could not be "
                "carried to min |alpha| = 0 and are left out")
    ends = []
    for direction, status, msg, row in (("forward", cur.status, cur.message, P[-1] if len(P) else None),
                                        ("backward", cur.status_backward, cur.message_backward,
                                         P[0] if len(P) else None)):
        kind = {Status.BOUNDARY: "bound", Status.MAX_POINTS: "max_points"}.get(status, "corrector failed")
        if status is None:
            kind, msg = "no curve", "not continued this way"
        ends.append(end_doc("gr", direction, kind, row, f"GR curve ({name}, the orbit through alpha = 0): "
                                                          f"{msg or (status.name if status else '')}{lost}"))
    if len(P) > 1 and P[0, 0] > P[-1, 0]:
        P = P[::-1]  # x increasing, as the fold edges (the ends keep their arclength directions)
    return FoldCurve(P, ends, "continue_grazing_curve (GR)", computed=len(cur), kind="GR")
