"""The homoclinic loop followed in two parameters as a curve of orbits of fixed large period.

Near a homoclinic loop to a saddle the period diverges logarithmically, so a
periodic orbit of a fixed large period ``T`` lies exponentially close (in the
parameters, ``~exp(-lambda T)``) to the loop. Holding ``T`` and freeing a
second parameter gives a curve of such orbits that approximates the
homoclinic curve: MatCont's "homoclinic by a large-period cycle" start
(Kuznetsov, Elements of Applied Bifurcation Theory, 3rd ed., sec. 10.3.3;
Dhooge, Govaerts, Kuznetsov, ACM TOMS 29 (2003), sec. on homoclinic orbits).

:class:`HomoclinicCurveProblem` is the shooting system of
:class:`~bifurc.periodic.shooting.ShootingSystem` at the fixed period, with
the first parameter in the place of the period as an unknown and the second
parameter continued; its phase section moves along the curve as for cycle
branches (:func:`~bifurc.periodic.continuation.move_section`).
:func:`continue_homoclinic_curve` starts it from a ``HOM`` point of a cycle
branch (:mod:`bifurc.periodic.homoclinic`).
"""
from __future__ import annotations

import numpy as np

from ..continuation import PALC, Branch, ContinuationOptions, PointData, SpecialPoint, ZeroProblem, continuation
from ..continuation.problem import basic_violation
from ..errors import IntegrationError
from .phase import MovingSectionState, move_section
from .shooting import ShootingSystem

__all__ = ["HomoclinicCurveProblem", "continue_homoclinic_curve"]


class HomoclinicCurveProblem(MovingSectionState, ZeroProblem):
    """Orbits of fixed period ``T`` in two parameters (unknowns ``[x_0 .. x_{N-1}, first]``, ``lam = second``).

    Parameters
    ----------
    cycle : CycleProblem
        Model, parameters (where the curve starts) and winding.
    first, second : str
        The parameter solved for (in the place of the period) and the one continued.
    mesh : ndarray (N, n)
        Shooting points of an orbit of period ``period`` at ``cycle.p``.
    period : float
    phase : (c, x_ref), optional
        Initial phase section (default: through ``mesh[0]``, normal to the flow there).
    integrator : dict, optional
    """

    kind = "homoclinic curve"
    engine_tests = ()

    def __init__(self, cycle, first: str, second: str, mesh, period: float, phase=None, integrator=None):
        if first == second:
            raise ValueError(f"first = second = {first!r}; expected two different parameters")
        self.cycle = cycle
        self.model = cycle.model
        self.ia = self.model.param_index(first)
        self.ib = self.model.param_index(second)
        self.first, self.param_name = first, second
        self.param_names = tuple(self.model.param_names)
        mesh = np.atleast_2d(np.asarray(mesh, float))
        self.N = mesh.shape[0]
        self.n_states = cycle.n
        self.period = float(period)
        if not (self.period > 0 and np.isfinite(self.period)):
            raise ValueError(f"period = {period!r}; expected a positive number")
        self.sys = ShootingSystem(cycle, self.N, integrator)
        self.n = self.sys.size
        self.u0 = np.append(mesh.reshape(-1), float(cycle.p[self.ia]))
        self.lam0 = float(cycle.p[self.ib])
        if phase is None:
            f0 = self.sys.f(mesh[0], cycle.p)
            phase = (f0 / np.linalg.norm(f0), mesh[0].copy())
        self.phase0 = (np.asarray(phase[0], float).copy(), np.asarray(phase[1], float).copy())
        self.phase = self.phase0

    def _p(self, u, lam):
        p = self.cycle.p.copy()
        p[self.ia], p[self.ib] = float(u[-1]), float(lam)
        return p

    def residual_jacobian(self, u, lam):
        u = np.asarray(u, float)
        p = self._p(u, lam)
        why = basic_violation(u, lam, [(self.model.parameters[self.ia], u[-1]),
                                       (self.model.parameters[self.ib], lam)])
        if why:
            raise IntegrationError(why)
        v = np.append(u[:-1], self.period)  # the shooting system's unknowns, the period held
        ends, Phis, dp = self.sys.segments_eval(v, p, params=(self.ia, self.ib))
        X, _ = self.sys.unpack(v)
        c, x_ref = self.phase
        F = np.concatenate((self.sys.matching(v, ends), [c @ (X[0] - x_ref)]))
        J = self.sys.jacobian(ends, Phis, p, c)
        J[:-1, -1] = dp[:, :, 0].reshape(-1)  # the first parameter's column replaces the period's
        J[-1, -1] = 0.0
        Jl = np.concatenate((dp[:, :, 1].reshape(-1), [0.0]))
        return F, J, Jl

    def domain_violation(self, u, lam):
        p = self._p(u, lam)
        return basic_violation(u, lam) or self.sys.orbit_violation(np.append(u[:-1], self.period), p)

    def state(self, u):
        return np.asarray(u[:self.n_states], float)

    def params(self, u, lam):
        return self._p(u, lam)

    def reset(self):
        self.phase = self.phase0

    def update(self, point: PointData):
        phase = move_section(self.sys, point, self._p(point.u, point.lam), self.n - 1)
        if phase is None:
            return False
        self.phase = phase
        return True


