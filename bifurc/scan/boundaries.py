"""Boundaries of a phase diagram: traced by two-parameter continuation where they are bifurcation curves.

For each pair of labels that meet (neighbouring computed points that
differ, :func:`bifurc.scan.grid.disagreeing_edges`), one such edge is taken
and its bifurcation located by one-parameter continuation along it:

- an equilibrium on one side (the vesicle's TT): continue it in the edge's
  parameter from that side; a fold (LP) or Hopf point (HB) between the two
  points is the boundary's special point;
- a periodic orbit on one side: continue it (:func:`bifurc.periodic.continue_cycle`);
  a fold (LPC), flip (PD) or torus (NS) point between them is.

The special point is then followed in both parameters
(:func:`continue_two`, the one call site of the two-parameter continuation:
``bifurc.continuation.curves.continue_curve`` where it exists, else
:func:`bifurc.continue_codim2` / :func:`bifurc.periodic.continue_cycle_curve`),
and the curve's points inside the box are the boundary. Sampled edges further
than 1.5 lattice cells from every traced curve of the pair start another
trace (up to ``max_traces``); what is still unexplained — a boundary with no
continuation formulation (the vesicle's SW/TB grazing of alpha = 0, the
onset of intermittency) or where no special point lay on the edge — stays
*sampled*: the midpoints of the differing edges, with the reason.

Hopf curves keep only their Hopf part (the neutral-saddle part, real
eigenvalues of opposite sign, is no boundary), and every curve only the
points where its other eigenvalues (multipliers) are stable: past a cusp or a
Bogdanov-Takens point a fold curve separates unstable states only.
"""
from __future__ import annotations

import numpy as np

from .grid import disagreeing_edges

__all__ = ["boundaries", "continue_two", "locate_on_edge", "distance_to_polyline"]

MAX_TRACES = 3


def continue_two(problem, sp, second: str, *, first_range, second_range, ds: float, ds_max: float,
                 checkpoint=None):
    """Follow the special point ``sp`` of ``problem``'s branch in (its parameter, ``second``).

    The one place the two-parameter continuation is called.

    Parameters
    ----------
    problem : EquilibriumProblem or CycleContinuationProblem
        The one-parameter problem whose branch holds ``sp``.
    sp : SpecialPoint
        LP or HB (equilibria); LPC, PD or NS (cycles).
    second : str
    first_range, second_range : (float, float)
    ds, ds_max : float
        Steps along the curve (parameter units).
    checkpoint : str or Path, optional
        A file the curve's continuation state is written to after every
        point, and resumed from when it exists: a run killed while tracing
        goes on from its last point, with the same points as a run never
        stopped (:mod:`bifurc.continuation.checkpoint`).

    Returns
    -------
    Branch

    Raises
    ------
    KeyboardInterrupt
        When the continuation was interrupted (the engine keeps the points
        so far and says so; a boundary must not be taken from half a curve).
    """
    from ..continuation import CheckpointOptions, ContinuationOptions
    ck = None if checkpoint is None else CheckpointOptions(str(checkpoint), every=1, resume=True)
    opts = ContinuationOptions(direction=0, lam_min=float(second_range[0]), lam_max=float(second_range[1]),
                               ds=ds, ds_max=ds_max, max_points=400, check_counts=False, checkpoint=ck)
    return _not_interrupted(_continue_two(problem, sp, second, opts, first_range, second_range))


def _not_interrupted(branch):
    """``branch``, unless the engine stopped it on a KeyboardInterrupt: then raise it again."""
    from ..continuation import BranchStatus
    if BranchStatus.INTERRUPTED in (getattr(branch, "status", None), getattr(branch, "status_backward", None)):
        raise KeyboardInterrupt("the continuation was interrupted")
    return branch


def _continue_two(problem, sp, second, opts, first_range, second_range):
    try:
        from ..continuation.curves import continue_curve
    except ImportError:
        continue_curve = None
    if continue_curve is not None:
        return continue_curve(problem, sp, second, first_range=first_range, second_range=second_range,
                              options=opts)
    if sp.kind in ("LP", "HB"):
        from ..continuation import continue_codim2
        return continue_codim2(problem.model, sp, problem.param_name, second, options=opts,
                               first_range=first_range)
    from ..periodic import continue_cycle_curve
    return continue_cycle_curve(problem, sp, second, first_range=first_range, second_range=second_range,
                                options=opts)


