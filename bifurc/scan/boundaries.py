"""Boundaries of a phase diagram: traced by two-parameter continuation where they are bifurcation curves.

For each pair of labels that meet (neighbouring computed points that
differ, :func:`bifurc.scan.grid.disagreeing_edges`), one such edge is taken
and its bifurcation located by one-parameter continuation along it
(:func:`locate_on_edge`), trying every attractor of either side:

- an equilibrium (the vesicle's TT): continued in the edge's parameter; a
  fold (LP) or Hopf point (HB) between the two points is the boundary's
  special point;
- a periodic orbit (the capsule's TT orbit, a locked Sync orbit, a PD orbit):
  continued (:func:`bifurc.periodic.continue_cycle`); a fold of cycles (LPC:
  the edge of a locking tongue), a flip (PD), a torus point (NS: TT/SW), or an
  end at a homoclinic loop (HOM) or a graze (GR) between them is.

The special point is then followed in both parameters (:func:`continue_two`,
the one call site of the two-parameter continuations:
``bifurc.continuation.curves.continue_curve`` for LP, HB, LPC, PD, NS;
:data:`TRACERS` for the others: HOM by
:func:`bifurc.periodic.homoclinic_curve.continue_homoclinic_curve`, GR by
:func:`bifurc.periodic.grazing_curve.continue_grazing_curve`; :func:`register_tracer` adds more), checkpointed after every point when
the run has a store, and the curve's points inside the box are the
boundary. Sampled edges further than 1.5 lattice cells from every traced
curve of the pair start another trace (up to ``max_traces``); what is still
unexplained — a boundary with no continuation formulation (between tori,
chaos, intermittent SW+TB), a located kind with no tracer, or
an edge with no special point on it — stays ``"type": "sampled"``: the
midpoints of the differing edges, with the reason in its ``message``.

Hopf curves keep only their Hopf part (the neutral-saddle part, real
eigenvalues of opposite sign, is no boundary), and every curve only the
points where its other eigenvalues (multipliers) are stable: past a cusp or a
Bogdanov-Takens point a fold curve separates unstable states only.
"""
from __future__ import annotations

import os

import numpy as np

from .grid import disagreeing_edges
from ..continuation.branch import not_interrupted

__all__ = ["boundaries", "continue_two", "locate_on_edge", "distance_to_polyline", "register_tracer",
           "TRACERS", "CYCLE_KINDS", "NoFormulation"]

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
        Steps along the curve (parameter units). The smallest step is
        ``ds / 20``: a boundary needs no finer steps, and a curve whose
        corrector fails there (a cycle curve near the tip of a tongue, where
        the shooting residual stalls near 1e-10) ends instead of crawling
        through hundreds of points of 1e-7.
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
                               ds=ds, ds_min=0.05 * ds, ds_max=ds_max, max_points=400, check_counts=False,
                               checkpoint=ck)
    from ..continuation import CheckpointMismatch
    try:
        return not_interrupted(_continue_two(problem, sp, second, opts, first_range, second_range))
    except CheckpointMismatch:
        # a checkpoint of another computation (e.g. written by another version): the curve starts afresh
        os.remove(ck.path)
        return not_interrupted(_continue_two(problem, sp, second, opts, first_range, second_range))


def _homoclinic_curve(problem, sp, second, *, first_range, second_range, options):
    from ..periodic.homoclinic_curve import continue_homoclinic_curve
    return continue_homoclinic_curve(problem, sp, second, second_range=second_range, options=options)


