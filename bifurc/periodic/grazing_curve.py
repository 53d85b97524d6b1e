"""The grazing condition followed in two parameters (``GR`` curves).

A cycle family grazes its chart's boundary (:mod:`bifurc.periodic.grazing`)
where the orbit's minimum of the chart coordinate ``x_b`` (``alpha`` for the
capsule and the vesicle) reaches 0: the SW/TB boundary of the vesicle in
``(eta_in, gamma)``. On the graze itself the orbit passes through the
coordinate singularity, so the curve is computed as a curve of orbits whose
minimum of ``|x_b|`` is a small fixed ``eps`` (as the homoclinic curve is one
of orbits of a fixed large period, :mod:`bifurc.periodic.homoclinic_curve`),
then carried to ``eps = 0`` to first order by the exact derivative of the
solution with respect to ``eps``.

The minimum is put at the first shooting point: unknowns
``u = [x_0 .. x_{N-1}, T, p1]``, ``lam = p2``, residual

- the matching of the ``N`` segments (:class:`~bifurc.periodic.shooting.ShootingSystem`),
- ``f_b(x_0, p) = 0`` (``x_b`` is extremal at ``x_0``: the phase condition),
- ``sigma x_{0,b} - eps = 0`` (``sigma`` the sign of ``x_b`` on the orbit).

``d u / d eps = J_u^{-1} e_last``; the reported graze is
``p1* = p1 - eps dp1/deps`` (error ``O(eps^2)``; the distance of the orbit
from the singular point is smooth in the parameters in a chart regular
there, so ``p1(eps)`` is smooth). Jacobians are exact (variational equations
with parameter sensitivities, the model's ``J`` and ``Jp``).
"""
from __future__ import annotations

import numpy as np

from ..continuation import PALC, Branch, BranchStatus, ContinuationOptions, PointData, SpecialPoint, ZeroProblem, continuation
from ..continuation.problem import basic_violation
from ..errors import IntegrationError
from .grazing import chart_boundary, minimum_of
from .phase import MovingSectionState, move_section
from .shooting import ShootingSystem

__all__ = ["GrazingCurveProblem", "graze_start", "continue_grazing_curve"]


