"""Fixed-step classical Runge-Kutta (RK4), the seed paper's method.

For comparison runs and benchmarks: no error control, so the step ``h``
decides the error (global error O(h^4)). The Butcher tableau is data.
"""
from __future__ import annotations

import math

import numpy as np

from .base import Backend, Trajectory
from ..results import Status

__all__ = ["RK4Backend", "RK4_TABLEAU"]

#: Classical RK4: nodes c, matrix a (lower triangular), weights b.
RK4_TABLEAU = {"c": (0.0, 0.5, 0.5, 1.0),
               "a": ((), (0.5,), (0.0, 0.5), (0.0, 0.0, 1.0)),
               "b": (1 / 6, 1 / 3, 1 / 3, 1 / 6)}


class RK4Backend(Backend):
    """Fixed-step RK4 on the generated right-hand side. Option: ``h`` (step)."""

    name = "rk4"

    def _run(self, x0, t0, t1, p, h, t_eval=None, record=True, max_steps=None):
        if not (h and h > 0 and np.isfinite(h)):
            raise ValueError(f"rk4 step h = {h!r}; expected a positive finite number")
        f = self.model.numeric.raw("f")
        pl = list(map(float, p))
        nsteps = max(1, int(np.ceil(abs(t1 - t0) / h - 1e-9)))
        if max_steps is not None and nsteps > max_steps:
            self._fail(f"max_steps = {max_steps} is fewer than the {nsteps} steps of h = {h:g} to t = {t1}",
                       t0, x0, p)
        hh = (t1 - t0) / nsteps  # land exactly on t1
        x = np.asarray(x0, float).copy()
        self._check_start(t0, x, p)
        a, b = RK4_TABLEAU["a"], RK4_TABLEAU["b"]
        keep = record and t_eval is None
        ts, xs = ([t0], [x.copy()]) if keep else ([], [])
        grid = None if t_eval is None else np.asarray(t_eval, float)
        ig = 0
        if grid is not None:
            while ig < len(grid) and grid[ig] <= t0:
                ts.append(grid[ig]); xs.append(x.copy()); ig += 1
        dom = self.model.numeric.raw("domain") if self.model.domain_descriptions else None
        xl = x.tolist()
        # Plain Python floats for the stage arithmetic: numpy on 3-vectors costs ~60 us a step.
        for i in range(nsteps):
            t = t0 + i * hh
            k = []
            for s in range(4):
                z = xl if s == 0 else [xi + hh * sum(a_ij * k_j[q] for a_ij, k_j in zip(a[s], k))
                                       for q, xi in enumerate(xl)]
                k.append(f(z, pl).tolist())
            xl_new = [xi + hh * (b[0] * k[0][q] + b[1] * k[1][q] + b[2] * k[2][q] + b[3] * k[3][q])
                      for q, xi in enumerate(xl)]
            tn = t0 + (i + 1) * hh
            if not (all(map(math.isfinite, xl_new)) and (dom is None or all(g > 0 for g in dom(xl_new, pl)))):
                with np.errstate(all="ignore"):
                    why = self.model.domain_violation(np.array(xl_new), p) or "the state is not finite"
                self._fail(f"{why} in the step after t = {t!r} (the last valid time and state)", t, np.array(xl), p)
            if grid is not None:
                # cubic Hermite between steps for requested output times
                x, x_new = np.array(xl), np.array(xl_new)
                while ig < len(grid) and grid[ig] <= tn + 1e-12 * abs(hh):
                    s = (grid[ig] - t) / hh
                    f1 = f(xl_new, pl)
                    h00, h10 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s
                    h01, h11 = -2 * s**3 + 3 * s**2, s**3 - s**2
                    xs.append(h00 * x + h10 * hh * np.array(k[0]) + h01 * x_new + h11 * hh * f1)
                    ts.append(grid[ig]); ig += 1
            xl = xl_new
            if keep:
                ts.append(tn); xs.append(xl)
        x = np.array(xl)
        if not record and grid is None:
            ts, xs = [t1], [x]
        self._count(nsteps, 4 * nsteps)
        return np.array(ts), np.array(xs).reshape(-1, self.model.n_states), nsteps

    def trajectory(self, x0, t_span, p, *, t_eval=None, events=(), h=None, max_steps=None):
        if events:
            raise ValueError("method 'rk4' does not locate events; use 'taylor' or 'dop853'")
        t0, t1 = self._span(t_span)
        p = self._params(p)
        ts, xs, n = self._run(x0, t0, t1, p, h, t_eval, max_steps=max_steps)
        return Trajectory(ts, xs, self.model.param_dict(p), "rk4", Status.SUCCESS, "", 4 * n, n, [],
                          self.model.state_names)

    def flow(self, x0, t_span, p, *, h=None, max_steps=None):
        t0, t1 = self._span(t_span)
        p = self._params(p)
        return self._run(x0, t0, t1, p, h, record=False, max_steps=max_steps)[1][-1]
