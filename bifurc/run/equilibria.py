"""Run: continue equilibria (fixed points of maps) in one parameter, then a special point in two."""
from __future__ import annotations

import time
from dataclasses import replace

from ..diagram import BifurcationDiagram
from ..errors import StartFailed
from .common import check_choices, model_of, params_of, state_vector, ranges_within_bounds
from .curves import follow_point
from .progress import watch
from .options import EQUILIBRIUM_CURVES, MAP_CURVES, EquilibriumStart, Steps, check_range
from .result import ContinuationRun

__all__ = ["continue_equilibria", "equilibrium_guess", "equilibrium_problem", "one_pitchfork_row"]

_CURVE_NAMES = {"LP": "fold", "HB": "Hopf", "PD": "flip", "NS": "Neimark-Sacker"}

#: Step growth after an easy correction on branches and curves of equilibria (the engine's default
#: is 1.5): measured on issue 14's T1 / T1' (vesicle), with the first step at ``ds_max`` (below),
#: 165 -> 141 points, the same special points (to 1e-10) and no step longer than before.
GROW = 2.0
#: Near a fold a step that grows straight back to the length that just failed fails again (the
#: undamped corrector's first step does not reduce the residual): hold the length after a retry
#: (:class:`~bifurc.continuation.ContinuationOptions` ``hold_after_retry``).
HOLD_AFTER_RETRY = True
#: Points located inside a step (special points, ends on a bound): Newton started from the step's
#: cubic Hermite interpolant, and the located point polished
#: (:class:`~bifurc.continuation.ContinuationOptions` ``interpolate_inside``, ``polish_located``).
#: T1 / T1' (vesicle): residual evaluations 422 -> 403 and 253 -> 226 at the same points (the
#: polish: +7 and +5 of them); the evaluations inside long steps converge (T1' at three times its
#: ds_max: the Hopf point could not be located from the line's starts).
INTERPOLATE_INSIDE = POLISH_LOCATED = True
#: A step over a bound ends on it at the point corrected there (:class:`~bifurc.continuation.ContinuationOptions`
#: ``correct_on_bound``).
CORRECT_ON_BOUND = True


#: Default largest step of a fold or Hopf curve of equilibria of a flow: this part of its range of the second
#: parameter (branches: :data:`BRANCH_DS_MAX`). A curve of codimension-one points
#: is smooth between its codimension-two points, which its test functions and eigenvalue counts
#: locate and guard on any step (as on the curves of cycles, whose default is also a quarter of the range,
#: up to 0.5): issue 14's T1 / T1' (vesicle) fold and Hopf curves 28 -> 12 and 29 -> 13 points at a tenth,
#: 7 and 7 at a quarter, their ends the same to 1e-10; the cusp, Bogdanov-Takens and Bautin points of
#: the normal forms where the closed forms put them (tests/continuation/test_codim2.py).
CURVE_DS_MAX = 1 / 4


#: Default largest step of a branch of equilibria of a flow: this part of its parameter range (other
#: branches, e.g. fixed points of maps: a 25th, :class:`~bifurc.run.options.Steps`). Between its
#: special points a branch is smooth, and a step is shortened where it is not: by the corrector (a
#: failed correction is retried shorter), the turning test (``max_angle``) and the eigenvalue counts
#: (a step over an unexplained change of stability is refined); the points located inside a step
#: start from its Hermite interpolant, which converges inside long steps too (``interpolate_inside``).
#: Issue 14's T1 / T1' (vesicle) branches 57 -> 39 and 28 -> 13 points, the same special points and
#: ends to 1e-10; the special points of the cusp, Bautin, van der Pol, Brusselator and Lorenz branches
#: where their closed forms put them (tests/run/test_equilibrium_steps.py).
BRANCH_DS_MAX = 1 / 10


