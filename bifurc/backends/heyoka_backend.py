"""Default backend: heyoka's Taylor integrator, compiled by LLVM.

The model's sympy expressions are translated into heyoka expressions
(:mod:`bifurc.backends.heyoka_expr`) with parameters as runtime ``par[i]``,
so one compiled integrator serves every parameter value. Compiled
integrators are pickled into the cache directory (heyoka serialises the
generated machine code), keyed by the model, the tolerance, the events and
the heyoka version: a second process loads them in milliseconds instead of
compiling for seconds.

Non-finite states end a run (heyoka's ``err_nf_state``); leaving the domain
is a terminal event on each domain constraint; both raise
:class:`~bifurc.errors.IntegrationError`.

References
----------
F. Biscani and D. Izzo, Revisiting high-order Taylor methods for
astrodynamics and celestial mechanics, MNRAS 504, 2614 (2021).
"""
from __future__ import annotations

import os
import pickle
import time

import numpy as np

from .._sha256 import sha256  # not hashlib: see bifurc._sha256
from ..errors import IntegrationError, ParameterError, TrajectoryInterrupted
from .base import Backend, EventRecord, FlowSecond, Trajectory
from ..results import Status

import importlib.util

# heyoka takes ~0.5 s to import: look it up now, import it when a backend is built.
HAVE_HEYOKA = importlib.util.find_spec("heyoka") is not None
hy = None


#: Modules hidden (made to raise ImportError) while heyoka loads, if not loaded already; heyoka
#: skips what needs them when they cannot be imported:
#: - sympy (~0.3 s): heyoka's ``to_sympy``/``from_sympy`` bridge, which bifurc does not use
#:   (:mod:`bifurc.backends.heyoka_expr` translates expressions itself); a run whose integrators
#:   and generated code are cached needs no sympy at all;
#: - certifi (~8 ms, with ``importlib.resources``): the certificate file heyoka hands to its
#:   downloader of Earth-orientation and space-weather data (``eop_data``/``sw_data``), which
#:   bifurc never downloads.
#: Both stay importable afterwards.
HIDDEN_WHILE_IMPORTING = ("sympy", "certifi")


#: Modules heyoka imports when it loads but bifurc does not use, replaced by stand-ins while heyoka
#: loads (see :func:`_stand_in`) where they are not loaded yet; what heyoka takes from them still
#: works, and loads the real module on first use:
#: - ``heyoka._ensemble_impl``, ensemble propagations (many integrations on thread or process
#:   pools), which imports multiprocessing and concurrent.futures' process pool (~14 ms of
#:   heyoka's ~45 ms); heyoka takes its functions by name when it loads, so each is a stand-in
#:   function;
#: - cloudpickle (~6 ms, with logging), heyoka's serialiser of Python objects held by an
#:   integrator (event callbacks), which only pickling or unpickling such an integrator uses
#:   (``heyoka.get_serialization_backend()`` then returns the stand-in, which answers for it).
STAND_INS = {"heyoka._ensemble_impl": "functions", "cloudpickle": "module"}


def _stand_in(name: str, kind: str):
    """A stand-in module for ``name`` (see :data:`STAND_INS`).

    ``kind == "functions"``: every name asked of it is a function that calls its namesake in the
    real module, imported on the first call. ``kind == "module"``: every name asked of it is the
    real module's, imported on the first such request (dunder names too, but ``__path__``, which
    the import system asks of a module it imports names from: a function stand-in answers no
    dunder name). The stand-in leaves ``sys.modules`` before the real module loads.
    """
    import importlib
    import sys
    import types
    mod = types.ModuleType(name, "bifurc's stand-in; the real module loads on first use")

    def real():
        if sys.modules.get(name) is mod:
            del sys.modules[name]
        return importlib.import_module(name)

    def __getattr__(attr):
        if attr.startswith("__") and (kind == "functions" or attr == "__path__"):
            raise AttributeError(attr)
        if kind == "module":
            return getattr(real(), attr)

        def forward(*args, **kwargs):
            return getattr(real(), attr)(*args, **kwargs)
        forward.__name__ = forward.__qualname__ = attr
        setattr(mod, attr, forward)
        return forward
    mod.__getattr__ = __getattr__
    return mod


