"""Portable backend: generated Python callables driven by scipy's ODE solvers.

The solver is stepped by hand (as :func:`scipy.integrate.solve_ivp` does
internally) so that every accepted step is checked for finiteness and for the
model's domain before it is kept; scipy's own LSODA, for one, reports success
with a NaN state on the capsule at rtol 1e-3. Events are located with
:func:`scipy.optimize.brentq` on the step's dense output; the variational
equations are integrated as an augmented system with the generated Jacobian.
"""
from __future__ import annotations

import math

import numpy as np

from ..errors import IntegrationError, TrajectoryInterrupted
from .base import Backend, EventRecord, FlowSecond, Trajectory
from ..results import Status

__all__ = ["ScipyBackend", "SCIPY_METHODS"]

#: Method names and the scipy.integrate solver classes they run (imported on first use).
SCIPY_METHODS = {"dop853": "DOP853", "rk45": "RK45", "rk23": "RK23", "radau": "Radau",
                 "bdf": "BDF", "lsoda": "LSODA"}


def _solver_class(method):
    from scipy import integrate
    return getattr(integrate, SCIPY_METHODS[method])


def brentq(*a, **k):
    from scipy.optimize import brentq as _brentq
    return _brentq(*a, **k)
_IMPLICIT = ("radau", "bdf", "lsoda")
#: Pieces of each step on which event functions are checked for sign changes.
EVENT_SUBSTEPS = 4


