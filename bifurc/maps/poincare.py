"""The Poincaré map of a flow: :class:`PoincareMap`.

``P`` from the section to itself as a function, with its Jacobian from the
variational equations and the section geometry

  .. math:: DP(x) = \\left(I - \\frac{f(x^*)\\, \\nabla h(x^*)^T}{\\nabla h(x^*) \\cdot f(x^*)}\\right) \\Phi(T(x)),

  ``x* = P(x)``, ``Phi`` the state-transition matrix over the return time
  ``T(x)`` (the bracket projects out the change of return time).

Fixed and periodic points of ``P`` are in :mod:`bifurc.maps.poincare_fixed`; the
crossing search is :mod:`bifurc.maps.crossings`, return maps :mod:`bifurc.maps.return_maps`,
the options :mod:`bifurc.maps.options` (the names are re-exported here for old imports).

References
----------
Yu. A. Kuznetsov, Elements of Applied Bifurcation Theory, 3rd ed., Springer
(2004), Sec. 1.5 (Poincaré maps) and 1.6 (their multipliers and the Floquet
multipliers of the cycle).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import IntegrationError
from ..model import load_model
from .crossings import Crossings, budget_stop, section_crossings
from .options import IntegratorOptions, PoincareOptions, ReturnMapOptions
from .return_maps import (ReturnMap, check_lo, coordinate_function, coordinate_values, diagonal_candidates,
                          make_return_map, return_map, wrap)
from .sections import SectionFunctions, parse_section
from .._checks import is_integer

__all__ = ["PoincareMap", "PoincareImage", "NoReturnError",
           # re-exported from their new homes
           "IntegratorOptions", "ReturnMapOptions", "PoincareOptions", "Crossings", "ReturnMap",
           "section_crossings", "return_map", "wrap", "coordinate_function", "coordinate_values",
           "diagonal_candidates", "make_return_map", "check_lo", "budget_stop"]


class NoReturnError(IntegrationError):
    """The trajectory did not come back to the section within the allowed time."""


@dataclass
class PoincareImage:
    """One application of the Poincaré map (plain data).

    Attributes
    ----------
    x : numpy.ndarray, shape (n,)
        ``P(x0)``, on the section (lift).
    t : float
        Return time.
    jacobian : numpy.ndarray, shape (n, n), or None
        ``DP`` in the ambient coordinates (maps into the tangent space of the
        section at ``P(x0)``; ``DP f(x0) = 0`` on a cycle).
    monodromy : numpy.ndarray, shape (n, n), or None
        ``Phi(T)``, the state-transition matrix over the return time.
    """

    x: np.ndarray
    t: float
    jacobian: np.ndarray | None = None
    monodromy: np.ndarray | None = None


class PoincareMap:
    """The Poincaré (first-return) map of a section, with its Jacobian.

    Parameters
    ----------
    model : Model or str
        A flow.
    section : Section or str
    params : dict or array, optional
    options : PoincareOptions

    Examples
    --------
    >>> P = PoincareMap("stuart_landau", "y=0,x>0,up", {"mu": 1.0})   # doctest: +SKIP
    >>> img = P.evaluate([0.5, 0.0], jacobian=True)                     # doctest: +SKIP
    """

    def __init__(self, model, section, params=None, options: PoincareOptions = PoincareOptions()):
        self.model = load_model(model)
        if self.model.kind != "flow":
            raise ValueError(f"model {self.model.name!r} is a map: it is its own return map")
        self.section = parse_section(section, self.model) if isinstance(section, str) else section
        self.p = self.model.param_vector(params)
        self.options = options
        self.functions = SectionFunctions(self.model, self.section)
        self._backend, self._opts = options.integrator.resolve(self.model)
        self._event = (self.section.event(),)
        self._chunk = options.first_chunk
        self._f = self.model.numeric.raw("f")

    # -- the map -------------------------------------------------------------
    def hit(self, x0):
        """First counted crossing after ``x0``: ``(T, x(T))``.

        Raises
        ------
        NoReturnError
            None within ``max_return_time``.
        IntegrationError
            The trajectory fails on the way.
        """
        x = np.asarray(x0, float)
        t, opts = 0.0, self.options
        while t < opts.max_return_time:
            t1 = min(t + self._chunk, opts.max_return_time)
            tr = self._backend.trajectory(x, (t, t1), self.p, t_eval=[t, t1], events=self._event,
                                          **self._opts)
            rec = tr.events[0]
            if len(rec.t):
                ok = self.functions.accept(rec.x, self.p) & (rec.t > opts.min_return_time)
                if ok.any():
                    i = int(np.argmax(ok))
                    T = float(rec.t[i])
                    # the next search starts with a window a bit longer than this return
                    self._chunk = max(1.5 * T, 1e-3)
                    return T, rec.x[i].copy()
            x, t = tr.x[-1].copy(), float(tr.t[-1])
            self._chunk *= 2
        raise NoReturnError(f"no return to the section {self.section.text or self.section.describe()!r} "
                            f"within max_return_time = {opts.max_return_time:g}",
                            t=t, state=x, params=self.model.param_dict(self.p))

    def evaluate(self, x0, jacobian=False) -> PoincareImage:
        """``P(x0)`` with its return time and, optionally, ``DP`` (see the module docstring)."""
        T, xh = self.hit(x0)
        if not jacobian:
            return PoincareImage(xh, T)
        xT, Phi = self._backend.flow_jacobian(np.asarray(x0, float), (0.0, T), self.p, **self._opts)
        return PoincareImage(xT, T, self.projector(xT) @ Phi, Phi)

    def __call__(self, x0) -> np.ndarray:
        """``P(x0)``, shape (n,)."""
        return self.evaluate(x0).x

    def projector(self, x) -> np.ndarray:
        """``I - f grad_h^T / (grad_h . f)`` at ``x`` (n, n): removes the return-time change."""
        f = np.asarray(self._f(np.asarray(x, float).tolist(), self.p.tolist()), float)
        gh = self.functions.gradient(x, self.p)
        d = float(gh @ f)
        if not (abs(d) > 0 and np.isfinite(d)):
            raise IntegrationError("the flow is tangent to the section at the crossing "
                                   "(grad h . f = 0): the Poincaré map is not differentiable there",
                                   state=x, params=self.model.param_dict(self.p))
        return np.eye(self.model.n_states) - np.outer(f, gh) / d

    def iterate(self, x0, k=1, jacobian=False):
        """``k`` applications of ``P``: list of :class:`PoincareImage` and ``D(P^k)`` (or None)."""
        if not (is_integer(k) and k >= 1):
            raise ValueError(f"k = {k!r}; expected an integer >= 1")
        imgs, x = [], np.asarray(x0, float)
        D = np.eye(self.model.n_states) if jacobian else None
        for _ in range(int(k)):
            img = self.evaluate(x, jacobian)
            imgs.append(img)
            if jacobian:
                D = img.jacobian @ D
            x = img.x
        return imgs, D
