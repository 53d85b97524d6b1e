"""How trajectories are integrated: :class:`IntegratorOptions` and :func:`resolve_method`.

========== ========= =================================================
method     backend   accuracy control
========== ========= =================================================
"taylor"   heyoka    ``tol`` (default 1e-15), Taylor order from it
"dop853"   scipy     ``rtol``, ``atol`` (also "rk45", "radau", "bdf",
                     "lsoda", "rk23")
"rk4"      rk4       fixed step ``h``
========== ========= =================================================

Where heyoka is not installed, ``method="taylor"`` runs scipy's DOP853 at
``rtol = max(tol, 1e-13)``, ``atol = rtol*1e-2`` and warns once.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from .heyoka_backend import HAVE_HEYOKA
from .registry import get_backend
from .scipy_backend import SCIPY_METHODS

__all__ = ["IntegratorOptions", "resolve_method"]

_warned = []


def _positive(name, value):
    """``value`` as a float, or a ValueError naming it unless positive and finite."""
    if value is None:
        return None
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} = {value!r}; expected a positive finite number") from None
    if not (v > 0 and np.isfinite(v)):
        raise ValueError(f"{name} = {value!r}; expected a positive finite number")
    return v


def resolve_method(method: str, backend: str | None, tol, rtol, atol, h):
    """Backend name and keyword options for ``method`` (see the module table)."""
    if not isinstance(method, str):
        raise ValueError(f"method = {method!r}; expected 'taylor', 'rk4' or one of {sorted(SCIPY_METHODS)}")
    if backend not in (None, "heyoka", "scipy", "rk4"):
        raise ValueError(f"backend = {backend!r}; expected 'heyoka', 'scipy' or None")
    tol, rtol, atol, h = (_positive(n, v) for n, v in (("tol", tol), ("rtol", rtol), ("atol", atol), ("h", h)))
    m = method.lower()
    if m == "taylor":
        if backend in (None, "heyoka") and HAVE_HEYOKA:
            return "heyoka", {"tol": 1e-15 if tol is None else float(tol)}
        if backend == "heyoka":
            raise ImportError("backend='heyoka' requested but heyoka is not installed")
        if not _warned and backend is None:
            warnings.warn("heyoka is not installed: method='taylor' falls back to scipy DOP853",
                          RuntimeWarning, stacklevel=3)
            _warned.append(1)
        r = max(1e-15 if tol is None else float(tol), 1e-13)
        return "scipy", {"method": "dop853", "rtol": r, "atol": r * 1e-2}
    if m in SCIPY_METHODS:
        if backend not in (None, "scipy"):
            raise ValueError(f"method {method!r} runs on backend 'scipy', not {backend!r}")
        opts = {"method": m}
        if rtol is not None:
            opts["rtol"] = float(rtol)
        if atol is not None:
            opts["atol"] = float(atol)
        return "scipy", opts
    if m == "rk4":
        if h is None:
            raise ValueError("method 'rk4' needs a step: h=...")
        return "rk4", {"h": float(h)}
    raise ValueError(f"method = {method!r}; expected 'taylor', 'rk4' or one of {sorted(SCIPY_METHODS)}")


@dataclass(frozen=True)
class IntegratorOptions:
    """How trajectories are integrated (see :func:`bifurc.integrate`).

    Parameters
    ----------
    method : str
        "taylor" (heyoka, default) or a scipy method ("dop853", ...);
        "rk4" cannot locate crossings and is refused.
    tol : float or None
        Taylor tolerance (default 1e-15).
    rtol, atol : float or None
        scipy tolerances (defaults 1e-10, 1e-12).
    backend : str or None
        Force "heyoka" or "scipy".
    """

    method: str = "taylor"
    tol: float | None = None
    rtol: float | None = None
    atol: float | None = None
    backend: str | None = None

    def __post_init__(self):
        if self.method == "rk4":
            raise ValueError("IntegratorOptions.method = 'rk4': fixed-step RK4 does not locate "
                             "section crossings; expected 'taylor' or a scipy method such as 'dop853'")
        for name in ("tol", "rtol", "atol"):
            v = getattr(self, name)
            if v is not None and not (v > 0 and math.isfinite(v)):
                raise ValueError(f"IntegratorOptions.{name} = {v!r}; expected a positive number or None")
        resolve_method(self.method, self.backend, self.tol, self.rtol, self.atol, None)

    def resolve(self, model):
        """``(backend object, keyword options)`` for ``model``."""
        name, opts = resolve_method(self.method, self.backend, self.tol, self.rtol, self.atol, None)
        return get_backend(model, name), opts