class ScipyBackend(Backend):
    """scipy ``OdeSolver`` classes on generated code (see module docstring).

    Tolerances: ``rtol`` (default 1e-10), ``atol`` (default 1e-12),
    ``method`` (one of :data:`SCIPY_METHODS`, default ``"dop853"``),
    ``max_step`` (default inf), ``max_steps`` (default 10**7).
    """

    name = "scipy"

    def __init__(self, model):
        super().__init__(model)
        self._event_fns = {}

    # -- right-hand sides --------------------------------------------------
    def _rhs(self, p):
        f = self.model.numeric.raw("f")
        pl = list(map(float, p))
        return lambda t, y: f(y.tolist(), pl)

    def _jac(self, p):
        J = self.model.numeric.raw("J")
        pl = list(map(float, p))
        return lambda t, y: J(y.tolist(), pl)

    def _var_rhs(self, p, cols):
        """The first-order variational system in ``y = [x, Phi, Phi_p]`` with ``Phi_p`` the
        sensitivities to the parameters ``cols`` (indices; None or empty: none)."""
        n, m = self.model.n_states, self.model.n_params
        f, J, Jp = (self.model.numeric.raw(k) for k in ("f", "J", "Jp"))
        pl = list(map(float, p))
        cols = list(cols or ())
        k = n + len(cols)
        every = cols == list(range(m))  # all parameters in order: Jp as it is

        def rhs(t, y):
            x = y[:n].tolist()
            S = y[n:].reshape(n, k)
            A = J(x, pl)
            dS = A @ S
            if cols:
                dS[:, n:] += Jp(x, pl) if every else Jp(x, pl)[:, cols]
            return np.concatenate((f(x, pl), dS.ravel()))
        return rhs

    def _var2_rhs(self, p, idx):
        """The augmented second-order system in ``y = [x, Phi, Phi_p, Phi_xx, Phi_xp]`` (flattened):

        Phi' = A Phi,  Phi_p' = A Phi_p + f_p,
        Phi_xx' = A Phi_xx + H[Phi, Phi],  Phi_xp' = A Phi_xp + H[Phi, Phi_p] + f_xp Phi,

        with ``A = df/dx``, ``H = d^2f/dx^2``, ``f_xp = d^2f/dx dp`` at ``x(t)``.
        """
        n, k = self.model.n_states, len(idx)
        f, J, Jp, d2, Jxp = (self.model.numeric.raw(a) for a in ("f", "J", "Jp", "d2", "Jxp"))
        pl = list(map(float, p))
        cols = list(idx)
        o1, o2, o3, o4 = n + n * n, n + n * n + n * k, n + n * n + n * k + n ** 3, None

        def rhs(t, y):
            x = y[:n].tolist()
            Phi = y[n:o1].reshape(n, n)
            Pp = y[o1:o2].reshape(n, k)
            Pxx = y[o2:o3].reshape(n, n, n)
            Pxp = y[o3:o4].reshape(n, n, k)
            A, H = J(x, pl), d2(x, pl)
            HPhi = np.einsum("irs,rj->isj", H, Phi)  # H[., Phi_j, .]
            dPhi = A @ Phi
            dPp = A @ Pp + Jp(x, pl)[:, cols]
            dPxx = np.einsum("ir,rjl->ijl", A, Pxx) + np.einsum("isj,sl->ijl", HPhi, Phi)
            dPxp = (np.einsum("ir,rja->ija", A, Pxp) + np.einsum("isj,sa->ija", HPhi, Pp)
                    + np.einsum("ira,rj->ija", Jxp(x, pl)[:, :, cols], Phi))
            return np.concatenate((f(x, pl), dPhi.ravel(), dPp.ravel(), dPxx.ravel(), dPxp.ravel()))
        return rhs

    def _event_fn(self, ev):
        if ev not in self._event_fns:
            self._event_fns[ev] = self.model.numeric.function([ev.expr], name="event")
        g = self._event_fns[ev]
        return g

    # -- the stepping loop ---------------------------------------------------
    def _solve(self, fun, y0, t0, t1, p, *, method="dop853", rtol=1e-10, atol=1e-12,
               max_step=np.inf, max_steps=10**7, t_eval=None, events=(), jac=None,
               record_steps=True, check_n=None, interruptible=False):
        method = method.lower()
        if method not in SCIPY_METHODS:
            raise ValueError(f"method = {method!r}; expected one of {sorted(SCIPY_METHODS)}")
        kw = {}
        if method in _IMPLICIT and jac is not None:
            kw["jac"] = jac
        n_chk = check_n or self.model.n_states
        y0 = np.asarray(y0, float)
        self._check_start(t0, y0[:n_chk], p)
        if t1 == t0:
            return [t0], [y0], 0, 0, [], Status.SUCCESS, ""
        solver = _solver_class(method)(fun, t0, y0, t1, rtol=rtol, atol=atol, max_step=max_step, **kw)
        direction = np.sign(t1 - t0)
        ts, ys = [t0], [y0.copy()]
        if t_eval is not None:
            t_eval = np.asarray(t_eval, float)
            ts, ys = [], []
            i_eval = 0
            while i_eval < len(t_eval) and t_eval[i_eval] == t0:
                ts.append(t0); ys.append(y0.copy()); i_eval += 1
        ev_fns = [self._event_fn(ev) for ev in events]
        pl = list(map(float, p))
        g_old = [fn(y0[:n_chk].tolist(), pl)[0] for fn in ev_fns]
        ev_t = [[] for _ in events]
        ev_x = [[] for _ in events]
        status, message, steps = Status.SUCCESS, "", 0
        y_last = y0.tolist()
        dom = self.model.numeric.raw("domain") if self.model.domain_descriptions else None
        try:
            while True:
                msg = solver.step()
                steps += 1
                if solver.status == "failed":
                    self._fail(f"{method} failed ({msg}); the right-hand side may be undefined here",
                               solver.t, solver.y[:n_chk], p)
                t, y = solver.t, solver.y
                # One list conversion serves both checks (~3 us per step instead of ~12 us).
                yl = y.tolist()
                if not all(map(math.isfinite, yl)):
                    self._fail(f"{method} produced a non-finite state in the step after t = {solver.t_old!r} "
                               "(the last valid state is shown)", solver.t_old, np.asarray(y_last)[:n_chk], p)
                y_last = yl
                if dom is not None and not all(g > 0 for g in dom(yl[:n_chk], pl)):
                    self._locate_exit(solver, p, n_chk)
                stop_at = None
                if ev_fns:
                    dense = solver.dense_output()
                    # Sign changes are looked for on EVENT_SUBSTEPS pieces of the step, so that two
                    # zeros inside one (long) step are not both missed, as they are by solve_ivp.
                    ss = np.linspace(solver.t_old, t, EVENT_SUBSTEPS + 1)
                    zs = [dense(si)[:n_chk].tolist() for si in ss[1:-1]] + [yl[:n_chk]]
                    for k, (fn, ev) in enumerate(zip(ev_fns, events)):
                        ga = g_old[k]
                        for j, z in enumerate(zs):
                            g_new = fn(z, pl)[0]
                            if np.sign(ga) != np.sign(g_new) and ga != 0:
                                up = g_new > ga
                                if ev.direction == 0 or (ev.direction > 0) == up:
                                    h = lambda s: fn(dense(s)[:n_chk].tolist(), pl)[0]
                                    te = brentq(h, ss[j], ss[j + 1], xtol=4 * np.finfo(float).eps * max(1, abs(t)),
                                                rtol=4 * np.finfo(float).eps)
                                    ev_t[k].append(te); ev_x[k].append(dense(te)[:n_chk])
                                    if ev.terminal:
                                        stop_at = te if stop_at is None else (min if direction > 0 else max)(stop_at, te)
                            ga = g_new
                        g_old[k] = ga
                if stop_at is not None:
                    t_end = stop_at
                    status, message = Status.TERMINATED, "a terminal event was reached"
                else:
                    t_end = t
                if t_eval is not None:
                    dense = solver.dense_output()
                    while i_eval < len(t_eval) and (t_eval[i_eval] - t_end) * direction <= 0:
                        ts.append(t_eval[i_eval]); ys.append(dense(t_eval[i_eval])); i_eval += 1
                elif record_steps:
                    if stop_at is not None:
                        ts.append(t_end); ys.append(solver.dense_output()(t_end))
                    else:
                        ts.append(t); ys.append(y.copy())
                if stop_at is not None or solver.status == "finished":
                    break
                if steps >= max_steps:
                    try:
                        self._fail(f"max_steps = {max_steps} reached before t = {t1}", t, y[:n_chk], p)
                    except IntegrationError as exc:
                        if interruptible:  # trajectory(): every step so far is valid, kept on the error
                            exc.partial = (ts, ys, steps)
                        raise
        except KeyboardInterrupt:  # Ctrl-C: trajectory() keeps the steps so far (TrajectoryInterrupted)
            if not interruptible:
                raise
            k = min(len(ts), len(ys))  # stopped between a time's and its state's append
            ts, ys = ts[:k], ys[:k]
            for a, b in zip(ev_t, ev_x):  # and an event's
                del a[len(b):], b[len(a):]
            t_end = ts[-1] if ts else t0
            status, message = Status.INTERRUPTED, (f"interrupted (KeyboardInterrupt) at t = {t_end:.10g} of "
                                                   f"{t1:g}, after {steps} steps")
        if not record_steps and t_eval is None:
            ts, ys = [t_end], [y.copy() if stop_at is None else solver.dense_output()(t_end)]
        if status == Status.TERMINATED and ev_fns:
            for k, ev in enumerate(events):  # drop crossings beyond the stop
                keep = [i for i, te in enumerate(ev_t[k]) if (te - t_end) * direction <= 0]
                ev_t[k] = [ev_t[k][i] for i in keep]; ev_x[k] = [ev_x[k][i] for i in keep]
        recs = [EventRecord(np.array(a), np.array(b).reshape(-1, n_chk)) for a, b in zip(ev_t, ev_x)]
        nfev = solver.nfev
        self._count(steps, nfev)
        return ts, ys, nfev, steps, recs, status, message

    def _locate_exit(self, solver, p, n_chk):
        """Raise at the first point of the last step where the state leaves the domain."""
        dom = self.model.numeric.raw("domain")
        pl = list(map(float, p))
        dense = solver.dense_output()
        t_a, t_b = solver.t_old, solver.t

        def margin(s):
            z = dense(s)[:n_chk]
            if not np.all(np.isfinite(z)):
                return -1.0
            g = dom(z.tolist(), pl)
            return float(np.min(g)) if len(g) else 1.0
        if self.model.domain_descriptions and margin(t_a) > 0 and np.isfinite(margin(t_b)):
            te = brentq(margin, t_a, t_b, xtol=1e-14 * max(1.0, abs(t_b)))
            why = self.model.domain_violation(solver.y[:n_chk], p)
            self._fail(why, te, dense(te)[:n_chk], p)
        self._check_state(t_b, solver.y[:n_chk], p)

    # -- the contract ----------------------------------------------------------
    def trajectory(self, x0, t_span, p, *, t_eval=None, events=(), method="dop853", rtol=1e-10,
                   atol=1e-12, max_step=np.inf, max_steps=10**7):
        t0, t1 = self._span(t_span)
        p = self._params(p)
        events = self._events(events)
        try:
            ts, ys, nfev, steps, recs, status, message = self._solve(
                self._rhs(p), x0, t0, t1, p, method=method, rtol=rtol, atol=atol, max_step=max_step,
                max_steps=max_steps, t_eval=t_eval, events=events, jac=self._jac(p), interruptible=True)
        except IntegrationError as exc:
            part = getattr(exc, "partial", None)
            if part is not None:  # out of its step budget: the steps it took (IntegrationError.trajectory)
                exc.trajectory = Trajectory(np.array(part[0]), np.array(part[1]).reshape(-1, self.model.n_states),
                                            self.model.param_dict(p), method, Status.INTEGRATION_ERROR, str(exc),
                                            part[2], part[2], [], self.model.state_names)
            raise
        tr = Trajectory(np.array(ts), np.array(ys).reshape(-1, self.model.n_states),
                        self.model.param_dict(p), method, status, message, nfev, steps, recs,
                        self.model.state_names)
        if status == Status.INTERRUPTED:
            raise TrajectoryInterrupted(tr)
        return tr

    def flow(self, x0, t_span, p, *, method="dop853", rtol=1e-10, atol=1e-12, max_steps=10**7):
        t0, t1 = self._span(t_span)
        p = self._params(p)
        ts, ys, *_r = self._solve(self._rhs(p), x0, t0, t1, p, method=method, rtol=rtol, atol=atol,
                                  max_steps=max_steps, jac=self._jac(p), record_steps=False)
        return np.asarray(ys[-1], float)

    def flow_jacobian(self, x0, t_span, p, *, with_params=False, params=None, method="dop853", rtol=1e-10,
                      atol=1e-12, max_steps=10**7):
        """See :meth:`Backend.flow_jacobian`: the augmented system of :meth:`_var_rhs`, with the
        sensitivities of ``params`` only when they are returned (there is nothing to compile)."""
        t0, t1 = self._span(t_span)
        p = self._params(p)
        n = self.model.n_states
        idx = self._sensitivity_set(params)[0]  # checked also where only Phi is returned
        cols = idx if with_params else ()
        k = n + len(cols)
        S0 = np.zeros((n, k))
        S0[:, :n] = np.eye(n)
        y0 = np.concatenate((np.asarray(x0, float), S0.ravel()))
        ts, ys, *_r = self._solve(self._var_rhs(p, cols), y0, t0, t1, p, method=method,
                                  rtol=rtol, atol=atol, max_steps=max_steps, record_steps=False,
                                  check_n=n)
        y = np.asarray(ys[-1])
        S = y[n:].reshape(n, k)
        if with_params:
            return y[:n].copy(), S[:, :n].copy(), S[:, n:].copy()
        return y[:n].copy(), S.copy()

    def flow_second(self, x0, t_span, p, *, params=None, method="dop853", rtol=1e-10, atol=1e-12,
                    max_steps=10**7, **_):
        """The augmented second-order variational system (see :meth:`_var2_rhs` and
        :meth:`Backend.flow_second`), integrated with the model's generated tensors."""
        idx = self._param_indices(params)
        t0, t1 = self._span(t_span)
        p = self._params(p)
        n, k = self.model.n_states, len(idx)
        y0 = np.zeros(n + n * n + n * k + n ** 3 + n * n * k)
        y0[:n] = np.asarray(x0, float)
        y0[n:n + n * n] = np.eye(n).ravel()
        ts, ys, nfev, steps, *_r = self._solve(self._var2_rhs(p, idx), y0, t0, t1, p, method=method,
                                               rtol=rtol, atol=atol, max_steps=max_steps,
                                               record_steps=False, check_n=n)
        y = np.asarray(ys[-1], float)
        o = np.cumsum([n, n * n, n * k, n ** 3])
        return FlowSecond(y[:n].copy(), y[o[0]:o[1]].reshape(n, n).copy(), y[o[1]:o[2]].reshape(n, k).copy(),
                          y[o[2]:o[3]].reshape(n, n, n).copy(), y[o[3]:].reshape(n, n, k).copy(), idx,
                          int(steps), int(nfev), method)
