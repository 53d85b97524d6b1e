"""What a user asks for, as library calls: the layer between the numerics and the CLI.

One function per task, as AUTO's Python ``run()`` is; the CLI parses its
arguments into the same choices (frozen, validated dataclasses of
:mod:`bifurc.run.options`), calls one of these and prints or writes files.

- :func:`continue_equilibria` (equilibria of flows, fixed points of maps; a special point in two parameters)
- :func:`continue_cycles` (from an integration, a guess or a Hopf point; LPC, PD, NS in two parameters)
- :func:`continue_from` (restart from a labelled point of a saved diagram: HB, BP, a curve)
- :func:`find_cycle` (one periodic orbit), :func:`compute_return_map`, :func:`integrate_model`
- :func:`save_continuation`, :func:`save_return_map`, :func:`save_cycle`, :func:`save_integration` (a run's
  files as one set; :func:`cycle_doc`, :func:`integration_doc` the JSON documents they write)
"""

# Names load their module on first use (PEP 562): a CLI run imports only the task it runs
# (``run.cycles`` pulls in the periodic-orbit and rotation machinery, ~0.1 s, that a continuation of
# equilibria never uses).
_LAZY = {
    "check_curve": "common", "model_of": "common", "reduced_state": "common", "CycleRun": "cycles",
    "continue_cycles": "cycles", "find_cycle": "cycles", "orbit_profile": "cycles", "save_cycle": "cycles",
    "cycle_doc": "cycles", "integration_doc": "integrate",
    "continue_equilibria": "equilibria", "IntegrationRun": "integrate", "integrate_model": "integrate", "save_integration": "integrate",
    "available_models": "models", "describe_model": "models", "load_model": "models", "CycleStart": "options",
    "EquilibriumStart": "options", "SecondParameter": "options", "Steps": "options", "options_from": "options",
    "ProgressBar": "progress", "FAILED": "result", "ContinuationRun": "result", "ReturnMapRun": "return_map",
    "compute_return_map": "return_map", "save_return_map": "return_map", "continue_from": "restart", "check_out": "save",
    "check_plot_state": "save", "save_continuation": "save",
}

__all__ = ["continue_equilibria", "continue_cycles", "continue_from", "find_cycle", "compute_return_map", "integrate_model",
           "save_continuation", "save_return_map", "save_integration", "save_cycle", "cycle_doc", "integration_doc", "orbit_profile", "check_out", "check_plot_state", "describe_model",
           "available_models", "load_model", "model_of", "check_curve", "reduced_state", "CycleStart", "EquilibriumStart", "SecondParameter",
           "Steps", "options_from", "ContinuationRun", "CycleRun", "ReturnMapRun", "IntegrationRun", "FAILED",
           "ProgressBar"]


from .._lazy import lazy_attributes  # noqa: E402

__getattr__, __dir__ = lazy_attributes(__name__, _LAZY)
