"""Damped Newton iteration with a result object.

Every zero problem in bifurc (equilibria, shooting, Poincaré fixed points,
continuation correctors) converges through :func:`newton`, so that
convergence criteria, damping and failure reporting are the same everywhere.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from itertools import chain
from operator import mul, sub
from typing import Callable

import numpy as np

from . import small_linalg
from .errors import IntegrationError
from .results import Status
from ._checks import is_integer

__all__ = ["newton", "newton_rows", "NewtonOptions", "NewtonResult", "NewtonStatus"]


#: The outcome of a Newton solve is a :class:`bifurc.results.Status` (the old name stays).
NewtonStatus = Status


@dataclass(frozen=True)
class NewtonOptions:
    """Options of :func:`newton` (validated).

    Parameters
    ----------
    tol : float
        Converged when ``||F||_inf <= tol`` and the last step satisfies
        ``||dx||_inf <= step_tol * (1 + ||x||_inf)``.
    step_tol : float
    max_iter : int
    damping : bool
        Backtracking line search on ``||F||_2`` (halving, at most
        ``max_halvings`` times); a full step is always tried first.
    max_halvings : int
    noise : float
        Round-off level of ``||F||_inf`` (default 0: none). An iterate with
        ``||F||_inf <= noise`` whose full Newton step is below the step
        tolerance counts as converged when the iteration cannot improve it
        (the line search finds no decrease, the residual stalls, or the
        iterations run out): the residual is then the evaluation's round-off,
        not a distance to the solution. Callers scale it to the size of the
        solution and the accuracy of ``F`` (shooting: the integrator's).
    """

    tol: float = 1e-11
    step_tol: float = 1e-9
    max_iter: int = 25
    damping: bool = True
    max_halvings: int = 8
    noise: float = 0.0

    def __post_init__(self):
        if not (self.noise >= 0 and np.isfinite(self.noise)):
            raise ValueError(f"NewtonOptions.noise = {self.noise!r}; expected a finite number >= 0")
        for name in ("tol", "step_tol"):
            v = getattr(self, name)
            if not (v > 0 and np.isfinite(v)):
                raise ValueError(f"NewtonOptions.{name} = {v!r}; expected a positive finite number")
        if not (is_integer(self.max_iter) and self.max_iter >= 1):
            raise ValueError(f"NewtonOptions.max_iter = {self.max_iter!r}; expected an integer >= 1")
        if not (is_integer(self.max_halvings) and self.max_halvings >= 0):
            raise ValueError(f"NewtonOptions.max_halvings = {self.max_halvings!r}; expected an integer >= 0")


@dataclass
class NewtonResult:
    """Result of :func:`newton` (plain data).

    Attributes
    ----------
    x : ndarray
        Last iterate (the solution when converged).
    status : NewtonStatus
    residual : float
        ``||F(x)||_inf``.
    iterations : int
    jacobian : ndarray or None
        Jacobian at the last iterate where it was evaluated there.
    history : list of float
        Residual norms, one per iterate.
    """

    x: np.ndarray
    status: NewtonStatus
    residual: float
    iterations: int
    jacobian: np.ndarray | None = None
    history: list = field(default_factory=list)

    @property
    def converged(self) -> bool:
        return self.status is NewtonStatus.CONVERGED

    @property
    def message(self) -> str:
        return f"{self.status.message} after {self.iterations} iterations, residual {self.residual:.3e}"


#: Errors of a residual evaluation that make its point unusable rather than end the solve: an
#: integration that failed, or a linear system of the residual itself that is singular there (a
#: bordered defining system at a point of higher codimension: a Hopf curve's step that lands exactly
#: on a double-Hopf point, where the bialternate product has a two-dimensional kernel). At the start
#: they end the solve (DOMAIN, SINGULAR); in the line search they halve the step.
_UNDEFINED = (IntegrationError, np.linalg.LinAlgError)

#: Arrays up to this size are checked and normed as Python floats: for the few entries of a
#: continuation point of a small model numpy's per-call overhead (~1.5 us per isfinite().all()
#: or abs().max()) is most of a Newton iteration; larger ones (shooting) stay in numpy.
_SMALL = 64


def _finite(v) -> bool:
    """Every entry of the array ``v`` is finite (``np.isfinite(v).all()``)."""
    if type(v) is np.ndarray and v.dtype.kind == "f" and v.size <= _SMALL:
        return all(map(math.isfinite, v.ravel().tolist()))
    return bool(np.isfinite(v).all())


def _amax(v) -> float:
    """``max |v_i|`` of a finite array (0 for an empty one): ``np.abs(v).max()``, the same number."""
    if v.dtype.kind == "f" and v.size <= _SMALL:
        return max(map(abs, v.ravel().tolist())) if v.size else 0.0
    return float(abs(v).max()) if v.size else 0.0


def newton(fun: Callable, jac: Callable | None, x0, options: NewtonOptions = NewtonOptions(),
           *, fun_jac: Callable | None = None, solve: Callable | None = None) -> NewtonResult:
    """Solve ``F(x) = 0`` by damped Newton.

    Parameters
    ----------
    fun : callable ``F(x) -> (m,)``
    jac : callable ``J(x) -> (m, n)``, or None when ``fun_jac`` is given
    x0 : array_like, shape (n,)
    options : NewtonOptions
    fun_jac : callable ``x -> (F, J)``, optional
        Residual and Jacobian together (cheaper for shooting, where both come
        from one variational integration).
    solve : callable ``(J, F) -> dx``, optional
        Linear solver for ``J dx = F`` (default: LU, or least squares when
        ``J`` is not square).

    Returns
    -------
    NewtonResult
        Never raises on non-convergence; exceptions raised by ``fun`` (for
        example :class:`~bifurc.errors.IntegrationError`) end the solve with
        status ``DOMAIN`` or ``NOT_FINITE``.
    """
    # Small systems (a continuation point of a 2- or 3-state model) spend most of an iteration in
    # numpy's per-call overhead: the norms here are the ndarray methods and math.sqrt of a dot
    # product (the same numbers as np.max(np.abs(.)) and np.linalg.norm, a fraction of the cost).
    x = np.array(x0, dtype=float)
    if fun_jac is None:
        fun_jac = lambda z: (fun(z), jac(z))
    if solve is None:
        def solve(J, F):
            if J.shape[0] == J.shape[1]:
                return small_linalg.solve(J, F)
            return np.linalg.lstsq(J, F, rcond=None)[0]
    hist = []
    isfinite, sqrt, amax = _finite, math.sqrt, _amax

    def at_noise(r, dx, x):  # a residual at round-off that the full Newton step cannot improve
        return r <= options.noise and amax(dx) <= options.step_tol * (1 + amax(x))

    dx = None
    try:
        F, J = fun_jac(x)
    except IntegrationError:
        return NewtonResult(x, NewtonStatus.DOMAIN, np.inf, 0, None, hist)
    except np.linalg.LinAlgError:  # the residual's own linear system is singular there (see _UNDEFINED)
        return NewtonResult(x, NewtonStatus.SINGULAR, np.inf, 0, None, hist)
    F = np.asarray(F, float)
    r = None  # ||F||_inf once F is known to be finite (an accepted step's residual carries over)
    for it in range(options.max_iter + 1):
        if not ((r is not None or isfinite(F)) and isfinite(J)):
            return NewtonResult(x, NewtonStatus.NOT_FINITE, np.inf, it, None, hist)
        if r is None:
            r = amax(F)
        hist.append(r)
        if it == 0 and r <= options.tol:  # the start already solves the problem
            return NewtonResult(x, NewtonStatus.CONVERGED, r, 0, J, hist)
        if it == options.max_iter:
            break
        try:
            dx = solve(J, F)
        except np.linalg.LinAlgError:
            return NewtonResult(x, NewtonStatus.SINGULAR, r, it, J, hist)
        if not isfinite(dx):
            return NewtonResult(x, NewtonStatus.SINGULAR, r, it, J, hist)
        lam, n2 = 1.0, sqrt(float(F @ F))
        for _ in range(options.max_halvings + 1):
            x_new = x - dx if lam == 1.0 else x - lam * dx
            try:
                F_new, J_new = fun_jac(x_new)
                F_new = np.asarray(F_new, float)
                ok = isfinite(F_new)
            except _UNDEFINED:
                ok = False
            if ok and not options.damping:
                break
            if ok:
                n2_new = sqrt(float(F_new @ F_new))
                if n2_new < n2 or lam == 1.0 and n2_new <= n2 * (1 + 1e-12) or r <= options.tol:
                    break
            if not options.damping:
                break
            lam *= 0.5
        else:
            if at_noise(r, dx, x):
                return NewtonResult(x, NewtonStatus.CONVERGED, r, it, J, hist)
            return NewtonResult(x, NewtonStatus.NO_DESCENT, r, it, J, hist)
        if not ok:
            return NewtonResult(x, NewtonStatus.DOMAIN, r, it, J, hist)
        step = lam * amax(dx)
        x, F, J = x_new, F_new, J_new
        r_new = amax(F)
        if r_new <= options.tol and step <= options.step_tol * (1 + amax(x)):
            hist.append(r_new)
            return NewtonResult(x, NewtonStatus.CONVERGED, r_new, it + 1, J, hist)
        if r_new > 0.5 * r and at_noise(r_new, lam * dx, x):  # stalled at round-off
            hist.append(r_new)
            return NewtonResult(x, NewtonStatus.CONVERGED, r_new, it + 1, J, hist)
        r = r_new
    r = amax(F)
    if r <= options.tol or (dx is not None and at_noise(r, dx, x)):
        return NewtonResult(x, NewtonStatus.CONVERGED, r, options.max_iter, J, hist)
    return NewtonResult(x, NewtonStatus.MAX_ITERATIONS, r, options.max_iter, J, hist)


def newton_rows(fun_jac: Callable, x0, options: NewtonOptions = NewtonOptions()) -> NewtonResult:
    """:func:`newton` for a few unknowns on Python floats (the corrector of a small model's continuation).

    The same iteration, tests and statuses as :func:`newton` with ``fun_jac`` and the default
    solver, step for step; the linear solves are :func:`~bifurc.small_linalg.solve_rows`, so the
    iterates agree with :func:`newton`'s to rounding. Per iteration it builds no arrays: for a 3 x 3
    corrector numpy's per-call overhead (the arrays of the system, their finiteness checks and
    norms, the LAPACK call's wrapping) was about as much as the model's own evaluation.

    Parameters
    ----------
    fun_jac : callable ``x -> (F, rows)``
        ``x``, ``F``: lists of floats (n,); ``rows``: the rows of the Jacobian, lists of floats
        (square). May raise :class:`~bifurc.errors.IntegrationError` (as in :func:`newton`).
    x0 : sequence of float, shape (n,)
    options : NewtonOptions

    Returns
    -------
    NewtonResult
        As :func:`newton`'s: ``x`` an ndarray, ``jacobian`` the ndarray of the last rows evaluated
        at ``x`` (None where :func:`newton` gives None).
    """
    isfinite, sqrt = math.isfinite, math.sqrt
    solve = small_linalg.solve_rows
    # map() over operator's functions rather than generator expressions: the same operations in
    # the same order (the same floats), without a Python frame per entry
    tol, step_tol, noise, damping = options.tol, options.step_tol, options.noise, options.damping

    def amax(v):
        return max(map(abs, v)) if v else 0.0

    def finite_rows(J):
        return all(map(isfinite, chain.from_iterable(J)))

    def done(x, status, r, it, J, hist):
        return NewtonResult(np.array(x, float), status, r, it, None if J is None else np.array(J, float), hist)

    def at_noise(r, dx, x):  # a residual at round-off that the full Newton step cannot improve
        return r <= noise and amax(dx) <= step_tol * (1 + amax(x))

    x = [float(v) for v in x0]
    hist = []
    dx = None
    try:
        F, J = fun_jac(x)
    except IntegrationError:
        return done(x, NewtonStatus.DOMAIN, np.inf, 0, None, hist)
    except np.linalg.LinAlgError:
        return done(x, NewtonStatus.SINGULAR, np.inf, 0, None, hist)
    r = None
    for it in range(options.max_iter + 1):
        if not ((r is not None or all(map(isfinite, F))) and finite_rows(J)):
            return done(x, NewtonStatus.NOT_FINITE, np.inf, it, None, hist)
        if r is None:
            r = amax(F)
        hist.append(r)
        if it == 0 and r <= tol:  # the start already solves the problem
            return done(x, NewtonStatus.CONVERGED, r, 0, J, hist)
        if it == options.max_iter:
            break
        dx = solve(J, F)
        if dx is None:  # singular, or a non-finite step
            return done(x, NewtonStatus.SINGULAR, r, it, J, hist)
        lam, n2 = 1.0, sqrt(sum(map(mul, F, F)))
        for _ in range(options.max_halvings + 1):
            x_new = list(map(sub, x, dx)) if lam == 1.0 else [a - lam * b for a, b in zip(x, dx)]
            try:
                F_new, J_new = fun_jac(x_new)
                ok = all(map(isfinite, F_new))
            except _UNDEFINED:
                ok = False
            if ok and not damping:
                break
            if ok:
                n2_new = sqrt(sum(map(mul, F_new, F_new)))
                if n2_new < n2 or lam == 1.0 and n2_new <= n2 * (1 + 1e-12) or r <= tol:
                    break
            if not damping:
                break
            lam *= 0.5
        else:
            if at_noise(r, dx, x):
                return done(x, NewtonStatus.CONVERGED, r, it, J, hist)
            return done(x, NewtonStatus.NO_DESCENT, r, it, J, hist)
        if not ok:
            return done(x, NewtonStatus.DOMAIN, r, it, J, hist)
        step = lam * amax(dx)
        x, F, J = x_new, F_new, J_new
        r_new = amax(F)
        if r_new <= tol and step <= step_tol * (1 + amax(x)):
            hist.append(r_new)
            return done(x, NewtonStatus.CONVERGED, r_new, it + 1, J, hist)
        if r_new > 0.5 * r and at_noise(r_new, [lam * b for b in dx], x):  # stalled at round-off
            hist.append(r_new)
            return done(x, NewtonStatus.CONVERGED, r_new, it + 1, J, hist)
        r = r_new
    r = amax(F)
    if r <= tol or (dx is not None and at_noise(r, dx, x)):
        return done(x, NewtonStatus.CONVERGED, r, options.max_iter, J, hist)
    return done(x, NewtonStatus.MAX_ITERATIONS, r, options.max_iter, J, hist)