def _import_heyoka():
    """heyoka, imported once, with :data:`HIDDEN_WHILE_IMPORTING` hidden and :data:`STAND_INS`
    stood in for where not loaded yet (the plain import if that heyoka does not fit them)."""
    global hy
    if hy is None:
        import sys
        hidden = [m for m in HIDDEN_WHILE_IMPORTING if m not in sys.modules]
        for m in hidden:
            sys.modules[m] = None  # makes `import m` raise ImportError inside heyoka
        stand_ins = {}
        if "concurrent.futures.process" not in sys.modules:  # else the ensemble module costs little
            stand_ins = {m: _stand_in(m, kind) for m, kind in STAND_INS.items() if m not in sys.modules}
        sys.modules.update(stand_ins)
        try:
            try:
                import heyoka
            except Exception:
                if not stand_ins:
                    raise
                for m in [m for m in sys.modules if m == "heyoka" or m.startswith("heyoka.") or m in stand_ins]:
                    del sys.modules[m]
                stand_ins = {}
                import heyoka
        finally:
            for m in hidden:
                if m in sys.modules and sys.modules[m] is None:
                    del sys.modules[m]
            for m, mod in stand_ins.items():
                if sys.modules.get(m) is mod:
                    del sys.modules[m]
        hy = heyoka
    return hy

__all__ = ["HeyokaBackend", "HAVE_HEYOKA"]

_MEM = {}


def _ending_on_state(ta, ts, xs, n):
    """``(ts, xs)`` recorded along a run of ``ta``, its last row the integrator's own time and state
    (appended where the record stops before it)."""
    if ts[-1] != ta.time:
        ts, xs = np.append(ts, ta.time), np.vstack([xs, ta.state[:n]])
    xs[-1] = ta.state[:n]
    return ts, xs


class _StepRecorder:
    """Step callback of ``propagate_until``: the time and state after every accepted step."""

    def __init__(self, n: int):
        self.n, self.times, self.states = n, [], []

    def __call__(self, ta) -> bool:
        self.times.append(ta.time)
        self.states.append(ta.state[:self.n].copy())
        return True


