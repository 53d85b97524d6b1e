"""The number of shooting segments chosen from the orbit, and adapted along a cycle branch.

Shooting solves ``Phi_k - I`` systems whose conditioning is the growth of the
segment transition matrices ``Phi_k``: single shooting of an orbit with a
multiplier ``~1e4`` (or one near a homoclinic loop, whose transition matrix
grows like ``exp(lambda_u T)``) loses the digits Newton needs and the
continuation stops at the minimum step. Cutting the period into ``N`` slices
divides the log-growth among them (multiple shooting; Stoer and Bulirsch,
*Introduction to Numerical Analysis*, sec. 7.3.5; Seydel 2010, sec. 7.3).

:class:`SegmentPolicy` says how much growth one segment may carry;
:func:`segments_for` picks ``N`` from the segment matrices of an orbit (the sum of
their log-norms, a bound on the log-growth of the period, divided by the allowed
log-growth per segment, with room to grow); :func:`continue_cycle_adaptive`
runs the continuation engine step by step and, where an accepted orbit's segments
grow past the bound (or the walk fails at the minimum step with segments to
spare), re-meshes that orbit with the new ``N`` and goes on from it, along the
secant of its last two points, as one branch. The pieces are re-meshed to the
largest ``N`` used, so every row of the branch is ``[x_0 .. x_{N-1}, T]`` with
equal time slices.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..continuation import PALC, Branch, BranchStatus, ContinuationOptions
from ..continuation.checkpoint import load_checkpoint, save_checkpoint
from ..continuation.engine import merge_branches, result, start_walk, step
from ..errors import IntegrationError, StartFailed
from .cycles import PeriodicOrbit
from .._checks import is_integer

__all__ = ["SegmentPolicy", "segments_for", "remesh", "continue_cycle_adaptive"]


@dataclass(frozen=True)
class SegmentPolicy:
    """How many shooting segments an orbit gets (validated).

    Parameters
    ----------
    max_growth : float
        Largest 2-norm of one segment's transition matrix before the orbit is re-meshed (> 1).
    target_growth : float
        Growth per segment aimed at when re-meshing (``1 < target <= max_growth``): the margin
        lets the growth increase along the branch before the next re-mesh.
    max_segments : int
    retries : int
        Re-meshes (doubling ``N``) tried where a walk fails at the minimum step.
    """

    max_growth: float = 1e3
    target_growth: float = 30.0
    max_segments: int = 64
    retries: int = 3

    def __post_init__(self):
        if not (np.isfinite(self.max_growth) and self.max_growth > 1):
            raise ValueError(f"SegmentPolicy.max_growth = {self.max_growth!r}; expected a number > 1")
        if not (np.isfinite(self.target_growth) and 1 < self.target_growth <= self.max_growth):
            raise ValueError(f"SegmentPolicy.target_growth = {self.target_growth!r}; expected a number in "
                             f"(1, max_growth = {self.max_growth}]")
        if not (is_integer(self.max_segments) and self.max_segments >= 1):
            raise ValueError(f"SegmentPolicy.max_segments = {self.max_segments!r}; expected an integer >= 1")
        if not (is_integer(self.retries) and self.retries >= 0):
            raise ValueError(f"SegmentPolicy.retries = {self.retries!r}; expected an integer >= 0")


def segment_growth(factors) -> np.ndarray:
    """2-norms of the segment transition matrices (N,)."""
    return np.array([np.linalg.norm(np.asarray(P, float), 2) for P in factors])


def segments_for(factors, policy: SegmentPolicy = SegmentPolicy()) -> int:
    """Number of equal-time segments for an orbit whose segment matrices are ``factors``.

    ``N = ceil(sum_k ln ||Phi_k|| / ln target_growth)``, between 1 and ``policy.max_segments``
    (the sum bounds the log-growth over the period; with ``N`` equal slices each carries about
    ``1/N`` of it where the growth is spread along the orbit).
    """
    g = np.log(np.maximum(segment_growth(factors), 1.0))
    n = int(np.ceil(float(np.sum(g)) / np.log(policy.target_growth)))
    return int(min(max(n, 1), policy.max_segments))


def _sample(prob, u, lam, ts):
    """Points of the orbit ``u`` at times ``ts`` (sorted, in ``[0, T)``), each integrated from the
    mesh point that starts its segment (the error grows by one segment's growth at most)."""
    X, T = prob.sys.unpack(np.asarray(u, float))
    h = T / prob.N
    p = prob._p(lam)
    out = np.empty((len(ts), prob.n_states))
    k_of = np.minimum((np.asarray(ts) // h).astype(int), prob.N - 1)
    for k in np.unique(k_of):
        sel = np.nonzero(k_of == k)[0]
        rel = np.asarray(ts)[sel] - k * h
        if np.all(rel == 0):
            out[sel] = X[k]
            continue
        tr = prob.sys.backend.trajectory(X[k], (0.0, float(rel.max())), p, t_eval=rel, **prob.sys.tol)
        if len(tr.t) < len(sel):
            raise IntegrationError("the orbit could not be re-integrated over a segment")
        out[sel] = tr.x[:len(sel)]
    return out


def remesh(problem, u, lam, segments: int, fastest: bool = True) -> np.ndarray:
    """The unknowns ``[x_0 .. x_{N'-1}, T]`` of the orbit ``u`` of ``problem`` with ``N' = segments``.

    Each new point is integrated from the old mesh point before it (so the error of an unstable
    orbit grows by one old segment's growth, not the period's). With ``fastest`` the new ``x_0``
    is where the orbit moves fastest (of 40 samples per segment): a phase section there is
    transversal, where the old ``x_0`` may sit next to a saddle (a family near a homoclinic loop).
    """
    X, T = problem.sys.unpack(np.asarray(u, float))
    t0 = 0.0
    if fastest:
        fine = np.arange(40 * max(problem.N, segments)) * T / (40 * max(problem.N, segments))
        xs = _sample(problem, u, lam, fine)
        p = problem._p(lam)
        t0 = float(fine[int(np.argmax([np.linalg.norm(problem.sys.f(x, p)) for x in xs]))])
    tj = t0 + np.arange(segments) * T / segments
    wrap = tj >= T
    tj = np.where(wrap, tj - T, tj)
    order = np.argsort(tj)
    pts = np.empty((segments, problem.n_states))
    pts[order] = _sample(problem, u, lam, tj[order])
    pts[wrap] += problem.cycle.shift  # past the period: the next lift of the angles
    return np.append(pts.reshape(-1), T)


def _polish(prob, u, lam):
    """A re-meshed row corrected by Newton at fixed ``lam`` (phase section through its ``x_0``)."""
    from ..newton import NewtonOptions, newton
    u = np.asarray(u, float)
    x0 = u[:prob.n_states]
    f0 = prob.sys.f(x0, prob._p(lam))
    nf = float(np.linalg.norm(f0))
    if not (np.isfinite(nf) and nf > 0):
        return u
    saved, prob.phase = prob.phase, (f0 / nf, x0.copy())  # the row lies on this section
    try:
        res = newton(None, None, u, NewtonOptions(tol=1e-11, step_tol=1e-9, max_iter=12),
                     fun_jac=lambda v: prob.residual_jacobian(v, lam)[:2])
    except IntegrationError:
        return u
    finally:
        prob.phase = saved
    return res.x if res.converged else u


def _problem_with(prob, u, lam, segments, phase):
    """A CycleContinuationProblem like ``prob`` at ``(u, lam)`` with ``segments`` segments."""
    v = remesh(prob, u, lam, segments)
    X = v[:-1].reshape(segments, prob.n_states)
    p = prob._p(lam)
    orb = PeriodicOrbit(X[0].copy(), float(v[-1]), dict(prob.cycle.winding_map), prob.model.param_dict(p), p, X,
                        0.0, 0, "converged", "re-meshed", f"shooting ({segments})")
    if phase is None:
        phase = _section(prob, v, lam)
    new = type(prob)(prob.cycle, prob.param_name, orb, phase, prob.sys.tol, prob.moving_phase)
    return new


def _remesh_to(prob, walk, policy, n_min):
    """The segment count the last point of ``walk`` asks for (None: keep ``prob.N``)."""
    fac = prob.factors(walk.points[-1])
    # at every point, and mostly far from both thresholds: the Frobenius norms bound the 2-norms
    # (|P|_F / sqrt(n) <= |P|_2 <= |P|_F) and settle both tests without an SVD where they can
    fro = np.array([np.sqrt(np.sum(np.square(P))) for P in fac])
    if fro.max() <= policy.max_growth and (prob.N == 1 or (fro.max() / np.sqrt(prob.n_states)) ** 4
                                             >= policy.target_growth):
        return None
    g = segment_growth(fac)
    if g.max() > policy.max_growth and prob.N < policy.max_segments:
        return max(segments_for(fac, policy), prob.N + 1)
    if prob.N > 1 and g.max() ** 4 < policy.target_growth:  # far below: fewer segments do
        k = max(segments_for(fac, policy), n_min)
        if k < prob.N // 2:
            return k
    return None


def _piece(prob, method, opts, spec, policy, n_min, ck, path):
    """One engine walk of ``prob`` from ``spec`` until it ends or asks for another segment count.

    With checkpoint options ``ck`` its state is written to ``path`` every ``ck.every`` points and
    when it stops, and read back from there where ``ck.resume`` and the file exists (a walk that
    stopped for a re-mesh is re-read as stopped: the decision is taken again on its last point).
    Returns ``(state, new segment count or None)``.
    """
    import os
    if ck is not None and ck.resume and os.path.exists(path):
        state = load_checkpoint(path, prob, method, opts, spec["u0"], spec["lam0"])
    else:
        state = start_walk(prob, method, opts, spec["u0"], spec["lam0"], corrected=spec["corrected"],
                           tangent=spec["t_start"])
    new_n, last = None, state.accepted
    walk = state.current
    if walk is not None and walk.ended and walk.status is BranchStatus.MAX_POINTS and len(walk.points) >= 2 \
            and walk.message.startswith("re-meshed"):
        new_n = _remesh_to(prob, walk, policy, n_min)  # a resumed piece that had stopped for a re-mesh
    while not state.done and new_n is None:
        step(prob, state)
        walk = state.current
        if not walk.ended and len(walk.points) >= 2:
            new_n = _remesh_to(prob, walk, policy, n_min)
            if new_n is not None:
                walk.end(BranchStatus.MAX_POINTS, f"re-meshed to {new_n} segments")
        if ck is not None and not state.interrupted and state.accepted - last >= ck.every:
            save_checkpoint(path, prob, state)
            last = state.accepted
    if ck is not None and not state.interrupted:
        save_checkpoint(path, prob, state)
    return state, new_n


def _walk_one_way(prob, method, options, direction, policy, tangent=None):
    """One direction, re-meshing as needed: list of (problem, Branch) pieces. With ``tangent`` the walk
    leaves the start (then taken as corrected) along it.

    With ``options.checkpoint`` (path ``P``) piece ``k`` of this direction is checkpointed in
    ``P.<d>k`` (``d`` is ``b`` or ``f``); a resumed run replays the finished pieces from their files
    (each re-mesh is a function of the piece's last point) and goes on from the last one.
    """
    from dataclasses import replace
    pieces = []
    start_u, start_lam, t_start, corrected = prob.u0, prob.lam0, tangent, tangent is not None
    retries = policy.retries
    n_min = prob.N  # never fewer segments than the run started with
    budget = options.max_points
    ds = options.ds
    ck = options.checkpoint
    while True:
        opts = replace(options, direction=direction, max_points=max(budget, 2), ds=ds, checkpoint=None)
        spec = {"u0": np.asarray(start_u, float).copy(), "lam0": float(start_lam), "corrected": corrected,
                "t_start": t_start}
        path = None if ck is None else f"{ck.path}.{'b' if direction < 0 else 'f'}{len(pieces)}"
        state, new_n = _piece(prob, method, opts, spec, policy, n_min, ck, path)
        walk = state.current
        if (new_n is None and walk.status is BranchStatus.MIN_STEP and retries > 0
                and prob.N < policy.max_segments and len(walk.points) >= 2):
            retries -= 1
            new_n = min(2 * prob.N, policy.max_segments)
        br = result(prob, state)
        pieces.append((prob, br))
        budget -= len(br) - (1 if len(pieces) > 1 else 0)
        if new_n is None or budget <= 1 or state.interrupted:
            return pieces
        P, Q = walk.points[-2], walk.points[-1]
        ds = float(min(max(walk.h, options.ds_min), options.ds_max))  # go on with the step reached
        try:
            nxt = _problem_with(prob, Q.u, Q.lam, new_n, None)
            u_new = _polish(nxt, nxt.u0, Q.lam)
        except IntegrationError:
            return pieces
        nxt.phase0 = nxt.phase = _section(nxt, u_new, Q.lam)
        F, Ju, Jl = nxt.residual_jacobian(u_new, Q.lam)
        t = _null(np.column_stack([Ju, Jl]))
        # orient by what no phase shift changes: the period and the parameter
        sec = np.array([Q.u[-1] - P.u[-1], Q.lam - P.lam])
        if np.array([t[-2], t[-1]]) @ sec < 0:
            t = -t
        prob, start_u, start_lam, corrected, t_start = nxt, u_new, Q.lam, True, t


def _section(prob, u, lam):
    x0 = np.asarray(u[:prob.n_states], float)
    f0 = prob.sys.f(x0, prob._p(lam))
    return f0 / np.linalg.norm(f0), x0.copy()


def _null(A):
    return np.linalg.svd(A)[2][-1]


def _join(pieces, target):
    """One Branch from consecutive one-way pieces, rows re-meshed to the segments of ``target``."""
    N = target.N
    us, lams, ss, sts, prs, evs, stbs, sps, warns = [], [], [], [], [], [], [], [], []
    s0 = 0.0
    off = 0
    last = pieces[-1][1]
    pieces = [pc for pc in pieces if len(pc[1])]  # a re-meshed start that failed adds no point
    if not pieces:  # not one point in this direction: the start itself did not converge
        raise StartFailed(f"the cycle continuation could not start: {last.message} (no point converged at "
                          f"{target.param_name} = {target.lam0:g} with {target.N} segment(s); check the "
                          "starting orbit, its period and its winding)")
    for i, (prob, br) in enumerate(pieces):
        a = 0 if i == 0 else 1  # the first point of a later piece is the last of the one before
        rows = range(a, len(br))
        for j in rows:
            us.append(br.u[j] if prob.N == N else _polish(target, remesh(prob, br.u[j], br.lam[j], N), br.lam[j]))
        lams.append(br.lam[a:])
        ss.append(br.s[a:] + s0)
        sts.append(br.state[a:])
        prs.append(br.params[a:])
        evs.append(None if br.eigenvalues is None else list(br.eigenvalues[a:]))
        stbs.append(None if br.stable is None else br.stable[a:])
        for sp in br.special_points:
            if prob.N != N:
                sp.u = _polish(target, remesh(prob, sp.u, sp.lam, N), sp.lam)
                sp.data.pop("tangent", None)
            sp.index = sp.index + off - a
            sps.append(sp)
        warns += br.warnings
        s0 += float(br.s[-1]) if len(br) else 0.0
        off += len(br) - a
    U = np.array(us)
    lam = np.concatenate(lams)
    # tangents of the joined rows: secants (the pieces' tangents live on different meshes)
    Z = np.column_stack([U, lam])
    D = np.gradient(Z, axis=0) if len(Z) > 1 else np.zeros_like(Z)
    nrm = np.linalg.norm(D, axis=1, keepdims=True)
    ev = None if any(e is None for e in evs) else np.array(sum(evs, []))
    stable = None if any(x is None for x in stbs) else np.concatenate(stbs)
    br = Branch(U, lam, np.concatenate(ss), np.concatenate(sts), np.concatenate(prs), last.param_names,
                last.param_name, ev, stable, sps, last.status, last.message, warnings=warns, kind=last.kind,
                meta={"tangent": np.where(nrm > 0, D / np.where(nrm > 0, nrm, 1), 0.0),
                      "segments": [int(p.N) for p, _ in pieces]})
    return br


def continue_cycle_adaptive(prob, method: PALC = PALC(), options: ContinuationOptions = ContinuationOptions(),
                            policy: SegmentPolicy = SegmentPolicy(), tangent=None):
    """Continue the cycles of ``prob``, choosing and adapting the number of shooting segments.

    Parameters
    ----------
    prob : CycleContinuationProblem
        Its starting orbit's segment count is where the branch starts; it is
        raised first where the orbit's own segments already grow past
        ``policy.max_growth``.
    method : PALC
    options : ContinuationOptions
        ``direction == 0`` runs both ways (the backward piece first, as the engine does). With
        ``options.checkpoint`` (path ``P``) each piece of each direction is checkpointed in its own
        file beside it (``P.b0``, ``P.b1``, ..., ``P.f0``, ...); with ``checkpoint.resume`` a run
        that was killed goes on from those files and gives the same points.
    policy : SegmentPolicy
    tangent : ndarray (n + 1,), optional
        Leave the start (a solution: a branch point) along this tangent, one way
        (``options.direction`` +1 or -1), on the start's own segments (they adapt from the
        walk's points on): the other branch at a branch point
        (:func:`~bifurc.periodic.continuation.switch_at_pd` with ``adapt``).

    Returns
    -------
    (Branch, CycleContinuationProblem)
        The branch (rows re-meshed to the largest segment count used,
        ``meta["segments"]`` the count of each piece; the ``tangent`` rows are
        secants), and a problem with that segment count, for which the branch's
        rows and special points are unknowns (for example to continue a special
        point in two parameters).
    """
    if tangent is not None:
        if options.direction not in (-1, 1):
            raise ValueError(f"options.direction = {options.direction!r}: a start along a tangent walks one way, "
                             "expected -1 or 1")
        tangent = np.asarray(tangent, float)
        if tangent.shape != (prob.n + 1,):
            raise ValueError(f"tangent has shape {tangent.shape}; expected ({prob.n + 1},) for the start's "
                             f"{prob.N} segment(s)")
    else:
        # the start's factors from its Jacobian, which the first walk's start then reuses (LastEvaluation)
        g_fac = prob.sys.factors_from_jacobian(prob.residual_jacobian(prob.u0, prob.lam0)[1])
        if segment_growth(g_fac).max() > policy.max_growth and prob.N < policy.max_segments:
            prob = _problem_with(prob, prob.u0, prob.lam0, max(segments_for(g_fac, policy), prob.N + 1), prob.phase0)
    dirs = (-1, 1) if options.direction == 0 else (options.direction,)
    runs = []
    for d in dirs:
        runs.append(_walk_one_way(prob, method, options, d, policy, tangent))
        if runs[-1][-1][1].status in (BranchStatus.CLOSED, BranchStatus.INTERRUPTED):
            break  # a loop closed by the backward walk is complete (as in the engine's two-way plan)
    N = max(p.N for r in runs for p, _ in r)
    final = next(p for r in runs for p, _ in r if p.N == N)
    joined = [_join(r, final) for r in runs]
    if len(joined) == 1:
        br = joined[0]
    else:
        back, fwd = joined
        segs = back.meta.get("segments", []) + fwd.meta.get("segments", [])
        br = merge_branches(back, fwd)
        br.meta["segments"] = segs
    return final.finish_branch(br), final