def distance_to_polyline(pts, curve) -> np.ndarray:
    """Euclidean distance of each point ``pts`` (k, 2) to the polyline ``curve`` (m, 2)."""
    pts = np.atleast_2d(np.asarray(pts, float))
    c = np.atleast_2d(np.asarray(curve, float))
    if len(c) == 0:
        return np.full(len(pts), np.inf)
    if len(c) == 1:
        return np.linalg.norm(pts - c[0], axis=1)
    a, b = c[:-1], c[1:]
    ab = b - a
    L2 = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300)
    out = np.empty(len(pts))
    for k, p in enumerate(pts):
        t = np.clip(np.einsum("ij,ij->i", p - a, ab) / L2, 0.0, 1.0)
        out[k] = np.min(np.linalg.norm(a + t[:, None] * ab - p, axis=1))
    return out


def _attractors(rec):
    return rec["evidence"].get("attractors", [])


def _equilibrium_side(recs):
    for r in recs:
        for a in _attractors(r):
            if a["kind"] == "equilibrium":
                return r, a
    return None, None


def _cycle_side(recs):
    for r in recs:
        for a in _attractors(r):
            ev = a["evidence"]
            if a["kind"] in ("periodic", "locked", "period-doubled") and "period" in ev:
                return r, a
    return None, None


def locate_on_edge(model, base, pname, lo, hi, ra, rb):
    """The bifurcation between the points of records ``ra``, ``rb`` (differing in ``pname``).

    Returns
    -------
    (problem, SpecialPoint) or (None, str)
        The one-parameter problem and its special point within ``[lo, hi]``,
        or None and why not.
    """
    from ..continuation import ContinuationOptions, continuation
    from ..continuation.equilibria import EquilibriumProblem
    span = hi - lo
    why = []
    side, att = _equilibrium_side((ra, rb))
    if side is not None:
        p = {**base, **side["params"]}
        prob = EquilibriumProblem(model, pname, p, np.asarray(att["state"], float))
        opts = ContinuationOptions(direction=0, lam_min=lo - 0.5 * span, lam_max=hi + 0.5 * span,
                                   ds=span / 20, ds_max=span / 4, max_points=200)
        br = _not_interrupted(continuation(prob, options=opts))
        sps = [s for s in br.special_points if s.kind in ("LP", "HB") and lo - 1e-12 <= s.lam <= hi + 1e-12]
        if sps:
            mid = 0.5 * (lo + hi)
            return prob, min(sps, key=lambda s: abs(s.lam - mid))
        why.append(f"no LP or HB of the equilibrium with {pname} in [{lo:.6g}, {hi:.6g}]")
    side, att = _cycle_side((ra, rb))
    if side is not None:
        from ..periodic import CycleGuess, CycleProblem, solve_cycle
        from ..periodic.continuation import CycleContinuationProblem, continue_cycle
        ev = att["evidence"]
        p = {**base, **side["params"]}
        pr = CycleProblem(model, p, ev["winding"] or None)
        orb = solve_cycle(pr, CycleGuess(np.asarray(att["state"], float), float(ev["period"])))
        if not orb.converged:
            why.append(f"the orbit at {side['params']} did not converge again ({orb.message})")
        else:
            br = _not_interrupted(continue_cycle(pr, orb, pname, lam_range=(lo - 0.5 * span, hi + 0.5 * span),
                                                 ds=span / 20, ds_max=span / 4, max_points=120))
            sps = [s for s in br.special_points if s.kind in ("LPC", "PD", "NS")
                   and lo - 1e-12 <= s.lam <= hi + 1e-12]
            if sps:
                mid = 0.5 * (lo + hi)
                return CycleContinuationProblem(pr, pname, orb), min(sps, key=lambda s: abs(s.lam - mid))
            why.append(f"no LPC, PD or NS of the {ev.get('winding')} orbit with {pname} in [{lo:.6g}, {hi:.6g}]")
    if not why:
        why.append("neither side is an equilibrium or a periodic orbit: no continuation formulation "
                   "(a torus, chaos, or a grazing/homoclinic boundary)")
    return None, "; ".join(why)