class HeyokaBackend(Backend):
    """heyoka ``taylor_adaptive`` on the model (see module docstring).

    Tolerance: ``tol`` (default 1e-15; heyoka's own default is machine
    epsilon). ``max_steps`` bounds the work of one call (default 10**7).
    """

    name = "heyoka"

    def __init__(self, model):
        if not HAVE_HEYOKA:
            raise ImportError("heyoka is not installed; use backend='scipy' (pip install heyoka on Linux)")
        _import_heyoka()
        super().__init__(model)
        self.timings = {}
        self._slots = {}
        self._plain = {}  # (tol, variational) -> the integrator without events of this backend
        self._step_rate = {}  # steps per unit time of each integrator's last recorded run

    # -- compilation -----------------------------------------------------------
    def _system(self, variational=None):
        from .heyoka_expr import model_symbol_map, to_heyoka
        sm = model_symbol_map(self.model, hy)
        vars_ = [sm[s] for s in self.model.state_symbols]
        sys_ = [(v, to_heyoka(e, sm, hy)) for v, e in zip(vars_, self.model.equations)]
        if isinstance(variational, tuple):  # ("order2" or "params", sorted parameter indices)
            sys_ = hy.var_ode_sys(sys_, vars_ + [hy.par[i] for i in variational[1]],
                                  order=2 if variational[0] == "order2" else 1)
        elif variational is not None:  # "params" (all of them) or "states" (none)
            args = vars_ + ([hy.par[i] for i in range(self.model.n_params)] if variational == "params" else [])
            sys_ = hy.var_ode_sys(sys_, args, order=1)
        return sys_, sm

    def _integrator(self, tol, events=(), variational=None):
        """A compiled integrator for this event set; from memory, disk or LLVM."""
        if not events:
            # every flow asks for its integrator: the shared cache's key (the repr of the model's
            # key, hashed) costs ~40 us a call, a tenth of a capsule segment's variational flow
            ta = self._plain.get((tol, variational))
            if ta is None:
                ta = self._plain[(tol, variational)] = self._integrator_for(tol, events, variational)
            return ta
        return self._integrator_for(tol, events, variational)

    def _integrator_for(self, tol, events, variational):
        ev_key = _event_key(events)

        def build():
            from .heyoka_expr import to_heyoka
            sys_, sm = self._system(variational)
            # Leaving the domain: terminal events, direction "decreasing through 0".
            t_events = [hy.t_event(to_heyoka(d.expr, sm, hy), direction=hy.event_direction.negative)
                        for d in self.model.domain]
            nt_events = []
            for k, ev in enumerate(events):
                g = to_heyoka(ev.expr, sm, hy)
                if ev.terminal:
                    t_events.append(hy.t_event(g, direction=EVENT_DIRECTIONS[ev.direction]()))
                else:
                    nt_events.append(hy.nt_event(g, _Recorder(k), direction=EVENT_DIRECTIONS[ev.direction]()))
            if variational is not None and _as_plain_system(variational):
                sys_ = sys_.sys  # see _as_plain_system
            n_state = len(sys_.sys) if hasattr(sys_, "sys") else len(sys_)
            return hy.taylor_adaptive(sys_, [0.0] * n_state, pars=[0.0] * self.model.n_params, tol=tol,
                                      t_events=t_events, nt_events=nt_events, compact_mode=compact)
        compact = _compact(self.model, variational)
        return cached_integrator(self.model, "hy", (float(tol), ev_key, variational, "v1")
                                 + (() if compact == (variational is not None) else ("full",))
                                 + (("plain",) if variational is not None and _as_plain_system(variational) else ()),
                                 build, self.timings)

    # -- running -----------------------------------------------------------------
    def _reset(self, ta, x0, t0, p):
        ta.time = float(t0)
        st = ta.state
        st[:] = 0.0
        x0 = np.asarray(x0, float)
        st[:len(x0)] = x0
        self._started = (x0.copy(), float(t0))  # to find the last valid state if the run turns non-finite
        if self.model.n_params:
            ta.pars[:] = np.asarray(p, float)
        if ta.with_events:
            for cb in ta.nt_events:
                cb.callback.clear()
                cb.callback.t0 = float(t0)
            ta.reset_cooldowns()

    def _outcome(self, ta, res, t1, p, n):
        oc = res[0]
        if oc == hy.taylor_outcome.time_limit:
            return Status.SUCCESS, ""
        if oc == hy.taylor_outcome.err_nf_state:
            t_ok, x_ok = self._last_finite(ta, t1, p, n)
            self._fail(f"the state became non-finite in the step after t = {t_ok!r} (the last valid time "
                       "and state)", t_ok, x_ok, p)
        if oc == hy.taylor_outcome.step_limit:
            self._fail(f"max_steps reached before t = {t1}", ta.time, ta.state[:n], p)
        if int(oc) < 0 and int(oc) > -(2**32):  # a terminal event fired: index -k-1
            idx = -int(oc) - 1
            if idx < len(self.model.domain):
                self._fail(f"left the domain {self.model.domain[idx].description}", ta.time,
                           ta.state[:n], p)
            return Status.TERMINATED, "a terminal event was reached"
        self._fail(f"heyoka stopped with outcome {oc}", ta.time, ta.state[:n], p)

    def _last_finite(self, ta, t1, p, n, max_steps=10**6):
        """The last finite ``(t, x)`` of the run that turned non-finite: it is stepped again from its start.

        heyoka leaves the time or the state NaN after ``err_nf_state``; the
        error promises the last valid time and state (only on this failure path).
        """
        x0, t0 = getattr(self, "_started", (None, None))
        if x0 is None:
            return float(ta.time), np.array(ta.state[:n], float)
        self._reset(ta, x0, t0, p)
        f, pl = self.model.numeric.raw("f"), np.asarray(p, float).tolist()
        t_ok, x_ok = float(t0), np.array(x0[:n], float)
        for _ in range(max_steps):
            oc, _h = ta.step(max_delta_t=float(t1) - ta.time) if t1 > ta.time else (None, 0.0)
            x = np.array(ta.state[:n], float)
            if oc != hy.taylor_outcome.success or not (np.isfinite(ta.time) and np.all(np.isfinite(x))):
                break
            with np.errstate(all="ignore"):
                if not np.all(np.isfinite(f(x.tolist(), pl))):  # finite, but where the field is not
                    break
            t_ok, x_ok = float(ta.time), x
        return t_ok, x_ok

    def trajectory(self, x0, t_span, p, *, t_eval=None, events=(), tol=1e-15, max_steps=10**7):
        t0, t1 = self._span(t_span)
        p = self._params(p)
        events = self._events(events)
        n = self.model.n_states
        self._check_start(t0, x0, p)
        ta = self._integrator(tol, tuple(events))
        self._reset(ta, x0, t0, p)
        if t_eval is not None:
            grid = np.asarray(t_eval, float)
            if grid.size and (grid[0] != t0):
                ta.propagate_until(float(grid[0]), max_steps=max_steps)
            res = ta.propagate_grid(grid, max_steps=max_steps)
            outcome = self._outcome(ta, res, t1, p, n)
            xs = np.asarray(res[-1]).reshape(-1, n)
            ts = grid[:len(xs)]
            if outcome[0] != Status.SUCCESS or len(xs) < len(grid):
                xs = xs[np.all(np.isfinite(xs), axis=1)]
                ts = ts[:len(xs)]
            nsteps = int(res[3]) if len(res) > 3 else 0
        else:
            # Every step is recorded. heyoka's continuous output costs ~2 ms to build plus
            # ~0.25 us a step; a step callback costs ~1.1-1.5 us a step and nothing fixed: the
            # callback wins below ~2000 steps (s = 1: 0.08 ms instead of 1.6 ms on the capsule),
            # so the expected step count (this integrator's last rate) picks the cheaper one.
            # Both record the same times and states.
            rate = self._step_rate.get(id(ta))
            if rate is not None and rate * abs(t1 - t0) < 2000:
                rec = _StepRecorder(n)
                res = ta.propagate_until(t1, max_steps=max_steps, callback=rec)
                outcome = self._outcome(ta, res, t1, p, n)
                ts = np.array([t0] + rec.times, float)
                xs = np.vstack([np.asarray(x0, float)[None, :]] + ([np.array(rec.states)] if rec.states else []))
            else:
                res = self._propagate_chunks(ta, x0, t0, t1, p, n, max_steps)
                ts, xs = res[4]
                try:
                    outcome = self._outcome(ta, res, t1, p, n)
                except IntegrationError as exc:
                    if res[0] == hy.taylor_outcome.step_limit:  # every step so far valid: kept on the error
                        ts, xs = _ending_on_state(ta, ts, xs, n)
                        exc.trajectory = Trajectory(ts, xs, self.model.param_dict(p), "taylor",
                                                    Status.INTEGRATION_ERROR, str(exc), int(res[3]), int(res[3]),
                                                    [], self.model.state_names)
                    raise
            if ts[-1] != t0:
                self._step_rate[id(ta)] = max(1, int(res[3])) / abs(ts[-1] - t0)
            ts, xs = _ending_on_state(ta, ts, xs, n)
            nsteps = int(res[3])
        self._count(nsteps, nsteps)
        recs = []
        k_nt = 0
        for ev in events:
            if ev.terminal:
                if outcome[0] == Status.TERMINATED:
                    recs.append(EventRecord(np.array([ta.time]), ta.state[:n].copy()[None, :]))
                else:
                    recs.append(EventRecord(np.zeros(0), np.zeros((0, n))))
            else:
                rec = ta.nt_events[k_nt].callback
                recs.append(rec.record(n))
                k_nt += 1
        return Trajectory(ts, xs, self.model.param_dict(p), "taylor", outcome[0], outcome[1],
                          nsteps, nsteps, recs, self.model.state_names)

    #: Steps of one ``propagate_until`` of :meth:`trajectory`'s continuous-output path (~0.05-0.5 s;
    #: continuous output's fixed ~2 ms is ~1% of that): Python takes a Ctrl-C only between two calls,
    #: and one call to the end ran on to ``max_steps`` (minutes) before it was taken, keeping nothing.
    #: A call stopped by its step limit ends on a full step, so the steps are those of one call.
    TRAJECTORY_CHUNK = 50_000

    def _propagate_chunks(self, ta, x0, t0, t1, p, n, max_steps):
        """``propagate_until(t1)`` with continuous output in calls of :attr:`TRAJECTORY_CHUNK` steps: the
        last call's result, its step count ``[3]`` that of all the calls and its ``[4]`` the ``(times,
        states)`` of every step. A Ctrl-C between (or in) the calls raises :class:`~bifurc.errors.TrajectoryInterrupted`
        with the steps recorded so far and the state reached."""
        ts, xs, steps = [np.array([t0], float)], [np.asarray(x0, float)[None, :n]], 0
        try:
            while True:
                res = ta.propagate_until(t1, max_steps=min(self.TRAJECTORY_CHUNK, max_steps - steps),
                                         c_output=True)
                steps += int(res[3])
                c_out = res[4]
                if c_out is not None:
                    tc = np.asarray(c_out.times, float)[1:].copy()  # [0]: the previous call's last time
                    ts.append(tc)
                    xs.append(np.array(c_out(tc)).reshape(len(tc), -1)[:, :n])
                if res[0] != hy.taylor_outcome.step_limit or steps >= max_steps:
                    break
        except KeyboardInterrupt:
            k = min(len(ts), len(xs))  # stopped between a call's times and its states
            t, x = np.concatenate(ts[:k]), np.vstack(xs[:k])
            if t[-1] != ta.time and np.isfinite(ta.time):  # the state reached, where its call's output was lost
                t, x = np.append(t, ta.time), np.vstack([x, ta.state[:n]])
            self._count(steps, steps)
            raise TrajectoryInterrupted(Trajectory(
                t, x, self.model.param_dict(p), "taylor", Status.INTERRUPTED,
                f"interrupted (KeyboardInterrupt) at t = {t[-1]:.10g} of {t1:g}, after {steps} steps", steps,
                steps, [], self.model.state_names)) from None
        return (res[0], res[1], res[2], steps, (np.concatenate(ts), np.vstack(xs))) + tuple(res[5:])

    def flow(self, x0, t_span, p, *, tol=1e-15, max_steps=10**7):
        t0, t1 = self._span(t_span)
        p = self._params(p)
        self._check_start(t0, x0, p)
        ta = self._integrator(tol)
        self._reset(ta, x0, t0, p)
        res = ta.propagate_until(t1, max_steps=max_steps)
        self._count(res[3], res[3])
        self._outcome(ta, res, t1, p, self.model.n_states)
        return ta.state[:self.model.n_states].copy()

    def flow_jacobian(self, x0, t_span, p, *, with_params=False, params=None, tol=1e-15, max_steps=10**7):
        """See :meth:`Backend.flow_jacobian`: one compiled variational integrator per sorted
        parameter set (``d/dx0`` and ``d/dp`` of those parameters), cached like the others."""
        t0, t1 = self._span(t_span)
        p = self._params(p)
        n = self.model.n_states
        if params is None and not with_params and self._default_set is not None:
            srt = self._default_set
            idx = srt
        else:
            idx, srt = self._sensitivity_set(params)
        self._check_start(t0, x0, p)
        # One integrator serves a run's flows with and without sensitivities (params, or the set of
        # variational_set): loading a compiled variational integrator from the cache costs 15-70 ms
        # (see _compact), a hundred flows of the capsule's; the extra columns cost little per step.
        # All parameters is "params" (the key of the integrator before parameter sets).
        var = "params" if len(srt) == self.model.n_params else ("params", srt) if srt else "states"
        ta = self._integrator(tol, variational=var)
        self._reset(ta, x0, t0, p)  # every sensitivity 0
        k = n + len(srt)
        # heyoka orders the first-order sensitivities row by row: d x_i / d arg_j, at n + i k + j;
        # d x0 / d x0 = I is a 1 at each n + i (k + 1) (indexed once: np.eye and a reshaped view
        # cost ~7 us of a ~100 us segment)
        diag = self._slots.get(("identity", n, k))
        if diag is None:
            diag = self._slots[("identity", n, k)] = n + np.arange(n) * (k + 1)
        ta.state[diag] = 1.0
        res = ta.propagate_until(t1, max_steps=max_steps)
        self._count(res[3], res[3])
        self._outcome(ta, res, t1, p, n)
        st = ta.state
        S = st[n:n + n * k].reshape(n, k)
        if with_params:
            if idx == srt:
                return st[:n].copy(), S[:, :n].copy(), S[:, n:].copy()
            return st[:n].copy(), S[:, :n].copy(), S[:, [n + srt.index(i) for i in idx]]
        return st[:n].copy(), S[:, :n].copy()

    def flow_second(self, x0, t_span, p, *, params=None, tol=1e-15, max_steps=10**7, **_):
        """Second-order variational equations (heyoka ``var_ode_sys(..., order=2)``); see
        :meth:`Backend.flow_second`. The integrator (compact mode) is compiled once per
        parameter set and cached like the others."""
        idx = self._param_indices(params)
        t0, t1 = self._span(t_span)
        p = self._params(p)
        n = self.model.n_states
        self._check_start(t0, x0, p)
        # one compiled integrator per parameter *set* (sorted); columns put back in the asked order
        srt = tuple(sorted(idx))
        ta = self._integrator(tol, variational=("order2", srt))
        sl = self._order2_slots(ta, n, len(idx))
        perm = np.concatenate((np.arange(n), n + np.array([srt.index(i) for i in idx], int)))
        self._reset(ta, x0, t0, p)
        ta.state[sl["identity"]] = 1.0  # d x0 / d x0 = I; every other derivative starts at 0
        res = ta.propagate_until(t1, max_steps=max_steps)
        self._outcome(ta, res, t1, p, n)
        st = ta.state
        D1 = st[sl["d1"]][:, perm]                 # (n, n + k)
        D2 = st[sl["d2"]][:, perm][:, :, perm]     # (n, n + k, n + k), symmetric
        return FlowSecond(st[:n].copy(), D1[:, :n].copy(), D1[:, n:].copy(), D2[:, :n, :n].copy(),
                          D2[:, :n, n:].copy(), idx, int(res[3]), int(res[3]), "taylor")

    def _order2_slots(self, ta, n, k):
        """Index arrays into the state of an order-2 variational integrator, from heyoka's
        multi-indices (so that no assumption is made on its ordering): ``d1`` (n, n+k),
        ``d2`` (n, n+k, n+k) and the slots of the identity initial condition."""
        key = (id(ta), n, k)
        if key not in self._slots:
            d1 = np.zeros((n, n + k), int)
            d2 = np.zeros((n, n + k, n + k), int)
            for s in range(n, len(ta.state)):
                mi = np.asarray(ta.get_mindex(s))
                comp, a = int(mi[0]), mi[1:]
                nz = np.flatnonzero(a)
                if a.sum() == 1:
                    d1[comp, nz[0]] = s
                elif len(nz) == 1:
                    d2[comp, nz[0], nz[0]] = s
                else:
                    d2[comp, nz[0], nz[1]] = d2[comp, nz[1], nz[0]] = s
            self._slots[key] = {"d1": d1, "d2": d2, "identity": d1[np.arange(n), np.arange(n)]}
        return self._slots[key]

    def _batch_integrator(self, tol):
        """A compiled batch-mode integrator (SIMD width of this CPU), cached like the others."""
        bs = int(hy.recommended_simd_size())

        def build():
            from .heyoka_expr import to_heyoka
            sys_, sm = self._system()
            t_events = [hy.t_event_batch(to_heyoka(d.expr, sm, hy), direction=hy.event_direction.negative)
                        for d in self.model.domain]
            n, m = self.model.n_states, self.model.n_params
            return hy.taylor_adaptive_batch(sys_, np.zeros((n, bs)), pars=np.zeros((m, bs)), tol=tol,
                                            t_events=t_events)
        return cached_integrator(self.model, "hyb", (float(tol), "batch", bs), build, self.timings)

    def flow_many(self, X0, t_span, P, *, tol=1e-15, max_steps=10**7):
        """Final states of many runs with heyoka's batch mode (see :meth:`Backend.flow_many`)."""
        t0, t1 = self._span(t_span)
        X0 = np.atleast_2d(np.asarray(X0, float))
        k, n, m = len(X0), self.model.n_states, self.model.n_params
        P = np.asarray(P, float)
        P = np.broadcast_to(P, (k, m)) if P.ndim == 1 else P
        out = np.full((k, n), np.nan)
        failures = {}
        ok = np.ones(k, bool)
        for i in range(k):
            try:  # the bounds and checks that flow() applies, one set at a time (issue 13)
                self.model.param_vector(P[i])
            except ParameterError as exc:
                ok[i] = False
                failures[i] = str(exc)
                continue
            why = self.model.domain_violation(X0[i], P[i])
            if why:
                ok[i] = False
                failures[i] = f"initial state: {why}"
        ta = self._batch_integrator(tol)
        bs = ta.batch_size
        idx_ok = np.flatnonzero(ok)
        for start in range(0, len(idx_ok), bs):
            chunk = idx_ok[start:start + bs]
            pad = np.concatenate([chunk, np.repeat(chunk[:1], bs - len(chunk))])  # fill unused lanes
            ta.set_time(np.full(bs, t0))
            ta.state[:] = X0[pad].T
            if m:
                ta.pars[:] = P[pad].T
            if ta.with_events:
                ta.reset_cooldowns()
            ta.propagate_until(np.full(bs, t1), max_steps=max_steps)
            for lane, i in enumerate(chunk):
                oc = ta.propagate_res[lane][0]
                if oc == hy.taylor_outcome.time_limit:
                    out[i] = ta.state[:, lane]
                elif oc == hy.taylor_outcome.err_nf_state:
                    failures[i] = f"the state became non-finite (t = {ta.time[lane]})"
                elif -(2**32) < int(oc) < 0 and -int(oc) - 1 < len(self.model.domain):  # domain event
                    failures[i] = (f"left the domain {self.model.domain[-int(oc) - 1].description} "
                                   f"(t = {ta.time[lane]})")
                else:  # stopped because another lane failed: rerun it alone (issue 13)
                    try:
                        out[i] = self.flow(X0[i], (t0, t1), P[i], tol=tol, max_steps=max_steps)
                    except IntegrationError as exc:
                        failures[i] = str(exc)
        return out, failures


