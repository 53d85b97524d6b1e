"""Where the cycles of a two-parameter curve collapse onto an equilibrium: the curve's end.

A curve of folds (LPC) or torus points (NS) of cycles is born where its cycles shrink to zero
amplitude at a codimension-two point of an equilibrium's Hopf curve: the Bautin point ``GH``
(LPC curves), the zero-Hopf point ``ZH`` and the double-Hopf point ``HH`` (NS curves); Kuznetsov,
*Elements of Applied Bifurcation Theory* (3rd ed., 2004), secs. 8.3, 8.5 and 8.6. Continued
there, a curve of cycles steps past the collapse (its orbits are not defined at zero amplitude)
and comes back over the same parameters: AUTO's demo tor's NS curve turned at its zero-Hopf
point (rn, be) = (-0.6, 0.6) at an amplitude of 4e-3 and walked the 31 points back to
rn = -0.9 along itself (on the mirror orbits of the model's symmetry).

:func:`collapse_end` reads a step of such a curve: where its orbits are small, turn back in the
parameters (or come out on the other side of the equilibrium) and circle an equilibrium at the
period of its Hopf pair, the curve ends there, at the codimension-two point of that
equilibrium's Hopf curve (continued by :func:`bifurc.continuation.curves.continue_curve` in a
window about the step; its ``GH``, ``ZH`` or ``HH`` point nearest the step), status ``HOPF``.
"""
from __future__ import annotations

import numpy as np

from ..results import Status

__all__ = ["collapse_end", "COLLAPSE_AMPLITUDE", "HOPF_PERIOD_TOL"]

#: An orbit counts as small where ``|f(x_0)| T / (2 pi)`` (its radius where it is nearly a circle)
#: is below this fraction of ``1 + max |x_0|``, as for branches (the tor demo's NS curve: 4.4e-3 at
#: its turn; the Bautin normal form's LPC curve r^2 = c / 2 turns at c = 0 within a step from
#: r = 0.15). That alone does not end a curve: its step must turn back in the parameters (or come
#: out on the other side of the equilibrium), circle an equilibrium at its Hopf period, and that
#: equilibrium's Hopf curve must hold the curve's codimension-two point near the step.
COLLAPSE_AMPLITUDE = 0.2
#: The period of a collapsing orbit is that of the equilibrium's Hopf pair, 2 pi / omega, to this
#: relative tolerance (tor: T = 9.9326 at the turn, 2 pi / sqrt(0.4) = 9.9346 at the zero-Hopf point).
HOPF_PERIOD_TOL = 0.05
#: The codimension-two points of a Hopf curve that each kind of cycle curve ends at.
ENDS_AT = {"LPC": ("GH",), "NS": ("ZH", "HH")}


def _radius(curve, point):
    b = curve.base.sys
    X, T = b.unpack(np.asarray(point.u[:b.size], float))
    f = np.asarray(b.f(X[0], curve.params(point.u, point.lam)), float)
    return float(np.linalg.norm(f)) * float(T) / (2 * np.pi), X[0], f, float(T)


def collapse_end(curve, previous, point):
    """``(Status.HOPF, message, SpecialPoint)`` where the cycles of ``curve`` collapse onto an
    equilibrium inside the step ``previous -> point``; else None.

    Parameters
    ----------
    curve : CycleCurveProblem
        An LPC or NS curve (a PD curve's cycles do not collapse onto an equilibrium).
    previous, point : PointData
        The step's ends (``u = [x.., T, p1]``, ``lam = p2``).

    Returns
    -------
    tuple or None
        The special point has the kind of the Hopf curve's point (``GH`` for an LPC curve, ``ZH``
        or ``HH`` for an NS curve), ``u`` the equilibrium on every mesh point with the Hopf period and ``p1``,
        ``lam`` its ``p2``; data ``equilibrium``, ``omega``, ``period``, ``reason``, ``located``.
        None where the step does not collapse, or the Hopf curve holds no such point near it.
    """
    if curve.kind_name not in ENDS_AT:
        return None
    aP, xP, fP, TP = _radius(curve, previous)
    aQ, xQ, fQ, TQ = _radius(curve, point)
    scale = 1.0 + max(float(np.max(np.abs(xP))), float(np.max(np.abs(xQ))))
    if not min(aP, aQ) <= COLLAPSE_AMPLITUDE * scale:
        return None
    tP = np.asarray(previous.tangent, float)[-2:]  # (p1, p2) parts of the tangents
    tQ = np.asarray(point.tangent, float)[-2:]
    if not (fP @ fQ < 0 or tP @ tQ < 0):
        return None
    small, x_small, T_small = (previous, xP, TP) if aP <= aQ else (point, xQ, TQ)
    p_small = curve.params(small.u, small.lam)
    # the equilibrium the orbit circles: Newton from the orbit's mean. Near a zero-Hopf point there are
    # others close by (tor: the pair born at the fold of its symmetric equilibria, 0.01 from the origin,
    # which Newton from the mean of the two x_0 found), with Hopf pairs of the same period.
    eq = _equilibrium(curve.model, _orbit_mean(curve, small), p_small)
    if eq is None:
        return None
    w = _hopf_frequency(curve.model, eq, p_small, T_small)
    if w is None or not abs(2 * np.pi / w - T_small) <= HOPF_PERIOD_TOL * T_small:
        return None
    sp = _codim2_on_hopf_curve(curve, previous, point, eq, ENDS_AT[curve.kind_name], T_small)
    if sp is None:  # no such point near: a turn of the curve with small orbits (it goes on)
        return None
    names = (curve.first_name, curve.param_name)
    p1, p2, x, omega, kind, located = sp
    period = 2 * np.pi / omega
    N = curve.base.N
    u = np.concatenate([np.tile(x, N), [period, p1]])
    params = curve.params(u, p2)
    from ..continuation import SpecialPoint
    data = {"equilibrium": np.asarray(x, float).copy(), "omega": float(omega), "period": float(period),
            "reason": "the cycles shrink onto the equilibrium", "located": bool(located)}
    sp = SpecialPoint(kind, u, p2, np.asarray(x, float).copy(), np.asarray(params, float), 0, data)
    state = ", ".join(f"{v:.10g}" for v in x)
    msg = (f"the cycles shrank onto the equilibrium ({state}) at its {kind} point ({names[0]}, {names[1]}) = "
           f"({p1:.10g}, {p2:.10g})")
    return Status.HOPF, msg, sp