def continue_homoclinic_curve(problem, sp: SpecialPoint, second: str, *, second_range=None,
                              options: ContinuationOptions | None = None, method: PALC = PALC(),
                              segments: int = 8, **option_kw) -> Branch:
    """Follow the homoclinic loop of a ``HOM`` end of a cycle branch in ``(first, second)``.

    Parameters
    ----------
    problem : CycleContinuationProblem
        The problem of the cycle branch (its continuation parameter is ``first``;
        ``sp.u`` are its unknowns).
    sp : SpecialPoint
        The branch's ``HOM`` point (:func:`~bifurc.periodic.homoclinic.mark_homoclinic_ends`):
        its orbit, of period ``T``, is the first point of the curve, and ``T`` is held.
    second : str
    second_range : (float, float), optional
    segments : int
        Shooting segments of the curve's orbits (at least the branch's).
    options : ContinuationOptions, optional
        Default ``ContinuationOptions(direction=0, ds=0.01, ds_max=0.05, max_points=200, **option_kw)``.

    Returns
    -------
    Branch
        Kind ``"homoclinic curve"``; ``u`` rows ``[x_0 .. x_{N-1}, first]``, ``lam`` the second
        parameter (``branch.param(first)`` gives the first); ``meta["period"]`` the held period.
        Its distance to the true homoclinic curve is of order ``exp(-lambda T)`` in the parameters
        (``lambda``: the saddle's leading eigenvalue).
    """
    if sp.kind != "HOM":
        raise ValueError(f"special point kind {sp.kind!r}; expected 'HOM'")
    if sp.data.get("kind") != "saddle":
        raise ValueError(f"the HOM point ends on a {sp.data.get('kind')!r}; a curve of fixed large period "
                         "follows loops to a saddle")
    from .segments import remesh
    # x_0 where the orbit is fast (its phase section transversal, not next to the saddle), and
    # enough segments that none carries more than the growth of one pass near the saddle
    v = remesh(problem, sp.u, sp.lam, max(problem.N, segments))
    T = float(v[-1])
    X = v[:-1].reshape(-1, problem.n_states)
    cyc = problem.cycle.with_params(sp.params)
    hp = HomoclinicCurveProblem(cyc, problem.param_name, second, X, T, integrator=problem.sys.tol)
    if options is None:
        kw = {"direction": 0, "ds": 0.01, "ds_max": 0.05, "max_points": 200}
        if second_range is not None:
            kw["lam_min"], kw["lam_max"] = float(second_range[0]), float(second_range[1])
        kw.update(option_kw)
        options = ContinuationOptions(**kw)
    br = continuation(hp, method, options)
    br.kind = "homoclinic curve"
    br.meta["period"] = T
    br.meta["first"] = problem.param_name
    return br