class GrazingCurveProblem(MovingSectionState, ZeroProblem):
    """Orbits whose minimum of ``|x_b|`` is ``eps``, in two parameters.

    Parameters
    ----------
    cycle : CycleProblem
        Model, parameters where the curve starts, winding.
    first, second : str
        The parameter solved for (the one-parameter branch's) and the one continued.
    mesh : ndarray (N, n)
        Shooting points of the starting orbit.
    period : float
    eps : float
        The held minimum of ``|x_b|`` (> 0, small).
    integrator : dict, optional
    first_range : (float, float), optional
        Bounds of ``first``; the curve ends where it leaves them.
    t_min : float, optional
        Time (from ``mesh[0]``) of the starting orbit's minimum of ``|x_b|`` (default: searched).

    Notes
    -----
    Unknowns ``[x_0 .. x_{N-1}, T, first]`` (``N n + 2``), ``lam = second``. Residual: the matching,
    the moving phase section through ``x_0`` (as for cycle branches), and
    ``min_t |x_b(t)| - eps``, the minimum found by zooming samples of the orbit around the last one's
    and differentiated by the envelope theorem (the trajectory's sensitivity at the minimizing time,
    from the segment that holds it: ``d/dz min_t g(t; z) = dg/dz (t*; z)``).
    """

    kind = "grazing curve"
    engine_tests = ()
    #: steps of :func:`~bifurc.continuation.curves.continue_curve` (its default options)
    default_steps = {"ds": 0.01, "ds_max": 0.05, "max_points": 200}
    eps_graze = 1e-8

    def __init__(self, cycle, first: str, second: str, mesh, period: float, eps: float = 1e-8,
                 integrator=None, first_range=None, t_min=None):
        if first == second:
            raise ValueError(f"first = second = {first!r}; expected two different parameters")
        if not (np.isfinite(eps) and eps > 0):
            raise ValueError(f"eps = {eps!r}; expected a small positive number")
        self.cycle, self.model = cycle, cycle.model
        self.ib = chart_boundary(self.model)
        if self.ib is None:
            raise ValueError(f"model {self.model.name!r} declares no chart boundary (model.chart_boundary); "
                             "a grazing curve needs one")
        self.ia, self.ic = self.model.param_index(first), self.model.param_index(second)
        self.first, self.param_name = first, second
        self.param_names = tuple(self.model.param_names)
        mesh = np.atleast_2d(np.asarray(mesh, float))
        self.N, self.n_states = mesh.shape[0], cycle.n
        self.sys = ShootingSystem(cycle, self.N, integrator)
        self.n = self.sys.size + 1
        self.eps = float(eps)
        if not (period > 0 and np.isfinite(period)):
            raise ValueError(f"period = {period!r}; expected a positive number")
        self.u0 = np.concatenate((mesh.reshape(-1), [float(period), float(cycle.p[self.ia])]))
        self.lam0 = float(cycle.p[self.ic])
        self.first_range = None if first_range is None else (float(first_range[0]), float(first_range[1]))
        f0 = self.sys.f(mesh[0], cycle.p)
        self.phase0 = (f0 / np.linalg.norm(f0), mesh[0].copy())
        self.phase = self.phase0
        self._frac0 = None if t_min is None else float(t_min) / float(period)
        self._frac = self._frac0  # where the last orbit had its minimum, as a fraction of its period

    def _p(self, u, lam):
        p = self.cycle.p.copy()
        p[self.ia], p[self.ic] = float(u[-1]), float(lam)
        return p

    def minimum(self, u, lam, full=False):
        """``(k, t_rel, |x_b|, t/T)`` of the orbit's minimum of ``|x_b|`` (:func:`~bifurc.periodic.grazing.
        minimum_of`, searched near the last orbit's unless ``full``)."""
        return minimum_of(self.sys, np.asarray(u, float)[:-1], self._p(u, lam), self.ib,
                          None if full else self._frac)

    def residual_jacobian(self, u, lam):
        u = np.asarray(u, float)
        p = self._p(u, lam)
        why = basic_violation(u, lam, [(self.model.parameters[self.ia], u[-1]),
                                       (self.model.parameters[self.ic], lam)])
        if why:
            raise IntegrationError(why)
        v = u[:-1]
        n, b = self.n_states, self.ib
        pair = (self.ia, self.ic)  # the two parameters' sensitivities only: columns 0 and 1
        ends, Phis, dp = self.sys.segments_eval(v, p, params=pair)
        X, _ = self.sys.unpack(v)
        c, x_ref = self.phase
        k, t_rel, _, _ = self.minimum(u, lam)
        if t_rel > 0:
            xm, Pm, dpm = self.sys.backend.flow_jacobian(X[k], t_rel, p, with_params=True, params=pair,
                                                         **self.sys.tol)
        else:
            xm, Pm, dpm = X[k], np.eye(n), np.zeros((n, 2))
        s = 1.0 if xm[b] >= 0 else -1.0
        m = self.sys.size - 1  # matching rows
        F = np.concatenate((self.sys.matching(v, ends), [c @ (X[0] - x_ref), s * xm[b] - self.eps]))
        J = np.zeros((self.n, self.n))
        J[:m + 1, :m + 1] = self.sys.jacobian(ends, Phis, p, c)
        J[:m, -1] = dp[:, :, 0].reshape(-1)
        J[m + 1, k * n:(k + 1) * n] = s * Pm[b]
        J[m + 1, -1] = s * dpm[b, 0]
        Jl = np.concatenate((dp[:, :, 1].reshape(-1), [0.0, s * dpm[b, 1]]))
        return F, J, Jl

    def domain_violation(self, u, lam):
        u = np.asarray(u, float)
        p = self._p(u, lam)
        return (basic_violation(u, lam, [(self.model.parameters[self.ia], u[-1]),
                                         (self.model.parameters[self.ic], lam)])
                or self.sys.orbit_violation(u[:-1], p))

    def unknown_bounds(self):
        if self.first_range is None:
            return ()
        return ((self.n - 1, self.first_range[0], self.first_range[1], self.first),)

    def state(self, u):
        return np.asarray(u[:self.n_states], float)

    def params(self, u, lam):
        return self._p(np.asarray(u, float), lam)

    def reset(self):
        self.phase = self.phase0
        self._frac = self._frac0

    def update(self, point: PointData):
        try:
            self._frac = self.minimum(point.u, point.lam)[3]
        except IntegrationError:
            pass
        phase = move_section(self.sys, point, self._p(point.u, point.lam), self.sys.size - 1)
        if phase is None:
            return False
        self.phase = phase
        return True

    def get_state(self) -> dict:
        return {**super().get_state(), "t_min_fraction": self._frac}

    def set_state(self, state: dict) -> None:
        super().set_state(state)
        if state and state.get("t_min_fraction") is not None:
            self._frac = float(state["t_min_fraction"])

    def finish_curve(self, branch: Branch) -> Branch:
        """:func:`finish_grazing_curve` (the hook of :func:`~bifurc.continuation.curves.continue_curve`)."""
        return finish_grazing_curve(self, branch, self.eps_graze)

    def held_at(self, u, lam, eps: float, eps_from: float | None = None):
        """The orbit ``u`` (held minimum ``eps_from``, default ``self.eps``) carried at fixed ``lam`` to the
        held minimum ``eps``: Newton down (or up) a geometric sequence, each stage predicted along
        ``du/deps``. ``self.eps`` is unchanged. Raises ValueError where a stage does not converge."""
        from ..newton import NewtonOptions, newton
        eps_from = self.eps if eps_from is None else float(eps_from)
        saved, frac = self.eps, self._frac
        u = np.asarray(u, float).copy()
        stages = np.geomspace(eps_from, eps, max(int(np.ceil(abs(np.log10(eps / eps_from)) * 2)), 1) + 1)[1:]
        try:
            prev = eps_from
            for e in stages:
                self.eps = prev
                _, Ju, _ = self.residual_jacobian(u, lam)
                d = np.zeros(self.n)
                d[-1] = 1.0
                guess = u + (e - prev) * np.linalg.solve(Ju, d)
                self.eps = float(e)
                res = newton(None, None, guess, NewtonOptions(tol=1e-10, step_tol=1e-10, max_iter=20, noise=1e-13),
                             fun_jac=lambda v: self.residual_jacobian(v, lam)[:2])
                if not res.converged:
                    res = newton(None, None, u, NewtonOptions(tol=1e-10, step_tol=1e-10, max_iter=20, noise=1e-13),
                                 fun_jac=lambda v: self.residual_jacobian(v, lam)[:2])
                if not res.converged:
                    raise ValueError(f"the orbit of min |{self.model.state_names[self.ib]}| = {e:.3g} did not "
                                     f"converge at {self.param_name} = {lam:g}: {res.message}")
                u, prev = res.x, float(e)
                self._frac = self.minimum(u, lam)[3]
        except (IntegrationError, np.linalg.LinAlgError) as exc:
            raise ValueError(f"the orbit could not be carried to min |{self.model.state_names[self.ib]}| = "
                             f"{eps:.3g} at {self.param_name} = {lam:g}: {exc}") from None
        finally:
            self.eps, self._frac = saved, frac
        return u

    def at_graze(self, u, lam, eps: float = 1e-8):
        """``(first*, T*)`` of the graze at ``lam``: the orbit ``u`` carried to the held minimum ``eps``
        (:meth:`held_at`), then to ``eps = 0`` to first order, ``u - eps du/deps``."""
        v = self.held_at(u, lam, eps)
        saved, self.eps = self.eps, float(eps)
        try:
            Ju = self.residual_jacobian(v, lam)[1]
        finally:
            self.eps = saved
        e = np.zeros(self.n)
        e[-1] = 1.0
        du = np.linalg.solve(Ju, e)  # J_u du/deps + dF/deps = 0, dF/deps = -e_last
        return float(v[-1] - eps * du[-1]), float(v[-2] - eps * du[-2])