def _grazing_curve(problem, sp, second, *, first_range, second_range, options):
    # the curve's params hold the graze itself (each row carried to min |x_b| = 0), which is the boundary
    from ..periodic.cycles import PeriodicOrbit
    from ..periodic.grazing_curve import continue_grazing_curve
    n = problem.n_states
    N = (len(sp.u) - 1) // n
    if N != problem.N:  # the branch re-meshed on its way to the graze (bifurc.periodic.segments): its mesh
        X, p = np.asarray(sp.u[:-1], float).reshape(N, n), np.asarray(sp.params, float)
        orb = PeriodicOrbit(X[0].copy(), float(sp.u[-1]), dict(problem.cycle.winding_map),
                            problem.model.param_dict(p), p, X, 0.0, 0, "converged", "", f"shooting ({N})")
        problem = type(problem)(problem.cycle.with_params(p), problem.param_name, orb, None, problem.sys.tol)
    # longer steps than the other curves': the arclength is that of (orbit, parameters), and the orbit
    # of a graze changes fast (the vesicle's SW/TB curve took 400 points of ~3e-4 in eta_in with the
    # common steps)
    from dataclasses import replace
    options = replace(options, ds=GR_STEP * options.ds, ds_max=GR_STEP * options.ds_max, max_points=GR_POINTS)
    return continue_grazing_curve(problem, sp, second, first_range=first_range, second_range=second_range,
                                  options=options)


#: step factor and points of a traced GR curve (:func:`_grazing_curve`)
GR_STEP, GR_POINTS = 20.0, 80


#: Two-parameter continuations of the special points that :func:`bifurc.continuation.curves.continue_curve`
#: does not follow, by kind: ``fn(problem, sp, second, *, first_range, second_range, options) -> Branch``
#: with ``branch.param(name)`` along the curve. A kind with none (:func:`register_tracer` adds one) leaves
#: its boundary sampled, saying so.
TRACERS = {"HOM": _homoclinic_curve}


def register_tracer(kind: str, fn) -> None:
    """Let the boundaries whose located point is a ``kind`` (e.g. ``"GR"``) be traced by ``fn``.

    ``fn(problem, sp, second, *, first_range, second_range, options)``
    follows the special point ``sp`` of the one-parameter cycle problem
    ``problem`` in ``(problem.param_name, second)`` and returns a Branch
    (``branch.param(name)`` per point; ``status`` INTERRUPTED on Ctrl-C, as
    the engine's continuation gives). ``options`` is the
    :class:`~bifurc.continuation.ContinuationOptions` of every traced curve,
    its checkpoint included: pass it on to the engine and the curve resumes
    after a kill like the others.
    """
    if not (isinstance(kind, str) and kind and callable(fn)):
        raise ValueError(f"register_tracer({kind!r}, {fn!r}): expected a special point kind and a callable")
    TRACERS[kind] = fn


#: GR (a graze of the chart boundary: the vesicle's SW/TB) by the grazing curve,
#: :func:`bifurc.periodic.grazing_curve.continue_grazing_curve`
register_tracer("GR", _grazing_curve)


def _continue_two(problem, sp, second, opts, first_range, second_range):
    if sp.kind in TRACERS:
        return TRACERS[sp.kind](problem, sp, second, first_range=first_range, second_range=second_range,
                                options=opts)
    if sp.kind not in _CRITICAL:
        raise NoFormulation(f"{sp.kind} located at {problem.param_name} = {sp.lam:.10g}, but no two-parameter "
                            f"continuation of {sp.kind} points is registered (bifurc.scan.boundaries."
                            f"register_tracer({sp.kind!r}, fn))")
    from ..continuation.curves import continue_curve
    return continue_curve(problem, sp, second, first_range=first_range, second_range=second_range, options=opts)


class NoFormulation(ValueError):
    """A boundary point was located, but its kind has no two-parameter continuation (yet)."""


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


def _sides(recs, kinds):
    """``(record, attractor)`` of every attractor of the given kinds on either side (first side first)."""
    out = []
    for r in recs:
        for a in _attractors(r):
            if a["kind"] in kinds and (a["kind"] == "equilibrium" or "period" in a["evidence"]):
                out.append((r, a))
    return out