def _orbit_mean(curve, point, samples: int = 64):
    """The mean of ``point``'s orbit over its period (``samples`` equally spaced times, one integration)."""
    b = curve.base.sys
    X, T = b.unpack(np.asarray(point.u[:b.size], float))
    ts = np.linspace(0.0, float(T), samples, endpoint=False)
    tr = b.backend.trajectory(X[0], (0.0, float(T)), curve.params(point.u, point.lam), t_eval=ts, **b.tol)
    return np.asarray(tr.x, float).mean(axis=0)


def _equilibrium(model, x0, p, tol=1e-12, max_iter=30):
    """Newton on ``f(x, p) = 0`` from ``x0``: the equilibrium, or None where it does not converge."""
    x = np.asarray(x0, float).copy()
    for _ in range(max_iter):
        f = model.rhs(x, p)
        if not np.all(np.isfinite(f)):
            return None
        if np.max(np.abs(f)) <= tol * (1 + np.max(np.abs(x))):
            return x
        try:
            x = x - np.linalg.solve(model.jacobian(x, p), f)
        except np.linalg.LinAlgError:
            return None
    return x if np.max(np.abs(model.rhs(x, p))) <= 1e-9 * (1 + np.max(np.abs(x))) else None


def _hopf_frequency(model, x, p, period):
    """``omega > 0`` of the complex eigenvalue of ``J(x, p)`` whose ``2 pi / omega`` is nearest
    ``period``, or None (no complex pair). Near a double-Hopf point both pairs are near the
    imaginary axis: the cycles' own is the one at their period."""
    ev = np.linalg.eigvals(model.jacobian(x, p))
    cx = ev[ev.imag > 1e-9 * (1 + np.abs(ev))]
    if not len(cx):
        return None
    return float(cx[np.argmin(np.abs(2 * np.pi / cx.imag - period))].imag)


def _codim2_on_hopf_curve(curve, previous, point, x_eq, kinds, period):
    """The point of ``kinds`` on the equilibrium's Hopf curve nearest the step ``previous -> point``:
    ``(p1, p2, x, omega, kind, True)``, or None. The Hopf curve starts at the equilibrium's Hopf point
    in ``p1`` at the smaller orbit's ``p2`` and is followed in a window about the step, widened tenfold
    twice where it holds no such point (the cycles' amplitude grows like the square root of the
    distance from it: the step may end well short of it)."""
    from ..continuation import PALC, ContinuationOptions, continuation
    from ..continuation.curves import continue_curve
    from ..continuation.equilibria import EquilibriumProblem
    from ..errors import BifurcError
    model = curve.model
    p1n, p2n = curve.first_name, curve.param_name
    a = np.array([previous.u[-1], previous.lam], float)
    b = np.array([point.u[-1], point.lam], float)
    mid = 0.5 * (a + b)
    base = np.asarray(curve.params(point.u, point.lam), float)
    for widen in (10.0, 100.0, 1000.0):
        pad = widen * (np.abs(b - a) + 1e-7 * (1 + np.abs(mid)))
        lo1, hi1 = mid[0] - pad[0], mid[0] + pad[0]
        lo2, hi2 = mid[1] - pad[1], mid[1] + pad[1]
        try:
            eqp = EquilibriumProblem(model, p1n, base, x_eq)
            br = continuation(eqp, PALC(), ContinuationOptions(direction=0, lam_min=lo1, lam_max=hi1,
                                                               ds=(hi1 - lo1) / 50, ds_max=(hi1 - lo1) / 10,
                                                               max_points=200))
            hbs = br.points_of("HB")
            if not hbs:
                continue
            hb = min(hbs, key=lambda s: abs(s.lam - mid[0]))
            hc = continue_curve(eqp, hb, p2n, first_range=(lo1, hi1), second_range=(lo2, hi2),
                                options=ContinuationOptions(direction=0, lam_min=lo2, lam_max=hi2,
                                                            ds=(hi2 - lo2) / 100, ds_max=(hi2 - lo2) / 10,
                                                            max_points=400))
        except (BifurcError, ValueError, np.linalg.LinAlgError):
            continue
        found = [s for s in hc.special_points if s.kind in kinds]
        if found:
            s = min(found, key=lambda s: float(np.hypot(*((np.array([s.u[-1], s.lam]) - mid) / (pad + 1e-300)))))
            x = np.asarray(s.state, float)
            omega = _hopf_frequency(model, x, np.asarray(s.params, float), period)
            if omega is None:
                continue
            return float(s.u[-1]), float(s.lam), x, float(omega), s.kind, True
    return None