def graze_start(problem, sp: SpecialPoint, second: str, *, eps: float = 1e-3, first_range=None):
    """A :class:`GrazingCurveProblem` through the ``GR`` end ``sp`` of a cycle branch of ``problem``.

    The orbit of ``sp`` (the branch's mesh) is carried at fixed ``second``, ``first`` free, from its own
    minimum of ``|x_b|`` to ``eps`` (:meth:`GrazingCurveProblem.held_at`).

    Raises
    ------
    ValueError
        ``sp`` is no ``GR`` point, or the orbit cannot be carried to ``eps``.
    """
    if sp.kind != "GR":
        raise ValueError(f"special point kind {sp.kind!r}; expected 'GR'")
    X, T = problem.sys.unpack(np.asarray(sp.u, float))
    cyc = problem.cycle.with_params(np.asarray(sp.params, float))
    gp = GrazingCurveProblem(cyc, problem.param_name, second, X, T, eps=eps, integrator=problem.sys.tol,
                             first_range=first_range)
    try:
        _, _, m0, gp._frac0 = gp.minimum(gp.u0, gp.lam0)
    except IntegrationError as exc:
        raise ValueError(f"the GR orbit could not be sampled: {exc}") from None
    gp._frac = gp._frac0
    gp.u0 = gp.held_at(gp.u0, gp.lam0, eps, eps_from=m0)
    gp._frac0 = gp._frac = gp.minimum(gp.u0, gp.lam0)[3]
    return gp


