"""``bifurc continue``: continue equilibria (or, with --cycle, periodic orbits) in one or two parameters.

    bifurc continue MODEL --set NAME=VALUE,... --vary NAME --range A:B
        [--start x1,x2,... | --start-from-integration T]
        [--second NAME --range C:D [--curve LP|HB]] --out DIR [--json]
    bifurc continue MAP ... [--period K --winding ANGLE=M] [--second NAME --range C:D [--curve LP|PD|NS]]

Prints the table of special points, writes the branch files (JSON + NPZ, see
:mod:`bifurc.io`) and a PNG into DIR; with --json prints one JSON document.
``--range`` is given once for --vary and a second time for --second
(``args.range`` is the list of (A, B) pairs, in order). With --cycle the
parsed arguments go to :func:`bifurc.cli.continue_cycle.run`. Options, JSON,
text and files are built by :mod:`bifurc.cli.continuation_output` (shared
with --cycle).
"""
from __future__ import annotations

import argparse
import importlib
import sys
import time

from ..model import load_model
from .common import add_model_args, parse_assignments, parse_range, positive_float, positive_int
from .continuation_output import (branch_doc, check_parameters, emit, engine_options, equilibrium_guess,
                                  second_start, special_point_doc, split_ranges, write_files)


def register(sub):
    p = sub.add_parser("continue", help="continue equilibria (or cycles with --cycle) in one or two parameters")
    add_model_args(p)
    p.add_argument("--vary", required=True, metavar="NAME", help="continuation parameter")
    p.add_argument("--range", action="append", type=parse_range, required=True, metavar="A:B",
                   help="bounds of --vary; given a second time, bounds of --second (a negative A: "
                        "--range=-0.6:0.6, or --range -0.6:0.6 through the bifurc command)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--start", default=None, metavar="X1,...,XN",
                   help="guess of the equilibrium at the starting parameters (default: the model's x0)")
    g.add_argument("--start-from-integration", dest="start_from_integration", type=positive_float, default=None,
                   metavar="T", help="integrate for T from the model's x0 and start from the final state")
    p.add_argument("--second", default=None, metavar="NAME",
                   help="then follow a special point in (--vary, --second)")
    p.add_argument("--curve", default=None, metavar="KIND",
                   help="special point to follow with --second: LP or HB (default: the first one found); "
                        "LP, PD, NS for maps (with --period, --winding); LPC, PD, NS with --cycle")
    p.add_argument("--out", default=None, metavar="DIR", help="folder for the branch files and the PNG")
    p.add_argument("--json", action="store_true", help="print one JSON document")
    p.add_argument("--ds", type=positive_float, default=None, help="initial step (default: range/200)")
    p.add_argument("--ds-max", dest="ds_max", type=positive_float, default=None, help="largest step (default: range/25)")
    p.add_argument("--max-points", dest="max_points", type=positive_int, default=2000,
                   help="points per direction (default 2000)")
    p.add_argument("--plot-state", dest="plot_state", default=None, metavar="NAME",
                   help="state plotted against the parameter (default: the first)")
    # periodic orbits (handled by bifurc.cli.continue_cycle)
    p.add_argument("--cycle", action="store_true", help="continue periodic orbits instead of equilibria")
    p.add_argument("--guess", default=None, metavar="X1,...,XN[,T]", help="(--cycle) a point on the orbit [and period]")
    p.add_argument("--from-integration", dest="from_integration", type=positive_float, default=None, metavar="T",
                   help="(--cycle) find the orbit after a transient T")
    p.add_argument("--from-hopf", dest="from_hopf", action="store_true",
                   help="(--cycle) continue the equilibrium first and start at its first Hopf point")
    try:
        from .cycle import add_cycle_start_args  # --winding, --period, --segments, --x0
        add_cycle_start_args(p)
    except (ImportError, argparse.ArgumentError):
        if not any("--winding" in a.option_strings for a in p._actions):
            p.add_argument("--winding", default=None, metavar="ANGLE=INT,...",
                           help="(--cycle) rotations of each angle per period")
    p.set_defaults(func=run)