#: Special points of a one-parameter cycle branch that bound a region: LPC, PD, NS, and the ends HOM
#: (a homoclinic loop, :mod:`bifurc.periodic.homoclinic`) and GR (grazing, :mod:`bifurc.periodic.grazing`).
CYCLE_KINDS = ("LPC", "PD", "NS", "HOM", "GR")


def _nearest_inside(sps, kinds, lo, hi):
    sps = [s for s in sps if s.kind in kinds and lo - 1e-12 <= s.lam <= hi + 1e-12]
    mid = 0.5 * (lo + hi)
    return min(sps, key=lambda s: abs(s.lam - mid)) if sps else None


def locate_on_edge(model, base, pname, lo, hi, ra, rb):
    """The bifurcation between the points of records ``ra``, ``rb`` (differing in ``pname``).

    Every equilibrium, then every periodic orbit, of either side is
    continued in ``pname`` along the edge (from its own side, half an edge
    beyond the other); the first with a special point inside ``[lo, hi]``
    gives it: LP or HB of an equilibrium; LPC (a locked orbit's saddle-node:
    a tongue edge), PD, NS (the torus of a TT orbit), or an end at a
    homoclinic loop (HOM) or a graze (GR) of a cycle.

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
    for side, att in _sides((ra, rb), ("equilibrium",)):
        p = {**base, **side["params"]}
        prob = EquilibriumProblem(model, pname, p, np.asarray(att["state"], float))
        opts = ContinuationOptions(direction=0, lam_min=lo - 0.5 * span, lam_max=hi + 0.5 * span,
                                   ds=span / 20, ds_max=span / 4, max_points=200)
        br = not_interrupted(continuation(prob, options=opts))
        sp = _nearest_inside(br.special_points, ("LP", "HB"), lo, hi)
        if sp is not None:
            return prob, sp
        why.append(f"no LP or HB of the equilibrium at {side['params']} with {pname} in [{lo:.6g}, {hi:.6g}]")
    for side, att in _sides((ra, rb), ("periodic", "locked", "period-doubled")):
        from ..periodic import CycleGuess, CycleProblem, solve_cycle
        from ..periodic.continuation import CycleContinuationProblem, continue_cycle
        ev = att["evidence"]
        p = {**base, **side["params"]}
        pr = CycleProblem(model, p, ev["winding"] or None)
        orb = solve_cycle(pr, CycleGuess(np.asarray(att["state"], float), float(ev["period"])))
        if not orb.converged:
            why.append(f"the orbit at {side['params']} did not converge again ({orb.message})")
            continue
        br = not_interrupted(continue_cycle(pr, orb, pname, lam_range=(lo - 0.5 * span, hi + 0.5 * span),
                                             ds=span / 20, ds_max=span / 4, max_points=120))
        sp = _nearest_inside(br.special_points, CYCLE_KINDS, lo, hi)
        if sp is not None:
            cp = CycleContinuationProblem(pr, pname, orb)
            segments = (len(sp.u) - 1) // model.n_states
            if segments != cp.N:
                # the branch re-meshed on its way (its rows, sp's too, carry its most segments: the
                # capsule's SW orbit from eta_in = 6.1 to its graze at 6.127, two): the problem on them
                from ..periodic.segments import _problem_with
                cp = _problem_with(cp, cp.u0, cp.lam0, segments, None)
            return cp, sp
        why.append(f"no {', '.join(CYCLE_KINDS)} of the {ev.get('winding')} orbit at {side['params']} with "
                   f"{pname} in [{lo:.6g}, {hi:.6g}]")
    if not why:
        why.append("neither side is an equilibrium or a periodic orbit: no continuation formulation "
                   "(a torus, chaos, intermittency)")
    return None, "; ".join(why)


_CRITICAL = {"LP": 1, "HB": 2, "LPC": 1, "PD": 1, "NS": 2}  # critical eigenvalues (multipliers) per kind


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
    except NoFormulation as exc:
        return None, f"{exc}: sampled"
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
