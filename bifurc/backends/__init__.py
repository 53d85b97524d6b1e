"""Integrators: heyoka (default), scipy (portable) and fixed-step RK4.

:func:`get_backend` returns the compiled backend object for a model, shared
per process so that compiled code is built once; :class:`IntegratorOptions`
is the one validated description of how to integrate.
"""
from .base import SECOND_ORDER_BACKENDS, Backend, Event, EventRecord, FlowSecond, Trajectory
from .heyoka_backend import HAVE_HEYOKA, HeyokaBackend
from .options import IntegratorOptions, resolve_method
from .registry import default_backend_name, get_backend
from .rk4 import RK4Backend
from .scipy_backend import SCIPY_METHODS, ScipyBackend

__all__ = ["Backend", "Event", "EventRecord", "Trajectory", "HeyokaBackend", "ScipyBackend",
           "RK4Backend", "get_backend", "HAVE_HEYOKA", "SCIPY_METHODS", "default_backend_name",
           "IntegratorOptions", "resolve_method", "FlowSecond", "SECOND_ORDER_BACKENDS"]
