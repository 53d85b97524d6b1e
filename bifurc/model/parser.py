"""Former home of the model-file parser (kept so that old imports work).

The expression parser is :mod:`bifurc.model.expr`, the file loader :mod:`bifurc.model.toml`.
"""
from .expr import FUNCTIONS, parse_expression
from .toml import load_toml_model

__all__ = ["parse_expression", "load_toml_model", "FUNCTIONS"]
