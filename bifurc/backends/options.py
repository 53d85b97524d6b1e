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
from .._checks import is_integer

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
        return "scipy", {"method": "dop853", "rtol": r if rtol is None else rtol,
                         "atol": (r * 1e-2) if atol is None else atol}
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


_FIELDS = ("method", "tol", "rtol", "atol", "h", "max_steps", "backend")


@dataclass(frozen=True)
class IntegratorOptions:
    """How trajectories are integrated: the one validated integrator-options object.

    Used by :func:`bifurc.integrate`, shooting (``ShootingOptions.integrator``),
    :class:`~bifurc.periodic.cycles.CycleProblem` (its ``backend``), sections,
    return maps, Poincaré maps and SIMD batches. Every field defaults to None,
    "the backend's default", so that two option sets can be merged
    (:meth:`merged`: the fields the second one sets win).

    Parameters
    ----------
    method : str or None
        "taylor" (heyoka), a scipy method ("dop853", "rk45", "rk23", "radau",
        "bdf", "lsoda") or "rk4" (fixed step ``h``). None: the backend's own
        (taylor for heyoka, dop853 for scipy); with no backend either,
        "taylor" (scipy DOP853, with a warning, where heyoka is missing).
    tol : float or None
        Taylor tolerance (default 1e-15).
    rtol, atol : float or None
        scipy tolerances (defaults 1e-10, 1e-12; ignored by Taylor runs).
    h : float or None
        RK4 step (required for "rk4").
    max_steps : int or None
        Step budget of one integrator call (default 10**7); exceeding it raises.
    backend : {"heyoka", "scipy", "rk4"} or None
        Force a backend.

    Raises
    ------
    ValueError
        A bad value or combination, naming it; :meth:`coerce` also rejects a
        dict with an unknown key, naming the valid ones.
    """

    method: str | None = None
    tol: float | None = None
    rtol: float | None = None
    atol: float | None = None
    h: float | None = None
    max_steps: int | None = None
    backend: str | None = None

    def __post_init__(self):
        for name in ("tol", "rtol", "atol", "h"):
            v = getattr(self, name)
            if v is not None and not (isinstance(v, (int, float, np.integer, np.floating))
                                      and not isinstance(v, bool) and v > 0 and math.isfinite(v)):
                raise ValueError(f"IntegratorOptions.{name} = {v!r}; expected a positive finite number or None")
        if self.max_steps is not None and not (is_integer(self.max_steps)
                                               and not isinstance(self.max_steps, bool) and self.max_steps >= 1):
            raise ValueError(f"IntegratorOptions.max_steps = {self.max_steps!r}; expected an integer >= 1 or None")
        if self.method is not None and not isinstance(self.method, str):
            raise ValueError(f"IntegratorOptions.method = {self.method!r}; expected 'taylor', 'rk4', one of "
                             f"{sorted(SCIPY_METHODS)} or None")
        self.backend_options()  # every other check (method names, method and backend agreeing, rk4's h)

    @classmethod
    def coerce(cls, value, what="integrator") -> "IntegratorOptions":
        """``value`` as IntegratorOptions: None, an IntegratorOptions, a dict of its fields or a backend name.

        Raises
        ------
        ValueError
            A dict with a key that is not a field (naming the valid ones), or
            anything else.
        """
        if value is None:
            return cls()
        if isinstance(value, cls):
            return value
        if isinstance(value, str):
            return cls(backend=value)
        if isinstance(value, dict):
            bad = sorted(set(value) - set(_FIELDS), key=str)
            if bad:
                raise ValueError(f"{what}: unknown option{'s' if len(bad) > 1 else ''} "
                                 f"{', '.join(map(repr, bad))}; valid: {', '.join(_FIELDS)}")
            return cls(**value)
        raise ValueError(f"{what} = {value!r}; expected IntegratorOptions, a dict of "
                         f"{', '.join(_FIELDS)}, a backend name or None")

    def merged(self, other) -> "IntegratorOptions":
        """These options with the fields ``other`` sets (not None) replacing ours."""
        other = IntegratorOptions.coerce(other)
        return IntegratorOptions(**{f: getattr(other, f) if getattr(other, f) is not None else getattr(self, f)
                                    for f in _FIELDS})

    def backend_options(self):
        """``(backend name, keyword options of its methods)``."""
        method = self.method
        if method is None:
            method = {"scipy": "dop853", "rk4": "rk4"}.get(self.backend, "taylor")
        name, opts = resolve_method(method, self.backend, self.tol, self.rtol, self.atol, self.h)
        if name == "scipy" and self.method is None and self.backend == "scipy":
            # the scipy backend chosen by name: its own defaults, unless tolerances are given
            opts = {"method": "dop853", **{k: float(getattr(self, k)) for k in ("rtol", "atol")
                                           if getattr(self, k) is not None}}
        if self.max_steps is not None:
            opts["max_steps"] = int(self.max_steps)
        return name, opts

    def resolve(self, model):
        """``(backend object, keyword options)`` for ``model``."""
        name, opts = self.backend_options()
        return get_backend(model, name), opts