#: Largest first-order variational system (equations, states and sensitivities) compiled in full
#: rather than compact mode (see :func:`_compact`).
FULL_MODE_MAX_EQUATIONS = 64


def _compact(model, variational) -> bool:
    """Whether an integrator is compiled in heyoka's compact mode.

    Plain integrators never are. A first-order variational system of at most
    :data:`FULL_MODE_MAX_EQUATIONS` equations (the capsule's with its parameter
    sensitivities: 3 + 3 * 9 = 30) is compiled in full: about twice the compile
    time (0.44 s instead of 0.2 s, once into the disk cache), but loading it
    from the cache costs half the CPU time (33 ms instead of 65 ms; the compact
    code is 16 LLVM modules) and a step ~35% less; with one parameter's sensitivities
    (``("params", (i,))``, 15 equations) the same holds. Larger and second-order
    systems stay compact, whose full compile grows quickly with their size.
    """
    if variational is None:
        return False
    n, m = model.n_states, model.n_params
    if isinstance(variational, tuple):  # ("params", a parameter subset) is first order; "order2" is not
        if variational[0] != "params":
            return True
        m = len(variational[1])
    elif variational == "states":
        m = 0
    elif variational != "params":
        return True
    return n * (1 + n + m) > FULL_MODE_MAX_EQUATIONS


