"""One compiled backend object per (model, backend name), shared per process."""
from __future__ import annotations

from .base import Backend
from .heyoka_backend import HAVE_HEYOKA, HeyokaBackend
from .rk4 import RK4Backend
from .scipy_backend import ScipyBackend

__all__ = ["get_backend", "default_backend_name"]

_BACKENDS = {"heyoka": HeyokaBackend, "scipy": ScipyBackend, "rk4": RK4Backend}
_INSTANCES = {}


def default_backend_name() -> str:
    """``"heyoka"`` where it is installed, else ``"scipy"``."""
    return "heyoka" if HAVE_HEYOKA else "scipy"


def get_backend(model, name=None) -> Backend:
    """The backend ``name`` ("heyoka", "scipy", "rk4"; default: heyoka if installed) for ``model``."""
    name = name or default_backend_name()
    if name not in _BACKENDS:
        raise ValueError(f"backend = {name!r}; expected one of {sorted(_BACKENDS)}")
    key = (model.key, id(model), name)
    if key not in _INSTANCES:
        _INSTANCES[key] = _BACKENDS[name](model)
    return _INSTANCES[key]
