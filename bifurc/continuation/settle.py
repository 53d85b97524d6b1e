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
:func:`settle` returns None and the caller integrates with a library integrator instead (the
default budget, 5000 steps, is ~0.05 s: what a chaotic or stiff run wastes before it hands over;
the vesicle's 200 time units take ~500).

With ``equilibrium=True`` (the continuation's guess) the integration stops as soon as the
trajectory has settled on a stable equilibrium by a Lyapunov certificate
(:func:`settled_equilibrium`: Newton from the current state converges to ``x*``, the Lyapunov
equation of ``x*``'s Jacobian has a positive definite solution, and the state lies ten times
inside the region where that quadratic Lyapunov function decreases along the flow, by the
Jacobian's variation measured there) and returns ``x*``: the flow from there converges
to ``x*``, so the state at ``T`` is ``x*`` to the integration's accuracy, and the vesicle's
200 time units end after ~2 (~1000 evaluations of f instead of ~3000-3750).
"""
from __future__ import annotations

import math

import numpy as np

from .. import small_linalg
from ..errors import IntegrationError

__all__ = ["settle", "settled_equilibrium"]

# Dormand-Prince 5(4) (nodes 0, 1/5, 3/10, 4/5, 8/9, 1, 1: unused, the models' fields are
# autonomous): stages a, 5th-order weights b (FSAL: b is the last row of a), and
# e = b - b_hat (the embedded 4th-order solution's difference).
_A = ((),
      (1 / 5,),
      (3 / 40, 9 / 40),
      (44 / 45, -56 / 15, 32 / 9),
      (19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729),
      (9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656),
      (35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84))
_E = np.array((71 / 57600, 0.0, -71 / 16695, 71 / 1920, -17253 / 339200, 22 / 525, -1 / 40))


#: Largest |f| (relative to 1 + |y|) at which :func:`settle` asks whether the flow has settled.
_SETTLE_F = 1e-2
#: Accepted steps before the first such check; the gap doubles after each check that fails, so a
#: trajectory that never settles pays for ~log2(max_steps / 8) checks.
_SETTLE_GAP = 8


def settle(model, x0, T: float, p, *, rtol: float = 1e-10, atol: float = 1e-12, max_steps: int = 5000,
           equilibrium: bool = False, certified_only: bool = False):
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
    equilibrium : bool
        Stop before ``T`` where the trajectory is certified to settle on a stable equilibrium
        (:func:`settled_equilibrium`) and return that equilibrium (to Newton's accuracy).
    certified_only : bool
        With ``equilibrium``: return None where no certificate was found before ``T`` (the state
        at ``T`` is not wanted at these tolerances: a caller runs a loose pass to find the
        equilibrium, which does not depend on the trajectory's accuracy, and integrates again at
        the accuracy the state at ``T`` needs only where none was certified).

    Returns
    -------
    numpy.ndarray, shape (n,), or None
        The state at ``T`` (with ``equilibrium``: or the stable equilibrium it converges to);
        None when the budget ran out (a stiff system: use an implicit or Taylor integrator).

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
    domain = model.numeric.raw("domain") if model.domain_descriptions else None
    k1 = f(y.tolist(), pl).tolist()
    if not all(map(math.isfinite, k1)):
        raise IntegrationError("the vector field is not finite at the initial state", t=0.0, state=y,
                               params=model.param_dict(pl))
    y = y.tolist()
    n = len(y)
    # Initial step (Hairer et al., sec. II.4): h with h |f| ~ 0.01 |y|, at most T.
    sc = [atol + rtol * abs(v) for v in y]
    d0 = math.sqrt(sum((v / c) ** 2 for v, c in zip(y, sc)) / n)
    d1 = math.sqrt(sum((v / c) ** 2 for v, c in zip(k1, sc)) / n)
    h = min(T, 0.01 * d0 / d1 if d0 > 1e-5 and d1 > 1e-5 else 1e-6)
    (a21,), (a31, a32), (a41, a42, a43), (a51, a52, a53, a54), (a61, a62, a63, a64, a65), \
        (a71, _, a73, a74, a75, a76) = _A[1:]
    e1, _, e3, e4, e5, e6, e7 = _E.tolist()
    t, steps = 0.0, 0
    J = model.numeric.raw("J") if equilibrium else None
    next_check, gap = _SETTLE_GAP, _SETTLE_GAP
    # The stages in plain Python floats, unrolled: for a few states this is ~2x faster than
    # numpy's per-call overhead on arrays of two or three entries.
    while t < T:
        if steps >= max_steps:
            return None
        steps += 1
        h = min(h, T - t)
        k2 = f([v + h * a21 * q1 for v, q1 in zip(y, k1)], pl).tolist()
        k3 = f([v + h * (a31 * q1 + a32 * q2) for v, q1, q2 in zip(y, k1, k2)], pl).tolist()
        k4 = f([v + h * (a41 * q1 + a42 * q2 + a43 * q3) for v, q1, q2, q3 in zip(y, k1, k2, k3)], pl).tolist()
        k5 = f([v + h * (a51 * q1 + a52 * q2 + a53 * q3 + a54 * q4)
                for v, q1, q2, q3, q4 in zip(y, k1, k2, k3, k4)], pl).tolist()
        k6 = f([v + h * (a61 * q1 + a62 * q2 + a63 * q3 + a64 * q4 + a65 * q5)
                for v, q1, q2, q3, q4, q5 in zip(y, k1, k2, k3, k4, k5)], pl).tolist()
        y_new = [v + h * (a71 * q1 + a73 * q3 + a74 * q4 + a75 * q5 + a76 * q6)
                 for v, q1, q3, q4, q5, q6 in zip(y, k1, k3, k4, k5, k6)]  # the 5th-order solution
        k7 = f(y_new, pl).tolist()
        err = math.sqrt(sum([(h * (e1 * q1 + e3 * q3 + e4 * q4 + e5 * q5 + e6 * q6 + e7 * q7)
                              / (atol + rtol * max(abs(v), abs(w)))) ** 2
                             for v, w, q1, q3, q4, q5, q6, q7 in zip(y, y_new, k1, k3, k4, k5, k6, k7)]) / n)
        if not math.isfinite(err):  # NaN from the field (outside its domain): a smaller step
            h *= 0.2
            if h < 1e-14 * max(1.0, t):
                raise IntegrationError("state is not finite", t=t, state=np.array(y), params=model.param_dict(pl))
            continue
        if err <= 1.0:
            if domain is not None and not all(g > 0 for g in domain(y_new, pl)):
                raise IntegrationError(model.domain_violation(np.array(y_new), np.asarray(pl)) or "left the domain",
                                       t=t + h, state=np.array(y), params=model.param_dict(pl))
            t = T if T - (t + h) <= 1e-15 * T else t + h
            y = y_new
            k1 = k7  # first stage of the next step (FSAL)
            h *= min(5.0, 0.9 * err ** -0.2) if err > 0 else 5.0
            if J is not None and steps >= next_check and \
                    max(map(abs, k1)) <= _SETTLE_F * (1.0 + max(map(abs, y))):
                x_eq = settled_equilibrium(model, y, pl, f=f, J=J)
                if x_eq is not None:
                    return x_eq
                next_check, gap = steps + gap, 2 * gap
        else:
            h *= max(0.2, 0.9 * err ** -0.2)
    return None if (equilibrium and certified_only) else np.array(y)


def settled_equilibrium(model, y, p, *, f=None, J=None, newton_steps: int = 8, margin: float = 0.1):
    """The stable equilibrium that the flow from ``y`` converges to, where that is certain; else None.

    Newton's method from ``y`` on ``f(x, p) = 0`` (the model's generated ``f`` and ``J``) must
    converge to ``x*`` (step below ``1e-12 (1 + |x*|)``, inside the model's domain), and
    ``A = J(x*)`` must be stable, shown by the Lyapunov equation ``A^T P + P A = -I`` having a
    symmetric positive definite solution ``P``. Along the flow ``V(e) = e^T P e`` (``e = x - x*``)
    then changes at ``dV/dt = -|e|^2 + 2 e^T P r(e)``, with the remainder
    ``|r(e)| <= L |e|^2 / 2`` where ``|J(x) - A| <= L |x - x*|``, so ``V`` decreases on the ball
    ``|e| < 1 / (L lambda_max(P))``; the flow from ``y`` stays in ``{V <= V(y)}``, inside the ball
    of radius ``R = |y - x*| sqrt(lambda_max / lambda_min)``. ``L`` is estimated from ``J`` at ``y``
    and at distance ``R`` from ``x*`` towards ``y``; the certificate asks
    ``L R lambda_max <= margin`` (0.1: ten times inside the ball, which covers an estimate of
    ``L`` that is off by that much). Near a saddle, on a slow transient (a far ``x*``, a large
    ``L R``) or at a weakly stable point (a large ``P``) it fails and the caller integrates on.

    Parameters
    ----------
    model : Model
        A flow.
    y : sequence of float, shape (n,)
        The current state.
    p : sequence of float, shape (m,)
        Parameter vector.
    f, J : callable, optional
        The model's generated ``f`` and ``J`` on lists (default: ``model.numeric.raw``).
    newton_steps : int
        Newton iterations allowed.
    margin : float
        The certificate's safety factor (see above; smaller is stricter).

    Returns
    -------
    numpy.ndarray, shape (n,), or None

    References
    ----------
    H. K. Khalil, *Nonlinear Systems*, 3rd ed., Prentice Hall 2002, sec. 4.3 (Lyapunov's indirect
    method and the estimate of the region of attraction from the quadratic Lyapunov function).
    """
    f = model.numeric.raw("f") if f is None else f
    J = model.numeric.raw("J") if J is None else J
    pl = list(p)
    n = len(y)
    x = np.array(y, float)
    with np.errstate(all="ignore"):
        for _ in range(newton_steps):
            F = np.asarray(f(x.tolist(), pl), float)
            Jx = np.asarray(J(x.tolist(), pl), float).reshape(n, n)
            if not (np.isfinite(F).all() and np.isfinite(Jx).all()):
                return None
            try:
                dx = small_linalg.solve(Jx, F)
            except np.linalg.LinAlgError:
                return None
            x = x - dx
            if np.abs(dx).max() <= 1e-12 * (1.0 + np.abs(x).max()):
                break
        else:
            return None
        if not np.isfinite(x).all() or model.domain_violation(x, np.asarray(pl, float)):
            return None
        A = np.asarray(J(x.tolist(), pl), float).reshape(n, n)
        if not np.isfinite(A).all():
            return None
        # vec(A^T P + P A) = K vec(P), row-major: K[(i, j), (k, l)] = A[k, i] d_jl + d_ik A[l, j]
        eye = np.eye(n)
        K = (A.T[:, None, :, None] * eye[None, :, None, :] + eye[:, None, :, None] * A.T[None, :, None, :])
        try:
            P = small_linalg.solve(K.reshape(n * n, n * n), -eye.reshape(-1)).reshape(n, n)
        except np.linalg.LinAlgError:
            return None
        P = 0.5 * (P + P.T)
        lam = np.linalg.eigvalsh(P)
        if not (np.isfinite(lam).all() and lam[0] > 0):
            return None  # not stable (a saddle, a centre, an unstable node)
        e = np.asarray(y, float) - x
        d = math.sqrt(float(e @ e))
        if d == 0.0:
            return x
        R = d * math.sqrt(lam[-1] / lam[0])
        L = 0.0
        for z, dz in ((np.asarray(y, float), d), (x + (R / d) * e, R)):
            D = np.asarray(J(z.tolist(), pl), float).reshape(n, n) - A
            nD = math.sqrt(float(np.sum(D * D)))  # Frobenius >= spectral norm: the larger L
            if not math.isfinite(nD):
                return None
            L = max(L, nD / dz)
        if not L * R * lam[-1] <= margin:
            return None
    return x
