"""Rotation numbers, locking, Devil's staircases and Arnold tongues.

- :mod:`.birkhoff`: :func:`frequencies` (plain and weighted Birkhoff averages with
  error bars), :class:`AverageOptions`, :func:`mean_frequencies` (of a trajectory)
- :mod:`.locking`: :func:`rotation` (p:q named exactly, the locked orbit converged),
  :func:`simplest_fraction`, :class:`RotationResult`
- :mod:`.staircase`: :func:`staircase` (one parameter; plateau edges located as folds)
- :mod:`.tongues`: :func:`tongues` (fold curves from the staircase's edges; the Farey tree)
- :mod:`.graze_edges`: :func:`~.graze_edges.graze_edge` (tongue edges that are no folds: GR curves)

The heavier modules are imported on first use of their names.
"""
import importlib

from .birkhoff import AverageOptions, Frequencies, frequencies, mean_frequencies, weighted_average

_LAZY = {"rotation": "locking", "RotationOptions": "locking", "RotationResult": "locking",
         "simplest_fraction": "locking", "name_ratio": "locking",
         "staircase": "staircase", "StaircaseOptions": "staircase", "Staircase": "staircase",
         "tongues": "tongues", "TongueOptions": "tongues", "TongueMap": "tongues", "farey_tree": "tongues"}

__all__ = ["AverageOptions", "Frequencies", "frequencies", "mean_frequencies", "weighted_average", *_LAZY]


def __getattr__(name):
    if name in _LAZY:
        return getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
