"""Equilibria of a flow, ``f(x, p) = 0``, continued in one parameter.

:class:`EquilibriumProblem` is a :class:`~bifurc.continuation.problem.ZeroProblem`
with unknowns ``u = x`` (the state, shape (n,)) and ``lam`` = one named
parameter; the others stay at their values. Jacobians are the model's
generated ``J`` and ``Jp`` (no finite differences).

Special points
--------------
- ``LP`` fold (engine test: the tangent's ``lam`` component), data ``a``
  (quadratic normal-form coefficient);
- ``BP`` branch point (engine test: the augmented determinant);
- ``HB`` Hopf: test ``prod_{i<j} (lambda_i + lambda_j)`` (the determinant of
  the bialternate product ``2A (.) I``), which also vanishes at a neutral
  saddle (``+-mu`` real); those are rejected. Data ``omega`` and the first
  Lyapunov coefficient ``l1`` (:func:`~bifurc.continuation.normal_forms.first_lyapunov`)
  with ``criticality`` ``"supercritical"`` / ``"subcritical"``.

Stability: every eigenvalue with negative real part. The engine compares the
number of eigenvalues in each half plane between points and refines the
step when a change is not explained by a located LP/BP (one eigenvalue) or
HB (a pair).
"""
from __future__ import annotations

from operator import itemgetter

import numpy as np

from ..errors import IntegrationError, ModelError
from .branch import Branch
from .engine import PALC, ContinuationOptions, continuation
from .. import small_linalg, spectrum
from ..spectrum import IMAG_TOL, hopf_test
from .normal_forms import first_lyapunov, fold_coefficient
from .problem import PointData, ZeroProblem, basic_violation
from .tests import refine_bp, refined_data, step_passes_start

__all__ = ["EquilibriumProblem", "continue_equilibrium", "hopf_test", "guess_from_integration"]


