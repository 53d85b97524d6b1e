"""Fixed and periodic points of a Poincaré map, by Newton in section coordinates.

A point of period ``k`` satisfies ``P^k(x) = x + w`` with ``w`` a whole number
of periods in each angle (the winding of the cycle; lifts are kept). The
unknowns are ``n - 1`` coordinates ``y`` on the section: with a base point
``x_b`` on it, its unit normal ``nu`` and an orthonormal basis ``Q`` (n, n-1)
of the normal's complement, the chart is ``x(y) = x_b + Q y + s(y) nu`` with
``s`` solving ``h(x(y)) = h(x_b)``. The residual is
``G(y) = Q^T (P^k(x(y)) - w - x_b) - y`` with Jacobian
``Q^T D(P^k) dx/dy - I``, ``dx/dy = Q - nu (grad h^T Q) / (grad h . nu)``.
At a solution the eigenvalues of ``M = Q^T D(P^k) dx/dy`` are the cycle's
non-trivial Floquet multipliers (Kuznetsov 2004, Sec. 1.6).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..angles import Winding
from ..errors import IntegrationError
from .fixed_points import MapFixedPoint
from ..newton import NewtonOptions, newton
from .poincare import PoincareMap
from .return_maps import diagonal_candidates
from ..results import Status
from .._checks import is_integer

__all__ = ["PoincareFixedPoint", "poincare_fixed_point", "SectionChart"]


class SectionChart:
    """Coordinates ``y`` (n-1,) on a section near a base point (see the module docstring).

    Parameters
    ----------
    functions : SectionFunctions
    p : numpy.ndarray
        Parameter vector.
    x_base : array_like, shape (n,)
        Near the section; it is moved onto it along the gradient of ``h``.
    """

    def __init__(self, functions, p, x_base):
        self.fns, self.p = functions, np.asarray(p, float)
        x = np.asarray(x_base, float)
        self.level = functions.level_of(x, p)
        g = functions.gradient(x, p)
        nrm = float(np.linalg.norm(g))
        if not (nrm > 0 and np.isfinite(nrm)):
            raise ValueError(f"the section function has no gradient at {x.tolist()}: cannot build a chart")
        self.normal = g / nrm
        # orthonormal complement of the normal: the last n-1 columns of a full QR
        q, _ = np.linalg.qr(np.column_stack([self.normal, np.eye(len(x))]))
        self.Q = q[:, 1:len(x)]
        self.base = x
        self.base = self.point(np.zeros(len(x) - 1))

    def point(self, y) -> np.ndarray:
        """``x(y)`` on the section (scalar Newton on ``s``; exact in one step for linear ``h``)."""
        x = self.base + self.Q @ np.asarray(y, float)
        for _ in range(30):
            r = self.fns.value(x, self.p) - self.level
            d = float(self.fns.gradient(x, self.p) @ self.normal)
            if not (abs(d) > 0 and np.isfinite(d)):
                raise IntegrationError("the section chart degenerates (grad h . normal = 0)",
                                       state=x)
            ds = -r / d
            x = x + ds * self.normal
            if abs(ds) <= 1e-15 * (1 + np.max(np.abs(x))):
                break
        return x

    def coords(self, x) -> np.ndarray:
        """``y`` of a point ``x`` near the section (the normal part is dropped)."""
        return self.Q.T @ (np.asarray(x, float) - self.base)

    def tangent(self, x) -> np.ndarray:
        """``dx/dy`` at ``x = x(y)``, shape (n, n-1)."""
        g = self.fns.gradient(x, self.p)
        return self.Q - np.outer(self.normal, g @ self.Q) / float(g @ self.normal)


@dataclass
class PoincareFixedPoint(MapFixedPoint):
    """A fixed point (period ``k``) of a Poincaré map: a cycle of the flow (plain data).

    Attributes
    ----------
    x : numpy.ndarray, shape (n,)
        The point on the section (lift).
    period : int
        ``k`` (returns per cycle).
    return_time : float
        Time of the ``k`` returns: the period of the cycle.
    winding : numpy.ndarray of int, shape (n,)
        Periods each angle advances per cycle (0 for non-angles).
    multipliers : numpy.ndarray, shape (n-1,)
        Eigenvalues of ``D(P^k)`` restricted to the section, by decreasing modulus.
    orbit : numpy.ndarray, shape (k, n)
        The ``k`` points on the section.
    status : str
        ``"converged"`` or the Newton status.
    message : str
    newton : NewtonResult
    """

    # The fields, `converged` and `stable` are those of MapFixedPoint; only the return time is new.
    return_time: float = float("nan")


def _failed(x, k, n, why, res=None):
    nan = np.full(n - 1, np.nan)
    return PoincareFixedPoint(np.asarray(x, float), k, np.zeros(n, int), nan, np.zeros((0, n)),
                              Status.FAILED if res is None else res.status, why, res, return_time=np.nan)


def poincare_fixed_point(pmap: PoincareMap, x0, period: int = 1, winding=None,
                         options: NewtonOptions = NewtonOptions(tol=1e-10, step_tol=1e-9)) -> PoincareFixedPoint:
    """Solve ``P^k(x) = x + w`` near ``x0`` by Newton (:func:`bifurc.newton.newton`).

    Parameters
    ----------
    pmap : PoincareMap
    x0 : array_like, shape (n,)
        Guess near the section (for example a crossing from a return map).
    period : int
        ``k >= 1``.
    winding : array_like of int, shape (n,), optional
        Periods per angle per cycle; default: read off ``P^k(x0) - x0``.
    options : NewtonOptions

    Returns
    -------
    PoincareFixedPoint
        ``status != "converged"`` with a message when Newton fails or the
        trajectory cannot be continued (no numbers from a failed run are kept).
    """
    if not (is_integer(period) and period >= 1):
        raise ValueError(f"period = {period!r}; expected an integer >= 1")
    model = pmap.model
    n = model.n_states
    if n < 2:
        raise ValueError("a Poincaré map needs a flow with at least 2 states")
    try:
        chart = SectionChart(pmap.functions, pmap.p, x0)
        imgs, _ = pmap.iterate(chart.base, period)
    except IntegrationError as exc:
        return _failed(x0, period, n, f"the start does not return to the section: {exc}")
    wind = Winding.from_lift(model, imgs[-1].x - chart.base) if winding is None else Winding.of(model, winding)
    w_int, w = wind.vector(), wind.shift

    def fun_jac(y):
        x = chart.point(y)
        imgs_, D = pmap.iterate(x, period, jacobian=True)
        G = chart.coords(imgs_[-1].x - w) - y
        JG = chart.Q.T @ D @ chart.tangent(x) - np.eye(n - 1)
        return G, JG

    res = newton(None, None, np.zeros(n - 1), options, fun_jac=fun_jac)
    if not res.converged:
        return _failed(chart.point(res.x) if np.all(np.isfinite(res.x)) else x0, period, n,
                       f"Newton: {res.message}", res)
    x = chart.point(res.x)
    speed = float(np.max(np.abs(model.rhs(x, pmap.p))))
    if speed <= 1e-8 * (1.0 + float(np.max(np.abs(x)))):
        # the crossings spiral into an equilibrium on the section: there P(x) = x, but no orbit returns
        return _failed(x, period, n, f"Newton converged onto an equilibrium (|f| = {speed:.1e}), not a "
                                     "periodic orbit")
    try:
        imgs, D = pmap.iterate(x, period, jacobian=True)
    except IntegrationError as exc:
        return _failed(x, period, n, f"the solution does not return: {exc}", res)
    M = chart.Q.T @ D @ chart.tangent(x)
    mult = np.linalg.eigvals(M)
    mult = mult[np.argsort(-np.abs(mult))]
    if np.all(np.abs(mult.imag) <= 1e-14 * np.maximum(1, np.abs(mult))):
        mult = mult.real
    orbit = np.array([x] + [im.x for im in imgs[:-1]])
    T = float(sum(im.t for im in imgs))
    return PoincareFixedPoint(x, int(period), w_int.astype(int), mult, orbit, Status.CONVERGED,
                              res.message, res, return_time=T)


def return_map_fixed_points(rmap, pmap: PoincareMap, period: int = 1, max_candidates: int = 4,
                            options: NewtonOptions = NewtonOptions(tol=1e-10, step_tol=1e-9)) -> list:
    """Fixed points of ``P^k`` started from the crossings where a return map has them.

    Candidates come from :func:`~bifurc.maps.poincare.diagonal_candidates`;
    each is refined by :func:`poincare_fixed_point`.

    Parameters
    ----------
    rmap : ReturnMap
        A return map computed on the same section and parameters as ``pmap``.
    pmap : PoincareMap
    period : int
    max_candidates : int
    options : NewtonOptions

    Returns
    -------
    list of PoincareFixedPoint
        Empty for a 1-D flow. The converged ones, without duplicates (same point modulo the angles'
        periods), in the order of increasing ``|d_n|`` of their candidates.
    """
    k = int(period)
    if pmap.model.n_states < 2:  # a 1-D flow's section is a point: nothing to solve
        return []
    cand = diagonal_candidates(rmap, k, max_candidates)
    from ..angles import same_point
    found = []
    for i in cand:
        fp = poincare_fixed_point(pmap, rmap.crossings.x[i], period=k, options=options)
        if fp.converged and not any(same_point(pmap.model, fp.x, g.x) for g in found):
            found.append(fp)
    return found
