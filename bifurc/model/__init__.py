"""Symbolic models: :class:`Model`, safe model files, the model registry.

``parse_expression`` and ``load_toml_model`` are imported on first use (they need
sympy, which a model loaded from the metadata cache does not).
"""
from .model import DomainConstraint, Model, Parameter
from .registry import available_models, load_model

__all__ = ["Model", "Parameter", "DomainConstraint", "load_model", "available_models",
           "load_toml_model", "parse_expression"]

_LAZY = {"parse_expression": ".expr", "load_toml_model": ".toml"}


def __getattr__(name):
    if name in _LAZY:
        import importlib
        value = getattr(importlib.import_module(_LAZY[name], __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