_CRITICAL = {"LP": 1, "HB": 2, "LPC": 1, "PD": 1, "NS": 2}


def _bounds_an_attractor(cur, kind):
    """Per curve point: every non-critical eigenvalue (multiplier) stable.

    Only there does the curve bound an attractor: past a cusp or a
    Bogdanov-Takens point a fold or Hopf curve goes on between unstable
    states, which no scan sees.
    """
    ev = getattr(cur, "eigenvalues", None)
    n = len(cur.params)
    if ev is None or len(ev) != n:
        return np.ones(n, bool)
    k = _CRITICAL.get(kind, 0)
    out = np.ones(n, bool)
    cycle = kind in ("LPC", "PD", "NS")
    for i, e in enumerate(ev):
        e = np.asarray(e, complex).ravel()
        if e.size == 0 or not np.all(np.isfinite(e)):
            continue
        # the critical ones are those closest to the stability boundary
        dist = np.abs(np.abs(e) - 1) if cycle else np.abs(e.real)
        rest = e[np.argsort(dist)[k:]]
        out[i] = bool(np.all(np.abs(rest) < 1) if cycle else np.all(rest.real < 0))
    return out


def _checkpoint_file(folder, pair, edge):
    """The curve checkpoint of the trace from ``edge`` of the labels ``pair`` (a name safe on any disk)."""
    import hashlib
    if folder is None:
        return None
    tag = hashlib.sha1(repr((list(pair), [list(e) for e in edge])).encode()).hexdigest()[:16]
    return folder / f"curve-{tag}.ckpt"


def _trace(model, base, pdg, edge, recs, checkpoint=None):
    lat = pdg.lattice
    ka, kb = edge
    ra, rb = recs[ka], recs[kb]
    along_x = ka[0] != kb[0]
    pname, other = (pdg.x, pdg.y) if along_x else (pdg.y, pdg.x)
    va, vb = ra["params"][pname], rb["params"][pname]
    lo, hi = min(va, vb), max(va, vb)
    prob, sp = locate_on_edge(model, base, pname, lo, hi, ra, rb)
    if prob is None:
        return None, sp
    fr = pdg.x_range if along_x else pdg.y_range
    sr = pdg.y_range if along_x else pdg.x_range
    fw, sw = fr[1] - fr[0], sr[1] - sr[0]
    try:
        cur = continue_two(prob, sp, other, first_range=(fr[0] - 0.05 * fw, fr[1] + 0.05 * fw),
                           second_range=(sr[0] - 0.05 * sw, sr[1] + 0.05 * sw), ds=0.01 * sw, ds_max=0.05 * sw,
                           checkpoint=checkpoint)
    except KeyboardInterrupt:
        raise
    except Exception as exc:  # a failed continuation leaves the boundary sampled, saying why
        return None, f"{sp.kind} at {pname} = {sp.lam:.10g} located, but its curve failed: {exc}"
    xs, ys = cur.param(pdg.x), cur.param(pdg.y)
    keep = np.ones(len(xs), bool)
    if "hopf" in getattr(cur, "meta", {}):
        keep &= np.asarray(cur.meta["hopf"], bool)
    keep &= _bounds_an_attractor(cur, sp.kind)
    inside = ((xs >= pdg.x_range[0]) & (xs <= pdg.x_range[1]) & (ys >= pdg.y_range[0]) & (ys <= pdg.y_range[1]))
    keep &= inside
    pts = np.column_stack([xs, ys])[keep]
    if len(pts) < 3:
        return None, (f"{sp.kind} located at {pname} = {sp.lam:.10g}, but its curve has {len(pts)} points in the "
                      "box (a degenerate end, e.g. a cycle shrinking to a Hopf point)")
    rec = {"type": sp.kind, "points": pts.tolist(), "located": {pdg.x: float(sp.params[list(model.param_names).index(pdg.x)]),
                                                                   pdg.y: float(sp.params[list(model.param_names).index(pdg.y)])},
           "message": (f"{sp.kind} located at {pname} = {sp.lam:.12g} between the points {ra['params']} and "
                       f"{rb['params']}, continued in ({pname}, {other}): {len(pts)} points inside the box"
                       + (f"; codimension-two points: {sorted({s.kind for s in cur.special_points if s.kind != 'EP'})}"
                          if any(s.kind != "EP" for s in cur.special_points) else ""))}
    return rec, ""


