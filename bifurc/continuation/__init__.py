"""Continuation: the generic engine and the problems built on it.

- :func:`continuation`, :class:`PALC`, :class:`ContinuationOptions`, :class:`UserPoint` (engine; step by step:
  ``engine.start`` / ``engine.step`` / ``engine.result``)
- :class:`CheckpointOptions`, :class:`CheckpointMismatch` (checkpoints: resume a run in another process)
- :class:`ZeroProblem`, :class:`PointData` (the contract problems follow)
- :class:`Branch`, :class:`SpecialPoint`, :class:`BranchStatus` (results)
- :func:`switch_branch`, :func:`branch_point_directions` (branch switching)
- :class:`EquilibriumProblem`, :func:`continue_equilibrium` (equilibria: LP, BP, HB)
- :func:`continue_curve` (:mod:`.curves`: the one two-parameter formulation, for
  equilibria, map points and cycles); :class:`FoldCurveProblem`,
  :class:`HopfCurveProblem`, :func:`continue_codim2` (its equilibrium part)
- :func:`first_lyapunov` (Hopf normal form)
"""
from .branch import Branch, BranchStatus, SpecialPoint
from .engine import (PALC, ContinuationOptions, UserPoint, branch_point_directions, continuation, correct,
                     switch_branch)
from .checkpoint import CheckpointMismatch, CheckpointOptions
from .problem import PointData, ZeroProblem
from .equilibria import EquilibriumProblem, continue_equilibrium  # noqa: E402  (after the engine)
from .codim2 import FoldCurveProblem, HopfCurveProblem, continue_codim2  # noqa: E402
from .curves import continue_curve  # noqa: E402
from .normal_forms import first_lyapunov  # noqa: E402

__all__ = ["continuation", "PALC", "ContinuationOptions", "UserPoint", "CheckpointOptions", "CheckpointMismatch",
           "correct", "switch_branch",
           "branch_point_directions", "ZeroProblem", "PointData", "Branch", "SpecialPoint",
           "BranchStatus", "EquilibriumProblem", "continue_equilibrium", "FoldCurveProblem",
           "HopfCurveProblem", "continue_codim2", "continue_curve", "first_lyapunov"]
