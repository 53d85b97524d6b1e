"""bifurc: bifurcation and continuation analysis of small ODE systems with angles.

Public API (each name lives in the submodule given; the heavier ones are
imported on first use, so ``import bifurc`` stays fast):

- models: :class:`Model`, :class:`Parameter`, :func:`load_model`, :func:`available_models`
- trajectories: :func:`integrate`, :class:`Trajectory`, :class:`Event`, :func:`get_backend`,
  :class:`IntegratorOptions` (:mod:`bifurc.backends.options`)
- angles: :class:`Winding` and the reductions modulo the periods (:mod:`bifurc.angles`)
- continuation (:mod:`bifurc.continuation`; the engine function itself is
  ``bifurc.continuation.continuation``, as the subpackage has its name): :class:`PALC`,
  :class:`ContinuationOptions`, :func:`continue_equilibrium`, :func:`continue_curve` (two-parameter
  curves of equilibria, map points and cycles), :func:`continue_codim2`,
  :class:`Branch`, :class:`SpecialPoint`
- periodic orbits (:mod:`bifurc.periodic`): :class:`CycleProblem`, :func:`solve_cycle`,
  :func:`cycle_from_integration`, :func:`continue_cycle`, :func:`continue_cycle_curve`,
  :func:`multipliers`
- sections and maps (:mod:`bifurc.maps`): :func:`parse_section`, :func:`return_map`,
  :class:`PoincareMap`, :func:`poincare_fixed_point`, :func:`iterate_map`, :func:`map_fixed_point`
- statuses: :class:`Status` (:mod:`bifurc.results`), the one status enum of every result
- results: :class:`BifurcationDiagram` (:mod:`bifurc.diagram`), :func:`save_diagram`,
  :func:`load_diagram`, :func:`save_branch`, :func:`load_branch` (:mod:`bifurc.io`)
- runs, what a user asks for, the CLI's choices (:mod:`bifurc.run`, ``from bifurc import run``):
  ``run.continue_equilibria``, ``run.continue_cycles``, ``run.find_cycle``, ``run.compute_return_map``
- errors: :class:`IntegrationError`, :class:`ModelError`, :class:`ParameterError`,
  :class:`ParseError`
"""

from .errors import BifurcError, IntegrationError, ModelError, ParameterError, ParseError
from .integrate import integrate

__version__ = "0.1.0"

# Everything else loads on first use; ``import bifurc`` itself imports no numpy, so that a program
# (the CLI) can still choose its numerical libraries' set-up after it (see bifurc.cli.main).
# ``integrate`` stays eager: it is also the name of a submodule, which importing would otherwise
# bind in its place.
_LAZY = {
    "Model": "model", "Parameter": "model", "DomainConstraint": "model",
    "load_model": "model", "available_models": "model",
    "Event": "backends", "Trajectory": "backends", "get_backend": "backends",
    "PALC": "continuation", "ContinuationOptions": "continuation",
    "continue_equilibrium": "continuation", "continue_codim2": "continuation", "continue_curve": "continuation",
    "Branch": "continuation", "SpecialPoint": "continuation",
    "CycleProblem": "periodic", "solve_cycle": "periodic", "cycle_from_integration": "periodic",
    "continue_cycle": "periodic", "continue_cycle_curve": "periodic", "multipliers": "periodic",
    "parse_section": "maps", "return_map": "maps", "PoincareMap": "maps",
    "poincare_fixed_point": "maps", "iterate_map": "maps", "map_fixed_point": "maps",
    "BifurcationDiagram": "diagram",
    "Status": "results", "Winding": "angles", "IntegratorOptions": "backends",
    "save_diagram": "io", "load_diagram": "io", "save_branch": "io", "load_branch": "io",
}

__all__ = ["Model", "Parameter", "DomainConstraint", "load_model", "available_models",
           "integrate", "Trajectory", "Event", "get_backend", "BifurcError", "IntegrationError",
           "ModelError", "ParameterError", "ParseError", "__version__", *_LAZY]


from ._lazy import lazy_attributes  # noqa: E402

__getattr__, __dir__ = lazy_attributes(__name__, _LAZY)