class EquilibriumProblem(spectrum.EigenvalueStability, ZeroProblem):
    """Equilibria of ``model`` continued in the parameter ``param``.

    Parameters
    ----------
    model : Model
        A flow (``kind == "flow"``).
    param : str
        Name of the continuation parameter.
    params : mapping or array, optional
        Values of all parameters (missing: defaults); the value of ``param``
        there is the starting ``lam0``.
    x0 : array_like, shape (n,), optional
        Starting guess of the equilibrium (default ``model.x0``).
    imag_tol : float
        A pair counts as complex (a Hopf pair rather than a neutral saddle)
        when ``|Im lambda| > imag_tol * (1 + |lambda|)`` (:mod:`bifurc.spectrum`'s policy).
    """

    kind = "equilibrium"
    engine_tests = ("LP", "BP")
    crossings = {"LP": 1, "BP": 1, "HB": 2}
    rows_corrector = True  # a generated f and J: the corrector of a few states on Python floats

    def __init__(self, model, param: str, params=None, x0=None, imag_tol: float = IMAG_TOL):
        if model.kind != "flow":
            raise ModelError(f"model {model.name!r} is a {model.kind}; equilibria need a flow "
                             "(fixed points of maps live in bifurc.maps)")
        self.model = model
        self.param_name = param
        self.index = model.param_index(param)
        self.p0 = model.param_vector(params)
        self.param_names = tuple(model.param_names)
        self.n = model.n_states
        self.u0 = np.asarray(model.x0 if x0 is None else x0, float).reshape(-1)
        if self.u0.shape != (self.n,):
            raise ValueError(f"x0 has shape {self.u0.shape}; expected ({self.n},) for states "
                             f"{', '.join(model.state_names)}")
        self.lam0 = float(self.p0[self.index])
        self.imag_tol = float(imag_tol)
        self.test_names = ("HB",) if self.n >= 2 else ()
        num = model.numeric
        self._f, self._J, self._Jp = num.raw("f"), num.raw("J"), num.raw("Jp")
        self._fused = None  # f, J, Jp in one generated function (NumericModel.fused), fetched on first use
        self._pl = self.p0.tolist()
        self._param = model.parameters[self.index]
        # the rows [f_x, f_lam] of the generated function's list [f, J row by row, Jp row by row]
        n, m = self.n, len(self._pl)
        self._rows_of = [itemgetter(*range(n + i * n, n + i * n + n), n + n * n + i * m + self.index)
                         for i in range(n)]

    # -- the zero problem ---------------------------------------------------
    def _p(self, lam):
        pl = list(self._pl)
        pl[self.index] = float(lam)
        return pl

    def residual(self, u, lam):
        return np.asarray(self._f(np.asarray(u, float).tolist(), self._p(lam)), float)

    def jacobian(self, u, lam):
        xl, pl = np.asarray(u, float).tolist(), self._p(lam)
        return (np.asarray(self._J(xl, pl), float).reshape(self.n, self.n),
                np.asarray(self._Jp(xl, pl), float).reshape(self.n, -1)[:, self.index])

    def residual_jacobian(self, u, lam):
        fused = self._fused
        if fused is None:
            fused = self._fused = self.model.numeric.fused()
        n = self.n
        a = fused(np.asarray(u, float).tolist(), self._p(lam))  # [f, J row by row, Jp row by row]
        nn = n + n * n
        return a[:n], a[n:nn].reshape(n, n), a[nn + self.index::len(self._pl)]

    def residual_jacobian_rows(self, u, lam):
        """``f`` and the rows ``[f_x, f_lam]`` as lists, from the generated function's list (``u``: floats)."""
        if getattr(self.residual_jacobian, "__func__", None) is not EquilibriumProblem.residual_jacobian:
            # residual_jacobian replaced (a subclass, or on the instance): its numbers are the problem's
            return ZeroProblem.residual_jacobian_rows(self, u, lam)
        fused = self._fused
        if fused is None:
            fused = self._fused = self.model.numeric.fused()
        a = fused(u, self._p(lam)).tolist()
        return a[:self.n], [list(row(a)) for row in self._rows_of]

    def domain_violation(self, u, lam):
        why = basic_violation(u, lam, [(self._param, lam)])
        if why:
            return why
        # u: the corrector's (n,) floats; the parameter list built here: no shape checks per point
        return self.model.domain_violation(np.asarray(u, float), self._p(lam), checked=True)

    def closes(self, previous: PointData, point: PointData, start: PointData, step: float) -> bool:
        """The step crosses ``lam0`` the way the start left it, at the starting equilibrium modulo the angles.

        Equilibria on an angle (``psi' = nu - K sin psi``) form a closed loop
        on the cylinder that comes back through another lift of the angle,
        which the engine's test in ``u`` does not see: the crossing is
        seen where the step passes through the start modulo the periods
        (:func:`~bifurc.continuation.tests.step_passes_start`).
        """
        return bool(self.model.angles) and step_passes_start(self, self.model, previous, point, start,
                                                            start.u, step)

    def state(self, u):
        return np.asarray(u, float)

    def params(self, u, lam):
        return np.asarray(self._p(lam), float)

    # -- stability ------------------------------------------------------------
    def eigenvalues(self, point: PointData):
        return small_linalg.eigvals_complex(point.Ju)

    def test_functions(self, point: PointData):
        return np.array([hopf_test(point.eigenvalues)]) if self.test_names else np.zeros(0)

    # -- special points -------------------------------------------------------
    def refine_special(self, kind, point: PointData):
        return refine_bp(self, kind, point)

    def may_cross(self, kind, previous: PointData, point: PointData) -> bool:
        """False for a Hopf test that changes sign between two points whose eigenvalues are all real
        (:mod:`bifurc.spectrum`'s ``imag_tol``) with the same stability counts: a Hopf point there
        would need the eigenvalues to turn complex and back inside the step and cross with the count
        changing by two, so the zero of the test (a sum of two real eigenvalues) is a neutral saddle,
        which :meth:`accept_special` rejects after locating it (the vesicle's saddle branch in T1:
        9 corrected points saved)."""
        if kind != "HB":
            return True
        for pt in (previous, point):
            ev = pt.eigenvalues
            if ev is None or any(abs(v.imag) > self.imag_tol * (1.0 + abs(v)) for v in np.asarray(ev).tolist()):
                return True
        return self.stability_counts(previous) != self.stability_counts(point)

    def curve_problem(self, sp, second: str, kind: str, first_range=None):
        """The fold or Hopf curve through ``sp`` in ``(param, second)`` (:mod:`bifurc.continuation.curves`)."""
        from .curves import CurveProblem, FlowPoints
        pts = FlowPoints(self.model, self.index, self.model.param_index(second))
        return CurveProblem(pts, kind, self.param_name, second, sp.params, sp.state, first_range)

    def accept_special(self, kind, point: PointData):
        x, p = point.u, self.params(point.u, point.lam)
        if kind == "HB":
            hd = spectrum.hopf_data(point.eigenvalues, self.imag_tol)
            if hd is None:
                return False, {"neutral_saddle": True}  # real pair +-mu: not a Hopf point
            omega = hd["omega"]
            try:
                l1, omega = first_lyapunov(self.model, x, p, A=point.Ju, omega=omega)
            except np.linalg.LinAlgError:
                l1 = float("nan")
            data = {"omega": omega, "l1": l1}
            if np.isfinite(l1):
                # l1 at rounding level (a linear centre, e.g. van der Pol at mu = 0, gives ~1e-17) has
                # no sign to read: the Hopf point is degenerate, and calling it super- or subcritical
                # would be a guess
                if abs(l1) <= 1e-12 * (1.0 + float(np.abs(point.Ju).max())):
                    data["criticality"] = "degenerate (l1 = 0 to rounding)"
                else:
                    data["criticality"] = "supercritical" if l1 < 0 else "subcritical"
            return True, data
        if kind == "LP":
            try:
                return True, {"a": fold_coefficient(self.model, x, p, A=point.Ju)}
            except np.linalg.LinAlgError:
                return True, {}
        return True, refined_data(self, kind, point)


