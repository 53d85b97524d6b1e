"""Two-parameter curves of LPC, PD and NS points of periodic orbits (the cycle part of the one formulation).

:class:`CycleCurveProblem` is a :class:`~bifurc.continuation.problem.ZeroProblem`
with unknowns ``u = [x_0 .. x_{N-1}, T, p1]`` and ``lam = p2``: the shooting
system of :class:`~bifurc.periodic.continuation.CycleContinuationProblem`
plus one scalar defining condition ``g = 0`` (a minimally augmented system,
Govaerts 2000; Kuznetsov 2004, sec. 10.3), as :mod:`bifurc.continuation.curves`
does for equilibria and maps:

- ``LPC``: ``g`` is the border scalar of the bordered system
  (:mod:`bifurc.continuation.defining`) on ``A``, the phase-conditioned
  shooting Jacobian in ``(x, T)`` (singular at a fold of cycles);
- ``PD``: the same with ``A`` the cyclic matrix ``Phi_k``/``-I`` closed by
  ``+I`` (``M + I`` for single shooting), singular when a multiplier is -1;
- ``NS``: ``g = prod_{i<j} (mu_i mu_j - 1)`` over the nontrivial multipliers
  (:func:`bifurc.spectrum.ns_test`; a symmetric polynomial of the deflated
  monodromy, so smooth).

The borders start as the singular vectors of the smallest singular value at
the starting point and follow the null vectors point by point; the phase
section starts through the special point and moves with the curve (the
moving Poincaré section of :mod:`bifurc.periodic.continuation`). Both are the
problem's saved state (:meth:`CycleCurveProblem.get_state`). The shooting
rows have exact derivatives (variational equations with parameter
sensitivities); ``g``'s gradient (:meth:`CycleCurveProblem.defining_gradient`)
needs the flow's second derivatives, contracted: by default
(``gradient="directional"``) they are differences of the segments' Jacobians
along one direction (LPC, PD: the null vector ``v``) or ``n - 1`` directions
(NS) per segment (:mod:`bifurc.periodic.second_order`), ``1 + 1`` or ``n``
first-order integrations per segment and Jacobian; ``"exact"`` integrates the
second-order variational equations, ``"fd"`` differences ``g`` itself in every
unknown (``N n + 3`` evaluations of every segment).

Codimension-two points (:func:`bifurc.continuation.curves.multiplier_tests`):
strong resonances R1-R4, LPNS and PDNS on NS curves; LPPD and LPNS on LPC
curves; LPPD and PDNS on PD curves. Their ``data``: ``period``,
``multipliers``, ``curve`` (and ``multiplier``, ``angle`` on NS curves).
"""
from __future__ import annotations

import contextlib
import dataclasses

import numpy as np

from .. import spectrum
from ..errors import IntegrationError
from ..backends import SECOND_ORDER_BACKENDS
from .last_eval import LastEvaluation
from .phase import move_section, phase_functional
from .second_order import (GRADIENTS, DirectionalDerivatives, along_direction, border_vectors, curve_gradient,
                           directional_derivatives, ns_gradient, segment_derivatives)
from .floquet import multipliers as periodic_qr
from ..continuation.branch import Branch, SpecialPoint
from ..continuation.curves import critical_multipliers, multiplier_tests, pair_event, pair_is_complex
from ..continuation.defining import Borders
from ..continuation.engine import PALC, ContinuationOptions, continuation
from ..continuation.problem import PointData, ZeroProblem, basic_violation
from ..newton import NewtonOptions

__all__ = ["CycleCurveProblem", "continue_cycle_curve", "fit_segments", "codim2_tests", "CURVES"]

CURVES = ("LPC", "PD", "NS")
#: default steps of cycle curves (each point costs integrations). ds_max 0.5: the arclength
#: includes the period, which grows by ~ds per step towards a homoclinic loop; at 0.05 the PD
#: curve of AUTO's demo tor took 1985 points to its ends (max_points 200 never reached them),
#: at 0.5 it takes ~270 (analyses/bench/auto_demos.py)
#: Newton with one halving of a step that does not decrease the residual (the engine's default
#: halves up to 8 times, each a full variational evaluation; a corrector that does not descend
#: is cheaper retried from a shorter continuation step: tor demo NS curve 15.3 -> 9.7
#: Jacobians per point, the same curve and ends)
#: noise: the curve's scalar equation (g from the bordered monodromy system, M - I nearly singular)
#: carries round-off of ~1e-10 on long orbits (the tor demo's LPC curve stalls at |F| = 2.7e-10 with
#: steps of 1e-9); a stalled iterate below 1e-9 whose full step is under step_tol is converged.
CYCLE_NEWTON = NewtonOptions(tol=1e-10, step_tol=1e-7, max_iter=10, max_halvings=1, noise=1e-9)
CYCLE_STEPS = {"ds": 0.005, "ds_max": 0.5, "max_points": 500, "newton": CYCLE_NEWTON}


