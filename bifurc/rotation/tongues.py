"""Arnold tongues in a parameter plane: each tongue's two edges as fold curves of its p:q orbit.

Steps (:func:`tongues`):

1. The staircase (:func:`~bifurc.rotation.staircase.staircase`) over the
   second parameter ``y`` at one value ``at`` of the first, ``x``, with
   ratios up to ``max_q``: its plateaus and their edges, located as folds.
2. The tongues in Farey / Stern-Brocot order (:func:`farey_tree`, a networkx
   graph: shallower fractions first).
3. Each edge continued in two parameters from its fold:

   - flows: the LPC curve of the ``p:q`` cycle,
     :func:`bifurc.periodic.continue_cycle_curve` (the minimally augmented
     shooting system);
   - maps: :func:`map_fold_curve`, the one adapter: it calls
     ``bifurc.continuation.curves.continue_curve`` on the
     :class:`~bifurc.maps.MapFixedPointProblem` when that module exists, and
     otherwise traces the fold curve itself: natural-parameter continuation in
     ``x`` with Newton on ``(u, y)`` for ``f^q(u) = u + w``,
     ``det(D(f^q)(u) - I) = 0`` (for a 1-D map ``(f^q)'(u) = 1``), exact
     residuals, a central-difference Jacobian, secant predictor and step
     halving.

Each edge is kept in its arclength order and ends at an identified end
(:mod:`bifurc.rotation.edge_ends`, a dict with a ``type``): a cusp of the fold
curve (the walk stops a few points past it; the stub is the edge's
``beyond``), a codimension-two point, a bound of the plane, an orbit at a
singularity of its angles (the capsule's alpha = 0, where the winding
changes), or the corrector's failure; a tongue closes where its two edges
meet (at one cusp, or where the width falls below ``close_tol`` of the
width at ``at``). Several seeds ``at`` give staircases at several ``x``;
from a later one only the edges not yet traced (tongue pieces that the
first seed's edges do not reach).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from ..model import load_model
from .edge_curve import FoldCurve
from .edge_ends import cusps, end_doc, is_singular, orbit_singularity
from .staircase import Plateau, StaircaseOptions, staircase
from .._checks import is_integer

__all__ = ["TongueOptions", "Tongue", "TongueMap", "tongues", "farey_tree", "map_fold_curve", "FoldCurve",
           "split_curve", "meet_fold_edges"]


def farey_tree(max_q: int, lo=(0, 1), hi=(1, 0), max_p: int | None = None):
    """The Stern-Brocot tree between the Farey neighbours ``lo`` and ``hi``, denominators ``<= max_q``.

    Parameters
    ----------
    max_q : int
    lo, hi : (int, int)
        Neighbouring fractions (``|p_lo q_hi - p_hi q_lo| = 1``); ``(1, 0)`` is infinity.
    max_p : int, optional
        Also bound the numerators (default: ``max_q`` when ``hi`` is infinity, else none).

    Returns
    -------
    networkx.DiGraph
        Nodes ``(p, q)`` with attributes ``depth`` (0 for the two bounds, 1 for
        their mediant ...) and ``value`` (``p/q``, ``inf`` for ``1/0``); an edge
        from each fraction to its two children.
    """
    import networkx as nx
    if max_q < 1:
        raise ValueError(f"max_q = {max_q!r}; expected an integer >= 1")
    if abs(lo[0] * hi[1] - hi[0] * lo[1]) != 1:
        raise ValueError(f"farey_tree: {lo} and {hi} are not Farey neighbours")
    if max_p is None and hi[1] == 0:
        max_p = max_q
    g = nx.DiGraph()
    for f in (lo, hi):
        g.add_node(f, depth=0, value=(f[0] / f[1]) if f[1] else math.inf)

    def grow(a, b, parent, depth):
        m = (a[0] + b[0], a[1] + b[1])
        if m[1] > max_q or (max_p is not None and m[0] > max_p):
            return
        g.add_node(m, depth=depth, value=m[0] / m[1])
        if parent is not None:
            g.add_edge(parent, m)
        grow(a, m, m, depth + 1)
        grow(m, b, m, depth + 1)

    grow(lo, hi, None, 1)
    return g


@dataclass(frozen=True)
class TongueOptions:
    """Options of :func:`tongues` (validated).

    Parameters
    ----------
    staircase : StaircaseOptions
        The staircase at ``x = at`` (its ``rotation.max_q`` is the tree's ``max_q``).
    max_points : int
        Points per direction of each edge curve.
    step : float
        First step of an edge curve in ``x`` (as a fraction of the x-range).
    close_tol : float
        A tongue closes where its width falls below this fraction of its width at ``at``.
    min_step : float
        Smallest arclength step of an edge curve, as a fraction of the x-range: a curve whose
        corrector fails there ends (and is classified, :mod:`bifurc.rotation.edge_ends`) instead of
        spending its points in ever smaller steps.
    past_cusp : int
        Points an edge curve goes on past a cusp (the stub of the cusp's other branch kept as the
        edge's ``beyond``) before its walk stops.
    gradient : {"auto", "exact", "fd"}
        The LPC curves' gradient of the defining function
        (:class:`bifurc.periodic.CycleCurveProblem`; "auto": forward differences with one
        shooting segment). Measured on the capsule's 2:1 upper edge below k_e = 1: with forward
        differences the steps stay at 1/8 of the first (the corrector fails at longer ones) and
        25 points reach k_e = 0.45; exact second-order variations: 10 points to gamma = 0.005,
        the same CPU time.
    """

    staircase: StaircaseOptions = field(default_factory=StaircaseOptions)
    max_points: int = 60
    step: float = 0.02
    close_tol: float = 1e-3
    min_step: float = 1e-4
    past_cusp: int = 3
    gradient: str = "auto"

    def __post_init__(self):
        if not isinstance(self.staircase, StaircaseOptions):
            raise ValueError(f"TongueOptions.staircase = {self.staircase!r}; expected a StaircaseOptions")
        if self.gradient not in ("auto", "exact", "fd"):
            raise ValueError(f"TongueOptions.gradient = {self.gradient!r}; expected 'auto', 'exact' or 'fd'")
        if not (is_integer(self.past_cusp) and self.past_cusp >= 1):
            raise ValueError(f"TongueOptions.past_cusp = {self.past_cusp!r}; expected an integer >= 1")
        if not (is_integer(self.max_points) and self.max_points >= 2):
            raise ValueError(f"TongueOptions.max_points = {self.max_points!r}; expected an integer >= 2")
        for name in ("step", "close_tol", "min_step"):
            v = getattr(self, name)
            if not (np.isfinite(v) and 0 < v < 1):
                raise ValueError(f"TongueOptions.{name} = {v!r}; expected a number in (0, 1)")

    @classmethod
    def from_dict(cls, d: dict) -> "TongueOptions":
        """Build from a mapping; an unknown key is an error naming the valid ones."""
        from ..run.options import options_from
        return options_from(cls, d)


@dataclass
class Tongue:
    """A tongue ``p:q``: its two edge curves (lower and upper edge in ``y`` at ``at``)."""

    p: int
    q: int
    edges: list
    ends: list
    depth: int
    plateau: Plateau | None = field(default=None, repr=False)
    at: float = float("nan")

    def to_dict(self) -> dict:
        return {"p": self.p, "q": self.q, "edges": [np.asarray(e.points).tolist() for e in self.edges],
                "ends": list(self.ends), "depth": self.depth, "at": self.at,
                "methods": [e.method for e in self.edges], "types": [e.kind for e in self.edges],
                "timing": [{"points": int(e.computed or len(e.points)), "seconds": e.seconds,
                            "cpu_seconds": e.cpu_seconds} for e in self.edges],
                "beyond": [[np.asarray(b).tolist() for b in e.beyond] for e in self.edges]}


@dataclass
class TongueMap:
    """Result of :func:`tongues` (plain data)."""

    x: str
    y: str
    x_range: tuple
    y_range: tuple
    at: float
    tongues: list
    tree: object
    staircase: object
    seconds: float = 0.0
    seeds: tuple = ()
    staircases: list = field(default_factory=list)
    #: edges that are no folds: ``{"edge": FoldCurve (kind "GR"), "seed": graze found}`` per
    #: :class:`~bifurc.rotation.graze_edges.GrazeSeed` (:func:`~bifurc.rotation.graze_edges.graze_edge`)
    grazes: list = field(default_factory=list)
    #: ``"ok"``, or ``"interrupted"`` (Ctrl-C): then ``tongues`` holds only those whose both edges were
    #: traced, and ``message`` says where the run stopped
    status: str = "ok"
    message: str = ""

    def to_dict(self) -> dict:
        """The JSON document of ``bifurc tongues --json``."""
        return {"x": self.x, "y": self.y, "x_range": list(self.x_range), "y_range": list(self.y_range),
                "at": self.at, "tongues": [t.to_dict() for t in self.tongues],
                "tree": {"nodes": [[int(p), int(q), int(d["depth"])] for (p, q), d in self.tree.nodes(data=True)],
                         "edges": [[list(a), list(b)] for a, b in self.tree.edges()]},
                "staircase": {"plateaus": [p.to_dict() for p in self.staircase.plateaus]},
                "seeds": list(self.seeds or (self.at,)),
                "staircases": [{"at": v, "plateaus": [p.to_dict() for p in st.plateaus]}
                               for v, st in zip(self.seeds, self.staircases)],
                "grazes": [{**g["edge"].to_dict(), "between": [list(g["seed"]["before"]), list(g["seed"]["after"])],
                            "seed": {k: (list(v) if isinstance(v, tuple) else v) for k, v in g["seed"].items()}}
                           for g in self.grazes],
                "status": self.status, "message": self.message, "seconds": self.seconds}


def tongues(model, params, x: str, x_range, y: str, y_range, *, at=None, angles=None, starts=None,
            options: TongueOptions = TongueOptions(), progress=None, grazes=(), graze_steps=None) -> TongueMap:
    """Tongues of ratios up to ``options.staircase.rotation.max_q`` in the plane ``(x, y)``.

    Parameters
    ----------
    model : Model or str
    params : dict, optional
    x, y : str
        The first parameter (the edge curves' continuation parameter) and the second
        (the staircase's).
    x_range, y_range : (float, float)
    at : float or sequence of float, optional
        The value(s) of ``x`` where staircases are taken (default: ``params[x]``);
        each must lie in ``x_range``. From a later one only the edges not already
        traced (whose fold lies on no curve of the same ratio) are traced: tongue
        pieces that the first seed's edges do not reach (past a cusp or an orbit
        through a singularity, where the edges of that ratio go on elsewhere).
    angles, starts
        As for :func:`~bifurc.rotation.staircase.staircase`.
    options : TongueOptions
    progress : tqdm-like, optional
    grazes : sequence of GrazeSeed, optional
        Edges that are no folds (:mod:`bifurc.rotation.graze_edges`): from each seed the locked
        orbit is continued in ``y`` to where it grazes its chart boundary (its winding switches
        there) and that graze followed in ``(x, y)``; the map's ``grazes``, each end also named by
        the fold edge it meets (:func:`meet_fold_edges`).
    graze_steps : dict, optional
        ``max_points``, ``ds``, ``ds_max`` of each ``GR`` curve (:func:`~bifurc.rotation.graze_edges.graze_edge`).

    Returns
    -------
    TongueMap
        ``status`` ``"ok"``, or ``"interrupted"`` after a KeyboardInterrupt (Ctrl-C, in a
        staircase or in an edge's continuation): then the tongues whose edges were traced
        before it (the one being traced is dropped), and the staircases so far.
    """
    t0 = time.perf_counter()
    model = load_model(model)
    for name in (x, y):
        if name not in model.param_names:
            raise ValueError(f"parameter {name!r} is not one of {list(model.param_names)}")
    if x == y:
        raise ValueError(f"x and y are both {x!r}; expected two different parameters")
    x_range, y_range = tuple(map(float, x_range)), tuple(map(float, y_range))
    pd = model.param_dict(params)
    seeds = [float(pd[x])] if at is None else [float(v) for v in np.atleast_1d(np.asarray(at, float))]
    for v in seeds:
        if not x_range[0] <= v <= x_range[1]:
            raise ValueError(f"x-range {x_range[0]:g}:{x_range[1]:g} does not contain the sample {x} = {v:g} "
                             "where the staircase is taken")
    max_q = options.staircase.rotation.max_q
    out, stairs, tree, gr = [], [], None, []
    try:
        tree = _trace_seeds(model, pd, x, x_range, y, y_range, seeds, angles, starts, options, progress,
                            out, stairs)
        if grazes:
            _trace_grazes(model, pd, x, x_range, y, y_range, grazes, angles, graze_steps, out, stairs, gr)
        status, msg = "ok", f"{len(out)} tongue{'s' * (len(out) != 1)}"
    except KeyboardInterrupt:
        # Ctrl-C (the staircase and the engine stop and report; this ends the map there): keep the tongues
        # whose edges were traced; the one in progress and the seeds and grazes after it are not done
        status, done = "interrupted", sum(st.status != "interrupted" for st in stairs)
        msg = (f"interrupted (KeyboardInterrupt) with {len(out)} tongue{'s' * (len(out) != 1)} traced and "
               f"{done} of {len(seeds)} staircase{'s' * (len(seeds) != 1)} finished: only the tongues whose "
               "edges were traced before it")
    out.sort(key=lambda t: (t.depth, t.p / t.q if t.q else math.inf, t.at))
    if not stairs:  # interrupted before the first staircase returned: an empty one stands for it
        from .staircase import Staircase
        stairs.append(Staircase(y, y_range, tuple(angles or ()), [], [], [], [], pd, "interrupted", msg, 0.0,
                                model.kind))
    if tree is None:
        tree = _tree_for(model, stairs[0], max_q)
    return TongueMap(x, y, x_range, y_range, seeds[0], out, tree, stairs[0], time.perf_counter() - t0,
                     tuple(seeds), stairs, gr, status, msg)


def _trace_seeds(model, pd, x, x_range, y, y_range, seeds, angles, starts, options, progress, out, stairs):
    """The staircase at each seed and the edges of its plateaus, appended to ``out`` and ``stairs`` as
    each is finished (so that a KeyboardInterrupt leaves the finished ones); returns the Farey tree."""
    max_q = options.staircase.rotation.max_q
    tree = None
    for v in seeds:
        pd[x] = v
        st = staircase(model, pd, y, y_range, angles=angles, starts=starts, options=options.staircase,
                       progress=progress)
        stairs.append(st)
        if st.status == "interrupted":  # the staircase caught the Ctrl-C and kept its part: stop here
            raise KeyboardInterrupt(st.message)
        tree = _tree_for(model, st, max_q) if tree is None else tree
        for pl in st.plateaus:
            node = (pl.p, pl.q)
            depth = tree.nodes[node]["depth"] if node in tree else 99
            edges = []
            for side in ("lo", "hi"):
                near = _traced_near(out, pl, side, v, x_range, y_range)
                edges.append(FoldCurve(np.zeros((0, 2)), [end_doc(side, "both", "no curve", None,
                                                                  f"its fold lies on the edge traced from {x} = "
                                                                  f"{near:g}")], "none") if near is not None
                             else _timed_edge(model, pl, side, x, x_range, y, y_range, v, options))
            if len(out) and all(e.method == "none" for e in edges) and v != seeds[0]:
                continue  # both edges known from an earlier seed
            scale = (x_range[1] - x_range[0], y_range[1] - y_range[0])
            out.append(Tongue(pl.p, pl.q, edges, _ends(edges, pl, options, scale), depth, pl, v))
    return tree


def _trace_grazes(model, pd, x, x_range, y, y_range, grazes, angles, graze_steps, out, stairs, gr):
    """The ``GR`` edge of each seed of ``grazes``, appended to ``gr``, each end named by the fold edge
    of ``out`` it meets."""
    from .graze_edges import graze_edge
    ang = tuple(angles) if angles is not None else tuple(stairs[0].angles)
    for g in grazes:
        try:
            e, found = graze_edge(model, {**pd, x: g.x}, x, x_range, y, y_range, g, angles=ang,
                                  **(graze_steps or {}))
        except ValueError as exc:
            e = FoldCurve(np.zeros((0, 2)), [end_doc("gr", "both", "no curve", None, str(exc))], "none", kind="GR")
            found = {"at": [g.x, g.y], "before": None, "after": None}
        meet_fold_edges(e, out, (x_range[1] - x_range[0], y_range[1] - y_range[0]))
        gr.append({"edge": e, "seed": found})


def meet_fold_edges(edge: FoldCurve, tongue_list, scale, tol: float = 5 * 2e-3) -> None:
    """Name, in each end of the ``GR`` edge ``edge`` that is not a bound, the nearest fold edge (and its
    nearest end) of ``tongue_list`` and their distance in the plane scaled by ``scale``; an end within
    ``tol`` of a fold edge's end gets type ``"meets fold edge"`` (in place)."""
    sc = np.asarray(scale, float)
    for d in edge.ends:
        if d["at"] is None or d["type"] == "bound":
            continue
        P = np.asarray(d["at"], float) / sc
        best = None
        for t in tongue_list:
            for side, f in zip(("lower", "upper"), t.edges):
                Q = np.asarray(f.points, float).reshape(-1, 2)
                if len(Q) == 0:
                    continue
                for end in (Q[0], Q[-1]):
                    dist = float(np.hypot(*(end / sc - P)))
                    if best is None or dist < best[0]:
                        best = (dist, f"{t.p}:{t.q} {side}", end)
        if best is None:
            continue
        dist, name, end = best
        d["message"] += (f"; nearest fold-edge end: the {name} edge's at ({end[0]:.5g}, {end[1]:.5g}), "
                         f"{dist:.2e} away (scaled)")
        if dist <= tol:
            d["type"] = "meets fold edge"


#: two ends closer than this (as a fraction of the plane's size) are one point
MEET = 2e-3


def _traced_near(tongues_so_far, pl, side, v, x_range, y_range, tol: float = MEET):
    """The seed of an edge of ratio ``pl.p:pl.q`` already traced through this plateau's fold
    (within ``tol`` of the plane's size), or None."""
    value = pl.lo if side == "lo" else pl.hi
    if (pl.lo_end if side == "lo" else pl.hi_end) != "fold":
        return None
    sc = np.array([x_range[1] - x_range[0], y_range[1] - y_range[0]])
    P = np.array([v, value]) / sc
    for t in tongues_so_far:
        if (t.p, t.q) != (pl.p, pl.q):
            continue
        for e in t.edges:
            Q = np.asarray(e.points, float).reshape(-1, 2) / sc
            if len(Q) < 2:
                continue
            A, B = Q[:-1], Q[1:]
            d = B - A
            w = np.clip(np.einsum("ij,ij->i", P - A, d) / np.maximum(np.einsum("ij,ij->i", d, d), 1e-300), 0, 1)
            if np.min(np.linalg.norm(A + w[:, None] * d - P, axis=1)) < tol:
                return t.at
    return None


def _tree_for(model, st, max_q):
    import networkx as nx
    if model.kind == "flow" and len(st.angles) == 2:
        return farey_tree(max_q)
    vals = [p.p / p.q for p in st.plateaus if p.q] + [s.main.estimate for s in st.samples
                                                    if np.isfinite(s.main.estimate)]
    lo, hi = (math.floor(min(vals)), math.ceil(max(vals))) if vals else (0, 1)
    g = nx.DiGraph()
    for n in range(lo, max(hi, lo + 1)):
        g = nx.compose(g, farey_tree(max_q, (n, 1), (n + 1, 1), max_p=None))
    return g


def _timed_edge(*args) -> FoldCurve:
    c0, w0 = time.process_time(), time.perf_counter()
    e = _edge(*args)
    e.seconds, e.cpu_seconds = time.perf_counter() - w0, time.process_time() - c0
    return e


def _edge(model, pl: Plateau, side, x, x_range, y, y_range, at, options) -> FoldCurve:
    pt, sp = (pl.lo_point, pl.lo_sp) if side == "lo" else (pl.hi_point, pl.hi_sp)
    if pt is None or sp is None:
        end = pl.lo_end if side == "lo" else pl.hi_end
        return FoldCurve(np.zeros((0, 2)), [end_doc(side, "both", "bound" if end == "bound" else "no curve", None,
                                                    f"no fold at {x} = {at:g}: the plateau edge is '{end}'")],
                         "none")
    if model.kind == "map":
        return map_fold_curve(model, pl.locked, sp, side, x, x_range, y, y_range, options)
    return _cycle_fold_curve(model, pl.locked, sp, side, x, x_range, y, y_range, options)


def _cycle_fold_curve(model, res, sp, side, x, x_range, y, y_range, options) -> FoldCurve:
    width = x_range[1] - x_range[0]
    steps = {"max_points": options.max_points, "ds": options.step * width,
             "ds_max": max(0.1 * width, options.step * width), "ds_min": options.min_step * width}
    if res.orbit is None or not hasattr(res.orbit, "mesh"):
        # a one-angle flow locks at an equilibrium: the edge is the LP curve of the equilibria
        from ..continuation.codim2 import continue_codim2
        from ..continuation.curves import default_options
        br = continue_codim2(model, sp, y, x, options=default_options(x_range, steps), first_range=y_range)
        return split_curve(model, br, side, x, y, "continue_codim2 (LP of the equilibrium)")
    base = _base_at(model, res, sp, y)
    cur = _walk_to_cusps(base, sp, x, y_range, x_range, steps, options.past_cusp, options.gradient)
    return split_curve(model, cur, side, x, y, "continue_cycle_curve (LPC)", singular=True)


def _walk_to_cusps(base, sp, x, y_range, x_range, steps, past: int, gradient: str = "auto"):
    """The LPC curve of ``sp`` both ways (as :func:`bifurc.periodic.continue_cycle_curve`), each walk
    stopped ``past`` points after it passes a cusp: beyond a cusp the curve is no longer the tongue's
    edge (:mod:`bifurc.rotation.edge_ends`), and those points would cost integrations for nothing."""
    from ..continuation.curves import default_options
    from ..continuation.engine import PALC, result, start, step
    from ..periodic.cycle_curves import CycleCurveProblem
    from ..results import Status
    prob = CycleCurveProblem(base, sp, x, sp.kind, first_range=y_range, gradient=gradient)
    state = start(prob, PALC(), default_options(x_range, steps))
    while not state.done:
        step(prob, state)
        w = state.current
        if w.ended or len(w.points) < past + 3:
            continue
        xy = np.array([[pt.lam, pt.u[-1]] for pt in w.points])  # (x = lam, y = the first parameter)
        found = cusps(np.arange(len(xy), dtype=float), xy)
        if found and len(xy) - 1 - found[0][0] >= past:
            w.end(Status.USER_STOP, f"stopped {past} points past a cusp of the fold curve")
    br = result(prob, state)
    br.kind = prob.kind
    return br


def split_curve(model, br, side, x, y, method, singular=False) -> FoldCurve:
    """The edge of a tongue from a traced fold curve ``br``: cut at its first cusp or codimension-two
    point on each side of the start, each end classified (:mod:`bifurc.rotation.edge_ends`).

    Parameters
    ----------
    model : Model
    br : Branch
        A two-way fold curve (``s`` its arclength, 0 at the start).
    side : {"lo", "hi"}
        Which edge of the tongue (in ``y`` at the start).
    x, y : str
    method : str
    singular : bool
        Check the orbit at an end where the corrector stalled for a singularity of its angles
        (cycles).

    Returns
    -------
    FoldCurve
        Points in arclength order, oriented so that ``x`` increases from the first to the last;
        ``beyond``: the pieces of the traced curve past the cuts (the other branch of a cusp).
    """
    from ..continuation.branch import not_interrupted
    not_interrupted(br)  # Ctrl-C in the curve's walk: no edge from half a curve (tongues() stops there)
    order = np.argsort(br.s, kind="stable")
    s = np.asarray(br.s, float)[order]
    xy = np.column_stack([br.param(x)[order], br.param(y)[order]])
    i0 = int(np.argmin(np.abs(s)))
    names = list(br.param_names)
    ix, iy = names.index(x), names.index(y)
    cuts = [(i, P, "cusp", f"cusp of the fold curve at ({x}, {y}) = ({P[0]:.6g}, {P[1]:.6g}): its "
                           f"direction in the plane reverses there; past it the {'LPC' if singular else 'LP'} curve is the "
                           "other branch (the edge of a wedge where three orbits of the ratio coexist), "
                           "and the locked orbit meets no fold")
            for i, P in cusps(s, xy)]
    for c in br.special_points:
        if c.kind in ("EP",):
            continue
        P = np.array([c.params[ix], c.params[iy]], float)
        j = int(np.argmin(np.hypot(*(xy - P).T)))
        cuts.append((j if s[j] <= 0 else max(j - 1, 0), P, "codimension-two point",
                     f"codimension-two point {c.kind} at ({x}, {y}) = ({P[0]:.6g}, {P[1]:.6g})"))
    fwd = sorted([c for c in cuts if c[0] >= i0], key=lambda c: c[0])
    bwd = sorted([c for c in cuts if c[0] < i0], key=lambda c: -c[0])
    ends, lo_i, hi_i = [], 0, len(s) - 1
    head, tail = [], []
    if fwd:
        k, P, kind, msg = fwd[0]
        hi_i = k
        tail = [P]
        ends.append(end_doc(side, "forward", kind, P, msg))
    else:
        ends.append(_engine_end(model, br, side, "forward", br.status, br.message, order[-1], x, y, singular))
    if bwd:
        k, P, kind, msg = bwd[0]
        lo_i = k + 1
        head = [P]
        ends.append(end_doc(side, "backward", kind, P, msg))
    else:
        ends.append(_engine_end(model, br, side, "backward", br.status_backward, br.message_backward, order[0],
                                x, y, singular))
    pts = np.array(head + list(xy[lo_i:hi_i + 1]) + tail, float).reshape(-1, 2)
    beyond = [b for b in (xy[:lo_i + 1] if head else xy[:0], xy[hi_i:] if tail else xy[:0]) if len(b) > 1]
    if len(pts) > 1 and pts[0, 0] > pts[-1, 0]:
        pts = pts[::-1]
    return FoldCurve(pts, ends, method, beyond, computed=len(s), kind="LPC" if singular else "LP")


def _engine_end(model, br, side, direction, status, message, idx, x, y, singular):
    """Classify an end the continuation itself reported (bound, stall, budget)."""
    from ..results import Status
    at = (float(br.param(x)[idx]), float(br.param(y)[idx]))
    message = message or (br.message if direction == "forward" else "")
    if status is None:
        return end_doc(side, direction, "no curve", at, "not continued this way")
    if status in (Status.BOUNDARY,):
        return end_doc(side, direction, "bound", at, message)
    if status == Status.CLOSED:
        return end_doc(side, direction, "bound", at, f"the curve closed on itself ({message})")
    if singular and status in (Status.MIN_STEP, Status.MAX_POINTS):
        sing = orbit_singularity(model, br.u[idx], br.params[idx])
        if is_singular(sing):
            ratio = max(sing["rate_ratio"].values(), default=0.0)
            near = ", ".join(f"min |{k}| = {v:.2e} (max {sing['max_abs'][k]:.3g})" for k, v in sing["min_abs"].items())
            return end_doc(side, direction, "singular orbit", at,
                           f"{message}; the orbit nears a singularity of its angle coordinates ({near}; an "
                           f"angle's rate peaks at {ratio:.3g} times its mean): there its winding type "
                           "changes (the capsule: an orbit through alpha = 0 has theta and phi jump by half a "
                           "turn), and the fold goes on as one of an orbit of another winding")
    kind = "max_points" if status == Status.MAX_POINTS else "corrector failed"
    return end_doc(side, direction, kind, at, message)


def _base_at(model, res, sp, y):
    """The one-parameter cycle problem (in ``y``) at the fold ``sp``, with the fold's own shooting mesh.

    The staircase's continuation re-meshes the orbit as it grows unstable
    (:mod:`bifurc.periodic.segments`), so the fold may have more segments than
    the locked orbit it started from.
    """
    from ..periodic import CycleContinuationProblem, CycleProblem
    from ..periodic.cycles import PeriodicOrbit
    n = model.n_states
    N = (len(sp.u) - 1) // n
    X = np.asarray(sp.u[:-1], float).reshape(N, n)
    pr = CycleProblem(model, np.asarray(sp.params, float), res.winding)
    orb = PeriodicOrbit(X[0], float(sp.u[-1]), dict(pr.winding_map), model.param_dict(sp.params),
                        np.asarray(sp.params, float), X, 0.0, 0, "converged", "", f"shooting ({N})")
    return CycleContinuationProblem(pr, y, orb)


def map_fold_curve(model, res, sp, side, x, x_range, y, y_range, options: TongueOptions) -> FoldCurve:
    """The fold curve (an edge of the tongue of ``res``'s period-q point) through ``sp``, in ``(x, y)``.

    The one adapter for maps: ``bifurc.continuation.curves.continue_curve`` when
    that module exists, else :func:`_trace_map_fold` (see the module docstring).
    """
    try:
        from ..continuation import curves  # noqa: F401  (added by the two-parameter formulation)
    except ImportError:
        curves = None
    fp = res.orbit
    if curves is not None and hasattr(curves, "continue_curve"):
        from ..maps import MapFixedPointProblem
        prob = MapFixedPointProblem(model, y, res.params, fp.x, period=int(fp.period), winding=fp.winding)
        br = curves.continue_curve(prob, sp, x, kind="LP", first_range=y_range, second_range=x_range)
        return split_curve(model, br, side, x, y, "continuation.curves.continue_curve")
    return _trace_map_fold(model, fp, sp, side, x, x_range, y, y_range, options)


def _fold_residual(model, p_of, q, w, n):
    """``G(u, y; x) = [f^q(u) - u - w, det(D f^q(u) - I)]`` (exact), shape (n + 1,)."""
    from ..maps.iterate import map_jacobian_product

    def G(z, xv):
        u, yv = z[:n], z[n]
        p = p_of(xv, yv)
        xs, D = map_jacobian_product(model, u, p, q)
        A = D - np.eye(n)
        return np.concatenate([xs[-1] - u - w, [np.linalg.det(A)]])
    return G


def _newton_fd(G, z0, xv, tol=1e-13, max_iter=12):
    """Newton with a central-difference Jacobian; returns (z, converged)."""
    z = np.array(z0, float)
    m = len(z)
    for _ in range(max_iter):
        F = G(z, xv)
        if not np.all(np.isfinite(F)):
            return z, False
        if np.max(np.abs(F)) < tol:
            return z, True
        J = np.empty((m, m))
        for j in range(m):
            h = 1e-7 * (1 + abs(z[j]))
            e = np.zeros(m)
            e[j] = h
            J[:, j] = (G(z + e, xv) - G(z - e, xv)) / (2 * h)
        try:
            dz = np.linalg.solve(J, -F)
        except np.linalg.LinAlgError:
            return z, False
        z = z + dz
        if np.max(np.abs(dz)) < 1e-15 * (1 + np.max(np.abs(z))):
            return z, bool(np.max(np.abs(G(z, xv))) < 1e3 * tol)
    return z, bool(np.max(np.abs(G(z, xv))) < 1e3 * tol)


def _trace_map_fold(model, fp, sp, side, x, x_range, y, y_range, options) -> FoldCurve:
    """Natural-parameter continuation of the fold in ``x``, Newton on ``(u, y)`` at each ``x``."""
    n = model.n_states
    q = int(fp.period)
    per = np.where(model.angle_mask, model.periods, 0.0)
    w = np.asarray(fp.winding, float) * per
    base = np.array(sp.params, float)
    ix, iy = model.param_index(x), model.param_index(y)

    def p_of(xv, yv):
        p = base.copy()
        p[ix], p[iy] = xv, yv
        return p

    G = _fold_residual(model, p_of, q, w, n)
    x0 = float(base[ix])
    z0 = np.concatenate([np.atleast_1d(np.asarray(sp.state, float)), [float(sp.lam)]])
    z0, ok = _newton_fd(G, z0, x0)
    width = x_range[1] - x_range[0]
    pts = {x0: z0[n]}
    ends = []
    for d in (1, -1):
        xs_, zs = [x0], [z0]
        h = options.step * width
        h_min = 1e-8 * width
        end = None
        kind = "max_points"
        for _ in range(options.max_points):
            xn = xs_[-1] + d * h
            if (d > 0 and xn > x_range[1]) or (d < 0 and xn < x_range[0]):
                xn = x_range[1] if d > 0 else x_range[0]
            if len(zs) > 1:  # secant predictor in x
                zp = zs[-1] + (zs[-1] - zs[-2]) * (xn - xs_[-1]) / (xs_[-1] - xs_[-2])
            else:
                zp = zs[-1]
            z, ok = _newton_fd(G, zp, xn)
            if ok and y_range[0] <= z[n] <= y_range[1] and np.max(np.abs(z[:n] - zs[-1][:n])) < 0.25:
                xs_.append(xn)
                zs.append(z)
                pts[xn] = z[n]
                if xn in x_range:
                    end, kind = f"bound {x} = {xn:g}", "bound"
                    break
                h = min(1.5 * h, 0.1 * width)
                continue
            if ok and not y_range[0] <= z[n] <= y_range[1]:
                end, kind = f"bound of {y} near {x} = {xn:.6g}", "bound"
                break
            h *= 0.5
            if h < h_min:
                kind = "corrector failed"
                end = (f"corrector lost the fold near {x} = {xs_[-1]:.8g} (a codimension-two point, the tongue "
                       "closing, or a degenerate fold condition)")
                break
        ends.append(end_doc(side, "forward" if d > 0 else "backward", kind, (xs_[-1], zs[-1][n]),
                            end or f"{options.max_points} points (max_points)"))
    xs = np.array(sorted(pts))
    return FoldCurve(np.column_stack([xs, [pts[v] for v in xs]]), ends,
                     "own natural-parameter fold continuation (f^q(u) = u + w, det(Df^q - I) = 0)", kind="LP")


def _ends(edges, pl: Plateau, options: TongueOptions, scale=(1.0, 1.0)) -> list:
    """Both edges' ends (:func:`bifurc.rotation.edge_ends.end_doc`), and where the tongue closes.

    The tongue closes (an entry of type ``"tongue closes"``) where its two edges meet: both end
    at one cusp (within ``MEET`` of the plane's size ``scale``, the cusps being located to about
    the square of the step: the tongue's two folds join there), or the width between them falls below
    ``close_tol`` of its width where the staircase was taken. A codimension-two point that an
    edge's test functions report at that meeting point is the tongue's tip (type ``"tongue tip"``),
    not a cusp: the fold is degenerate there (a map that is a rotation has every point a fold).
    """
    out = [dict(e) for ed in edges for e in ed.ends]
    a, b = (np.asarray(e.points) for e in edges)
    w0 = abs(pl.hi - pl.lo)
    meet = None
    cl = [e for e in out if e["type"] == "cusp"]
    for e in [e for e in cl if e["edge"] == "lo"]:
        for f in [f for f in cl if f["edge"] == "hi"]:
            d = math.hypot((e["at"][0] - f["at"][0]) / scale[0], (e["at"][1] - f["at"][1]) / scale[1])
            if d <= MEET:
                meet = (e["at"], f"closes at a cusp where its two edges meet, ({e['at'][0]:.6g}, {e['at'][1]:.6g})")
    if meet is None and len(a) >= 2 and len(b) >= 2:
        lo_x, hi_x = max(a[:, 0].min(), b[:, 0].min()), min(a[:, 0].max(), b[:, 0].max())
        if hi_x > lo_x and np.all(np.diff(a[:, 0]) > 0) and np.all(np.diff(b[:, 0]) > 0):
            xs = np.linspace(lo_x, hi_x, 400)
            wid = np.interp(xs, b[:, 0], b[:, 1]) - np.interp(xs, a[:, 0], a[:, 1])
            j = int(np.argmin(np.abs(wid)))
            if abs(wid[j]) <= options.close_tol * w0:
                y = float(np.interp(xs[j], a[:, 0], a[:, 1]))
                meet = ((float(xs[j]), y), f"closes: width {wid[j]:.2e} at {xs[j]:.6g} "
                                           f"(from {w0:.3e} where the staircase was taken)")
    if meet is not None:
        at, msg = meet
        for e in out:
            if e["type"] == "codimension-two point" and e["at"] is not None and math.hypot(
                    e["at"][0] - at[0], e["at"][1] - at[1]) <= max(10 * options.close_tol * w0, 1e-6):
                e["type"] = "tongue tip"
                e["message"] += (": the tongue's tip, where its two edges meet and the fold is degenerate "
                                 "(its test vanishes there identically), not a cusp")
        out.append(end_doc("both", "both", "tongue closes", at, msg))
    return out
