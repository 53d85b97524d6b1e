"""One-parameter continuation of periodic orbits on the generic engine; LPC, PD, NS.

:class:`CycleContinuationProblem` is a :class:`~bifurc.continuation.ZeroProblem`
with unknowns ``u = [x_0, ..., x_{N-1}, T]`` (the shooting points and the
period, as in :class:`~bifurc.periodic.shooting.ShootingSystem`) and ``lam``
one named parameter. The residual is the shooting system with a linear
phase condition ``c . (x_0 - x_ref) = 0``, a *moving Poincaré section*: after
every accepted point (the engine's :meth:`~bifurc.continuation.ZeroProblem.update`
hook) the section passes through that point's ``x_0`` with normal
``c = f(x_0) / |f(x_0)|``, so the next orbit is pinned where the last one
crossed it transversally, however much the orbits change along the branch
(Doedel, Keller and Kernévez 1991, sec. 4; the shooting form of AUTO's
integral phase condition). Each walk starts from the initial section
(:func:`phase_functional`):

- orbits that wind around angles: ``c`` along the winding shift
  ``sum_i m_i P_i e_i`` (for a single rotating angle, the section
  ``x_k = const``, which every such orbit crosses: a global section);
- closed orbits: ``c = f(x_ref)`` at the start, or, for a family born at a
  Hopf point, the plane through the equilibrium spanned by ``Re q`` and the
  normal ``Im q``, which orbits around the equilibrium keep crossing.

Locked families on a torus are closed loops modulo the angle periods (and
the phase): :meth:`CycleContinuationProblem.closes` tells the engine when
the branch is back at its first orbit, so the engine ends it there (status
``CLOSED``).

Jacobians are exact (variational equations with parameter sensitivities).

Special points (Kuznetsov 2004, sec. 10.3.2; test functions on the
nontrivial multipliers ``mu_i``, the trivial one split off exactly):

- ``LPC`` fold of cycles: the ``lam`` component of the tangent, confirmed by
  a multiplier 1 (a turn without one is a tangency of the orbit with the
  phase section, rejected);
- ``PD`` period doubling: ``prod_i (mu_i + 1)``;
- ``NS`` torus (Neimark-Sacker): ``prod_{i<j} (mu_i mu_j - 1)``; real pairs
  with ``mu_i mu_j = 1`` (neutral saddles) are rejected.

Every special point's ``data`` has ``period`` and ``multipliers``
(nontrivial, complex); NS also ``multiplier`` and ``angle`` (the argument
of the critical multiplier, radians: ``angle / 2 pi`` is the rotation number
of the torus born there), PD ``multiplier`` (:mod:`bifurc.spectrum`'s keys).
"""
from __future__ import annotations

import dataclasses

import numpy as np

from .. import spectrum
from ..continuation import (PALC, Branch, ContinuationOptions, PointData, SpecialPoint, ZeroProblem,
                            continuation, switch_branch)
from ..continuation.problem import basic_violation
from ..continuation.tests import refine_bp, refined_data, start_crossing
from ..errors import BifurcError, IntegrationError, StartFailed
from ..results import Status
from .corrector import chord_correct
from .cycles import CycleProblem, PeriodicOrbit
from .floquet import multipliers as periodic_qr, orbit_factors
from .last_eval import LastEvaluation
from .locate import locate_zero_secant
from .predictor import extrapolated_start, interpolated_start
from .roundoff import parameter_resolution
from .phase import MovingSectionState, move_section, phase_functional
from .shooting import ShootingSystem

__all__ = ["CycleContinuationProblem", "continue_cycle", "switch_at_pd", "phase_functional", "start_at_hopf",
           "distance_to_orbit", "finish_cycle_branch", "move_section"]