def _as_plain_system(variational) -> bool:
    """Whether a variational integrator is built from its equations as a plain system.

    heyoka's ``var_ode_sys`` integrator of order 1 steps exactly as a plain integrator of the
    same equations (``var_ode_sys.sys``: the same Taylor decomposition, the same compiled step;
    the flows agree bit for bit), but it also keeps, and pickles, the ``var_ode_sys`` and a
    compiled function for its Taylor map (``eval_taylor_map``, 3 LLVM states), which bifurc
    never calls. Loading the capsule's integrator with eta_in's sensitivities (15 equations) from
    the cache in a fresh process costs 78.6 M instructions as a ``var_ode_sys`` integrator and
    43.3 M as a plain one (callgrind; 16 LLVM JITs built instead of 7; ~17 ms -> ~9 ms CPU). The
    layout of the state is that of ``var_ode_sys.sys``, which :meth:`HeyokaBackend.flow_jacobian`
    reads.

    Order 2 keeps the variational integrator: :meth:`HeyokaBackend._order2_slots` reads its
    multi-indices (``get_mindex``).
    """
    return not (isinstance(variational, tuple) and variational[0] == "order2")


def _directions():
    return {0: hy.event_direction.any, 1: hy.event_direction.positive, -1: hy.event_direction.negative}


