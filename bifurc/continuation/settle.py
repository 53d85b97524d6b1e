"""The end state of a short integration of a small flow, without an integrator library.

A continuation that starts from an integration (``--start-from-integration T``) needs only the
state at ``T``, as a guess that Newton's method then corrects. For a system of a few states
heyoka costs more to load (its import, the compiled integrator, its first call: ~0.2 s) than
the whole continuation; :func:`settle` integrates with the embedded Dormand-Prince 5(4) pair
(Hairer, Norsett & Wanner, *Solving Ordinary Differential Equations I*, 2nd ed., Springer 1993,
sec. II.5, Table 5.2; step control of sec. II.4) on the model's generated right-hand side.
Any explicit Runge-Kutta step keeps an equilibrium fixed, so a run that settles on a stable
equilibrium ends on it to rounding, as the Taylor integrator does.

Stiff systems would need many steps: past ``max_steps`` accepted and rejected steps
:func:`settle` returns None and the caller integrates with a library integrator instead.
"""
from __future__ import annotations

import math

import numpy as np

from ..errors import IntegrationError

__all__ = ["settle"]

# Dormand-Prince 5(4): nodes c, stages a, 5th-order weights b (FSAL: b is the last row of a),
# and e = b - b_hat (the embedded 4th-order solution's difference).
_C = (0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0)
_A = ((),
      (1 / 5,),
      (3 / 40, 9 / 40),
      (44 / 45, -56 / 15, 32 / 9),
      (19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729),
      (9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656),
      (35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84))
_E = np.array((71 / 57600, 0.0, -71 / 16695, 71 / 1920, -17253 / 339200, 22 / 525, -1 / 40))
_ROWS = [np.array(a) for a in _A]


def settle(model, x0, T: float, p, *, rtol: float = 1e-10, atol: float = 1e-12, max_steps: int = 20000):
    """The state of ``model``'s flow at time ``T`` from ``x0`` (Dormand-Prince 5(4), adaptive step).

    Parameters
    ----------
    model : Model
        A flow.
    x0 : array_like, shape (n,)
        Initial state (angles as lifts).
    T : float
        Final time (> 0), in the model's time unit.
    p : array_like, shape (m,)
        Parameter vector (:meth:`Model.param_vector`).
    rtol, atol : float
        Local error tolerances of the step control (relative, absolute).
    max_steps : int
        Budget of steps (accepted and rejected).

    Returns
    -------
    numpy.ndarray, shape (n,), or None
        The state at ``T``; None when the budget ran out (a stiff system: use an implicit or
        Taylor integrator).

    Raises
    ------
    IntegrationError
        The state left the model's domain or turned non-finite (the last valid state attached).
    """
    f = model.numeric.raw("f")
    pl = np.asarray(p, float).tolist()
    y = np.array(x0, float)
    why = model.domain_violation(y, np.asarray(pl))
    if why:
        raise IntegrationError(f"initial state: {why}", t=0.0, state=y, params=model.param_dict(pl))
    check = bool(model.domain_descriptions)
    k = np.empty((7, y.size))
    k[0] = f(y.tolist(), pl)
    if not np.all(np.isfinite(k[0])):
        raise IntegrationError("the vector field is not finite at the initial state", t=0.0, state=y,
                               params=model.param_dict(pl))
    # Initial step (Hairer et al., sec. II.4): h with h |f| ~ 0.01 |y|, at most T.
    scale = atol + rtol * np.abs(y)
    d0, d1 = np.sqrt(np.mean((y / scale) ** 2)), np.sqrt(np.mean((k[0] / scale) ** 2))
    h = min(T, 0.01 * d0 / d1 if d0 > 1e-5 and d1 > 1e-5 else 1e-6)
    t, steps = 0.0, 0
    while t < T:
        if steps >= max_steps:
            return None
        steps += 1
        h = min(h, T - t)
        for s in range(1, 7):
            y_new = y + h * (_ROWS[s] @ k[:s])  # at s = 6 the 5th-order solution
            k[s] = f(y_new.tolist(), pl)
        err_vec = h * (_E @ k)
        scale = atol + rtol * np.maximum(np.abs(y), np.abs(y_new))
        err = math.sqrt(float(np.mean((err_vec / scale) ** 2)))
        if not math.isfinite(err):  # NaN from the field (outside its domain): a smaller step
            h *= 0.2
            if h < 1e-14 * max(1.0, t):
                raise IntegrationError("state is not finite", t=t, state=y, params=model.param_dict(pl))
            continue
        if err <= 1.0:
            if check:
                why = model.domain_violation(y_new, np.asarray(pl))
                if why:
                    raise IntegrationError(why, t=t + h, state=y, params=model.param_dict(pl))
            t = T if T - (t + h) <= 1e-15 * T else t + h
            y = y_new
            k[0] = k[6]  # first stage of the next step (FSAL)
            h *= min(5.0, 0.9 * err ** -0.2) if err > 0 else 5.0
        else:
            h *= max(0.2, 0.9 * err ** -0.2)
    return y