class CycleContinuationProblem(MovingSectionState, spectrum.MultiplierStability, ZeroProblem):
    """Periodic orbits of ``problem.model`` continued in the parameter ``param``.

    Parameters
    ----------
    problem : CycleProblem
        Model, starting parameters and winding.
    param : str
        Continuation parameter (its value in ``problem.p`` is ``lam0``).
    orbit : PeriodicOrbit
        A converged orbit at the starting parameters (its mesh gives ``u0``;
        its segment count ``N``).
    phase : (c, x_ref), optional
        Initial phase condition (default :func:`phase_functional` at ``orbit.x0``).
    integrator : dict
        Backend tolerances.
    moving_phase : bool
        Move the phase section through every accepted point (default); False
        keeps ``phase`` for the whole branch.

    Attributes
    ----------
    phase : (c, x_ref)
        The phase condition in use now (it moves along a branch).
    phase0 : (c, x_ref)
        The initial one, restored before every walk (:meth:`reset`).
    """

    kind = "periodic orbit"
    engine_tests = ("BP",)
    test_names = ("LPC", "PD", "NS")
    crossings = {"LPC": 1, "PD": 1, "NS": 2, "BP": 1}
    #: special points located in fewer corrected orbits than by regula falsi (:mod:`bifurc.periodic.locate`)
    locate_zero = staticmethod(locate_zero_secant)

    def __init__(self, problem: CycleProblem, param: str, orbit: PeriodicOrbit, phase=None, integrator=None,
                 moving_phase: bool = True):
        self.cycle = problem
        self.model = problem.model
        self.param_name = param
        self.index = self.model.param_index(param)
        self.param_names = tuple(self.model.param_names)
        self._param = self.model.parameters[self.index]
        mesh = np.atleast_2d(np.asarray(orbit.mesh, float))
        self.N = mesh.shape[0]
        self.sys = ShootingSystem(problem, self.N, integrator)
        self.n_states = problem.n
        self.n = self.sys.size
        self.u0 = self.sys.pack(mesh, orbit.period)
        self.lam0 = float(problem.p[self.index])
        phase = phase_functional(problem, mesh[0]) if phase is None else phase
        self.phase0 = (np.asarray(phase[0], float).copy(), np.asarray(phase[1], float).copy())
        self.phase = self.phase0
        self.moving_phase = bool(moving_phase)
        self._start_orbit = None  # (start point, samples of its orbit) for closes()
        self._stall = None  # (lam, T, steps in a row that did not resolve lam, T where they began)
        self._vertical = None  # (lam, T, steps in a row that did not resolve lam, least and largest T over them)
        self._last_eval = LastEvaluation()
        self._flows = {}  # (u, lam, base parameters) -> f at the mesh points (see flow_at_mesh)

    # -- the zero problem -------------------------------------------------------
    #: Orbits whose flow directions :meth:`flow_at_mesh` keeps (a step reads its two ends and the two
    #: points before them).
    FLOWS_KEPT = 8
    #: A walk ends (``UNRESOLVED``; :func:`finish_cycle_branch` then reads that end for a homoclinic
    #: loop) after at least ``STALLED_STEPS`` steps in a row whose parameter change is below
    #: :func:`parameter_resolution` while the period grows, once the period is ``STALLED_GROWTH``
    #: times the one where that began. Near a saddle loop ``lam - lam* ~ exp(-lambda T)`` stops
    #: changing in double precision, and the walk went on at one ``lam`` until its point budget (a
    #: torqued pendulum's rotations: 507 of 599 points at ``lam*`` to 1e-12, 40 s, 97 false PD points
    #: from T = 117 on, where the orbits pass the saddle within exp(-lambda T)). The longer orbits still
    #: approach the loop in the state: the BT normal form's fixed-period homoclinic curve from the
    #: last orbit is 5.8e-8 off at b2 = -0.3 ending after 5 such steps (T = 45.4), 6.3e-11 at 1.4x
    #: (T = 60.9, 36 steps); false PD points began at 1.56x (T = 67.7).
    STALLED_STEPS = 5
    STALLED_GROWTH = 1.4
    #: A walk ends ``VERTICAL`` after ``VERTICAL_STEPS`` steps in a row whose parameter change is below
    #: :func:`parameter_resolution` while the period stays within a relative ``VERTICAL_PERIOD`` (the
    #: orbits move, the parameter and the period do not): a vertical family, such as the circles of a
    #: linear centre (van der Pol's Hopf point at mu = 0, where every orbit of x'' + x = 0 is periodic
    #: with period 2 pi). The walk went on along it to its point budget (2000 points, 5 s), at a
    #: parameter that moved by 1e-17..1e-12 at random, and its LPC test (the tangent's parameter
    #: component, rounding noise about 0) changed sign at most steps: ~1300 LPC points at mu ~ 1e-17.
    #: The LPC points located inside that stretch are dropped (:func:`finish_cycle_branch`): a fold is a
    #: turn of the parameter, and it did not move by more than the orbits determine it. A family near
    #: a saddle loop stalls with a growing period (``UNRESOLVED``, above), by 1e-3 of it within 2 steps
    #: of 0.2 at T = 60.
    VERTICAL_STEPS = 5
    VERTICAL_PERIOD = 1e-3
    #: ... and the walk moves the orbits, not the period: at most ``VERTICAL_TANGENT`` of the unit
    #: tangent at both ends of the step is the period's (van der Pol's centre: 1e-12). Adler's orbits
    #: approaching their saddle-node at nu = 1 (T -> infinity) reached T = 404 under the steps of up
    #: to 0.4, where corrections failed and the steps fell to 1.5e-6 of arclength, all of it the
    #: period's (a tangent 1 in T): the parameter and the period (to 4e-9 of it) did not move over 5
    #: of them, and the family ended VERTICAL, 'such as a centre'.
    VERTICAL_TANGENT = 0.5
    #: ... and the parameter's share of it at most ``VERTICAL_LAM_TANGENT``, rounding: van der Pol's
    #: centre 5e-13 (2.7e-12 at ds_max 0.6). Stuart-Landau's cycles r = sqrt(mu) started at r = 1e-6
    #: with ``--ds 1e-7`` moved mu by r h ~ 1e-13 a step, below :func:`parameter_resolution`, along a
    #: tangent of 1.2e-6 in mu: both ends were VERTICAL ('such as a centre') after 8 points, at the
    #: non-degenerate Hopf point mu = 0 (l1 = -1) and at mu = 7e-12 on the way to the range's end.
    VERTICAL_LAM_TANGENT = 1e-9

    def flow_at_mesh(self, u, lam) -> list:
        """``f(x_k)`` (n,) at every mesh point of ``u`` at ``lam``: N read-only arrays.

        Every accepted point's ``f(x_0)`` is read six times (its domain check, multipliers, the
        ends test of two steps, the section moved through it, the start of two later steps), each
        ``f`` ~10 us on the capsule: the last :attr:`FLOWS_KEPT` orbits' are kept, under the bytes of
        what they depend on (the same numbers as evaluating again).
        """
        u = np.asarray(u, float)
        key = (u.tobytes(), float(lam), self.cycle.p.tobytes())
        fs = self._flows.get(key)
        if fs is None:
            X, _ = self.sys.unpack(u)
            p = self._p(lam)
            fs = [self.sys.f(x, p) for x in X]
            for v in fs:
                v.flags.writeable = False  # shared by the callers
            if len(self._flows) >= self.FLOWS_KEPT:
                del self._flows[next(iter(self._flows))]  # the oldest
            self._flows[key] = fs
        return fs

    def _p(self, lam):
        p = self.cycle.p.copy()
        p[self.index] = float(lam)
        return p

    def _evaluate(self, u, lam):
        """Ends, Phis and d(ends)/d(lam) of every segment."""
        p = self._p(lam)
        why = basic_violation(u, lam, [(self._param, lam)])
        if why:  # outside the parameter's bounds: a failed step (shorter next time), not an error
            raise IntegrationError(why)
        X, T = self.sys.unpack(np.asarray(u, float))
        ends, Phis, dp = self.sys.segments_eval(np.asarray(u, float), p, params=(self.index,))
        return p, X, T, ends, Phis, dp[:, :, 0]

    def residual_jacobian(self, u, lam):
        u = np.asarray(u, float)
        c, x_ref = self.phase
        # The flows do not depend on the phase section: what they give (every row but the phase
        # condition's) is kept under (u, lam) alone, and the phase row is put in for the section in
        # use now. A walk's start is evaluated twice in a row, every walk begins there, and a branch
        # that starts on its range's bound locates its end there after the section has moved.
        key = LastEvaluation.key(u, [lam], self.cycle.p)
        hit = self._last_eval.get(key)
        if hit is not None:
            F, J, Jl = hit
            X, _ = self.sys.unpack(u)
        else:
            p, X, T, ends, Phis, dl = self._evaluate(u, lam)
            F = np.concatenate((self.sys.matching(u, ends), [0.0]))
            J = self.sys.jacobian(ends, Phis, p, c)
            Jl = np.concatenate((dl.reshape(-1), [0.0]))
            self._last_eval.put(key, (F, J, Jl))
            if lam == self.lam0 and np.array_equal(u, self.u0):
                self._last_eval.pin(key, (F, J, Jl))  # the start: every walk begins there
        F[-1] = c @ (X[0] - x_ref)
        J[-1, :] = 0.0
        J[-1, :self.n_states] = c
        return F, J, Jl

    def plain_residual(self, z, z_pred, wt, period_column: bool = True):
        """The corrector's residual at ``z = [u, lam]`` from plain flows (no variational equations).

        Returns ``(G, T_col)``: ``G = [F(u, lam); wt . (z - z_pred)]`` (n + 1,) as the engine's
        corrector has it, and the exact period column of the matching rows, ``f(ends_k) / N`` (n - 1,),
        or None without ``period_column`` (the chord steps read it at their first iterate only:
        Broyden's update keeps it after that; ``f`` at every end costs ~10 us each on the capsule).
        Raises :class:`~bifurc.errors.IntegrationError` where a flow fails or ``lam`` is out of bounds.
        """
        z = np.asarray(z, float)
        u, lam = z[:-1], float(z[-1])
        why = basic_violation(u, lam, [(self._param, lam)])
        if why:
            raise IntegrationError(why)
        p = self._p(lam)
        c, x_ref = self.phase
        ends = self.sys.segments_eval(u, p, jacobians=False)[0]
        X, _ = self.sys.unpack(u)
        G = np.empty(self.n + 1)
        G[:-2] = self.sys.matching(u, ends)
        G[-2] = c @ (X[0] - x_ref)
        G[-1] = wt @ (z - z_pred)
        if not period_column:
            return G, None
        T_col = np.concatenate([self.sys.f(e, p) for e in ends]) / self.N
        return G, T_col

    def corrector(self, fun_jac, z0, z_pred, wt, options, points, end=None):
        """The engine's corrector for this problem (:func:`~bifurc.periodic.corrector.chord_correct`):
        chord steps on plain flows, the exact Jacobian at the point it returns. A subclass with a
        residual of its own (which :meth:`plain_residual` does not know) gets exact Newton."""
        if type(self).residual_jacobian is not CycleContinuationProblem.residual_jacobian:
            from ..newton import newton
            return newton(None, None, z0, options, fun_jac=fun_jac)
        return chord_correct(self, fun_jac, z0, z_pred, wt, options, points, end)

    def domain_violation(self, u, lam):
        p = self._p(lam)
        why = basic_violation(u, lam, [(self._param, lam)]) or self.sys.orbit_violation(u, p)
        if why:
            return why
        X, T = self.sys.unpack(np.asarray(u, float))
        if max(np.max(np.abs(v)) for v in self.flow_at_mesh(u, lam)) * T < 1e-9:
            return "the orbit collapsed onto an equilibrium"
        return None

    def ends(self, previous: PointData, point: PointData):
        """The family shrinks onto an equilibrium inside the step: end there, at its Hopf point.

        Continued through zero amplitude, a family born at a Hopf point comes
        back as the same orbits again (walked a second time, with a false LPC
        where ``lam`` turns at the Hopf point). Zero amplitude lies inside the
        step where the flow at ``x_0`` reverses (the orbit came out on the
        other side of the equilibrium) while the orbits are small. The Hopf
        point is then located on the equilibrium branch through the mean of
        the two orbits (:class:`~bifurc.continuation.equilibria.EquilibriumProblem`,
        the same location as the equilibrium branch's HB).

        Through zero amplitude ``lam`` turns (``lam - lam_H ~ r^2``): the
        tangents' ``lam`` components differ in sign. Without that turn a
        reversed flow at ``x_0`` is the moving phase section taking ``x_0`` to
        another point of a growing orbit (the vesicle's small SW orbits near
        gamma = 0.85, where ``l1 ~ -150``): the walk goes on.
        """
        (XP, TP), (XQ, TQ) = self.sys.unpack(np.asarray(previous.u, float)), self.sys.unpack(np.asarray(point.u, float))
        fP, fQ = self.flow_at_mesh(previous.u, previous.lam)[0], self.flow_at_mesh(point.u, point.lam)[0]
        turns = float(previous.tangent[-1]) * float(point.tangent[-1]) < 0
        if not (fP @ fQ < 0 and turns):
            return self._stalled_end(previous, point) or self._vertical_end(previous, point)
        scale = 1.0 + max(np.max(np.abs(XP[0])), np.max(np.abs(XQ[0])))
        amplitude = min(np.linalg.norm(fP) * TP, np.linalg.norm(fQ) * TQ) / (2 * np.pi)  # ~ radius of a small orbit
        if amplitude > 0.2 * scale:
            return self._stalled_end(previous, point) or self._vertical_end(previous, point)
        hb = self._hopf_near(0.5 * (XP.mean(axis=0) + XQ.mean(axis=0)), previous.lam, point.lam)
        if hb is None:
            where = f"between {self.param_name} = {previous.lam:.10g} and {point.lam:.10g}"
            return Status.HOPF, f"{Status.HOPF.message} {where} (the Hopf point was not located)", None
        data = dict(hb.data, reason="the cycles shrink onto the equilibrium")
        u = self.sys.pack(np.tile(hb.state, (self.N, 1)), 2 * np.pi / float(data.get("omega", np.nan)))
        sp = SpecialPoint("HB", u, hb.lam, np.asarray(hb.state, float), np.asarray(hb.params, float), 0, data)
        state = ", ".join(f"{v:.10g}" for v in hb.state)
        vertical = self._vertical_end(previous, point, (hb, state))
        if vertical is not None:
            return vertical
        return Status.HOPF, f"{Status.HOPF.message} {self.param_name} = {hb.lam:.10g} (equilibrium {state})", sp

    #: Steps in a row without a resolved change of the parameter, at a constant period, after which a
    #: family that shrinks onto its Hopf point is vertical there (:meth:`_vertical_end`).
    VERTICAL_HOPF_STEPS = 3

    def _stalled(self, lam_prev: float, T_prev: float, lam: float, T: float):
        """``(steps, T0)``: the steps in a row up to ``(lam_prev, T_prev) -> (lam, T)`` in which ``lam``
        did not resolve while the period grew, and the period where they began (``(lam_prev,
        T_prev)`` the last accepted point)."""
        if not (abs(lam - lam_prev) <= parameter_resolution(lam) and T > T_prev):
            return 0, T
        st = self._stall
        if st is not None and st[0] == lam_prev and st[1] == T_prev and st[2] > 0:
            return st[2] + 1, st[3]
        return 1, T_prev

    def _stalled_end(self, previous: PointData, point: PointData):
        """``(UNRESOLVED, message, None)`` where the walk ends at ``previous`` (:attr:`STALLED_STEPS`,
        :attr:`STALLED_GROWTH`); else None."""
        T_prev = float(previous.u[-1])
        n, T0 = self._stalled(previous.lam, T_prev, point.lam, float(point.u[-1]))
        if n < self.STALLED_STEPS or T_prev < self.STALLED_GROWTH * T0:
            return None
        msg = (f"{Status.UNRESOLVED.message} ({self.param_name} = {previous.lam:.15g} over the last "
               f"{n - 1} steps, the period from {T0:.6g} to {T_prev:.6g})")
        return Status.UNRESOLVED, msg, None

    def _vertical_steps(self, lam_prev: float, T_prev: float, lam: float, T: float):
        """``(steps, T_lo, T_hi)``: the steps in a row up to ``(lam_prev, T_prev) -> (lam, T)`` in which
        ``lam`` did not resolve, and the least and largest period over them."""
        if not abs(lam - lam_prev) <= parameter_resolution(lam):
            return 0, T, T
        v = self._vertical
        if v is not None and v[0] == lam_prev and v[1] == T_prev and v[2] > 0:
            return v[2] + 1, min(v[3], T), max(v[4], T)
        return 1, min(T_prev, T), max(T_prev, T)

    def _moves_orbits_only(self, previous: PointData, point: PointData) -> bool:
        """Whether the step's tangents at both ends move the orbits alone: the period's share at most
        :attr:`VERTICAL_TANGENT`, the parameter's at most :attr:`VERTICAL_LAM_TANGENT`."""
        return all(abs(float(pt.tangent[-2])) <= self.VERTICAL_TANGENT
                   and abs(float(pt.tangent[-1])) <= self.VERTICAL_LAM_TANGENT for pt in (previous, point))

    def _vertical_end(self, previous: PointData, point: PointData, hopf=None):
        """``(VERTICAL, message, None)`` where the walk ends at ``previous`` (:attr:`VERTICAL_STEPS`,
        :attr:`VERTICAL_PERIOD`, :meth:`_moves_orbits_only`), or with ``hopf = (hb, state)`` where it
        reached the Hopf point ``hb`` down a vertical family (:attr:`VERTICAL_HOPF_STEPS`: a degenerate
        Hopf point, van der Pol's centre at mu = 0, which long steps reach before :attr:`VERTICAL_STEPS`);
        else None."""
        n, lo, hi = self._vertical_steps(previous.lam, float(previous.u[-1]), point.lam, float(point.u[-1]))
        least = self.VERTICAL_STEPS if hopf is None else self.VERTICAL_HOPF_STEPS
        if n < least or not hi - lo <= self.VERTICAL_PERIOD * lo:
            return None
        if not self._moves_orbits_only(previous, point):
            return None  # the step is the period's (a stalled family) or the parameter's: not vertical
        head = (f"{Status.VERTICAL.message} ({self.param_name} = {previous.lam:.10g}, to within "
                f"{parameter_resolution(previous.lam):.1g}, over the last ")
        if hopf is None:
            msg = head + (f"{n - 1} steps, the period {0.5 * (lo + hi):.10g}; a degenerate point, such as a "
                          "centre where every orbit is periodic)")
        else:
            hb, state = hopf
            msg = head + (f"{n} steps, the period {0.5 * (lo + hi):.10g}), down to the equilibrium {state} at "
                          f"its Hopf point {self.param_name} = {hb.lam:.10g}: a degenerate Hopf point, such as a "
                          "centre where every orbit is periodic")
        return Status.VERTICAL, msg, None

    def _hopf_near(self, x, lam_a, lam_b):
        """The Hopf point of the equilibrium branch through ``x`` near ``lam`` in [lam_a, lam_b], or None."""
        from ..continuation.equilibria import EquilibriumProblem
        lo, hi = min(lam_a, lam_b), max(lam_a, lam_b)
        # Through zero amplitude the parameter barely moves (lam - lam_H ~ amplitude^2 on both sides),
        # so the step's own interval need not contain the Hopf point: widen it tenfold, twice, if needed.
        try:
            prob = EquilibriumProblem(self.model, self.param_name, self._p(0.5 * (lo + hi)), x)
        except (BifurcError, ValueError, np.linalg.LinAlgError):
            return None
        for widen in (1.0, 10.0, 100.0):
            pad = widen * ((hi - lo) + 1e-6 * (1 + abs(lo)))
            try:
                br = continuation(prob, PALC(), ContinuationOptions(
                    direction=0, lam_min=lo - pad, lam_max=hi + pad, ds=min(0.01, pad / 4), ds_max=pad,
                    max_points=200))
            except (BifurcError, ValueError, np.linalg.LinAlgError):
                return None
            hbs = [sp for sp in br.special_points if sp.kind == "HB"]
            if hbs:
                return min(hbs, key=lambda sp: abs(sp.lam - 0.5 * (lo + hi)))
        return None

    def state(self, u):
        return np.asarray(u[:self.n_states], float)

    def params(self, u, lam):
        return self._p(lam)

    # -- the moving phase section and loops on the torus -------------------------
    def reset(self):
        self.phase = self.phase0
        self._start_orbit = None
        self._stall = None
        self._vertical = None

    def get_state(self) -> dict:
        """The phase section and the stall counts (:attr:`STALLED_STEPS`, :attr:`VERTICAL_STEPS`), for a
        checkpoint."""
        state = super().get_state()
        if self._stall is not None:
            state["stall"] = np.array(self._stall, float)
        if self._vertical is not None:
            state["vertical"] = np.array(self._vertical, float)
        return state

    def set_state(self, state: dict) -> None:
        """Put the phase section and the stall counts where :meth:`get_state` found them."""
        super().set_state(state)
        st = state.get("stall") if state else None
        self._stall = None if st is None else (float(st[0]), float(st[1]), int(st[2]), float(st[3]))
        v = state.get("vertical") if state else None
        self._vertical = None if v is None else (float(v[0]), float(v[1]), int(v[2]), float(v[3]), float(v[4]))

    def update(self, point: PointData):
        """Move the phase section through ``x_0`` of the accepted ``point``, normal to the flow there.

        The point stays a solution (it lies on its own section); only the
        phase row of its Jacobian changes, refreshed here in place.
        """
        # counted on accepted points here (ends() also sees steps that are rejected afterwards)
        lam, T, st, v = float(point.lam), float(point.u[-1]), self._stall, self._vertical
        self._stall = (lam, T) + ((0, T) if st is None else self._stalled(st[0], st[1], lam, T))
        self._vertical = (lam, T) + ((0, T, T) if v is None else self._vertical_steps(v[0], v[1], lam, T))
        if not self.moving_phase:
            return False
        phase = move_section(self.sys, point, self._p(point.lam), self.n - 1,
                             fs=self.flow_at_mesh(point.u, point.lam))
        if phase is None:
            return False
        self.phase = phase
        return True

    def point_on_footing(self, point: PointData) -> np.ndarray:
        """``(u, lam)`` of an accepted point's orbit pinned by the phase section in use now.

        The point's mesh is moved along the flow by the time ``tau`` that takes
        ``x_0`` onto the section, to first order (``x_k + tau f(x_k)``): the
        section moved through a neighbouring point, so ``tau`` is of the order
        of the step squared and the error of the order of its fourth power.
        """
        X, T = self.sys.unpack(np.asarray(point.u, float))
        c, x_ref = self.phase
        fs = self.flow_at_mesh(point.u, point.lam)
        cf = float(c @ fs[0])
        z = point.z
        if cf != 0 and np.isfinite(cf):
            z[:self.N * self.n_states] += -float(c @ (X[0] - x_ref)) / cf * np.concatenate(fs)
        return z

    def newton_start(self, points, s, sigma, w, end=None):
        """Where the engine's Newton starts (:mod:`bifurc.periodic.predictor`): on the cubic through the
        walk's last three points (on the current section), or inside the step ``end = (Q, h)``, on
        the Hermite cubic of its two ends; None (the tangent predictor) where neither applies."""
        P = points[-1]
        if end is not None:
            Q, h = end
            return interpolated_start(P.z, P.tangent, Q.z, Q.tangent, h, sigma, w)
        k = min(len(points), 3)
        zs = [self.point_on_footing(q) for q in points[-k:-1]] + [P.z]
        return extrapolated_start(zs, s[-k:], P.tangent, sigma, w)

    def closes(self, previous: PointData, point: PointData, start: PointData, step: float) -> bool:
        """The step crosses the starting parameter the way the start left it, on the starting orbit.

        A family of locked orbits on a torus (an Arnold tongue: node and saddle
        orbits joined at two LPCs) is a closed loop on the torus, but the
        continuation comes back to its first orbit through another lift of
        the angles and (the section moves) another phase point, which the
        engine's test in ``u`` does not see. Here the step's crossing of
        ``lam0`` (moving as the start did) is interpolated; it closes the loop
        when its period and its ``x_0``, as a point on the torus, lie within a
        quarter step of the starting orbit (sampled once per walk).
        """
        u = start_crossing(previous, point, start)
        if u is None:
            return False
        tol = 0.25 * step
        dT = float(u[-1] - start.u[-1])
        if abs(dT) >= tol:
            return False
        if self._start_orbit is None or self._start_orbit[0] is not start:
            n = self.n_states
            T0 = float(start.u[-1])
            ts = np.linspace(0.0, T0, 2001)
            xs = self.sys.backend.trajectory(np.asarray(start.u[:n], float), (0.0, T0), self._p(start.lam),
                                             t_eval=ts, **self.sys.tol).x
            self._start_orbit = (start, xs)
        d = distance_to_orbit(self.model, self._start_orbit[1], u[:self.n_states])
        return bool(np.hypot(d, dT) < tol)

    def period(self, u) -> float:
        return float(u[-1])

    # -- stability -------------------------------------------------------------
    def factors(self, point: PointData):
        """Segment transition matrices from the Jacobian of a point."""
        return self.sys.factors_from_jacobian(point.Ju)

    def eigenvalues(self, point: PointData):
        fl = periodic_qr(self.factors(point), flow_directions=self.flow_at_mesh(point.u, point.lam))
        point.extra["trivial_multiplier"] = fl.trivial
        return fl.multipliers

    def test_functions(self, point: PointData):
        mu = point.eigenvalues
        return np.array([float(point.tangent[-1]), spectrum.flip_test(mu), spectrum.ns_test(mu)])

    def finish_branch(self, branch: Branch) -> Branch:
        """:func:`finish_cycle_branch` of a branch computed with this problem (HOMOCLINIC / GRAZING ends)."""
        return finish_cycle_branch(branch, self)

    def curve_problem(self, sp, second: str, kind: str, first_range=None):
        """The LPC, PD or NS curve through ``sp`` in ``(param, second)`` (:mod:`bifurc.periodic.cycle_curves`);
        ``GR``: the grazing curve (:mod:`bifurc.periodic.grazing_curve`)."""
        if kind == "GR":
            from .grazing_curve import graze_start
            return graze_start(self, sp, second, first_range=first_range)
        from .cycle_curves import CycleCurveProblem
        return CycleCurveProblem(self, sp, second, kind, first_range=first_range)

    def refine_special(self, kind, point: PointData):
        """A BP by Newton on the regular extended system, as an equilibrium's
        (:func:`~bifurc.continuation.tests.refine_bp`): located on the step alone, the corrector's
        Jacobian is singular there and van der Pol's crossing with its centre's vertical family at
        mu = 0 (x = 2) came out at x = 2 + 3.3e-6 under the default steps, 7e-11 at ds_max 0.02."""
        if kind != "BP":
            return None
        try:
            return refine_bp(self, kind, point)
        except (IntegrationError, np.linalg.LinAlgError):
            # Newton's iterates left the model's domain (the capsule's SW orbits at eta_in = 6.1: an
            # iterate at eta_in = 3.6 with |alpha| > alpha_max): the located point stands, and the walk
            # goes on (the error ended it at the step, 'grazing' at 6.127 instead of the range's end)
            self._refined_bp = None
            return None

    def accept_special(self, kind, point: PointData):
        mu = np.asarray(point.eigenvalues, complex)
        data = {"period": self.period(point.u), "multipliers": mu.copy(),
                "trivial_multiplier": point.extra.get("trivial_multiplier")}
        data.update(refined_data(self, kind, point))
        if self.N == 1:
            # Single shooting: the reported multipliers from the periodic QR on
            # slices of the orbit (accurate for tiny ones too).
            try:
                X, T = self.sys.unpack(point.u)
                p = self._p(point.lam)
                fac, pts = orbit_factors(self.cycle.with_params(p), X[0], T, 8, **self.sys.tol)
                fl = periodic_qr(fac, flow_directions=[self.sys.f(x, p) for x in pts[:-1]])
                data["multipliers"], data["trivial_multiplier"] = fl.multipliers, fl.trivial
            except IntegrationError:
                pass
        if kind == "NS":
            if len(mu) < 2:
                return False, {}
            nd = spectrum.ns_data(mu)
            if nd is None:
                return False, {"neutral_saddle": True}
            data.update(nd)
        if kind == "LPC" and (len(mu) == 0 or np.min(np.abs(mu - 1.0)) > 1e-3):
            # The tangent turned back without a multiplier 1: not a fold of the
            # orbit but of its intersection with the phase section (tangency).
            return False, {"section_tangency": True}
        if kind == "PD":
            k = spectrum.critical_index(mu, "PD")
            if abs(mu[k].imag) > 1e-6:
                return False, {}
            data["multiplier"] = complex(mu[k])
        return True, data

    def orbit_at(self, u, lam) -> PeriodicOrbit:
        """The :class:`PeriodicOrbit` of a branch point (multipliers recomputed; residual of the matching)."""
        X, T = self.sys.unpack(np.asarray(u, float))
        prob = self.cycle.with_params(self._p(lam))
        F, J, Jl = self.residual_jacobian(u, lam)
        pt = PointData(np.asarray(u, float), float(lam), F, J, Jl, np.zeros(self.n + 1))
        mu = self.eigenvalues(pt)
        return PeriodicOrbit(X[0].copy(), T, dict(prob.winding_map), self.model.param_dict(prob.p), prob.p.copy(),
                             X.copy(), float(np.max(np.abs(F[:-1]))), 0, "converged", "on a branch",
                             f"shooting ({self.N})", mu, pt.extra["trivial_multiplier"],
                             spectrum.is_stable(mu, "map"))