def run(args):
    if args.cycle:
        try:
            mod = importlib.import_module(".continue_cycle", __package__)
        except ModuleNotFoundError as exc:
            if exc.name == f"{__package__}.continue_cycle":
                print("bifurc: error: --cycle needs bifurc.cli.continue_cycle, which is not available yet",
                      file=sys.stderr)
                return 2
            raise
        return mod.run(args)
    from ..continuation import continuation
    from ..continuation.equilibria import EquilibriumProblem
    from ..diagram import BifurcationDiagram

    model = load_model(args.model)
    (lo, hi), second_range = split_ranges(args)
    params = model.param_dict(parse_assignments(args.set))
    curves = ("LP", "PD", "NS") if model.kind == "map" else ("LP", "HB")
    check_parameters(model, args, params, lo, hi, curves,
                     hint="LP, PD or NS for maps" if model.kind == "map" else
                     "LP or HB for equilibria (LPC, PD, NS need --cycle)")
    x0 = equilibrium_guess(model, params, args)
    t0 = time.perf_counter()
    if model.kind == "map":
        try:
            from ..maps import MapFixedPointProblem
        except ImportError:
            raise argparse.ArgumentTypeError(f"model {model.name!r} is a map; fixed-point continuation of maps "
                                             "(bifurc.maps.MapFixedPointProblem) is not available") from None
        problem = MapFixedPointProblem(model, args.vary, params, x0, **_map_point_args(model, args))
    else:
        problem = EquilibriumProblem(model, args.vary, params, x0)
    branch = continuation(problem, options=engine_options(args, lo, hi, direction=0))
    if len(branch) == 0:
        raise argparse.ArgumentTypeError(f"{branch.message} (at {args.vary} = {params[args.vary]:g} from "
                                         f"{', '.join(f'{v:g}' for v in x0)}); give a better --start, or "
                                         "--start-from-integration T for a stable equilibrium")
    diagram = BifurcationDiagram()
    diagram.add_branch(branch, f"{problem.kind} in {args.vary}")
    if args.second is not None:
        _second(args, model, branch, second_range, diagram, (lo, hi), problem, curves)
    wall = time.perf_counter() - t0

    sps = []
    for bid, b in enumerate(diagram.branches):
        sps += [special_point_doc(sp, b.param_names, bid) for sp in b.special_points]
    doc = {"model": model.name, "vary": args.vary, "second": args.second,
           "branches": [branch_doc(b, i, lab) for i, (b, lab) in enumerate(zip(diagram.branches, diagram.labels))],
           "special_points": sps, "wall_s": wall}
    write_files(diagram, model, args, doc)
    emit(doc, args, [f"model {model.name}  " + "  ".join(f"{k}={v:g}" for k, v in params.items())], diagram, wall)
    return 0 if len(branch) else 1


def _map_point_args(model, args):
    """``period`` and ``winding`` of a map's point from --period and --winding."""
    from .cycle import parse_winding
    period = 1 if args.period is None else args.period
    if period != int(period):
        raise argparse.ArgumentTypeError(f"--period {period:g}: a map's period is an integer number of iterations")
    w = parse_winding(args.winding)
    if w is not None and set(w) - set(model.state_names):
        raise argparse.ArgumentTypeError(f"--winding {args.winding!r}: expected angles of {model.name!r} "
                                         f"({', '.join(model.state_names)})")
    winding = None if w is None else [w.get(name, 0) for name in model.state_names]
    return {"period": int(period), "winding": winding}


def _second(args, model, branch, second_range, diagram, first_range, problem, curves):
    from ..continuation.curves import CURVE_NAMES, continue_curve
    start = second_start(model, args, branch, second_range, curves if args.curve is None else (args.curve,))
    lo2, hi2 = second_range
    opts = engine_options(args, lo2, hi2, direction=0)
    curve = continue_curve(problem, start, args.second, options=opts, first_range=first_range)
    name = CURVE_NAMES[start.kind]
    diagram.add_branch(curve, f"{name} curve in ({args.vary}, {args.second})")
    return curve
