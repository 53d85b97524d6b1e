"""Counted crossings of a section along long trajectories: :func:`section_crossings`.

The successive counted crossings of a :class:`~bifurc.maps.sections.Section`
along one long trajectory, integrated in windows (the policy of
:class:`~bifurc.backends.search.ChunkPolicy`) with one compiled event set
(heyoka compiles the section's event once and reuses it from its caches);
or along an ensemble of trajectories integrated together by heyoka's SIMD
batch integrator (:mod:`bifurc.backends.heyoka_batch`).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..backends.heyoka_batch import parallel_batch_crossings
from ..backends.search import budget_stop
from ..errors import IntegrationError
from ..model import load_model
from .options import ReturnMapOptions
from .sections import Section, SectionFunctions, parse_section
from ..results import Status

__all__ = ["Crossings", "section_crossings", "budget_stop"]


@dataclass
class Crossings:
    """Counted crossings of a section along one trajectory or an ensemble (plain data).

    Attributes
    ----------
    t : numpy.ndarray, shape (k,)
        Crossing times (every trajectory of an ensemble starts its clock at
        the end of the transient).
    x : numpy.ndarray, shape (k, n)
        States at the crossings (lifts).
    trajectory : numpy.ndarray of int, shape (k,)
        Which trajectory of the ensemble each crossing belongs to (all 0 for
        one trajectory); sorted by trajectory, then time.
    status : str
        ``"success"`` (``n`` crossings), ``"no_crossing"``, ``"max_time"``,
        ``"integration_error"`` or ``"interrupted"``; what was found before
        the stop is kept.
    message : str
    t_end : float
        Time reached (by the first trajectory).
    x_end : numpy.ndarray, shape (n,)
        State at ``t_end`` (a valid state: the last one before any failure;
        NaN where there is none).
    section : Section
    params : dict
    n_calls : int
        Integrator calls made.
    t_ends : numpy.ndarray, shape (B,)
        Time reached by each trajectory.
    x_ends : numpy.ndarray, shape (B, n)
        Their last valid states (NaN where none).
    work : dict
        ``calls``, ``steps`` and ``evaluations`` (right-hand side or Taylor
        coefficient evaluations) of the integrations, transient included.
    """

    t: np.ndarray
    x: np.ndarray
    trajectory: np.ndarray
    status: Status
    message: str
    t_end: float
    x_end: np.ndarray
    section: Section
    params: dict
    n_calls: int = 0
    t_ends: np.ndarray | None = None
    x_ends: np.ndarray | None = None
    work: dict = field(default_factory=dict)

    def __post_init__(self):
        self.status = Status(self.status)  # a code or an old message string reads as the one enum

    @property
    def ok(self) -> bool:
        return self.status == Status.SUCCESS


def _section(model, section):
    return parse_section(section, model) if isinstance(section, str) else section


def section_crossings(model, section, x0=None, params=None,
                      options: ReturnMapOptions = ReturnMapOptions(), progress=None) -> Crossings:
    """Integrate from ``x0`` and collect ``options.n`` counted crossings of ``section``.

    Parameters
    ----------
    model : Model or str
    section : Section or str
        A :class:`Section` or a string for :func:`parse_section`.
    x0 : array_like, shape (n,), optional
        Initial state (default: the model's).
    params : dict, optional
    options : ReturnMapOptions

    progress : callable, optional
        ``progress(k)`` after each integrated chunk of a trajectory, with the
        number ``k`` of crossings it added (a progress bar; the chunks and so the
        numbers are the same with or without it).

    Returns
    -------
    Crossings
        Never raises for a failed or interrupted run: the status says why it
        stopped and the crossings found before are kept (none of them
        computed from a failed step).
    """
    model = load_model(model)
    sec = _section(model, section)
    p = model.param_vector(params)
    x = model.x0 if x0 is None else np.asarray(x0, float)
    if x.shape != (model.n_states,):
        raise ValueError(f"x0 has shape {x.shape}; expected ({model.n_states},)")
    be, opts = options.integrator.resolve(model)
    before = dict(be.work)
    fns = SectionFunctions(model, sec)
    pd = model.param_dict(p)
    B = int(options.trajectories)
    calls = 0
    t = 0.0
    starts = []
    try:
        if options.transient > 0:
            x = be.flow(x, (0.0, options.transient), p, **opts)
            t = options.transient
            calls += 1
        starts.append(x)
        for _ in range(B - 1):  # further starts along the same trajectory
            starts.append(be.flow(starts[-1], (t, t + options.spread), p, **opts))
            calls += 1
    except IntegrationError as exc:
        nan = np.full(model.n_states, np.nan)
        return Crossings(np.zeros(0), np.zeros((0, model.n_states)), np.zeros(0, int), Status.INTEGRATION_ERROR,
                         f"during the transient: {exc}", t, nan, sec, pd, calls, np.array([t]), nan[None],
                         be.work_since(before))
    except KeyboardInterrupt:
        nan = np.full(model.n_states, np.nan)
        return Crossings(np.zeros(0), np.zeros((0, model.n_states)), np.zeros(0, int), Status.INTERRUPTED,
                         "interrupted by the user during the transient", t, nan, sec, pd, calls,
                         np.array([t]), nan[None], be.work_since(before))
    if B > 1 and be.name == "heyoka":
        r = parallel_batch_crossings(model, SectionSearch(sec), np.array(starts), p, workers=options.workers,
                                     t0=t, n=int(options.n), policy=options.chunks, max_time=options.max_time,
                                     max_gap=options.max_gap, tol=opts.get("tol", 1e-15),
                                     max_steps=opts.get("max_steps", 10**7))
        # the time to the last crossing kept (the integration runs on to its chunk's end: 2 crossings
        # 'in t = 100' read as one crossing in 50 time units)
        span = (np.max(r.t) if len(r.t) else np.max(r.t_end)) - t
        msg = r.message or (f"{len(r.t)} crossings of {B} trajectories within t = {span:g} of their starts, "
                            f"after a transient of {options.transient:g}")
        if r.failed and r.status == Status.SUCCESS:
            msg += "; " + "; ".join(m for _, m in r.failed)
        work = be.work_since(before)
        work = {"calls": work["calls"] + r.calls, "steps": work["steps"] + r.steps,
                "evaluations": work["evaluations"] + r.steps}
        return Crossings(r.t, r.x, r.traj, r.status, msg, float(r.t_end[0]), r.x_end[0],
                         sec, pd, calls + r.calls, r.t_end, r.x_end, work)
    # one trajectory, or an ensemble run one after the other (scipy)
    parts, statuses = [], []
    left = int(options.n)
    for j, xs0 in enumerate(starts):
        want = -(-left // (B - j))  # ceil: share what is left among the trajectories left
        run = _scalar_run(be, opts, fns, (sec.event(),), xs0, t, p, want, options, progress)
        parts.append(run)
        left -= len(run[0])
        statuses.append(run[2:4])
        if run[2] == Status.INTERRUPTED:
            break
    ts = np.concatenate([r[0] for r in parts])
    xs = np.concatenate([r[1] for r in parts]).reshape(-1, model.n_states)
    traj = np.concatenate([np.full(len(r[0]), j, int) for j, r in enumerate(parts)])
    bad = [(st, m) for st, m in statuses if st != Status.SUCCESS]
    status, message = bad[0] if bad else (Status.SUCCESS, "")
    if not message:  # the time to the last crossing kept, not the end of the last chunk integrated
        span = (np.max(ts) if len(ts) else parts[0][4]) - t
        message = (f"{len(ts)} crossings in t = {span:g} after a transient of {options.transient:g}"
                   + (f" ({B} trajectories)" if B > 1 else ""))
    t_ends = np.array([r[4] for r in parts])
    x_ends = np.array([r[5] for r in parts])
    return Crossings(ts, xs, traj, status, message, float(t_ends[0]), x_ends[0], sec, pd,
                     calls + sum(r[6] for r in parts), t_ends, x_ends, be.work_since(before))


def _scalar_run(be, opts, fns, ev, x, t, p, want, options, progress=None):
    """One trajectory from ``(t, x)``: (ts, xs, status, message, t_end, x_end, calls)."""
    policy = options.chunks
    chunk = policy.first()
    ts, xs = [], []
    status, message, calls = Status.SUCCESS, "", 0
    try:
        t_start = t_last = t  # t_last: time of the last counted crossing (or the start)
        t_stop = t_start + options.max_time
        while len(ts) < want:
            stop = budget_stop(t, t_last, t_stop, options.max_gap, options.max_time)
            if stop:
                status, message = stop
                break
            t1 = min(t + chunk, t_stop)
            try:
                tr = be.trajectory(x, (t, t1), p, t_eval=[t, t1], events=ev, **opts)
            except IntegrationError as exc:
                # keep the crossings before the failure: integrate again up to just before it
                calls += 1
                if exc.t is not None and t < exc.t <= t1:
                    t_ok = t + (exc.t - t) * (1 - 1e-9)
                    try:
                        tr = be.trajectory(x, (t, t_ok), p, t_eval=[t, t_ok], events=ev, **opts)
                        _collect(fns, tr, p, ts, xs)
                        x, t = tr.x[-1].copy(), float(tr.t[-1])
                    except IntegrationError:
                        pass
                raise exc
            calls += 1
            k = _collect(fns, tr, p, ts, xs)
            if k:
                t_last = ts[-1]
            if progress is not None:
                progress(min(k, max(want - (len(ts) - k), 0)))
            x, t = tr.x[-1].copy(), float(tr.t[-1])
            chunk = policy.next(chunk, len(ts), want, t, t_start)
    except IntegrationError as exc:
        status, message = Status.INTEGRATION_ERROR, str(exc)
    except KeyboardInterrupt:
        status, message = Status.INTERRUPTED, "interrupted by the user"
    n = len(x)
    return (np.asarray(ts[:want], float), np.asarray(xs[:want], float).reshape(-1, n), status, message, t,
            np.asarray(x, float), calls)


def _collect(fns, tr, p, ts, xs) -> int:
    """Append the counted crossings of one trajectory's section event; return how many."""
    rec = tr.events[0]
    if not len(rec.t):
        return 0
    keep = fns.accept(rec.x, p)
    ts.extend(rec.t[keep].tolist())
    xs.extend(rec.x[keep])
    return int(np.count_nonzero(keep))


class SectionSearch:
    """``search(model) -> (event, accept)`` of a section: what a batch worker process rebuilds.

    Picklable (it holds the section, not its compiled functions), for
    :func:`~bifurc.backends.heyoka_batch.parallel_batch_crossings`.
    """

    def __init__(self, section: Section):
        self.section = section

    def __call__(self, model):
        return self.section.event(), SectionFunctions(model, self.section).accept