#: End statuses that :func:`~bifurc.periodic.homoclinic.mark_homoclinic_ends` (minimum step, maximum
#: number of points, domain, the parameter no longer resolving) or :func:`~bifurc.periodic.grazing.mark_grazing_ends` (minimum step,
#: domain) look at; :func:`finish_cycle_branch` calls them only where an end has one.
ENDS_CHECKED_AFTER = frozenset({Status.MIN_STEP, Status.MAX_POINTS, Status.DOMAIN, Status.UNRESOLVED})


def _drop_vertical_folds(branch: Branch) -> None:
    """Drop the LPC points located in the steps of a ``VERTICAL`` end's stretch: the points from that
    end inwards whose parameter is the end's to :func:`parameter_resolution` (see
    :attr:`CycleContinuationProblem.VERTICAL_STEPS`; a fold is a turn of the parameter)."""
    for end, status, _ in branch.ends():
        lam = np.asarray(branch.lam, float) if status is Status.VERTICAL else ()
        if not len(lam):
            continue
        i = branch.end_index(end)
        flat = np.abs(lam - lam[i]) <= parameter_resolution(float(lam[i]))
        k = i
        while 0 <= k - end < len(lam) and flat[k - end]:
            k -= end
        # the steps between two of the rows k..i (forward end) or i..k (backward end): a special
        # point's index is the lower row of its step (the backward walk's too, once merged)
        lo, hi = (k, i) if end == 1 else (i, k - 1)
        branch.special_points = [sp for sp in branch.special_points
                                 if not (sp.kind == "LPC" and lo <= sp.index <= hi)]


