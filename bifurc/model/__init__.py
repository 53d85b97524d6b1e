"""Symbolic models: :class:`Model`, safe model files, the model registry."""
from .model import DomainConstraint, Model, Parameter
from .expr import parse_expression
from .toml import load_toml_model
from .registry import available_models, load_model

__all__ = ["Model", "Parameter", "DomainConstraint", "load_model", "available_models",
           "load_toml_model", "parse_expression"]