#: Event direction (-1, 0, 1) -> heyoka's enum (a function: heyoka is imported lazily).
EVENT_DIRECTIONS = {d: (lambda d=d: _directions()[d]) for d in (-1, 0, 1)}


def _event_key(events):
    """The events' part of an integrator's cache key (sympy only when there are events)."""
    if not events:
        return []
    from sympy import srepr
    return [(srepr(e.expr), e.direction, e.terminal) for e in events]


#: version of heyoka_expr's translation, part of every cached integrator's key (2: integer powers
#: >= 3 as products of squares). Here, not there: importing heyoka_expr imports sympy (0.39 s), which
#: a cached integrator does not need.
TRANSLATION = 2


def cached_integrator(model, prefix, key_parts, build, timings=None):
    """A compiled heyoka integrator, from memory, from the disk cache, or from ``build()``.

    Compiling costs seconds; heyoka pickles the generated machine code, so the
    integrator is stored in :func:`~bifurc.model.codegen.cache_dir` under a key made
    of the model's key, the heyoka version and ``key_parts`` (tolerance, events,
    batch size...), and kept in memory for the process. The integrator is shared:
    callers reset its time, state, parameters and event callbacks before use.

    Parameters
    ----------
    model : Model
    prefix : str
        File-name prefix (kind of integrator).
    key_parts : tuple
        Everything besides the model that determines the compiled code (repr-able).
    build : callable
        ``build() -> integrator``, called on a cache miss.
    timings : dict, optional
        Receives ``"compile"`` or ``"load"`` seconds.
    """
    from ..model.codegen import cache_dir
    _import_heyoka()
    key = sha256(repr((model.key, hy.__version__, prefix, key_parts, TRANSLATION)).encode()).hexdigest()[:24]
    if key in _MEM:
        return _MEM[key]
    path = cache_dir() / f"{prefix}_{model.name}_{key}.pickle"
    t0 = time.perf_counter()
    ta = None
    if path.exists():
        try:
            with open(path, "rb") as fh:
                ta = pickle.load(fh)
            if timings is not None:
                timings["load"] = time.perf_counter() - t0
        except Exception:  # a stale or truncated cache file: rebuild it
            ta = None
    if ta is None:
        ta = build()
        if timings is not None:
            timings["compile"] = time.perf_counter() - t0
        try:
            import tempfile  # here: only a cache miss writes (see bifurc.model.codegen)
            fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
            with os.fdopen(fd, "wb") as fh:
                pickle.dump(ta, fh)
            os.replace(tmp, path)
        except Exception:  # caching is an optimisation only
            pass
    _MEM[key] = ta
    return ta


class _Recorder:
    """Non-terminal event callback: records the time and the dense-output state."""

    def __init__(self, k):
        self.k = k
        self.t0 = None
        self.t = []
        self.x = []

    def __call__(self, ta, time, d_sgn):
        if time == self.t0:  # a zero at the initial state is not a crossing (as in scipy)
            return
        ta.update_d_output(time)
        self.t.append(time)
        self.x.append(ta.d_output.copy())

    def clear(self):
        self.t, self.x = [], []

    def record(self, n):
        if not self.t:
            return EventRecord(np.zeros(0), np.zeros((0, n)))
        order = np.argsort(self.t)
        return EventRecord(np.asarray(self.t)[order], np.asarray(self.x)[order][:, :n])

    def __getstate__(self):
        return {"k": self.k}

    def __setstate__(self, state):
        self.k = state["k"]
        self.t0 = None
        self.t, self.x = [], []
