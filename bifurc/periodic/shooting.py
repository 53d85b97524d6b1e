"""Single and multiple shooting for periodic orbits (with windings), period unknown.

Unknowns: the shooting points ``x_0 .. x_{N-1}`` (angles as lifts) and the
period ``T``; segment ``k`` is integrated over ``T/N``. Equations:

    phi_{T/N}(x_k) - x_{k+1} = 0                  k = 0 .. N-2
    phi_{T/N}(x_{N-1}) - x_0 - shift = 0          (closing, with the winding shift)
    f(x_ref) . (x_0 - x_ref) = 0                  (Poincare phase condition)

``N = 1`` is single shooting. The Jacobian is exact: segment transition
matrices ``Phi_k`` from the variational equations (``Backend.flow_jacobian``)
and ``d/dT phi_{T/N}(x_k) = f(phi_{T/N}(x_k)) / N``. Newton is
:func:`bifurc.newton.newton`; unstable orbits converge like stable ones since
nothing here relies on attraction. Multipliers come from the same segment
matrices by periodic QR (:mod:`bifurc.periodic.floquet`).

References
----------
R. Seydel, Practical Bifurcation and Stability Analysis, 3rd ed. (Springer
2010), ch. 7; Yu. A. Kuznetsov, Elements of Applied Bifurcation Theory, 3rd
ed. (Springer 2004), sec. 10.3.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ..backends.options import IntegratorOptions
from .. import spectrum
from ..errors import IntegrationError
from ..newton import NewtonOptions, newton
from .cycles import CycleGuess, CycleProblem, PeriodicOrbit
from ..results import Status
from .floquet import multipliers as periodic_qr, orbit_factors
from .roundoff import residual_noise
from .._checks import is_integer

__all__ = ["SingleShooting", "MultipleShooting", "ShootingOptions", "ShootingSystem", "solve_cycle"]


@dataclass(frozen=True)
class SingleShooting:
    """One segment over the whole period (the method; no settings)."""

    @property
    def segments(self) -> int:
        return 1

    @property
    def name(self) -> str:
        return "single shooting"


@dataclass(frozen=True)
class MultipleShooting:
    """``segments`` equal time slices of the period.

    Parameters
    ----------
    segments : int
        Number of shooting segments (>= 2; use :class:`SingleShooting` for 1).
    """

    segments: int = 8

    def __post_init__(self):
        if not (is_integer(self.segments) and self.segments >= 2):
            raise ValueError(f"MultipleShooting.segments = {self.segments!r}; expected an integer >= 2")

    @property
    def name(self) -> str:
        return f"multiple shooting ({self.segments})"


@dataclass(frozen=True)
class ShootingOptions:
    """Options of :func:`solve_cycle` (validated).

    Parameters
    ----------
    newton : NewtonOptions
        Newton settings; the default asks for ``max |F| <= 1e-12``.
    integrator : IntegratorOptions or dict
        How the shooting integrates, over the problem's own choice
        (:attr:`CycleProblem.integrator`): the fields set here win. A dict
        is read by :meth:`IntegratorOptions.coerce` (an unknown key is an error).
    floquet_segments : int
        With single shooting, the orbit is re-integrated in this many slices
        for the periodic QR multipliers (1: the Newton monodromy, eig only).
    collapse_tol : float
        A solution whose vector field times period is below this everywhere
        on the mesh is an equilibrium, not an orbit (status ``"equilibrium"``).
    """

    newton: NewtonOptions = NewtonOptions(tol=1e-12, step_tol=1e-9, max_iter=30)
    integrator: IntegratorOptions = field(default_factory=IntegratorOptions)
    floquet_segments: int = 8
    collapse_tol: float = 1e-7

    def __post_init__(self):
        if not isinstance(self.newton, NewtonOptions):
            raise ValueError(f"ShootingOptions.newton = {self.newton!r}; expected a NewtonOptions")
        object.__setattr__(self, "integrator", IntegratorOptions.coerce(self.integrator, "ShootingOptions.integrator"))
        if not (is_integer(self.floquet_segments) and self.floquet_segments >= 1):
            raise ValueError(f"ShootingOptions.floquet_segments = {self.floquet_segments!r}; "
                             "expected an integer >= 1")
        if not (self.collapse_tol > 0 and np.isfinite(self.collapse_tol)):
            raise ValueError(f"ShootingOptions.collapse_tol = {self.collapse_tol!r}; expected a positive number")


class ShootingSystem:
    """The shooting equations of one :class:`CycleProblem` with ``N`` segments.

    Unknown vector ``u = [x_0, ..., x_{N-1}, T]`` (length ``N n + 1``).
    Reused by the continuation of cycles, which adds a parameter.

    Parameters
    ----------
    problem : CycleProblem
    segments : int
    integrator : IntegratorOptions, dict or None
        Over the problem's integrator (see :class:`ShootingOptions`).

    Attributes
    ----------
    integrator : IntegratorOptions
        The problem's, with the fields of ``integrator`` over them.
    backend : Backend
    tol : dict
        The keyword options of the backend's methods.
    """

    def __init__(self, problem: CycleProblem, segments: int = 1, integrator=None):
        self.problem = problem
        self.N = int(segments)
        self.n = problem.n
        self.integrator = problem.integrator.merged(IntegratorOptions.coerce(integrator, "integrator"))
        self.backend, self.tol = self.integrator.resolve(problem.model)
        self._f = problem.model.numeric.raw("f")
        self._last = None  # (key, ends, Phis) of the last evaluation

    @property
    def size(self) -> int:
        return self.N * self.n + 1

    def pack(self, mesh, T) -> np.ndarray:
        return np.concatenate((np.asarray(mesh, float).reshape(-1), [float(T)]))

    def unpack(self, u):
        return u[:-1].reshape(self.N, self.n), float(u[-1])

    def f(self, x, p=None) -> np.ndarray:
        p = self.problem.p if p is None else p
        # float arrays (every caller here) as lists of Python floats by tolist(): the same numbers as
        # list(map(float, .)), a few microseconds sooner (this runs several times a continuation step)
        x = x.tolist() if type(x) is np.ndarray and x.dtype == float else list(map(float, x))
        p = p.tolist() if type(p) is np.ndarray and p.dtype == float else list(map(float, p))
        return np.asarray(self._f(x, p))

    def mesh_and_step(self, u):
        """``(X, T, h)``: the mesh (N, n), the period and the segment time ``h = T / N`` of ``u``;
        :class:`~bifurc.errors.IntegrationError` for a period that is not positive."""
        X, T = self.unpack(np.asarray(u, float))
        if not (T > 0 and np.isfinite(T)):
            raise IntegrationError(f"period T = {T!r} is not positive")
        return X, T, T / self.N

    def segments_eval(self, u, p=None, jacobians=True, params=False):
        """Integrate every segment: ends (N, n) and, optionally, Phis (N, n, n).

        With ``params=True`` (implies ``jacobians``) also the parameter
        sensitivities ``d ends / dp`` (N, n, n_params) and returns three arrays;
        ``params`` a sequence of parameter indices: only those, ``(N, n, len(params))``
        in its order (a one-parameter variational system is half the capsule's full one).
        Raises :class:`~bifurc.errors.IntegrationError` for a period that is not positive.
        """
        p = self.problem.p if p is None else p
        X, T, h = self.mesh_and_step(u)
        ends = np.empty((self.N, self.n))
        with_p = params is not False and params is not None
        subset = None if params is True or not with_p else tuple(params)
        Phis = np.empty((self.N, self.n, self.n)) if jacobians or with_p else None
        dp = np.empty((self.N, self.n, len(p) if subset is None else len(subset))) if with_p else None
        for k in range(self.N):
            if with_p:
                ends[k], Phis[k], dp[k] = self.backend.flow_jacobian(X[k], h, p, with_params=True, params=subset,
                                                                     **self.tol)
            elif jacobians:
                ends[k], Phis[k] = self.backend.flow_jacobian(X[k], h, p, **self.tol)
            else:
                ends[k] = self.backend.flow(X[k], h, p, **self.tol)
        return (ends, Phis, dp) if with_p else (ends, Phis)

    def orbit_violation(self, u, p) -> str | None:
        """Why the mesh ``u`` is no orbit at parameters ``p``: a period that is not positive, a point
        outside the model's domain (None when neither)."""
        X, T = self.unpack(np.asarray(u, float))
        if not T > 0:
            return f"period T = {T} is not positive"
        for x in X:
            why = self.problem.model.domain_violation(x, p)
            if why:
                return why
        return None

    def matching(self, u, ends):
        """Matching residuals (N n,) from segment ends."""
        X, _ = self.unpack(u)
        out = np.array(ends, float)  # ends - [x_1, ..., x_{N-1}, x_0 + shift] (np.roll's 20 us spared)
        out[:-1] -= X[1:]
        out[-1] -= X[0] + self.problem.shift
        return out.reshape(-1)

    def residual(self, u, ref, p=None) -> np.ndarray:
        """``F(u)`` (N n + 1,) for the phase reference ``ref = (x_ref, f_ref)``."""
        ends, _ = self.segments_eval(u, p, jacobians=False)
        X, _ = self.unpack(u)
        return np.concatenate((self.matching(u, ends), [ref[1] @ (X[0] - ref[0])]))

    def residual_jacobian(self, u, ref, p=None):
        """``(F, dF/du)``: the exact Jacobian (see module docstring)."""
        p = self.problem.p if p is None else p
        ends, Phis = self.segments_eval(u, p, jacobians=True)
        X, _ = self.unpack(u)
        F = np.concatenate((self.matching(u, ends), [ref[1] @ (X[0] - ref[0])]))
        J = self.jacobian(ends, Phis, p, ref[1])
        self._last = (u.tobytes(), p.tobytes() if hasattr(p, "tobytes") else None, ends, Phis)
        return F, J

    def jacobian(self, ends, Phis, p, c) -> np.ndarray:
        """The exact Jacobian (N n + 1, N n + 1) in ``(x_0 .. x_{N-1}, T)`` from one evaluation.

        Parameters
        ----------
        ends : ndarray, shape (N, n)
            Segment ends ``phi_{T/N}(x_k)``.
        Phis : ndarray, shape (N, n, n)
            Segment transition matrices.
        p : ndarray, shape (n_params,)
        c : ndarray, shape (n,)
            Normal of the linear phase condition ``c . (x_0 - x_ref) = 0`` (its last row).
        """
        n, N = self.n, self.N
        J = np.zeros((N * n + 1, N * n + 1))
        for k in range(N):
            r = slice(k * n, (k + 1) * n)
            J[r, k * n:(k + 1) * n] += Phis[k]
            k1 = (k + 1) % N
            J[r, k1 * n:(k1 + 1) * n] -= np.eye(n)
            J[r, -1] = self.f(ends[k], p) / N
        J[-1, :n] = c
        return J

    def factors_from_jacobian(self, J) -> list:
        """The segment transition matrices ``Phi_k`` (n, n) back from a Jacobian of :meth:`jacobian`.

        With one segment the closing ``-I`` sits on the diagonal block and is added back.
        """
        n, N = self.n, self.N
        Phis = []
        for k in range(N):
            B = np.array(J[k * n:(k + 1) * n, k * n:(k + 1) * n], float)
            if N == 1:
                B += np.eye(n)
            Phis.append(B)
        return Phis

    def factors_at(self, u, p=None):
        """Segment matrices at ``u`` (reusing the last evaluation when it was there)."""
        p = self.problem.p if p is None else np.asarray(p, float)
        if self._last is not None and self._last[0] == u.tobytes() and self._last[1] == p.tobytes():
            return self._last[2], self._last[3]
        return self.segments_eval(u, p, jacobians=True)

    def initial_mesh(self, guess: CycleGuess) -> np.ndarray:
        """Shooting points at ``t_k = k T / N`` from the guess (interpolated or integrated)."""
        T = guess.period
        tk = np.arange(self.N) * T / self.N
        if self.N == 1:
            return guess.x0[None, :].copy()
        if guess.mesh is not None and guess.times is not None and len(guess.times) >= 2:
            ts = np.append(np.asarray(guess.times, float), T)
            xs = np.vstack((np.asarray(guess.mesh, float), guess.x0 + self.problem.shift))
            return np.column_stack([np.interp(tk, ts, xs[:, i]) for i in range(self.n)])
        tr = self.backend.trajectory(guess.x0, (0.0, T), self.problem.p, t_eval=tk, **self.tol)
        if len(tr.t) < self.N:
            raise IntegrationError("the guess trajectory ended before one period")
        return tr.x[:self.N].copy()


def _collapsed(system, X, T, p, tol):
    return max(np.max(np.abs(system.f(x, p))) for x in X) * T < tol


def solve_cycle(problem: CycleProblem, guess: CycleGuess, method=SingleShooting(),
                options: ShootingOptions = ShootingOptions()) -> PeriodicOrbit:
    """Converge a periodic orbit from a guess by shooting and compute its multipliers.

    Parameters
    ----------
    problem : CycleProblem
        Model, parameters and winding (the guess's detected winding is not
        used here: build the problem with it).
    guess : CycleGuess
    method : SingleShooting or MultipleShooting
    options : ShootingOptions

    Returns
    -------
    PeriodicOrbit
        ``status == "converged"`` with multipliers, or the reason of failure
        (never numbers computed from NaN or outside the domain).
    """
    if not isinstance(method, (SingleShooting, MultipleShooting)):
        raise ValueError(f"method = {method!r}; expected SingleShooting() or MultipleShooting(segments)")
    if guess.x0.shape != (problem.n,):
        raise ValueError(f"guess.x0 has shape {guess.x0.shape}; expected ({problem.n},) for model "
                         f"{problem.model.name!r}")
    sysm = ShootingSystem(problem, method.segments, options.integrator)
    before = dict(sysm.backend.work)
    model = problem.model
    params = model.param_dict(problem.p)

    def failed(status, message, u=None, it=0, res=np.inf):
        X, T = (sysm.unpack(u) if u is not None else (guess.x0[None, :], guess.period))
        return PeriodicOrbit(np.array(X[0]), float(T), dict(problem.winding_map), params, problem.p.copy(),
                             np.array(X), float(res), it, status, message, method.name,
                             work=sysm.backend.work_since(before))

    try:
        X0 = sysm.initial_mesh(guess)
    except IntegrationError as exc:
        return failed(Status.DOMAIN, f"could not build the initial mesh: {exc}")
    u0 = sysm.pack(X0, guess.period)
    # A guess outside the domain (or where the field is NaN) is no orbit and no equilibrium:
    # it gets its own status naming the violated constraint.
    for k, xk in enumerate(X0):
        why = model.domain_violation(xk, problem.p)
        if why:
            return failed(Status.DOMAIN, f"the guess (mesh point {k}) is outside the domain: {why}")
    ref = (X0[0].copy(), sysm.f(X0[0]))
    if not np.all(np.isfinite(ref[1])):
        return failed(Status.DOMAIN, f"the vector field is not finite at the guess: f = {ref[1].tolist()}")
    if np.linalg.norm(ref[1]) == 0:
        return failed(Status.EQUILIBRIUM, "the vector field vanishes at the guess; no phase condition")
    # a residual at the integrator's round-off (large or strongly contracting orbits) is converged
    nopt = replace(options.newton, noise=max(options.newton.noise, residual_noise(
        sysm.backend, sysm.tol, X0, guess.period)))
    res = newton(None, None, u0, nopt, fun_jac=lambda u: sysm.residual_jacobian(u, ref))
    if not res.converged:
        return failed(res.status, res.message, res.x, res.iterations, res.residual)
    X, T = sysm.unpack(res.x)
    if _collapsed(sysm, X, T, problem.p, options.collapse_tol):
        return failed(Status.EQUILIBRIUM, "the solve collapsed onto an equilibrium (f * T ~ 0 on the mesh)",
                      res.x, res.iterations, res.residual)
    try:
        if method.segments == 1 and options.floquet_segments > 1:
            same = CycleProblem(model, problem.p, problem.winding_map, sysm.integrator)  # sysm's backend
            factors, pts = orbit_factors(same, X[0], T, options.floquet_segments, **sysm.tol)
            pts = pts[:-1]
        else:
            _, factors = sysm.factors_at(res.x)
            pts = X
    except IntegrationError as exc:
        return failed(Status.DOMAIN, f"converged, but the multipliers failed: {exc}", res.x, res.iterations,
                      res.residual)
    fl = periodic_qr(list(factors), flow_directions=[sysm.f(x) for x in pts])
    stable = spectrum.is_stable(fl.multipliers, "map")
    return PeriodicOrbit(X[0].copy(), T, dict(problem.winding_map), params, problem.p.copy(), X.copy(),
                         res.residual, res.iterations, Status.CONVERGED, res.message, method.name,
                         fl.multipliers, fl.trivial, stable, work=sysm.backend.work_since(before))