def continue_grazing_curve(problem, sp: SpecialPoint, second: str, *, eps: float = 1e-3, eps_graze: float = 1e-8,
                           first_range=None,
                           second_range=None, options: ContinuationOptions | None = None, method: PALC = PALC(),
                           **option_kw) -> Branch:
    """Follow the graze of the ``GR`` end ``sp`` of a cycle branch in ``(problem.param_name, second)``.

    Parameters
    ----------
    problem : CycleContinuationProblem
        The problem of the cycle branch (its parameter is ``first``).
    sp : SpecialPoint
        The branch's ``GR`` point (:func:`~bifurc.periodic.grazing.mark_grazing_ends`).
    second : str
    eps : float
        The held minimum of ``|x_b|`` of the curve's orbits (large enough that a predictor step does not
        carry the minimum across the boundary, where the orbit's winding changes).
    eps_graze : float
        The held minimum each row is carried to before the first-order step to 0 (``meta["graze_first"]``).
    first_range, second_range : (float, float), optional
    options : ContinuationOptions, optional
        Default ``ContinuationOptions(direction=0, ds=0.01, ds_max=0.05, max_points=200, **option_kw)``.

    Returns
    -------
    Branch
        Kind ``"grazing curve"``; rows ``[x_0 .. x_{N-1}, T, first]`` (orbits with min ``|x_b| = eps``
        at ``x_0``), ``lam`` the second parameter; ``meta["graze_first"]`` and ``meta["graze_period"]``
        the first parameter and the period carried to ``eps = 0`` per row (``params`` hold the former where
        it was found: the curve of the graze itself; ``u[:, -1]`` stays the row's own), ``meta["eps"]``,
        ``meta["first"]``, ``meta["coordinate"]``.
    """
    gp = graze_start(problem, sp, second, eps=eps, first_range=first_range)
    if options is None:
        kw = {"direction": 0, "ds": 0.01, "ds_max": 0.05, "max_points": 200}
        if second_range is not None:
            kw["lam_min"], kw["lam_max"] = float(second_range[0]), float(second_range[1])
        kw.update(option_kw)
        options = ContinuationOptions(**kw)
    br = continuation(gp, method, options)
    return finish_grazing_curve(gp, br, eps_graze)


def finish_grazing_curve(gp: GrazingCurveProblem, br: Branch, eps_graze: float = 1e-8) -> Branch:
    """Kind and meta of a branch of ``gp``: each row carried to the graze (:meth:`GrazingCurveProblem.at_graze`;
    NaN where that failed, with a warning).

    Ctrl-C (during the walk, or here: the carrying takes longer than the walk) stops the carrying: the
    rows so far are kept, the others NaN with a warning, and the branch ends ``INTERRUPTED``."""
    br.kind = "grazing curve"
    first, period = np.full(len(br), np.nan), np.full(len(br), np.nan)
    failed = 0
    interrupted = BranchStatus.INTERRUPTED in (br.status, br.status_backward)
    done = 0  # the rows whose carrying finished
    try:
        for i in range(0 if interrupted else len(br)):
            try:
                first[i], period[i] = gp.at_graze(br.u[i], br.lam[i], eps_graze)
            except (ValueError, IntegrationError, np.linalg.LinAlgError):
                failed += 1
            done = i + 1
    except KeyboardInterrupt:
        interrupted = True
        br.status, br.message = BranchStatus.INTERRUPTED, "interrupted; points so far kept"
    if interrupted:
        br.warnings.append(f"interrupted (Ctrl-C) while the rows were carried to the graze: {done} of {len(br)} "
                           "carried (the others' graze_first NaN, their parameters those of the held minimum)")
    if failed:
        br.warnings.append(f"{failed} of {len(br)} rows could not be carried to the graze (graze_first NaN)")
    ok = np.isfinite(first)
    br.params = np.array(br.params, float)
    br.params[ok, gp.ia] = first[ok]  # what the table and the plots show: the graze itself
    br.meta.update(graze_first=first, graze_period=period, eps=gp.eps, eps_graze=float(eps_graze), first=gp.first,
                   coordinate=gp.model.state_names[gp.ib])
    return br
