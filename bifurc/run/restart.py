"""Restart from a labelled special point of a saved diagram (AUTO's ``IRS``): ``bifurc continue --from DIR --label N``.

Every special point of a diagram carries a label (``data["label"]``, numbered
over the diagram by :meth:`~bifurc.diagram.BifurcationDiagram.add_branch`).
:func:`continue_from` loads the diagram written by
:func:`~bifurc.run.save_continuation`, finds the point and continues from it:

- ``HB`` of an equilibrium branch: the family of cycles born there;
- ``BP`` of an equilibrium branch (flows): the other branch through it;
- ``PD`` of a map's fixed points: the doubled (period-2k) point; of a cycle branch: the doubled cycle;
- with ``second``: the curve of the point's kind in two parameters (LP, HB of equilibria; LP, PD, NS
  of maps; LPC, PD, NS, GR (the grazing curve) of cycles);
- with ``second`` and curve ``HOM``, from a BT point of a fold or Hopf curve: the homoclinic curve
  (:mod:`bifurc.periodic.homoclinic_bt`; the Hopf curve and the cycles on the way join the diagram too).

The new branch joins the loaded diagram (the returned run holds the old
branches and the new one, so that saving it into the same folder keeps one
diagram).
"""
from __future__ import annotations

import copy
import time

import numpy as np

from .common import a_an, model_of, ranges_within_bounds
from .options import EQUILIBRIUM_CURVES, SecondParameter, Steps, check_range
from .progress import watch
from .result import ContinuationRun

__all__ = ["continue_from", "find_label"]


def find_label(diagram, label: int):
    """``(special point, branch index)`` of the point labelled ``label``; a ValueError listing the labels."""
    found = [(sp, i) for i, b in enumerate(diagram.branches) for sp in b.special_points
             if sp.data.get("label") == int(label)]
    if not found:
        have = [f"{sp.data['label']} ({sp.kind})" for b in diagram.branches for sp in b.special_points
                if "label" in sp.data]
        raise ValueError(f"--label {label}: no such labelled point in the diagram; labels: {', '.join(have) or 'none'}")
    return found[0]


def _period_column(branch):
    return branch.u.shape[1] - 1 if "profile_x" in getattr(branch, "meta", {}) else None


def _curve_problem(model, old, sp, vary, params, label):
    """The one-parameter problem ``sp`` lies on, for following it in two parameters:
    ``(problem, kinds, period column or None, cycle?)``."""
    from .options import CYCLE_CURVES, MAP_CURVES
    if old.kind == "equilibrium" and sp.kind in EQUILIBRIUM_CURVES:
        from ..continuation.equilibria import EquilibriumProblem
        return EquilibriumProblem(model, vary, params, np.asarray(sp.state, float)), EQUILIBRIUM_CURVES, None, False
    if model.kind == "map" and sp.kind in MAP_CURVES and "period" in old.meta:
        from ..maps.fixed_points import MapFixedPointProblem
        w = {a: int(m) for a, m in dict(old.meta.get("winding") or {}).items()}
        return (MapFixedPointProblem(model, vary, params, np.asarray(sp.state, float), period=int(old.meta["period"]),
                                     winding=w or None), MAP_CURVES, None, False)
    if "profile_x" in old.meta and sp.kind in CYCLE_CURVES:
        from ..periodic import CycleProblem, PeriodicOrbit
        from ..periodic.continuation import CycleContinuationProblem
        w = {a: int(m) for a, m in dict(old.meta.get("winding") or {}).items()}
        cp = CycleProblem(model, params, w or None)
        u = np.asarray(sp.u, float)
        X = u[:-1].reshape(-1, model.n_states)
        orbit = PeriodicOrbit(X[0], float(u[-1]), dict(cp.winding_map), dict(params), np.asarray(sp.params, float),
                              X, 0.0, 0, "converged", "", "")
        prob = CycleContinuationProblem(cp, vary, orbit)
        return prob, CYCLE_CURVES, prob.n - 1, True
    raise ValueError(f"--second from label {label}: {a_an(sp.kind)} point on {a_an(old.kind)} branch has no curve to follow "
                     "(equilibria: LP, HB; maps: LP, PD, NS; cycles: LPC, PD, NS, GR)")