class CycleCurveProblem(ZeroProblem):
    """A curve of ``kind`` ("LPC", "PD" or "NS") in the parameters ``(p1, p2)``.

    Parameters
    ----------
    base : CycleContinuationProblem
        The one-parameter problem the special point was found on (``p1`` is
        its parameter).
    sp : SpecialPoint
        The located special point of ``kind`` on ``base``'s branch.
    second : str
        Name of ``p2``, the continuation parameter of the curve.
    kind : {"LPC", "PD", "NS"}
    fd_step : float
        Relative step of the forward differences of ``g`` (``"fd"``); the largest change of a
        state component along a direction (``"directional"``).
    first_range : (float, float), optional
        Bounds of ``p1``; the curve ends where it leaves them.
    gradient : {"auto", "directional", "exact", "fd"}
        How ``g``'s gradient is computed (module docstring; "auto" is "directional";
        "exact" becomes "fd" on a backend without second-order variational equations).
    moving_phase : bool
        Move the phase section through every accepted point (as
        :class:`~bifurc.periodic.continuation.CycleContinuationProblem` does;
        the row of ``g`` in the stored Jacobian is not refreshed, only the
        phase row and the tangent).
    """

    engine_tests = ()
    #: codimension-two points detected on each kind of curve, and how many multipliers cross there
    CODIM2 = {"LPC": {"LPPD": 1, "LPNS": 2}, "PD": {"LPPD": 1, "PDNS": 2},
              "NS": {"R1": 0, "R2": 0, "R3": 0, "R4": 0, "LPNS": 1, "PDNS": 1}}

    #: the engine steps a cycle curve takes by default (read by continue_curve)
    default_steps = CYCLE_STEPS

    def __init__(self, base: "CycleContinuationProblem", sp: SpecialPoint, second: str, kind: str,
                 fd_step: float = 1e-7, first_range=None, moving_phase: bool = True,
                 gradient: str = "auto"):
        if kind not in CURVES:
            raise ValueError(f"curve kind = {kind!r}; expected one of {CURVES}")
        if gradient not in GRADIENTS + ("auto",):
            raise ValueError(f"gradient = {gradient!r}; expected one of {GRADIENTS + ('auto',)}")
        # "auto": the second derivatives along directions (LPC, PD: 2 first-order integrations
        # per segment and Jacobian, NS: n; forward differences of g take 1 + N n + 3 per
        # segment, the order-2 system ~12 per segment on the capsule; per point on the
        # capsule's curves (analyses/bench/cycle_curves.py) 2-3x less time than either).
        if gradient == "auto":
            gradient = "directional"
        if gradient == "exact" and base.sys.backend.name not in SECOND_ORDER_BACKENDS:
            gradient = "fd"  # rk4 has no second-order flow
        self.gradient = gradient
        if second == base.param_name:
            raise ValueError(f"second parameter {second!r} is the first one; expected another parameter")
        self.base = base
        self.model = base.model
        self.kind_name = kind
        self.kind = f"{kind} curve"
        self.test_names = tuple(self.CODIM2[kind])
        self.crossings = dict(self.CODIM2[kind])
        self.i1 = base.index
        self.i2 = self.model.param_index(second)
        #: the two parameters of the curve: its variational flows differentiate in these only
        self.pair = (self.i1, self.i2)
        self.param_name = second
        self.first_name = base.param_name
        self.param_names = base.param_names
        self._params = (self.model.parameters[self.i1], self.model.parameters[self.i2])
        self.m = base.n  # shooting unknowns (x's and T)
        self.n = self.m + 1
        self.p_fixed = np.asarray(sp.params, float).copy()
        self.u0 = np.append(np.asarray(sp.u, float), sp.params[self.i1])
        self.lam0 = float(sp.params[self.i2])
        self.fd_step = float(fd_step)
        self.first_range = None if first_range is None else (float(first_range[0]), float(first_range[1]))
        # Its own phase section, through the special point (the base problem's
        # section moves along the base branch and may be anywhere by now).
        X = np.asarray(sp.u[:-1], float).reshape(base.N, base.n_states)
        self.phase0 = phase_functional(base.cycle.with_params(self.p_fixed), X[0])
        self.phase = self.phase0
        self.moving_phase = bool(moving_phase)
        self.borders = None
        self._last_eval = LastEvaluation()
        if kind in ("LPC", "PD"):
            e = self._eval(self.u0, self.lam0)
            self.borders = Borders(self._matrix(e["Phis"], self._shoot_jac(e)))

    # -- pieces -------------------------------------------------------------
    def _p(self, p1, lam):
        p = self.p_fixed.copy()
        p[self.i1], p[self.i2] = float(p1), float(lam)
        return p

    def _eval(self, u, lam, params=False):
        """Shooting residual pieces at ``u`` = [x.., T, p1]."""
        b = self.base
        p = self._p(u[-1], lam)
        w = np.asarray(u[:-1], float)
        why = basic_violation(u, lam, zip(self._params, (u[-1], lam)))
        if why:  # outside a parameter's bounds: a failed step, not an error
            raise IntegrationError(why)
        X, T = b.sys.unpack(w)
        ends, Phis, *dp = b.sys.segments_eval(w, p, params=params)
        return {"p": p, "X": X, "T": T, "ends": ends, "Phis": Phis, "dp": dp[0] if dp else None, "w": w}

    def _shoot_jac(self, e):
        """Phase-conditioned shooting Jacobian in (x, T), (m, m)."""
        return self.base.sys.jacobian(e["ends"], e["Phis"], e["p"], self.phase[0])

    def _matrix(self, Phis, shoot_jac):
        """The defining matrix: the shooting Jacobian (LPC) or the cyclic ``Phi_k``/``-I`` closed by ``+I`` (PD)."""
        if self.kind_name == "LPC":
            return shoot_jac
        b = self.base
        n, N = b.n_states, b.N
        A = np.zeros((N * n, N * n))
        for k in range(N):
            r = slice(k * n, (k + 1) * n)
            A[r, k * n:(k + 1) * n] += Phis[k]
            k1 = (k + 1) % N
            A[r, k1 * n:(k1 + 1) * n] += np.eye(n) if k == N - 1 else -np.eye(n)
        return A

    def _g(self, e):
        if self.borders is not None:
            return self.borders.solve(self._matrix(e["Phis"], self._shoot_jac(e)))[2]
        return spectrum.ns_test(self._nontrivial_multipliers(e))

    def _nontrivial_multipliers(self, e):
        """The nontrivial multipliers at an evaluation ``e`` (the trivial one split off by the flow
        direction at every segment start): :func:`~bifurc.periodic.floquet.multipliers`, which on one
        segment is the eigenvalues of ``P^T M P`` without periodic-QR sweeps (2.6 ms of an NS curve's
        4 ms Jacobian on AUTO's tor demo before)."""
        return periodic_qr(list(e["Phis"]), flow_directions=[self.base.sys.f(x, e["p"]) for x in e["X"]]).multipliers

    def defining_gradient(self, u, lam, g0, d=None, e=None):
        """Gradient of ``g`` in ``(u, lam)``: ``(dg/du (n,), dg/dlam)``.

        Exact (``gradient="exact"``: ``d`` the segments' second-order derivatives,
        :mod:`bifurc.periodic.second_order`, ``-w^T dA v`` for LPC and PD, the
        derivative of the pair product for NS), with ``-w^T dA v`` from the
        derivatives of the segments along ``v`` (``gradient="directional"``: ``d`` a
        :class:`~bifurc.periodic.second_order.DirectionalDerivatives`, one extra
        integration per segment; on NS curves ``n - 1``, along directions the gradient
        itself picks), or by forward differences (each needs the flow's
        Jacobian at a shifted point: n + 3 extra evaluations of every segment per Jacobian).
        """
        if d is not None:
            num = self.model.numeric
            if self.kind_name == "NS":
                along = None
                if isinstance(d, DirectionalDerivatives):
                    sys_, h = self.base.sys, e["T"] / self.base.N

                    def along(s, direction):
                        return along_direction(sys_, e["X"][s], h, e["p"], self.pair, e["Phis"][s], e["dp"][s],
                                               direction, self.fd_step)
                grad = ns_gradient(d, e["X"], e["p"], num.J, num.Jp, self.base.sys.f, along=along)
            else:
                A = self._matrix(e["Phis"], self._shoot_jac(e))
                _, v, w = border_vectors(A, self.borders.b, self.borders.c)
                grad = curve_gradient(self.kind_name, d, e["p"], v, w, num.J, num.Jp, self.base.sys.f)
            return np.asarray(grad[:self.m + 1], float), float(grad[self.m + 1])
        z = np.append(np.asarray(u, float), lam)
        grad = np.zeros(self.n + 1)
        for j in range(self.n + 1):
            h = self.fd_step * (1.0 + abs(z[j])) if j >= self.m - 1 else self.fd_step
            zj = z.copy()
            zj[j] += h
            grad[j] = (self._g(self._eval(zj[:-1], zj[-1])) - g0) / h
        return grad[:-1], float(grad[-1])

    # -- the zero problem -----------------------------------------------------
    def residual_jacobian(self, u, lam):
        u = np.asarray(u, float)
        state = (self.borders.b, self.borders.c) if self.borders is not None else ()
        key = LastEvaluation.key(u, [lam], *self.phase, *state, self.p_fixed)  # each walk's start: twice
        hit = self._last_eval.get(key)
        if hit is None:
            hit = self._residual_jacobian(u, lam)
            self._last_eval.put(key, hit)
        return hit

    def _residual_jacobian(self, u, lam):
        b = self.base
        d = None
        if self.gradient == "exact":  # one second-order integration per segment: rows and g's gradient
            p = self._p(u[-1], lam)
            why = basic_violation(u, lam, zip(self._params, (u[-1], lam)))
            if why:
                raise IntegrationError(why)
            d = segment_derivatives(b.sys, u[:-1], p, self.pair)
            X, T = b.sys.unpack(u[:-1])
            e = {"p": p, "X": X, "T": T, "ends": d.ends, "Phis": d.Phis, "dp": d.dp, "w": u[:-1]}
        else:  # the sensitivities of the two parameters only (dp: (N, n, 2), in pair order)
            e = self._eval(u, lam, params=self.pair)
        c, x_ref = self.phase
        if self.gradient == "directional" and self.borders is not None:
            # LPC, PD: g, v, w from one bordered solve, then dA along v
            A = self._matrix(e["Phis"], self._shoot_jac(e))
            v, _, g = self.borders.solve(A)
            d = directional_derivatives(b.sys, e["w"], e["p"], self.pair, e["ends"], e["Phis"],
                                        e["dp"], v[:b.N * b.n_states], step=self.fd_step)
        else:
            g = self._g(e)
            if self.gradient == "directional":  # NS: the directions come out of the gradient itself
                d = DirectionalDerivatives(e["ends"], e["Phis"], e["dp"], None, None, None, self.pair, b.N)
        F = np.concatenate((b.sys.matching(e["w"], e["ends"]), [c @ (e["X"][0] - x_ref)], [g]))
        J = np.zeros((self.n, self.n))
        J[:self.m, :self.m] = self._shoot_jac(e)
        J[:self.m - 1, self.m] = e["dp"][:, :, 0].reshape(-1)  # d/dp1
        Jl = np.zeros(self.n)
        Jl[:self.m - 1] = e["dp"][:, :, 1].reshape(-1)  # d/dlam
        J[-1], Jl[-1] = self.defining_gradient(u, lam, g, d, e)
        return F, J, Jl

    def reset(self):
        self.phase = self.phase0
        if self.borders is not None:
            self.borders.reset()

    def update(self, point: PointData):
        moved = False
        if self.moving_phase and not self._phase_shift_dominates(point):
            phase = move_section(self.base.sys, point, self.params(point.u, point.lam), self.m - 1)
            if phase is not None:
                self.phase, moved = phase, True
        if self.borders is not None:
            # borders at the current null vectors (point.Ju holds the phase row of the new section)
            Phis = self.base.sys.factors_from_jacobian(point.Ju[:self.m, :self.m])
            self.borders.adapt(self._matrix(Phis, point.Ju[:self.m, :self.m]))
        return moved

    def _phase_shift_dominates(self, point: PointData) -> bool:
        """Whether moving the section through ``point`` would turn its tangent by more than ~17 degrees.

        :func:`~bifurc.periodic.phase.move_section` takes the phase shift along the orbit out of the
        tangent. Where the curve's motion is mostly that shift (near a cusp of cycles, where ``x_0``
        slides along the orbit faster than the orbit changes), the new tangent turns so far from the
        old one that the engine rejects every step as too sharp, down to the minimum step (AUTO's demo
        plp from the run layer: 1900 points at s = 58.8232). The section is then kept for this point.
        """
        b = self.base.sys
        n = b.n
        X, _ = b.unpack(np.asarray(point.u[:b.size], float))
        p = self.params(point.u, point.lam)
        fs = [np.asarray(b.f(x, p), float) for x in X]
        nf = float(np.linalg.norm(fs[0]))
        if not (np.isfinite(nf) and nf > 0):
            return False
        t = np.asarray(point.tangent, float)
        shift_norm = float(np.sqrt(sum(float(f @ f) for f in fs)))
        part = abs(float(fs[0] @ t[:n])) / nf ** 2 * shift_norm
        return part > 0.3 * float(np.linalg.norm(t))

    def get_state(self) -> dict:
        state = {"phase": [np.array(self.phase[0], float), np.array(self.phase[1], float)]}
        if self.borders is not None:
            state["borders"] = self.borders.get_state()
        return state

    def set_state(self, state: dict) -> None:
        if not state:
            return
        self.phase = (np.array(state["phase"][0], float), np.array(state["phase"][1], float))
        if self.borders is not None and "borders" in state:
            self.borders.set_state(state["borders"])

    def unknown_bounds(self):
        """The first parameter's range (``u[-1]``): the curve ends there as at ``lam``'s bounds."""
        if self.first_range is None:
            return ()
        return ((self.n - 1, self.first_range[0], self.first_range[1], self.first_name),)

    def domain_violation(self, u, lam):
        return (basic_violation(u, lam, zip(self._params, (u[-1], lam)))
                or self.base.sys.orbit_violation(u[:-1], self._p(u[-1], lam)))

    def state(self, u):
        return np.asarray(u[:self.base.n_states], float)

    def params(self, u, lam):
        return self._p(u[-1], lam)

    # -- spectrum and codimension-two points ---------------------------------------
    def eigenvalues(self, point: PointData):
        b = self.base
        n, N = b.n_states, b.N
        Phis = b.sys.factors_from_jacobian(point.Ju)
        X = np.asarray(point.u[:N * n]).reshape(N, n)
        p = self.params(point.u, point.lam)
        return periodic_qr(Phis, flow_directions=[b.sys.f(x, p) for x in X]).multipliers

    def stability_counts(self, point: PointData, exclude: int = 0):
        mu = np.asarray(point.eigenvalues, complex)
        rest = np.delete(mu, critical_multipliers(self.kind_name, mu))
        return spectrum.stability_counts(rest, "map", exclude)

    def test_functions(self, point: PointData):
        vals = codim2_tests(self.kind_name, point.eigenvalues)
        return np.array([vals[name] for name in self.test_names])

    def ends(self, previous: PointData, point: PointData):
        """The curve's cycles collapse onto an equilibrium inside the step: end at the codimension-two
        point of its Hopf curve (:func:`~bifurc.periodic.collapse.collapse_end`), else None."""
        from .collapse import collapse_end
        return collapse_end(self, previous, point)

    def accept_special(self, kind, point: PointData):
        mu = np.asarray(point.eigenvalues, complex)
        if kind in ("R1", "R2", "R3", "R4") and abs(codim2_tests(self.kind_name, mu)[kind]) > 1e-3:
            # the trace t = mu_1 + mu_2 changed sign across a step without a zero on it (a step over the
            # sharp turn of a torus curve at its R1 point: t - 2 = 2.3e-3 at the 'located' point)
            return False, {"unconfirmed": True}
        if pair_event("map", self.kind_name, kind) and not pair_is_complex(
                "map", np.delete(mu, critical_multipliers(self.kind_name, mu))):
            return False, {"neutral_saddle": True}
        data = {"period": float(point.u[-2]), "multipliers": mu.copy(), "curve": self.kind_name}
        if self.kind_name == "NS":
            data.update(spectrum.ns_data(mu) or {})
        return True, data