def finish_cycle_branch(branch: Branch, problem: "CycleContinuationProblem | None" = None) -> Branch:
    """A continuation's branch of a :class:`CycleContinuationProblem` as a cycle branch.

    Kind ``"periodic orbit"``; every special point (the engine's EP and BP
    too) gets ``period`` and ``multipliers`` in its data. With the ``problem``
    it was computed with, an end whose period diverges becomes ``HOMOCLINIC``
    (:func:`~bifurc.periodic.homoclinic.mark_homoclinic_ends`), one that grazes the
    model's chart boundary ``GRAZING`` (:func:`~bifurc.periodic.grazing.mark_grazing_ends`).
    Returns ``branch``.
    """
    branch.kind = "periodic orbit"
    _drop_vertical_folds(branch)
    for sp in branch.special_points:  # the engine's EP/BP points: period and multipliers too
        sp.data.setdefault("period", float(sp.u[-1]))
        if sp.data.get("multipliers") is None and sp.data.get("eigenvalues") is not None:
            sp.data["multipliers"] = np.asarray(sp.data["eigenvalues"], complex)
    # Only these ends are read by the two checks (each skips any other): a branch that ended at its
    # range (or closed) does not import them (~4 ms at a process's first branch; issue 14).
    if problem is not None and any(status in ENDS_CHECKED_AFTER for _, status, _ in branch.ends()):
        from .grazing import mark_grazing_ends
        from .homoclinic import mark_homoclinic_ends
        mark_homoclinic_ends(problem, branch)
        mark_grazing_ends(problem, branch)
    return branch