def boundaries(model, base, pdg, *, trace: bool = True, store=None, max_traces: int = MAX_TRACES) -> list:
    """The boundaries of a completed phase diagram ``pdg`` (list of JSON-ready dicts).

    Parameters
    ----------
    model : Model
    base : dict
        All parameter values (the axes' overridden per point).
    pdg : PhaseDiagram
    trace : bool
        False: every boundary sampled.
    store : Store, optional
        Checkpoints: every traced curve is appended to it as soon as it is
        done, a pair of labels marked complete when all its curves are, and
        the curve being traced checkpointed after each of its points (in the
        store's ``curves/`` folder). A resumed run reuses the complete pairs
        and the finished curves and goes on with the curve it was tracing from
        its last point: the result is that of a run never stopped.
    max_traces : int
        Curves traced per pair of labels at most.

    Raises
    ------
    KeyboardInterrupt
        Passed on from a continuation (what finished is in ``store``).
    """
    lat = pdg.lattice
    labels = pdg.labels()
    recs = {tuple(c["key"]): c for c in pdg.cells}
    pairs = {}
    for ka, kb in disagreeing_edges(lat, labels):
        pair = tuple(sorted((labels[ka], labels[kb])))
        pairs.setdefault(pair, []).append((ka, kb))
    saved, done = {}, set()
    for b in (store.boundaries() if store is not None else []):
        pair = tuple(b["between"])
        if b.get("type") == _DONE:
            done.add(pair)
        else:
            saved.setdefault(pair, []).append(b)
    folder = None
    if store is not None:
        folder = store.path / "curves"
        folder.mkdir(exist_ok=True)
    dx, dy = lat.spacing
    scale = np.array([dx, dy])
    out = []
    for pair in sorted(pairs):
        if pair in done:
            out.extend(_public(b) for b in saved.get(pair, []))
            continue
        edges = pairs[pair]
        mids = np.array([0.5 * (np.array(lat.value(a)) + np.array(lat.value(b))) for a, b in edges])
        left = list(range(len(edges)))
        # the curves this pair finished before an interruption, each with the edge it was traced from
        found = [b for b in saved.get(pair, []) if b["type"] != "sampled"]
        for rec in found:
            d = distance_to_polyline(mids[left] / scale, np.asarray(rec["points"]).reshape(-1, 2) / scale)
            left = [j for j, dj in zip(left, d) if dj > 1.5]
        why = []
        while trace and left and len(found) < max_traces:
            i = left[len(left) // 2]
            rec, reason = _trace(model, base, pdg, edges[i], recs, _checkpoint_file(folder, pair, edges[i]))
            if rec is None:
                why.append(reason)
                break
            d = distance_to_polyline(mids[left] / scale, np.asarray(rec["points"]).reshape(-1, 2) / scale)
            still = [j for j, dj in zip(left, d) if dj > 1.5]
            if i in still:  # the curve misses the edge it was located on: do not loop on it
                why.append(f"the traced {rec['type']} curve does not pass the edge it was located on")
                break
            rec = {"between": list(pair), **rec}
            found.append(rec)
            if store is not None:
                store.add_boundary(rec)
            left = still
        group = list(found)
        if left:
            samp = {"type": "sampled", "between": list(pair), "points": mids[left].tolist(),
                    "message": ("sampled (midpoints of differing neighbours): "
                                + ("; ".join(why) if why else ("tracing off" if not trace else
                                                              f"{len(found)} curves traced, these edges left")))}
            group.append(samp)
            if store is not None:
                store.add_boundary(samp)
        if store is not None:
            store.add_boundary({"type": _DONE, "between": list(pair)})
        out.extend(_public(b) for b in group)
    return out


#: The record that marks a pair of labels' boundaries complete in the store.
_DONE = "pair complete"


def _public(b):
    return {k: v for k, v in b.items() if k != "complete"}
