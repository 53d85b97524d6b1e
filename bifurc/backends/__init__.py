"""Integrators: heyoka (default), scipy (portable) and fixed-step RK4.

:func:`get_backend` returns the compiled backend object for a model, shared
per process so that compiled code is built once.
"""
from .base import SECOND_ORDER_BACKENDS, Backend, Event, EventRecord, FlowSecond, Trajectory
from .heyoka_backend import HAVE_HEYOKA, HeyokaBackend
from .rk4 import RK4Backend
from .scipy_backend import SCIPY_METHODS, ScipyBackend

__all__ = ["Backend", "Event", "EventRecord", "Trajectory", "HeyokaBackend", "ScipyBackend",
           "RK4Backend", "get_backend", "HAVE_HEYOKA", "SCIPY_METHODS", "default_backend_name",
           "FlowSecond", "SECOND_ORDER_BACKENDS"]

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