def continue_equilibrium(model, param: str, params=None, x0=None, *, lam_range=None,
                         method: PALC = PALC(), options: ContinuationOptions | None = None,
                         **option_kw) -> Branch:
    """Continue an equilibrium of ``model`` in ``param`` (both ways by default).

    Parameters
    ----------
    model : Model
    param : str
    params : mapping, optional
        Starting parameter values (``params[param]`` is where it starts).
    x0 : array_like, optional
        Guess of the equilibrium at the start.
    lam_range : (float, float), optional
        Bounds of ``param`` (sets ``lam_min``, ``lam_max``).
    method : PALC
    options : ContinuationOptions, optional
        Default: ``ContinuationOptions(direction=0, **option_kw)``.

    Returns
    -------
    Branch
    """
    prob = EquilibriumProblem(model, param, params, x0)
    if options is None:
        kw = {"direction": 0}
        if lam_range is not None:
            kw["lam_min"], kw["lam_max"] = float(lam_range[0]), float(lam_range[1])
        kw.update(option_kw)
        options = ContinuationOptions(**kw)
    return continuation(prob, method, options)


def guess_from_integration(model, params=None, T: float = 1000.0, x0=None, method: str | None = None):
    """Final state of an integration over ``[0, T]``: a guess of a stable equilibrium.

    Angles are wrapped into ``[-period/2, period/2)`` (the integration follows
    their lifts). ``method`` names an integrator of :func:`bifurc.integrate`;
    None (default) integrates a small system with the Dormand-Prince pair of
    :func:`~bifurc.continuation.settle.settle` (no integrator library to load: the guess
    only seeds Newton's method), and with ``"taylor"`` where that would take too many
    steps (a stiff system) or the system is large; a trajectory certified to settle on a stable
    equilibrium before ``T`` returns that equilibrium
    (:func:`~bifurc.continuation.settle.settled_equilibrium`), found by a first pass at a looser
    tolerance (the equilibrium does not depend on the trajectory's accuracy; where none is
    certified the second pass integrates to ``T`` at the full accuracy, as before). Raises
    :class:`~bifurc.errors.IntegrationError` when the integration fails.
    """
    if not (T > 0 and np.isfinite(T)):
        raise ValueError(f"T = {T!r}; expected a positive finite time")
    x = None
    if method is None and model.kind == "flow" and model.n_states <= _SETTLE_MAX_STATES:
        from .settle import settle
        x0 = model.x0 if x0 is None else np.asarray(x0, float)
        if x0.shape != (model.n_states,):
            raise ModelError(f"x0 has shape {x0.shape}; expected ({model.n_states},) for states "
                             f"{', '.join(model.state_names)}")
        # tolerances: the start is the guess itself where its residual is below Newton's tol
        # (1e-11), so the guess is the branch's first point; at 1e-12 it lies within ~1e-11 of
        # the Taylor integration's (at 1e-10 the printed start moved by 1e-9)
        # equilibrium=True: a trajectory certified to settle on a stable equilibrium before T
        # ends there, on that equilibrium (to Newton's accuracy: what the state at T is too)
        pv = model.param_vector(params)
        x = None
        try:  # that equilibrium does not depend on the trajectory's accuracy: first a looser pass
            # (rtol 1e-10: the vesicle's 971 evaluations of f -> 401, the same equilibrium to 1e-16)
            x = settle(model, x0, float(T), pv, rtol=_LOOSE_RTOL, atol=1e-14, equilibrium=True, certified_only=True)
        except IntegrationError:
            x = None  # the accurate pass below says where it fails (or does not)
        if x is None:  # none certified: the state at T, at the accuracy the guess needs
            x = settle(model, x0, float(T), pv, rtol=1e-12, atol=1e-14, equilibrium=True)
    if x is None:
        from ..integrate import integrate
        x = integrate(model, x0, float(T), model.param_dict(params), method=method or "taylor").x[-1]
    from ..angles import reduce_angles
    return reduce_angles(model, x)


#: Relative tolerance of :func:`guess_from_integration`'s first pass, which only looks for a
#: certified stable equilibrium (:func:`~bifurc.continuation.settle.settle`, ``certified_only``).
_LOOSE_RTOL = 1e-10

#: Largest system whose integration guess :func:`guess_from_integration` runs in plain numpy.
_SETTLE_MAX_STATES = 8