def codim2_tests(kind, mu) -> dict:
    """Codimension-two tests on a ``kind`` ("LPC", "PD", "NS") curve from the nontrivial multipliers.

    See :func:`bifurc.continuation.curves.multiplier_tests` (LPC curves are fold curves of the
    cycles' Poincaré map). Cusp of cycles and generalised flip need normal-form coefficients
    and are not detected on cycle curves.
    """
    return multiplier_tests("LP" if kind == "LPC" else kind, mu)


def fit_segments(base: "CycleContinuationProblem", sp: SpecialPoint, policy=None):
    """``(base, sp)`` on the shooting segments ``sp``'s own orbit needs, where ``base`` has more.

    A branch of :func:`~bifurc.periodic.segments.continue_cycle_adaptive` hands over the problem
    of its last piece, with the segments of its farthest orbit (AUTO's demo tor: 2000 points
    spiralling into a Shilnikov loop, many segments); its rows, special points included, are
    re-meshed to them. A curve through a mildly unstable orbit on that mesh costs every segment at
    every point, and its arclength (over all mesh points) takes more steps: the tor demo's NS curve
    took 934 points at 130 ms each. The count is :func:`~bifurc.periodic.segments.segments_for` the
    point's own segment matrices (never more than ``base.N``); the point is re-meshed by
    integrating from the old mesh (the curve's first correction polishes it).
    """
    from .segments import SegmentPolicy, _problem_with, segments_for
    if base.N == 1:
        return base, sp
    p = np.asarray(sp.params, float)
    w = np.asarray(sp.u, float)
    _, Phis, *_ = base.sys.segments_eval(w, p)
    k = segments_for(Phis, policy or SegmentPolicy())
    if k >= base.N:
        return base, sp
    new = _problem_with(base, w, float(sp.lam), k, None)
    u = np.asarray(new.u0, float)
    return new, SpecialPoint(sp.kind, u, sp.lam, u[:base.n_states].copy(), p.copy(), sp.index, dict(sp.data))


