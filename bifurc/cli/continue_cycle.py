"""``bifurc continue MODEL --cycle ...``: continue periodic orbits; LPC, PD, NS; their curves.

    bifurc continue MODEL --cycle --set ... --vary NAME --range A:B [--winding ANGLE=INT,...]
        (--from-integration T | --guess X1,...,XN,T | --from-hopf) [--segments N]
        [--second NAME --range C:D --curve LPC|PD|NS] [--out DIR] [--json]

Called by :mod:`bifurc.cli.continue_` (which parses the arguments) when
``--cycle`` is given. The JSON document is the equilibria document of
``bifurc continue`` (branches, points, special points) with point types
``LPC``, ``PD``, ``NS``; every special point's ``data`` holds ``period`` and
``multipliers`` (``[[re, im], ...]``, the nontrivial ones), and every branch
point its ``period``.
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from ..model import load_model
from .common import parse_assignments
from .continuation_output import (branch_doc, check_parameters, cycle_branch_doc, cycle_special_point_doc, emit,
                                  engine_options, equilibrium_guess, second_start, special_point_doc,
                                  split_ranges, write_files)

CURVES = ("LPC", "PD", "NS")


def _cycle_options(args, lo, hi, **kw):
    """Engine options for cycle branches: as for equilibria, but the largest step is at least 0.05.

    The arclength of a cycle branch is dominated by the period and the
    shooting points, not the parameter, so a cap of range/25 (the equilibria
    default) would make hundreds of steps where a few tens do.
    """
    if args.ds_max is None:
        args = argparse.Namespace(**{**vars(args), "ds_max": max((hi - lo) / 25, 0.05)})
    return engine_options(args, lo, hi, **kw)


def _start(model, params, args, lo, hi):
    """(CycleProblem, PeriodicOrbit, phase or None, direction, extra branches)."""
    from ..periodic.continuation import start_at_hopf
    from .cycle import make_start
    if args.from_hopf:
        if args.guess is not None or args.from_integration is not None:
            raise argparse.ArgumentTypeError("--from-hopf excludes --guess and --from-integration")
        from ..continuation import continuation
        from ..continuation.equilibria import EquilibriumProblem
        eq = EquilibriumProblem(model, args.vary, params, equilibrium_guess(model, params, args))
        branch = continuation(eq, options=engine_options(args, lo, hi, direction=0))
        hb = branch.points_of("HB")
        if not hb:
            raise argparse.ArgumentTypeError(f"no Hopf point on the equilibrium branch in {args.vary} "
                                             f"over {lo:g}:{hi:g}; nothing to start the cycles from")
        sp = hb[0]
        problem, orbit, phase, d = start_at_hopf(model, sp.params, args.vary, sp.state,
                                                 segments=max(1, args.segments))
        return problem, orbit, phase, d, [(branch, f"equilibrium in {args.vary}")]
    problem, orbit, _ = make_start(model, args, params)
    if not orbit.converged:
        raise argparse.ArgumentTypeError(f"the starting cycle did not converge: {orbit.status}: {orbit.message}")
    return problem, orbit, None, 0, []


def run(args):
    from ..continuation import continuation
    from ..diagram import BifurcationDiagram
    from ..periodic.codim2 import continue_cycle_curve
    from ..periodic.continuation import CycleContinuationProblem, finish_cycle_branch
    from ..periodic.segments import continue_cycle_adaptive

    model = load_model(args.model)
    if model.kind != "flow":
        raise argparse.ArgumentTypeError(f"model {model.name!r} is a {model.kind}; --cycle needs a flow")
    (lo, hi), second_range = split_ranges(args)
    params = model.param_dict(parse_assignments(args.set))
    check_parameters(model, args, params, lo, hi, CURVES, hint=f"one of {', '.join(CURVES)} with --cycle")
    t0 = time.perf_counter()
    problem, orbit, phase, direction, extra = _start(model, params, args, lo, hi)
    prob = CycleContinuationProblem(problem, args.vary, orbit, phase)
    opts = _cycle_options(args, lo, hi, direction=direction)
    if opts.checkpoint is None:  # the segment count adapts along the branch (issue 11)
        branch, prob = continue_cycle_adaptive(prob, options=opts)
    else:
        branch = finish_cycle_branch(continuation(prob, options=opts), prob)
    diagram = BifurcationDiagram()
    cols = []
    for b, lab in extra:
        diagram.add_branch(b, lab)
        cols.append(None)
    diagram.add_branch(branch, f"periodic orbit in {args.vary}")
    cols.append(prob.n - 1)
    if args.second is not None:
        start = second_start(model, args, branch, second_range, CURVES if args.curve is None else (args.curve,),
                             where="cycle branch")
        lo2, hi2 = second_range
        curve = continue_cycle_curve(prob, start, args.second, first_range=(lo, hi),
                                     options=_cycle_options(args, lo2, hi2, direction=0, check_counts=False))
        diagram.add_branch(curve, f"{start.kind} curve in ({args.vary}, {args.second})")
        cols.append(prob.n - 1)
    wall = time.perf_counter() - t0

    sps, branches = [], []
    for bid, (b, lab, col) in enumerate(zip(diagram.branches, diagram.labels, cols)):
        if col is None:
            branches.append(branch_doc(b, bid, lab))
            sps += [special_point_doc(sp, b.param_names, bid) for sp in b.special_points]
        else:
            branches.append(cycle_branch_doc(b, bid, lab, col))
            sps += [cycle_special_point_doc(sp, b.param_names, bid) for sp in b.special_points]
    doc = {"model": model.name, "vary": args.vary, "second": args.second, "cycle": True,
           "winding": dict(problem.winding_map), "branches": branches, "special_points": sps, "wall_s": wall}
    write_files(diagram, model, args, doc)
    w = ", ".join(f"{k}={v}" for k, v in problem.winding_map.items()) or "none (closed orbit)"
    header = [f"model {model.name}  " + "  ".join(f"{k}={v:g}" for k, v in params.items()),
              f"cycles with winding {w}; start: period {orbit.period:.12g}"]
    details = []
    for sp in sps:
        if sp["type"] in CURVES:
            mods = ", ".join(f"{np.hypot(*m):.8f}" for m in sp["data"].get("multipliers", []))
            details.append(f"  {sp['type']} at {args.vary} = {sp['params'][args.vary]:.10g}: period "
                           f"{sp['data']['period']:.10g}, |multipliers| {mods}")
    emit(doc, args, header, diagram, wall, details)
    return 0 if len(branch) else 1
