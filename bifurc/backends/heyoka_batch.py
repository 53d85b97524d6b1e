"""Event crossings of several trajectories at once with heyoka's batch (SIMD) integrator.

heyoka's ``taylor_adaptive_batch`` advances ``B`` independent trajectories in
one vectorised Taylor step (Biscani & Izzo 2021); on the capsule, ``B = 4``
gives about four times the crossings per second of one trajectory. Each
trajectory is a lift like in the scalar backend; its crossings are located
on its own dense output (non-terminal ``nt_event_batch`` of the event, e.g.
a section's :meth:`~bifurc.maps.sections.Section.event`); a caller's
``accept(x, p)`` says which zeros count. A trajectory whose state becomes
non-finite or reaches a domain boundary (terminal events) is frozen there:
its crossings before the failure are kept and its failure is reported.

The compiled batch integrator is cached in memory and pickled into the
model cache directory like the backend's scalar integrators.

References
----------
F. Biscani and D. Izzo, MNRAS 504, 2614 (2021).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .heyoka_backend import EVENT_DIRECTIONS, HAVE_HEYOKA, _import_heyoka, cached_integrator
from .search import ChunkPolicy, budget_stop
from ..results import Status

__all__ = ["BatchCrossings", "batch_crossings", "parallel_batch_crossings", "batch_available"]


def batch_available() -> bool:
    """Whether heyoka (and so the batch integrator) is installed."""
    return HAVE_HEYOKA


@dataclass
class BatchCrossings:
    """Counted zeros of one event along ``B`` trajectories (plain data).

    Attributes
    ----------
    traj : numpy.ndarray of int, shape (k,)
        Trajectory of each crossing; sorted by trajectory, then time.
    t : numpy.ndarray, shape (k,)
        Crossing times.
    x : numpy.ndarray, shape (k, n_states)
        States at the crossings (lifts).
    t_end : numpy.ndarray, shape (B,)
        Time reached by each trajectory.
    x_end : numpy.ndarray, shape (B, n_states)
        Last valid state of each trajectory (NaN where none).
    failed : list of (int, str)
        Trajectories that failed, and why.
    status : str
        ``"success"``, ``"no_crossing"``, ``"max_time"``, ``"integration_error"``
        or ``"interrupted"``.
    message : str
    calls : int
        Integrator calls made.
    steps : int
        Taylor steps taken, summed over the trajectories (one Taylor
        coefficient evaluation each).
    """

    traj: np.ndarray
    t: np.ndarray
    x: np.ndarray
    t_end: np.ndarray
    x_end: np.ndarray
    failed: list = field(default_factory=list)
    status: Status = Status.SUCCESS
    message: str = ""
    calls: int = 0
    steps: int = 0

    def __post_init__(self):
        self.status = Status(self.status)  # a code or an old message string reads as the one enum


class _Recorder:
    """nt_event_batch callback: (trajectory, time, state) of every zero."""

    def __init__(self):
        self.rows = []

    def __call__(self, ta, time, d_sgn, idx):
        tv = np.array(ta.time, float)
        tv[idx] = time
        ta.update_d_output(tv)
        self.rows.append((int(idx), float(time), np.array(ta.d_output[:, idx], float)))

    def __getstate__(self):
        return {}

    def __setstate__(self, state):
        self.rows = []


def _integrator(model, event, B, tol):
    hy = _import_heyoka()
    import sympy as sp

    from .heyoka_expr import model_symbol_map, to_heyoka

    def build():
        sm = model_symbol_map(model, hy)
        xs = [sm[s] for s in model.state_symbols]
        sys_ = [(v, to_heyoka(e, sm, hy)) for v, e in zip(xs, model.equations)]
        t_events = [hy.t_event_batch(to_heyoka(d.expr, sm, hy), direction=hy.event_direction.negative)
                    for d in model.domain]
        nt = [hy.nt_event_batch(to_heyoka(event.expr, sm, hy), _Recorder(),
                                direction=EVENT_DIRECTIONS[event.direction]())]
        n, m = model.n_states, model.n_params
        return hy.taylor_adaptive_batch(sys_, np.zeros((n, B)), pars=np.zeros((m, B)) if m else None,
                                        tol=tol, t_events=t_events, nt_events=nt)
    return cached_integrator(model, "hyb", (float(tol), sp.srepr(event.expr), event.direction, int(B),
                                            "batch-v1"), build)


def batch_crossings(model, event, accept, starts, p, *, t0, n, max_time, max_gap, policy=ChunkPolicy(),
                    tol=1e-15, max_steps=10**7) -> BatchCrossings:
    """Counted crossings of ``len(starts)`` trajectories integrated together.

    Parameters
    ----------
    model : Model
    event : Event
        The zeros searched for (its ``expr`` and ``direction``).
    accept : callable
        ``accept(X (k, n_states), p) -> bool (k,)``: which zeros count.
    starts : numpy.ndarray, shape (B, n_states)
        Initial states, all at time ``t0``.
    p : numpy.ndarray
        Parameter vector (the same for every trajectory).
    t0 : float
    n : int
        Stop once this many counted crossings are found in all.
    max_time, max_gap : float
        Stop after this much time in all, or this long without a counted crossing.
    policy : ChunkPolicy
        Lengths of the integration windows.
    tol : float
        Taylor tolerance.
    max_steps : int
        Step budget of one window.

    Returns
    -------
    BatchCrossings
    """
    hy = _import_heyoka()

    starts = np.atleast_2d(np.asarray(starts, float))
    B, nst = starts.shape
    chunk = policy.first()
    ta = _integrator(model, event, B, tol)
    rec = ta.nt_events[0].callback
    rec.rows = []
    ta.set_time(np.full(B, float(t0)))
    ta.state[:] = starts.T
    if model.n_params:
        ta.pars[:] = np.tile(np.asarray(p, float)[:, None], (1, B))
    ta.reset_cooldowns()
    alive = np.ones(B, bool)
    failed = []
    found = {"traj": [], "t": [], "x": []}
    t, t_last = float(t0), float(t0)
    t_stop = t0 + max_time
    status, message, calls, steps = Status.SUCCESS, "", 0, 0
    dom = model.domain
    try:
        while len(found["t"]) < n and alive.any():
            stop = budget_stop(t, t_last, t_stop, max_gap, max_time)
            if stop:
                status, message = stop
                break
            t1 = min(t + chunk, t_stop)
            stop_at = np.full(B, np.inf)
            pending = alive.copy()
            while pending.any():
                # a terminal event of one trajectory ends the call for all (the others
                # report "success" short of the target): call again until each is done
                target = np.where(pending, t1, np.array(ta.time, float))
                ta.propagate_until(target, max_steps=max_steps)
                calls += 1
                res = ta.propagate_res
                steps += sum(int(r[3]) for r in res)
                for i in np.nonzero(pending)[0]:
                    oc = res[i][0]
                    if oc == hy.taylor_outcome.time_limit:
                        pending[i] = False
                        continue
                    if oc == hy.taylor_outcome.success and float(ta.time[i]) < t1:
                        continue
                    pending[i] = alive[i] = False
                    tt = float(ta.time[i])
                    stop_at[i] = tt
                    if oc == hy.taylor_outcome.err_nf_state:
                        why = "the state became non-finite"
                    elif int(oc) < 0 and -int(oc) - 1 < len(dom):
                        why = f"left the domain {dom[-int(oc) - 1].description}"
                    else:
                        why = f"heyoka stopped with outcome {oc}"
                    failed.append((i, f"trajectory {i}: {why} at t = {tt!r}"))
            rows, rec.rows = rec.rows, []
            new = 0
            if rows:
                idx = np.array([r[0] for r in rows])
                tt = np.array([r[1] for r in rows])
                xx = np.array([r[2][:nst] for r in rows])
                # a zero at the start of the call is not a crossing (as in the scalar backend)
                keep = accept(xx, p) & (tt < stop_at[idx]) & (tt > t)
                found["traj"].extend(idx[keep].tolist())
                found["t"].extend(tt[keep].tolist())
                found["x"].extend(xx[keep])
                new = int(keep.sum())
                if new:
                    t_last = float(np.max(tt[keep]))
            t = t1
            chunk = policy.next(chunk, len(found["t"]), n, t, t0)
    except KeyboardInterrupt:
        status, message = Status.INTERRUPTED, "interrupted by the user"
    if not alive.any() and status == Status.SUCCESS and len(found["t"]) < n:
        status, message = Status.INTEGRATION_ERROR, "; ".join(m for _, m in failed)
    traj = np.asarray(found["traj"], int)
    ts = np.asarray(found["t"], float)
    xs = np.asarray(found["x"], float).reshape(-1, nst)
    if len(ts) > n:  # keep the n earliest (all trajectories run in lockstep from t0)
        keep = np.sort(np.argsort(ts, kind="stable")[:n])
        traj, ts, xs = traj[keep], ts[keep], xs[keep]
    order = np.lexsort((ts, traj))
    x_end = np.array(ta.state[:nst].T, float)
    t_end = np.array(ta.time, float)
    for i, _ in failed:  # the frozen state of a failed trajectory is not a valid state
        if not np.all(np.isfinite(x_end[i])) or model.domain_violation(x_end[i], p):
            x_end[i] = np.nan
    return BatchCrossings(traj[order], ts[order], xs[order], t_end, x_end, failed, status, message, calls, steps)


def _job(source, key, search, p, starts, t0, n, policy, max_time, max_gap, tol, max_steps):
    """One worker process: load the model from its file and run :func:`batch_crossings`."""
    from ..model import load_model
    model = load_model(source)
    if model.key != key:
        raise RuntimeError(f"model file {source!r} changed since the run started (key {model.key} != {key})")
    event, accept = search(model)
    return batch_crossings(model, event, accept, starts, p, t0=t0, n=n, policy=policy, max_time=max_time,
                           max_gap=max_gap, tol=tol, max_steps=max_steps)


def parallel_batch_crossings(model, search, starts, p, *, workers, t0, n, max_time, max_gap,
                             policy=ChunkPolicy(), tol=1e-15, max_steps=10**7) -> BatchCrossings:
    """:func:`batch_crossings` split over ``workers`` processes (same result layout).

    ``search`` is a picklable callable, ``search(model) -> (event, accept)``,
    that each process calls on its own copy of the model (compiled event and
    acceptance functions do not travel between processes).

    The starts are split into ``workers`` contiguous groups, each integrated
    as one batch in its own process (``spawn``: each loads the model from its
    file and the compiled integrator from the disk cache, about a second);
    trajectory numbers stay those of ``starts``. Models without a source
    file run in this process.
    """
    import concurrent.futures as cf
    import multiprocessing as mp

    starts = np.atleast_2d(np.asarray(starts, float))
    B = len(starts)
    workers = max(1, min(int(workers), B))
    event, accept = search(model)
    if workers == 1 or not model.source:
        return batch_crossings(model, event, accept, starts, p, t0=t0, n=n, policy=policy, max_time=max_time,
                               max_gap=max_gap, tol=tol, max_steps=max_steps)
    # compile (or load) once here, so that the workers find the integrator in the disk cache
    groups = np.array_split(np.arange(B), workers)
    for g in {len(g) for g in groups}:
        _integrator(model, event, g, tol)
    results = [None] * workers
    status, message = Status.SUCCESS, ""
    with cf.ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context("spawn")) as pool:
        futs = {pool.submit(_job, model.source, model.key, search, np.asarray(p, float),
                            starts[g], t0, -(-n * len(g) // B), policy, max_time, max_gap, tol, max_steps): k
                for k, g in enumerate(groups)}
        try:
            for f in cf.as_completed(futs):
                results[futs[f]] = f.result()
        except KeyboardInterrupt:
            for f in futs:
                f.cancel()
            status, message = Status.INTERRUPTED, "interrupted by the user"
    n_st = starts.shape[1]
    parts = [(g, r) for g, r in zip(groups, results) if r is not None]
    traj = np.concatenate([g[r.traj] for g, r in parts]) if parts else np.zeros(0, int)
    ts = np.concatenate([r.t for _, r in parts]) if parts else np.zeros(0)
    xs = np.concatenate([r.x for _, r in parts]).reshape(-1, n_st) if parts else np.zeros((0, n_st))
    if len(ts) > n:
        keep = np.sort(np.argsort(ts, kind="stable")[:n])
        traj, ts, xs = traj[keep], ts[keep], xs[keep]
    order = np.lexsort((ts, traj))
    t_end = np.full(B, np.nan)
    x_end = np.full((B, n_st), np.nan)
    failed, calls, steps = [], 0, 0
    for g, r in parts:
        t_end[g], x_end[g] = r.t_end, r.x_end
        failed += [(int(g[i]), m) for i, m in r.failed]
        calls += r.calls
        steps += r.steps
        if status == Status.SUCCESS and r.status != Status.SUCCESS:
            status, message = r.status, r.message
    return BatchCrossings(traj[order], ts[order], xs[order], t_end, x_end, failed, status, message, calls, steps)
