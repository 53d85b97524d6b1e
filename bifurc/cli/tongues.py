"""``bifurc tongues``: Arnold tongues in a parameter plane, each edge a fold curve of its p:q orbit."""
from __future__ import annotations

import argparse
import json
from pathlib import Path

from ..run import ProgressBar, check_out, load_model
from ..rotation.tongues import TongueOptions, tongues
from .common import _clean, add_model_args, check_param, parse_assignments, parse_floats, parse_range, positive_int, print_json
from .rotation import add_rotation_args, parse_angles
from .staircase import add_staircase_args, staircase_options, start_states


def register(sub):
    p = sub.add_parser("tongues", help="Arnold tongues in (x, y): edges traced as fold curves from a staircase",
                       description="A staircase over --y at one value of --x (--at, default the --set value), "
                                   "then each plateau's two edges continued as fold curves (LPC of the p:q "
                                   "cycle, LP of the period-q point) in (--x, --y); tongues in Stern-Brocot "
                                   "order up to --max-q; PNG in --out.")
    add_model_args(p)
    p.add_argument("--x", required=True, help="the first parameter (the edge curves run along it)")
    p.add_argument("--x-range", dest="x_range", required=True, type=parse_range, metavar="A:B",
                   help="range of --x: the edge curves are followed inside it (it must contain the --set value of --x)")
    p.add_argument("--y", required=True, help="the second parameter (the staircase's)")
    p.add_argument("--y-range", dest="y_range", required=True, type=parse_range, metavar="C:D",
                   help="range of --y: the staircase at the --set value of --x is taken over it")
    p.add_argument("--at", type=lambda t: parse_floats(t, "--at"), default=None, metavar="X[,X...]",
                   help="value(s) of --x where staircases are taken (default: its --set or default value); "
                        "from a later one only the edges not traced yet")
    p.add_argument("--max-points", dest="max_points", type=positive_int, default=60,
                   help="points per direction of each edge curve (default 60)")
    add_rotation_args(p, sections=False)
    add_staircase_args(p)
    p.add_argument("--out", default=None, help="folder for tongues.png and tongues.json")
    p.add_argument("--json", action="store_true", help="print one JSON document")
    p.set_defaults(func=run)


def run(args):
    model = load_model(args.model)
    if args.out:
        check_out(args.out)  # before computing: an existing file or an unwritable place is bad input
    given = parse_assignments(args.set)
    for flag, name in (("--x", args.x), ("--y", args.y)):
        check_param(model, flag, name)
    # --max-q: default 8 as its help says (staircase_options checks it)
    params = model.param_dict(given)
    at = [params[args.x]] if args.at is None else [float(v) for v in args.at]
    lo, hi = args.x_range
    for v in at:
        if not lo <= v <= hi:
            raise argparse.ArgumentTypeError(f"--x-range {lo:g}:{hi:g} does not contain the sample {args.x}={v:g} "
                                             "where the staircase is taken (give --at or --set it inside)")
    if args.y in given and not args.y_range[0] <= given[args.y] <= args.y_range[1]:
        raise argparse.ArgumentTypeError(f"--y-range {args.y_range[0]:g}:{args.y_range[1]:g} does not contain "
                                         f"the sample {args.y}={given[args.y]:g} given with --set")
    angles = parse_angles(model, args.angles)
    if not model.angles:
        raise ValueError(f"model {model.name!r} has no angle states; tongues need one")
    starts = start_states(model, args)
    opts = TongueOptions(staircase=staircase_options(args, model), max_points=args.max_points)
    with ProgressBar("staircase samples", unit="sample", total=opts.staircase.max_samples * len(at),
                     enabled=args.progress) as bar:
        tm = tongues(model, params, args.x, args.x_range, args.y, args.y_range, at=at, angles=angles,
                     starts=starts, options=opts, progress=bar)
    doc = tm.to_dict()
    doc["model"] = model.name
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        from ..rotation.plots import plot_tongues
        plot_tongues(tm, out / "tongues.png")
        (out / "tongues.json").write_text(json.dumps(_clean(doc), indent=1))
    # Ctrl-C: the tongues traced before it are written and printed as usual, exit 130 as staircase
    rc = 130 if tm.status == "interrupted" else 0
    if args.json:
        print_json(doc)
        return rc
    print(f"model {model.name}: {len(tm.tongues)} tongue{'s' * (len(tm.tongues) != 1)} in ({args.x}, {args.y}), "
          f"staircase at {args.x} = {', '.join(f'{v:g}' for v in at)} ({tm.seconds:.1f} s)")
    if rc:
        print(f"  {tm.message}")
    for t in tm.tongues:
        print(f"  {t.p}:{t.q}  edges of {', '.join(str(len(e.points)) for e in t.edges)} points")
        for e in t.ends:
            at = "" if e["at"] is None else f" at ({e['at'][0]:.6g}, {e['at'][1]:.6g})"
            print(f"      {e['edge']} edge, {e['direction']}: {e['type']}{at}: {e['message']}")
    return rc