def continue_cycle(problem: CycleProblem, orbit: PeriodicOrbit, param: str, *, lam_range=None,
                   method: PALC = PALC(), options: ContinuationOptions | None = None, phase=None,
                   integrator=None, segments="auto", **option_kw) -> Branch:
    """Continue a converged periodic orbit in ``param`` (both ways by default).

    Parameters
    ----------
    problem : CycleProblem
        Its parameter values must be the orbit's.
    orbit : PeriodicOrbit
        Converged (from :func:`~bifurc.periodic.shooting.solve_cycle`).
    param : str
    lam_range : (float, float), optional
        Bounds of ``param``.
    method : PALC
    options : ContinuationOptions, optional
        Default ``ContinuationOptions(direction=0, ds=0.01, ds_max=0.05, **option_kw)``.
    phase : (c, x_ref), optional
        Fixed phase condition (default :func:`phase_functional`).
    segments : SegmentPolicy or None
        How the number of shooting segments adapts along the branch
        (:mod:`bifurc.periodic.segments`; default ``SegmentPolicy()``); None keeps
        the orbit's segment count.

    Returns
    -------
    Branch
        ``u`` rows are ``[x_0 .. x_{N-1}, T]`` (period: ``branch.u[:, -1]``),
        ``eigenvalues`` the nontrivial multipliers, special points ``LPC``,
        ``PD``, ``NS`` (``BP`` too, rare) and ``EP``.
    """
    if not orbit.converged:
        raise ValueError(f"orbit status is {orbit.status!r}; expected a converged orbit to continue")
    prob = CycleContinuationProblem(problem, param, orbit, phase, integrator)
    if options is None:
        kw = {"direction": 0, "ds": 0.01, "ds_max": 0.05, "max_points": 300}
        if lam_range is not None:
            kw["lam_min"], kw["lam_max"] = float(lam_range[0]), float(lam_range[1])
        kw.update(option_kw)
        options = ContinuationOptions(**kw)
    from .segments import SegmentPolicy, continue_cycle_adaptive
    policy = SegmentPolicy() if isinstance(segments, str) and segments == "auto" else segments
    if policy is not None:
        return continue_cycle_adaptive(prob, method, options, policy)[0]
    return finish_cycle_branch(continuation(prob, method, options), prob)


