"""Fixed and periodic points of maps given as models, and their continuation.

A point of period ``k`` of ``x -> f(x, p)`` with winding ``m`` solves
``f^k(x) = x + w``, ``w_i = m_i P_i`` for angle states of period ``P_i``
(``w_i = 0`` otherwise): on the circle map the lift advances by ``m`` turns in
``k`` iterations (rotation number ``m/k``). Its multipliers are the
eigenvalues of ``D(f^k) = J(x_{k-1}) ... J(x_0)`` from the model's
generated Jacobian.

:class:`MapFixedPointProblem` is the :class:`~bifurc.continuation.ZeroProblem`
of such points in one parameter, for the generic engine
(:func:`bifurc.continuation.continuation`): fold (``LP``, a multiplier +1,
from the engine's tangent test), branch point (``BP``), flip
(``PD``, a multiplier -1: ``det(D(f^k) + I)`` changes sign) and
Neimark-Sacker (``NS``, a complex pair on the unit circle:
``prod_{i<j} (mu_i mu_j - 1)`` changes sign; a real pair with
``mu_i mu_j = 1``, a neutral saddle, is rejected).

References
----------
Yu. A. Kuznetsov, Elements of Applied Bifurcation Theory, 3rd ed. (2004),
ch. 4 (bifurcations of fixed points of maps) and Sec. 10.3 (test functions).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .. import spectrum
from ..continuation.problem import PointData, ZeroProblem
from ..continuation.tests import refine_bp, refined_data, step_passes_start
from ..model import load_model
from ..newton import NewtonOptions, NewtonResult, newton
from ..angles import Winding, same_point
from ..results import Status
from .iterate import _check_map, map_jacobian_product
from .._checks import is_integer

__all__ = ["MapFixedPoint", "map_fixed_point", "map_multipliers", "MapFixedPointProblem",
           "map_return_map_fixed_points", "same_point"]


@dataclass
class MapFixedPoint:
    """A fixed point (period ``k``) of a map (plain data).

    Attributes
    ----------
    x : numpy.ndarray, shape (n,)
    period : int
    winding : numpy.ndarray of int, shape (n,)
        Periods each angle advances in ``k`` iterations (0 for non-angles).
    multipliers : numpy.ndarray, shape (n,)
        Eigenvalues of ``D(f^k)(x)``, by decreasing modulus.
    orbit : numpy.ndarray, shape (k, n)
        ``x_0 .. x_{k-1}``.
    status : str
        ``"converged"`` or the Newton status.
    message : str
    newton : NewtonResult
    """

    x: np.ndarray
    period: int
    winding: np.ndarray
    multipliers: np.ndarray
    orbit: np.ndarray
    status: Status
    message: str
    newton: NewtonResult | None = field(default=None, repr=False)

    def __post_init__(self):
        self.status = Status(self.status)  # a code or an old message string reads as the one enum

    @property
    def converged(self) -> bool:
        return self.status == "converged"

    @property
    def stable(self) -> bool:
        return bool(self.converged and spectrum.is_stable(self.multipliers, "map"))


def _sorted_eigs(D):
    mu = np.linalg.eigvals(D)
    mu = mu[np.argsort(-np.abs(mu), kind="stable")]
    if np.all(np.abs(mu.imag) <= 1e-14 * np.maximum(1, np.abs(mu))):
        mu = mu.real
    return mu


def _winding_shift(model, winding):
    return Winding.of(model, winding).shift


def map_multipliers(model, x, params=None, period=1) -> np.ndarray:
    """Eigenvalues of ``D(f^k)(x)``, by decreasing modulus."""
    model = load_model(model)
    _check_map(model)
    _, D = map_jacobian_product(model, x, model.param_vector(params), period)
    return _sorted_eigs(D)


def map_fixed_point(model, x0, params=None, period: int = 1, winding=None,
                    options: NewtonOptions = NewtonOptions()) -> MapFixedPoint:
    """Solve ``f^k(x) = x + w`` near ``x0`` by Newton (:func:`bifurc.newton.newton`).

    Parameters
    ----------
    model : Model or str
        A map.
    x0 : array_like, shape (n,)
    params : dict, optional
    period : int
        ``k >= 1``.
    winding : array_like of int, shape (n,), optional
        ``m``; default: ``round((f^k(x0) - x0) / P)`` for angles, 0 otherwise.
    options : NewtonOptions

    Returns
    -------
    MapFixedPoint
    """
    model = load_model(model)
    _check_map(model)
    if not (is_integer(period) and period >= 1):
        raise ValueError(f"period = {period!r}; expected an integer >= 1")
    p = model.param_vector(params)
    x0 = np.asarray(x0, float)
    n = model.n_states
    if x0.shape != (n,):
        raise ValueError(f"x0 has shape {x0.shape}; expected ({n},)")
    if winding is None:
        xs, _ = map_jacobian_product(model, x0, p, period)
        winding = Winding.from_lift(model, xs[-1] - x0).vector()
    w = _winding_shift(model, winding)

    def fun_jac(x):
        xs, D = map_jacobian_product(model, x, p, period)
        return xs[-1] - x - w, D - np.eye(n)

    res = newton(None, None, x0, options, fun_jac=fun_jac)
    w_int = np.asarray(winding, float).astype(int)
    if not res.converged:
        return MapFixedPoint(res.x, int(period), w_int, np.full(n, np.nan), np.zeros((0, n)),
                             res.status.value, res.message, res)
    xs, D = map_jacobian_product(model, res.x, p, period)
    bad = [model.domain_violation(x, p) for x in xs]
    if any(bad):
        msg = next(b for b in bad if b)
        return MapFixedPoint(res.x, int(period), w_int, np.full(n, np.nan), np.zeros((0, n)),
                             "domain", f"the orbit is outside the domain: {msg}", res)
    return MapFixedPoint(res.x, int(period), w_int, _sorted_eigs(D), xs[:-1], "converged",
                         res.message, res)


class MapFixedPointProblem(spectrum.MultiplierStability, ZeroProblem):
    """Fixed points (period ``k``, winding ``m``) of a map in one parameter: a ZeroProblem.

    Parameters
    ----------
    model : Model or str
        A map (``kind == "map"``).
    param : str
        The continuation parameter.
    params : dict, optional
        The other parameters (and the start value of ``param``).
    x0 : array_like, shape (n,), optional
        Starting guess (default: the model's initial state); the engine
        corrects it at fixed ``param`` first.
    period : int
    winding : array_like of int, optional
        As in :func:`map_fixed_point` (default: read off ``f^k(x0) - x0``).

    Notes
    -----
    Unknowns ``u = x`` (n,), residual ``F = f^k(x) - x - w``,
    ``F_u = D(f^k) - I``, ``F_lam`` by the chain rule
    ``dx_{j+1}/dlam = J(x_j) dx_j/dlam + df/dlam(x_j)``. Eigenvalues reported
    to the engine are the multipliers; the stability boundary is the unit
    circle.
    """

    engine_tests = ("LP", "BP")
    test_names = ("PD", "NS")
    crossings = {"LP": 1, "BP": 1, "PD": 1, "NS": 2}
    kind = "map fixed point"

    def __init__(self, model, param, params=None, x0=None, period: int = 1, winding=None):
        self.model = load_model(model)
        _check_map(self.model)
        if not (is_integer(period) and period >= 1):
            raise ValueError(f"period = {period!r}; expected an integer >= 1")
        self.period = int(period)
        self.ip = self.model.param_index(param)
        self.param_name = param
        self.param_names = self.model.param_names
        self.p0 = self.model.param_vector(params)
        self.n = self.model.n_states
        self.u0 = self.model.x0 if x0 is None else np.asarray(x0, float)
        if self.u0.shape != (self.n,):
            raise ValueError(f"x0 has shape {self.u0.shape}; expected ({self.n},)")
        self.lam0 = float(self.p0[self.ip])
        if winding is None:
            xs, _ = map_jacobian_product(self.model, self.u0, self.p0, self.period)
            winding = Winding.from_lift(self.model, xs[-1] - self.u0).vector()
        self.winding = np.asarray(winding, float).astype(int)
        self.w = _winding_shift(self.model, self.winding)
        m = self.model
        self._f, self._J, self._Jp = m.numeric.raw("f"), m.numeric.raw("J"), m.numeric.raw("Jp")

    # -- the problem -------------------------------------------------------
    def params(self, u, lam) -> np.ndarray:
        p = self.p0.copy()
        p[self.ip] = lam
        return p

    def residual_jacobian(self, u, lam):
        pl = self.params(u, lam).tolist()
        x = np.asarray(u, float)
        D = np.eye(self.n)
        dl = np.zeros(self.n)
        for _ in range(self.period):
            xl = x.tolist()
            J = self._J(xl, pl)
            dl = J @ dl + self._Jp(xl, pl)[:, self.ip]
            D = J @ D
            x = self._f(xl, pl)
        return x - np.asarray(u, float) - self.w, D - np.eye(self.n), dl

    def residual(self, u, lam):
        return self.residual_jacobian(u, lam)[0]

    def jacobian(self, u, lam):
        _, Ju, Jl = self.residual_jacobian(u, lam)
        return Ju, Jl

    def domain_violation(self, u, lam):
        bad = super().domain_violation(u, lam)
        if bad:
            return bad
        p = self.params(u, lam)
        try:
            self.model.param_vector(p)
        except ValueError as exc:
            return str(exc)
        return self.model.domain_violation(np.asarray(u, float), p)

    def closes(self, previous: PointData, point: PointData, start: PointData, step: float) -> bool:
        """The step crosses the starting parameter the way the start left it, on the starting orbit.

        A family of period-k points of a circle map (a tongue at fixed
        parameters: node and saddle joined at two folds) is a closed loop on
        the torus that comes back through another lift, or another point of
        the orbit, which the engine's test in ``u`` does not see. Here the
        step passes through a point of the starting orbit (angles modulo
        their periods) moving as the start did
        (:func:`~bifurc.continuation.tests.step_passes_start`). The
        interpolated crossing of ``lam0`` missed it where a fold lies inside
        the step, and the loop was walked again (each fold reported two or
        three times).
        """
        xs, _ = map_jacobian_product(self.model, start.u, self.params(start.u, start.lam), self.period)
        return step_passes_start(self, self.model, previous, point, start, np.asarray(xs[:-1]), step)

    def curve_problem(self, sp, second: str, kind: str, first_range=None):
        """The LP, PD or NS curve of this period-k point (its winding kept) through ``sp`` in ``(param, second)``."""
        from ..continuation.curves import CurveProblem, MapPoints
        pts = MapPoints(self.model, self.ip, self.model.param_index(second), self.period, self.w)
        return CurveProblem(pts, kind, self.param_name, second, sp.params, sp.state, first_range)

    # -- stability and tests -------------------------------------------------
    def eigenvalues(self, point: PointData):
        mu = np.linalg.eigvals(point.Ju + np.eye(self.n))
        return mu[np.argsort(-np.abs(mu), kind="stable")].astype(complex)

    def test_functions(self, point: PointData):
        mu = point.eigenvalues
        return np.array([spectrum.flip_test(mu), spectrum.ns_test(mu)])

    def refine_special(self, kind, point: PointData):
        return refine_bp(self, kind, point)

    def accept_special(self, kind, point: PointData):
        mu = np.asarray(point.eigenvalues, complex)
        data = {"multipliers": mu.copy(), **refined_data(self, kind, point)}
        if kind == "NS":
            nd = spectrum.ns_data(mu)
            if nd is None:
                return False, {"neutral_saddle": True}  # real mu_i mu_j = 1
            data.update(nd)
        if kind == "PD":
            data["multiplier"] = complex(mu[spectrum.critical_index(mu, "PD")])
        return True, data


def map_return_map_fixed_points(rmap, model, params=None, period: int = 1, max_candidates: int = 3,
                                options: NewtonOptions = NewtonOptions()) -> list:
    """Fixed points of ``f^k`` refined from the iterates where a map's return map meets the diagonal.

    Parameters
    ----------
    rmap : ReturnMap
        From :func:`bifurc.maps.iterate.map_return_map` at the same parameters.
    model : Model or str
    params : dict, optional
    period : int
    max_candidates : int
    options : NewtonOptions

    Returns
    -------
    list of MapFixedPoint
        The converged ones, without duplicates (angles modulo their periods).
    """
    from .poincare import diagonal_candidates
    model = load_model(model)
    found = []
    for i in diagonal_candidates(rmap, period, max_candidates):
        fp = map_fixed_point(model, rmap.crossings.x[i], params, period=period, options=options)
        if fp.converged and not any(same_point(model, fp.x, g.x) for g in found):
            found.append(fp)
    return found