def _homoclinic_from(model, old, sp, vary, lam_range, second, label, diagram, cols):
    """``--curve HOM`` from a BT point of a fold or Hopf curve: the Hopf curve to a start, the cycles from
    it to their homoclinic end, the homoclinic curve (:func:`~bifurc.periodic.homoclinic_bt.homoclinic_from_bt`);
    the three join ``diagram``. Returns the homoclinic curve."""
    from ..periodic.homoclinic_bt import homoclinic_from_bt
    from .cycles import add_orbit_profiles
    if sp.kind != "BT" or model.kind != "flow":
        raise ValueError(f"--curve HOM from label {label}: expected a BT point of a fold or Hopf curve of a flow's "
                         f"equilibria, not {a_an(sp.kind)} point on {a_an(old.kind)} branch")
    params = dict(zip(old.param_names, np.asarray(sp.params, float).tolist()))
    state = np.asarray(sp.state, float)[:model.n_states]
    got = homoclinic_from_bt(model, params, state, vary, second.name, first_range=lam_range,
                             second_range=second.range)
    diagram.add_branch(got.hopf, f"Hopf curve in ({vary}, {second.name}) from label {label}")
    cols.append(None)
    add_orbit_profiles(model, got.cycles, got.cycles.u.shape[1] - 1)
    diagram.add_branch(got.cycles, f"periodic orbit in {vary} (to the homoclinic loop)")
    cols.append(got.cycles.u.shape[1] - 1)
    diagram.add_branch(got.curve, f"homoclinic curve in ({vary}, {second.name}) from label {label}")
    cols.append(None)
    return got.curve


