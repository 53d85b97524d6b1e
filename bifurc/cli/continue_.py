"""``bifurc continue``: continue equilibria (or, with --cycle, periodic orbits) in one or two parameters.

    bifurc continue MODEL --set NAME=VALUE,... --vary NAME --range A:B
        [--start x1,x2,... | --start-from-integration T] [--period K --winding ANGLE=INT,...  (maps)]
        [--second NAME --range C:D [--curve LP|HB|PD|NS]] --out DIR [--json]
    bifurc continue MODEL --from DIR --label N --vary NAME --range A:B --second NAME --range C:D [--curve HOM]

Parses the arguments, calls :func:`bifurc.run.continue_equilibria` (or, with
--cycle, :func:`bifurc.run.continue_cycles` through
:mod:`bifurc.cli.continue_cycle`) and prints the table of special points;
with --out, writes the run's files (:func:`bifurc.run.save_continuation`).
``--range`` is given once for --vary and a second time for --second.
"""
from __future__ import annotations

import argparse

from .. import run as runs
from .common import add_model_args, add_out_arg, parse_assignments, parse_floats, parse_range, parse_winding, \
    parse_user_points, positive_float, positive_int
from .continuation_output import finish, prepare, refuse, second_of, steps_of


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
                   help="(with --second) special point to follow: LP or HB for equilibria, LP, PD or NS for "
                        "maps, LPC, PD, NS or GR (the graze of the chart boundary) with --cycle, HOM with "
                        "--from a BT point (the homoclinic curve) (default: the first one found)")
    add_out_arg(p, "folder for the branch files (diagram.json, branch_<i>.json/.npz) and the PNGs")
    p.add_argument("--json", action="store_true", help="print one JSON document")
    p.add_argument("--ds", type=positive_float, default=None, help="initial step (default: range/200; equilibria, fixed points and their curves: the largest step, shortened where its correction fails; branches of cycles: half the largest step)")
    p.add_argument("--ds-max", dest="ds_max", type=positive_float, default=None,
                   help="largest step (default: range/25; equilibria of a flow: range/10, their fold and Hopf curves (--second): a quarter of the second range; cycles: at least 0.4; curves of cycles: up to a quarter of the second range, at most 0.5)")
    p.add_argument("--max-points", dest="max_points", type=positive_int, default=2000,
                   help="points per direction (default 2000)")
    p.add_argument("--at", action="append", type=parse_user_points, default=None, metavar="NAME=V1,V2,...",
                   help="a located point (UZ) on the branch where parameter NAME (or 'period', with --cycle) "
                        "takes each value, like AUTO's UZR (repeatable)")
    p.add_argument("--stop-at", dest="stop_at", action="append", type=parse_user_points, default=None,
                   metavar="NAME=V", help="end the branch where NAME reaches V, like AUTO's UZSTOP (repeatable)")
    p.add_argument("--from", dest="from_dir", default=None, metavar="DIR",
                   help="restart from a labelled point (--label) of the diagram saved in DIR: from HB the "
                        "cycles, from BP the other branch, with --second the point's curve; it joins that diagram")
    p.add_argument("--label", type=positive_int, default=None, metavar="N",
                   help="(with --from) the label of the special point to restart from (the table's 'label N')")
    p.add_argument("--plot-state", dest="plot_state", default=None, metavar="NAME",
                   help="state (or parameter) plotted against the parameter (default: the first state)")
    p.add_argument("--progress", dest="progress", action=argparse.BooleanOptionalAction, default=True,
                   help="a progress bar on stderr for runs over ~2 s (default on)")
    # periodic orbits (bifurc.cli.continue_cycle)
    p.add_argument("--cycle", action="store_true", help="continue periodic orbits instead of equilibria")
    p.add_argument("--guess", default=None, metavar="X1,...,XN,T",
                   help="(--cycle) a point on the orbit followed by its period")
    p.add_argument("--from-integration", dest="from_integration", type=positive_float, default=None, metavar="T",
                   help="(--cycle) find the orbit after a transient T")
    p.add_argument("--from-hopf", dest="from_hopf", action="store_true",
                   help="(--cycle) continue the equilibrium first (with its own default steps: --ds, --ds-max, "
                        "--max-points, --at and --stop-at are the cycles') and start at its first Hopf point")
    p.add_argument("--winding", default=None, metavar="ANGLE=INT,...",
                   help="(--cycle) rotations of each angle per period; (maps) turns of each angle over "
                        "--period iterates")
    p.add_argument("--period", type=positive_int, default=None, metavar="K",
                   help="(maps) continue the fixed points of the K-th iterate (default 1)")
    p.add_argument("--segments", type=positive_int, default=1, help="(--cycle) shooting segments (1 = single)")
    p.add_argument("--through-graze", dest="through_graze", action="store_true",
                   help="(--cycle) go on past a graze of the chart boundary (GR, alpha = 0 of the capsule and "
                        "vesicle) with the new winding, as one branch (each point's winding in the JSON)")
    p.add_argument("--x0", default=None, metavar="X1,...,XN",
                   help="(--cycle) initial state of --from-integration (default: the model's)")
    p.set_defaults(func=run)


def run(args):
    if args.plot_state is not None and not args.out:
        runs.check_plot_state(runs.load_model(args.model), args.plot_state)
        raise ValueError("--plot-state chooses what branch.png shows; it needs --out DIR")
    if (args.from_dir is None) != (args.label is None):
        raise ValueError("--from DIR and --label N go together (restart from the point labelled N in DIR)")
    if args.from_dir is not None:
        return _restart(args)
    if args.cycle:
        from .continue_cycle import run as run_cycle
        return run_cycle(args)
    for dest in ("guess", "from_integration", "from_hopf", "x0"):
        refuse(args, [dest], "needs --cycle (it sets how a periodic orbit starts)")
    refuse(args, ["through_graze"], "needs --cycle (it continues periodic orbits past a graze)")
    if args.segments != 1:
        raise ValueError("--segments needs --cycle (shooting segments of a periodic orbit)")
    model, (lo, hi), second_range = prepare(args)
    start = runs.EquilibriumStart(None if args.start is None else parse_floats(args.start, "--start"),
                                  args.start_from_integration)
    with runs.ProgressBar(args.vary, enabled=args.progress) as bar:
        result = runs.continue_equilibria(
            model, args.vary, (lo, hi), params=parse_assignments(args.set), start=start,
            second=second_of(args, second_range, model), steps=steps_of(args), period=args.period or 1,
            winding=parse_winding(args.winding), progress=bar)
    return finish(result, args)


def _restart(args):
    """``--from DIR --label N``: continue from a labelled point of a saved diagram."""
    for dest in ("cycle", "guess", "from_integration", "from_hopf", "x0", "start", "start_from_integration",
                 "winding", "period", "through_graze"):
        refuse(args, [dest], "is not used with --from (the labelled point is the start)")
    model, (lo, hi), second_range = prepare(args)
    with runs.ProgressBar(args.vary, enabled=args.progress) as bar:
        result = runs.continue_from(model, args.from_dir, args.label, args.vary, (lo, hi),
                                    second=second_of(args, second_range, model), steps=steps_of(args), progress=bar)
    return finish(result, args)
