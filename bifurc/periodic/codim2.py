"""LPC, PD and NS curves of periodic orbits: the old entry point, now a thin wrapper.

The formulation lives in :mod:`bifurc.periodic.cycle_curves` (the cycle part of the one
minimally augmented formulation of :mod:`bifurc.continuation.curves`). This module keeps
``CycleCurveProblem``, ``continue_cycle_curve`` and ``codim2_tests`` importable from their old path.
"""
from .cycle_curves import CURVES, CycleCurveProblem, codim2_tests, continue_cycle_curve

__all__ = ["CycleCurveProblem", "continue_cycle_curve", "codim2_tests", "CURVES"]