def engine_options(steps: Steps, lo, hi, *, curve: bool = False, flow_branch: bool = False, **kw):
    """``steps.engine_options(lo, hi, **kw)`` with the step control of equilibria: steps grow by
    :data:`GROW`, and the first step is ``ds_max`` unless ``steps.ds`` is given (the engine halves
    a first step whose correction fails; a branch that needs short steps gets them as before);
    ``curve``: a two-parameter curve, whose ``ds_max`` is at least :data:`CURVE_DS_MAX` of the range
    unless ``steps.ds_max`` is given; ``flow_branch``: a branch of equilibria of a flow, whose ``ds_max``
    is at least :data:`BRANCH_DS_MAX` of the range unless ``steps.ds_max`` is given. Points located inside
    a step start from its Hermite interpolant and are polished (:data:`INTERPOLATE_INSIDE`,
    :data:`POLISH_LOCATED`)."""
    kw.setdefault("grow", GROW)
    kw.setdefault("hold_after_retry", HOLD_AFTER_RETRY)
    kw.setdefault("interpolate_inside", INTERPOLATE_INSIDE)
    kw.setdefault("polish_located", POLISH_LOCATED)
    kw.setdefault("correct_on_bound", CORRECT_ON_BOUND)
    o = steps.engine_options(lo, hi, **kw)
    if (curve or flow_branch) and steps.ds_max is None:
        o = replace(o, ds_max=max(o.ds_max, (hi - lo) * (CURVE_DS_MAX if curve else BRANCH_DS_MAX)))
    return o if steps.ds is not None else replace(o, ds=o.ds_max)


def curve_engine_options(steps: Steps, lo, hi, *, flow: bool):
    """:func:`engine_options` of a fold or Hopf curve of equilibria (``flow``) or of fixed points over
    its second range ``[lo, hi]``: both ways, no user points, the undamped corrector; a flow's curves
    step up to :data:`CURVE_DS_MAX` of the range. ``continue_equilibria``'s ``--second`` and a restart
    from a label (:func:`bifurc.run.restart.continue_from`) follow the same curve."""
    return engine_options(steps, lo, hi, curve=flow, user=False, direction=0, corrector_halvings=0)


def equilibrium_guess(model, params, start: EquilibriumStart):
    """The starting guess: ``start.guess``, the end of an integration, or ``model.x0``."""
    if start.guess is not None:
        return state_vector(model, start.guess, "--start")
    if start.from_integration is not None:
        from ..continuation.equilibria import guess_from_integration
        return guess_from_integration(model, params, start.from_integration)
    return model.x0


def equilibrium_problem(model, vary, params, start: EquilibriumStart, period: int = 1, winding=None):
    """The one-parameter zero problem: equilibria of a flow, fixed points (period, winding) of a map."""
    x0 = equilibrium_guess(model, params, start)
    if model.kind == "map":
        from ..maps import MapFixedPointProblem
        if winding is not None:
            winding = [int(dict(winding).get(s, 0)) for s in model.state_names]
        return MapFixedPointProblem(model, vary, params, x0, period=period, winding=winding), x0
    from ..continuation.equilibria import EquilibriumProblem
    return EquilibriumProblem(model, vary, params, x0), x0