def continue_from(model, folder, label: int, vary: str, lam_range, *, second: SecondParameter | None = None,
                  steps: Steps = Steps(), progress=None) -> ContinuationRun:
    """Continue from the special point labelled ``label`` of the diagram saved in ``folder``.

    Parameters
    ----------
    model : str or Model
        The model the diagram was computed for.
    folder : path
        Where :func:`~bifurc.run.save_continuation` wrote ``diagram.json``.
    label : int
    vary : str
        The continuation parameter of the new branch.
    lam_range : (float, float)
    second : SecondParameter, optional
        Follow the point itself in ``(vary, second.name)`` (its kind is the curve's).
    steps : Steps

    Returns
    -------
    ContinuationRun
        The loaded branches, then the new one.

    Raises
    ------
    ValueError
        No such label, a point of a kind that cannot be restarted from (yet), or bad ranges.
    """
    from ..continuation import switch_branch
    from ..continuation.equilibria import EquilibriumProblem
    from ..io import load_diagram
    model = model_of(model)
    lam_range = check_range("--range", lam_range)
    lo, hi = lam_range
    diagram = load_diagram(folder)
    sp, bid = find_label(diagram, label)
    old = diagram.branches[bid]
    if tuple(old.param_names) != tuple(model.param_names) or len(sp.state) != model.n_states:
        # the folder keeps no model name: its parameters and state size tell another model's diagram
        raise ValueError(f"--from {folder}: its diagram has parameters {', '.join(old.param_names)} and "
                         f"{len(sp.state)} states; model {model.name!r} has {', '.join(model.param_names)} and "
                         f"{model.n_states}: expected the model the diagram was computed for")
    params = dict(zip(old.param_names, np.asarray(sp.params, float).tolist()))
    if vary not in params:
        raise ValueError(f"--vary {vary!r}: expected a parameter of the diagram's model: {', '.join(params)}")
    if not lo <= params[vary] <= hi:
        raise ValueError(f"{vary} = {params[vary]:g} at label {label} is outside --range {lo:g}:{hi:g}")
    lam_range, second = ranges_within_bounds(model, vary, lam_range, second)  # names second's parameter if unknown
    lo, hi = lam_range
    cols = [_period_column(b) for b in diagram.branches]
    on_equilibria = old.kind == "equilibrium" and model.kind == "flow"
    t0 = time.perf_counter()
    start_orbit, winding = None, {}
    if second is not None and second.curve == "HOM":
        branch = _homoclinic_from(model, old, sp, vary, lam_range, second, label, diagram, cols)
    elif second is not None:
        from .curves import follow_point
        if second.curve is not None and second.curve != sp.kind:  # the labelled point is what is followed
            raise ValueError(f"--curve {second.curve}: label {label} is {a_an(sp.kind)} point; from --label the "
                             f"curve followed is the point's own kind ({sp.kind}; leave --curve out)")
        problem, kinds, col, cycle = _curve_problem(model, old, sp, vary, params, label)
        one = copy.copy(old)
        one.special_points = [sp]
        lo2, hi2 = second.range
        # the step control of the curves that --second follows, so that a restart from a label follows
        # the same curve
        from .cycles import cycle_engine_options
        from .equilibria import curve_engine_options
        opts = (cycle_engine_options(steps, lo2, hi2, curve=True, direction=0) if cycle
                else curve_engine_options(steps, lo2, hi2, flow=model.kind == "flow"))
        _, branch = follow_point(problem, one, SecondParameter(second.name, second.range, sp.kind), lam_range,
                                 opts, kinds)
        diagram.add_branch(branch, f"{sp.kind} curve in ({vary}, {second.name}) from label {label}")
        cols.append(None if col is None else branch.u.shape[1] - 2)  # cycles: (x.., T, p1), its own segments
    elif on_equilibria and sp.kind == "HB":
        from ..periodic.continuation import CycleContinuationProblem, start_at_hopf
        from ..periodic.segments import continue_cycle_adaptive
        from .cycles import add_orbit_profiles, cycle_engine_options
        problem, orbit, phase, direction = start_at_hopf(model, params, vary, np.asarray(sp.state, float))
        prob = CycleContinuationProblem(problem, vary, orbit, phase)
        name = f"periodic orbit in {vary} from label {label}"
        # as continue_cycles from a Hopf point: the shooting segments adapt along the branch and its ends
        # are read (homoclinic loop, graze); one segment and no end checks stopped a family at the
        # minimum step 1.2e-7 short of its loop (the BT normal form at b2 = -1)
        with watch(prob, progress, name):
            branch, prob = continue_cycle_adaptive(prob, options=cycle_engine_options(
                steps, lo, hi, direction=direction))
        add_orbit_profiles(model, branch, branch.u.shape[1] - 1)  # the period: u's last column
        diagram.add_branch(branch, name)
        cols.append(branch.u.shape[1] - 1)
        start_orbit, winding = orbit, dict(problem.winding_map)
    elif on_equilibria and sp.kind == "BP":
        problem = EquilibriumProblem(model, vary, params, np.asarray(sp.state, float))
        name = f"equilibrium in {vary} from label {label} (the other branch)"
        with watch(problem, progress, name):
            branch = switch_branch(problem, sp, options=steps.engine_options(lo, hi, direction=0))
        diagram.add_branch(branch, name)
        cols.append(None)
    elif sp.kind == "PD" and model.kind == "flow" and "profile_x" in old.meta:
        # the doubled cycle (bifurc.periodic.switch_at_pd), on the branch's own winding
        from ..periodic import CycleProblem
        from ..periodic.continuation import switch_at_pd
        from .cycles import add_orbit_profiles, cycle_engine_options
        w = {a: int(m) for a, m in dict(old.meta.get("winding") or {}).items()}
        problem = CycleProblem(model, params, w or None)
        name = f"periodic orbit (period doubled) in {vary} from label {label}"
        # its shooting segments adapt along it, as on every branch of cycles the run layer continues
        branch = switch_at_pd(problem, old, sp, vary, options=cycle_engine_options(steps, lo, hi, direction=0),
                              adapt=True)
        add_orbit_profiles(model, branch, branch.u.shape[1] - 1)
        diagram.add_branch(branch, name)
        cols.append(branch.u.shape[1] - 1)
        winding = {a: 2 * m for a, m in w.items()}
    elif model.kind == "map" and sp.kind == "PD" and "period" in old.meta:
        # the doubled point: at the flip, the fixed points of f^(2k) have a branch point (multiplier -1 of
        # f^k is +1 of f^(2k)); the other branch through it is the period-2k orbit
        from ..continuation import SpecialPoint
        from ..maps.fixed_points import MapFixedPointProblem
        k, w = int(old.meta["period"]), dict(old.meta.get("winding") or {})
        w2 = {a: 2 * int(m) for a, m in w.items()}
        problem = MapFixedPointProblem(model, vary, params, np.asarray(sp.state, float), period=2 * k,
                                       winding=w2 or None)
        t = np.asarray(sp.data["tangent"], float)
        bp = SpecialPoint("BP", np.asarray(sp.u, float), float(sp.lam), np.asarray(sp.state, float),
                          np.asarray(sp.params, float), 0, {"tangent": t / np.linalg.norm(t)})
        name = f"map fixed point (period {2 * k}) in {vary} from label {label}"
        # one side, as the doubled cycle (switch_at_pd): the other half is the same orbit, its points
        # swapped (each of its points listed twice), and the flip is no LP or BP of the doubled family
        with watch(problem, progress, name):
            branch = switch_branch(problem, bp, options=steps.engine_options(lo, hi, direction=0), one_side=True)
        branch.drop_doubling_points(("LP", "BP"), float(sp.lam))
        branch.meta.update(period=2 * k, winding=w2)
        diagram.add_branch(branch, name)
        cols.append(None)
        winding = w2
    else:
        raise ValueError(f"label {label} is {a_an(sp.kind)} point on {a_an(old.kind)} branch: restarts so far go from HB "
                         "(the cycles) and BP (the other branch) of a flow's equilibria and from PD (the doubled "
                         "cycle; maps: the doubled point), and with --second from the points that have a curve "
                         "(equilibria: LP, HB; maps: LP, PD, NS; cycles: LPC, PD, NS, GR)")
    return ContinuationRun(diagram, model, params, vary, lam_range, second, cols, winding, start_orbit,
                           time.perf_counter() - t0)