def distance_to_orbit(model, samples, x) -> float:
    """Distance from ``x`` (n,) to the path through ``samples`` (k, n), angles modulo their periods.

    The path is taken as straight pieces between consecutive samples (one
    lift, so no wrap inside a piece); the distance is to the nearest piece.
    """
    from ..angles import lift_difference as torus_difference
    d = torus_difference(model, samples, x)  # samples - x, reduced
    j = int(np.argmin(np.linalg.norm(d, axis=1)))
    best = float(np.linalg.norm(d[j]))
    for a, b in ((j - 1, j), (j, j + 1)):
        if 0 <= a and b < len(samples):
            v = samples[b] - samples[a]
            vv = float(v @ v)
            s = 0.0 if vv == 0 else min(max(-float(d[a] @ v) / vv, 0.0), 1.0)
            best = min(best, float(np.linalg.norm(d[a] + s * v)))
    return best


def switch_at_pd(problem: CycleProblem, branch: Branch, sp: SpecialPoint, param: str, *, lam_range=None,
                 method: PALC = PALC(), options: ContinuationOptions | None = None, integrator=None,
                 adapt: bool = False, policy=None, **option_kw) -> Branch:
    """Continue the period-doubled family born at a ``PD`` point of ``branch``.

    The orbit traversed twice (period ``2T``, winding doubled) solves the
    doubled shooting problem, and at the PD point that problem has a branch
    point: the multiplier -1 of the single orbit is +1 of the double one. The
    engine's :func:`~bifurc.continuation.switch_branch` takes the other
    branch there, on one side: the two sides of that pitchfork are the same
    orbits shifted by ``T`` (walking both lists every orbit twice). The
    options are those of :func:`continue_cycle` (``lam_range``, ``options`` or
    the engine's keywords). With ``adapt`` the doubled family's shooting segments
    adapt along it (:func:`~bifurc.periodic.segments.continue_cycle_adaptive`,
    ``policy`` a :class:`~bifurc.periodic.segments.SegmentPolicy`): its orbits are
    twice as long and grow more unstable on the way to the next doubling, where
    one fixed mesh loses the digits of its Jacobian.

    Returns
    -------
    Branch
        The doubled family (``u`` rows ``[x_0 .. x_{2N-1}, 2T]``; with ``adapt``, on
        the most segments the walk used, ``meta["segments"]`` each piece's).
    """
    if sp.kind != "PD":
        raise ValueError(f"special point kind {sp.kind!r}; expected 'PD'")
    base = CycleContinuationProblem(problem.with_params(sp.params), param,
                                    _fake_orbit(problem, branch, sp), integrator=integrator)
    N, n = base.N, base.n_states
    X, T = base.sys.unpack(sp.u)
    double = CycleProblem(problem.model, sp.params, {k: 2 * v for k, v in problem.winding_map.items()},
                          problem.backend)
    mesh2 = np.vstack((X, X + problem.shift))
    orb2 = PeriodicOrbit(mesh2[0], 2 * T, double.winding_map, problem.model.param_dict(sp.params), sp.params,
                         mesh2, 0.0, 0, "converged", "", "")
    prob2 = CycleContinuationProblem(double, param, orb2, phase=base.phase0, integrator=integrator)
    t = np.asarray(sp.data["tangent"], float)
    tX = t[:N * n].reshape(N, n)
    t2 = np.concatenate((tX.reshape(-1), tX.reshape(-1), [2 * t[N * n], t[-1]]))
    sp2 = SpecialPoint("BP", prob2.u0.copy(), float(sp.lam), sp.state, sp.params, 0,
                       {"tangent": t2 / np.linalg.norm(t2)})
    if options is None:
        kw = {"ds": 0.01, "ds_max": 0.05, "max_points": 200}
        if lam_range is not None:
            kw["lam_min"], kw["lam_max"] = float(lam_range[0]), float(lam_range[1])
        kw.update(option_kw)
        options = ContinuationOptions(**kw)
    if adapt:
        from ..continuation.engine import branch_point_directions
        from .segments import SegmentPolicy, continue_cycle_adaptive
        _, t_new = branch_point_directions(prob2, sp2)
        # as switch_branch's one side: leave the branch point along +t_new
        one_way = dataclasses.replace(options, direction=1 if t_new[-1] >= 0 else -1, checkpoint=None)
        br, _ = continue_cycle_adaptive(prob2, method, one_way, policy or SegmentPolicy(), tangent=t_new)
    else:
        br = finish_cycle_branch(switch_branch(prob2, sp2, method, options, one_side=True))
    # Seen from the doubled family, the PD point is a pitchfork (the old orbit
    # traversed twice, a multiplier +1): the engine may report it as LPC/BP
    # where the two halves join. It is the PD itself, not a new point.
    br.drop_doubling_points(("LPC", "BP"), float(sp.lam))
    return br