def continue_equilibria(model, vary: str, lam_range, *, params=None, start: EquilibriumStart = EquilibriumStart(),
                        second=None, steps: Steps = Steps(), period: int = 1, winding=None,
                        progress=None) -> ContinuationRun:
    """Continue equilibria of a flow (fixed points of a map) in ``vary``, both ways inside ``lam_range``;
    with ``second``, follow the branch's first LP or HB point (``second.curve``) in two parameters.

    Parameters
    ----------
    model : Model or str
    vary : str
        The continuation parameter.
    lam_range : (float, float)
        Its bounds; its starting value (``params`` or the default) must lie inside.
    params : mapping, optional
        Parameter values (the others take their defaults).
    start : EquilibriumStart
        The starting guess.
    second : SecondParameter, optional
    steps : Steps
    period : int
        Maps: the iterate whose fixed points are continued.
    winding : mapping angle -> int, optional
        Maps: the turns of each angle over ``period`` iterates (default: read off the start).
    progress : callable, optional
        ``progress(branch_label, lam)`` after each point (for a progress bar).

    Returns
    -------
    ContinuationRun
        ``diagram.branches[0]`` the branch, ``[1]`` the curve (with ``second``).

    Raises
    ------
    ValueError
        A choice that does not fit the model (named, with what was expected); a start that
        did not converge raises its subclass :class:`~bifurc.errors.StartFailed`.
    """
    model = model_of(model)
    params = params_of(model, params)
    lam_range = check_range("--range", lam_range)
    is_map = model.kind == "map"
    curves = MAP_CURVES if is_map else EQUILIBRIUM_CURVES
    check_choices(model, params, vary, lam_range, second)
    lam_range, second = ranges_within_bounds(model, vary, lam_range, second)
    if not is_map and (period != 1 or winding):
        raise ValueError("--period and --winding set a map's periodic point; "
                         f"model {model.name!r} is a flow (for cycles use --cycle)")
    _check_winding(model, winding)
    from ..continuation import continuation
    t0 = time.perf_counter()
    problem, x0 = equilibrium_problem(model, vary, params, start, period, winding)
    lo, hi = lam_range
    label = f"{problem.kind} in {vary}"
    # corrector_halvings=0: AUTO's undamped corrector; a correction whose Newton step does not reduce
    # the residual fails at once and the step is halved (a converging one takes full steps anyway)
    with watch(problem, progress, label):
        branch = continuation(problem, options=engine_options(steps, lo, hi, flow_branch=not is_map, direction=0,
                                                              corrector_halvings=0))
    if len(branch) == 0:
        where = f"at {vary} = {params[vary]:g} from {', '.join(f'{v:g}' for v in x0)}"
        if start.from_integration is not None:  # the hint below was taken: the flow settles on no equilibrium
            raise StartFailed(f"{branch.message} ({where}, the end of the integration over T = "
                              f"{start.from_integration:g}, which settled on no equilibrium: a cycle or other "
                              "attractor there?); give --start X1,...,XN near an equilibrium (or try "
                              "'bifurc continue --cycle')")
        raise StartFailed(f"{branch.message} ({where}); "
                         "give a better --start, or --start-from-integration T for a stable equilibrium")
    one_pitchfork_row(branch)
    if is_map:  # what a restart from its points needs (run.continue_from: the doubled point at a PD)
        branch.meta.update(period=int(period), winding=dict(winding or {}))
    diagram = BifurcationDiagram()
    diagram.add_branch(branch, label)
    cols = [None]
    if second is not None:
        lo2, hi2 = second.range
        sp, curve = follow_point(problem, branch, second, lam_range,
                                 curve_engine_options(steps, lo2, hi2, flow=not is_map), curves)
        diagram.add_branch(curve, f"{_CURVE_NAMES.get(sp.kind, sp.kind)} curve in ({vary}, {second.name})")
        cols.append(None)
    turns = {}
    if is_map:  # the winding of the map's periodic points, per period
        turns = {s: int(w) for s, w in zip(model.state_names, problem.winding) if s in model.angles}
    return ContinuationRun(diagram, model, params, vary, lam_range, second, cols, turns,
                           wall_s=time.perf_counter() - t0)


def one_pitchfork_row(branch):
    """Drop an LP that is a BP of the same branch (a pitchfork: the bifurcating branch folds there).

    The engine finds both between the same two points (equal ``index``); the BP is kept, with
    ``data["fold"] = True`` and the LP's normal-form coefficient as ``data["fold_a"]``.
    """
    bps = {sp.index: sp for sp in branch.special_points if sp.kind == "BP"}
    keep = []
    for sp in branch.special_points:
        bp = bps.get(sp.index) if sp.kind == "LP" else None
        if bp is None:
            keep.append(sp)
            continue
        bp.data["fold"] = True
        if "a" in sp.data:
            bp.data["fold_a"] = sp.data["a"]
    branch.special_points = keep
    return branch


def _check_winding(model, winding):
    if not winding:
        return
    bad = [k for k in winding if k not in model.angles]
    if bad:
        have = ", ".join(model.angles) or "none"
        raise ValueError(f"--winding {', '.join(bad)}: not an angle of model {model.name!r} (angle states: {have})")