def continue_cycle_curve(base: "CycleContinuationProblem", sp: SpecialPoint, second: str, *,
                         first_range=None, second_range=None, method: PALC = PALC(),
                         options: ContinuationOptions | None = None, gradient: str = "auto",
                         **option_kw) -> Branch:
    """Continue the LPC, PD or NS point ``sp`` (its ``kind``) in ``(base.param_name, second)``.

    Parameters
    ----------
    base : CycleContinuationProblem
        The problem whose branch holds ``sp``.
    sp : SpecialPoint
    second : str
        The second parameter (the curve's continuation parameter ``lam``).
    first_range, second_range : (float, float), optional
        Bounds of the two parameters (the curve ends where it leaves them).
    method, options
        Default options (``CYCLE_STEPS``): both directions, ``ds = 0.005``, ``ds_max = 0.5``,
        500 points, ``CYCLE_NEWTON``; ``option_kw`` override them. Given ``options`` with the
        engine's default Newton options get ``CYCLE_NEWTON``.
    gradient : {"auto", "directional", "exact", "fd"}
        How the gradient of the defining function is computed (see
        :class:`CycleCurveProblem`).

    Returns
    -------
    Branch
        ``kind`` ``"LPC curve"`` etc.; ``params`` hold both parameters along
        the curve, ``u[:, -2]`` the period, ``u[:, -1]`` the first parameter.
    """
    from ..continuation.curves import default_options
    if options is None:
        options = default_options(second_range, dict(CYCLE_STEPS, **option_kw))
    elif options.newton == ContinuationOptions().newton:  # the engine's default: the curves' own
        options = dataclasses.replace(options, newton=CYCLE_NEWTON)
    # every variational flow of the curve (its Jacobians, the directional second derivatives, the
    # segments' fit, Phi-only flows) differentiates in the curve's two parameters: one compiled
    # integrator (heyoka; 18 instead of 30 equations on the capsule, with its 6 parameters)
    pair = (base.index, base.model.param_index(second)) if second in base.model.param_names else None
    scope = base.sys.backend.variational_set(pair) if pair and pair[0] != pair[1] else contextlib.nullcontext()
    with scope:
        base, sp = fit_segments(base, sp)
        prob = CycleCurveProblem(base, sp, second, sp.kind, first_range=first_range, gradient=gradient)
        branch = continuation(prob, method, options)
    branch.kind = prob.kind
    return branch