def _fake_orbit(problem, branch, sp):
    n = problem.n
    N = (len(sp.u) - 1) // n
    X = np.asarray(sp.u[:-1]).reshape(N, n)
    return PeriodicOrbit(X[0], float(sp.u[-1]), dict(problem.winding_map), {}, np.asarray(sp.params), X, 0.0, 0,
                         "converged", "", "")


def start_at_hopf(model, params, param: str, x_hopf, *, amplitude: float = 1e-3, segments: int = 1,
                  integrator=None, newton_options=None):
    """The first orbit of the family born at a Hopf point, and how to continue it.

    Parameters
    ----------
    model : Model
    params : mapping or array
        Parameters at the Hopf point (``params[param]`` is ``lam_H``).
    param : str
        The parameter the family is continued in.
    x_hopf : ndarray (n,)
        The equilibrium at the Hopf point.
    amplitude : float
        Size of the first orbit, relative to ``1 + |x_hopf|``.
    segments : int

    Returns
    -------
    problem : CycleProblem
        At the parameters of the first orbit.
    orbit : PeriodicOrbit
        The first orbit: ``x_H + eps Re(q e^{i omega t})`` corrected with the
        amplitude held (pseudo-arclength along the eigen-direction), so that
        it does not collapse onto the equilibrium; ``lam`` moves to where that
        amplitude exists (either side: super- or subcritical).
    phase : (c, x_ref)
        The phase condition through the equilibrium (see module docstring).
    direction : int
        Sign of the ``lam`` step that moves away from the Hopf point.

    Raises
    ------
    StartFailed
        (A ``ValueError``) when the correction fails (not a Hopf point, amplitude too large, a Hopf
        point that the parameter does not cross).
    """
    from ..continuation import correct
    from ..newton import NewtonOptions
    from .start import hopf_data
    x_hopf = np.asarray(x_hopf, float)
    p = model.param_vector(params)
    omega, q, _ = hopf_data(model, x_hopf, p)
    T = 2 * np.pi / omega
    base = CycleProblem(model, p)
    phase = phase_functional(base, x_hopf, hopf_q=q)
    N = int(segments)
    tk = np.arange(N) * T / N
    rq = np.real(q[None, :] * np.exp(1j * omega * tk)[:, None])
    scale = 1.0 + float(np.linalg.norm(x_hopf))
    nopt = newton_options or NewtonOptions(tol=1e-10, step_tol=1e-9, max_iter=30)
    seed = PeriodicOrbit(x_hopf.copy(), T, dict(base.winding_map), model.param_dict(p), p.copy(),
                         np.repeat(x_hopf[None, :], N, axis=0), 0.0, 0, "converged", "", "")
    prob = CycleContinuationProblem(base, param, seed, phase, integrator)
    t = np.concatenate((rq.reshape(-1), [0.0, 0.0]))
    t /= np.linalg.norm(t)
    z_h = np.concatenate((np.repeat(x_hopf[None, :], N, axis=0).reshape(-1), [T, prob.lam0]))
    lams = []
    zs = []
    for eps in (amplitude * scale, 2 * amplitude * scale):
        res = correct(prob, z_h + eps * np.linalg.norm(np.concatenate((rq.reshape(-1), [0, 0]))) * t, t, nopt)
        if not res.converged:  # the cycles could not start (the CLI's exit 1), a ValueError still
            raise StartFailed(f"no cycle near the Hopf point at amplitude {eps:g}: {res.message}")
        zs.append(res.x)
        lams.append(res.x[-1])
    z = zs[0]
    direction = 1 if lams[1] >= lams[0] else -1
    p1 = prob._p(z[-1])
    problem = CycleProblem(model, p1, None, None)
    X, T1 = prob.sys.unpack(z[:-1])
    orbit = PeriodicOrbit(X[0].copy(), T1, dict(problem.winding_map), model.param_dict(p1), p1, X.copy(),
                          float(np.max(np.abs(prob.residual(z[:-1], z[-1])))), 0, "converged",
                          "first orbit of the Hopf family", f"shooting ({N})")
    return problem, orbit, phase, direction
