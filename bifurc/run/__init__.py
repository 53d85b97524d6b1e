"""What a user asks for, as library calls: the layer between the numerics and the CLI.

One function per task, as AUTO's Python ``run()`` is; the CLI parses its
arguments into the same choices (frozen, validated dataclasses of
:mod:`bifurc.run.options`), calls one of these and prints or writes files.

- :func:`continue_equilibria` (equilibria of flows, fixed points of maps; a special point in two parameters)
- :func:`continue_cycles` (from an integration, a guess or a Hopf point; LPC, PD, NS in two parameters)
- :func:`continue_from` (restart from a labelled point of a saved diagram: HB, BP, a curve)
- :func:`find_cycle` (one periodic orbit), :func:`compute_return_map`, :func:`integrate_model`
- :func:`save_continuation`, :func:`save_return_map`, :func:`save_cycle` (a run's files as one set)
"""
from .common import check_curve, model_of, reduced_state
from .cycles import CycleRun, continue_cycles, find_cycle, orbit_profile, save_cycle
from .equilibria import continue_equilibria
from .integrate import IntegrationRun, integrate_model, save_integration
from .models import available_models, describe_model, load_model
from .options import CycleStart, EquilibriumStart, SecondParameter, Steps, options_from
from .progress import ProgressBar
from .result import FAILED, ContinuationRun
from .return_map import ReturnMapRun, compute_return_map, save_return_map
from .restart import continue_from
from .save import check_out, check_plot_state, save_continuation

__all__ = ["continue_equilibria", "continue_cycles", "continue_from", "find_cycle", "compute_return_map", "integrate_model",
           "save_continuation", "save_return_map", "save_integration", "save_cycle", "orbit_profile", "check_out", "check_plot_state", "describe_model",
           "available_models", "load_model", "model_of", "check_curve", "reduced_state", "CycleStart", "EquilibriumStart", "SecondParameter",
           "Steps", "options_from", "ContinuationRun", "CycleRun", "ReturnMapRun", "IntegrationRun", "FAILED",
           "ProgressBar"]
