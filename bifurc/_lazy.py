"""Module attributes loaded on first use (PEP 562), so that ``import bifurc`` pays only for what a run uses."""
from __future__ import annotations

import importlib


def lazy_attributes(module_name: str, table: dict):
    """``(__getattr__, __dir__)`` for the package ``module_name``: a name in ``table`` is imported from
    the submodule ``table[name]`` when first asked for, then kept in the package's globals."""
    import sys

    def __getattr__(name):
        if name in table:
            value = getattr(importlib.import_module(f".{table[name]}", module_name), name)
            setattr(sys.modules[module_name], name, value)
            return value
        raise AttributeError(f"module {module_name!r} has no attribute {name!r}")

    def __dir__():
        return sorted(set(vars(sys.modules[module_name])) | set(table))

    return __getattr__, __dir__
