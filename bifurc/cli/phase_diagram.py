"""``bifurc phase-diagram``: modes over two parameters, adaptive, parallel, resumable, boundaries traced."""
from __future__ import annotations

import argparse
import json
from pathlib import Path

from ..run import check_out, load_model
from .common import (_clean, add_model_args, check_param, parse_assignments, parse_floats, parse_range, positive_float,
                     positive_int, print_json)


def register(sub):
    p = sub.add_parser("phase-diagram", help="dynamic modes over two parameters; boundaries traced by continuation",
                       description="Labels (the capsule's TT, TB, SW, Sync p:q, ...; else equilibrium, periodic, "
                                   "locked, quasi-periodic, period-doubled, chaotic) on an adaptive quadtree over "
                                   "(--x, --y), refined only where neighbours disagree; boundaries that are "
                                   "bifurcation curves (LP, HB, LPC, PD, NS, HOM) continued in two parameters, the "
                                   "others sampled (saying why). Finished points, finished curves and the curve "
                                   "being traced are kept in --out (resume with --resume). "
                                   "Write a negative range as --x-range=-1:1.")
    add_model_args(p)
    p.add_argument("--x", required=True, help="parameter of the horizontal axis")
    p.add_argument("--x-range", dest="x_range", required=True, type=parse_range, metavar="A:B", help="range of --x")
    p.add_argument("--y", required=True, help="parameter of the vertical axis")
    p.add_argument("--y-range", dest="y_range", required=True, type=parse_range, metavar="C:D", help="range of --y")
    p.add_argument("--resolution", type=positive_int, default=33,
                   help="points per axis at the finest level (default 33; only disagreeing cells get there)")
    p.add_argument("--coarse", type=positive_int, default=5, help="points per axis of the starting grid (default 5)")
    grp = p.add_mutually_exclusive_group()
    grp.add_argument("--workers", type=positive_int, default=None,
                     help="start a local dask.distributed cluster of N worker processes")
    grp.add_argument("--scheduler", default=None, metavar="ADDRESS",
                     help="send the work to an existing dask scheduler (tcp://host:port)")
    grp.add_argument("--serial", action="store_true", help="compute in this process (no pool)")
    p.add_argument("--x0", action="append", default=None, metavar="V1,V2,...",
                   help="an initial state tried at every point (repeat for several; default: the model's)")
    p.add_argument("--transient", type=positive_float, default=500.0, help="time before measuring (default 500)")
    p.add_argument("-T", "--T", dest="T", type=positive_float, default=1000.0,
                   help="averaging window (default 1000)")
    p.add_argument("--no-trace", dest="trace", action="store_false", help="sample every boundary (no continuation)")
    p.add_argument("--resume", action="store_true", help="continue the run in --out")
    p.add_argument("--out", required=True, help="run folder: cells.jsonl, boundaries.jsonl, phase_diagram.png/.json")
    p.add_argument("--json", action="store_true", help="print the JSON document")
    p.add_argument("--progress", action=argparse.BooleanOptionalAction, default=True,
                   help="progress bar on stderr (default on; --no-progress: off, as in continue)")
    p.set_defaults(func=run)


def run(args):
    from ..scan.classify import ClassifyOptions
    from ..scan.executors import make_executor
    from ..scan.figure import plot_phase_diagram
    from ..scan.phase_diagram import PhaseDiagramOptions, phase_diagram
    model = load_model(args.model)
    check_out(args.out)  # before computing: an existing file or an unwritable place is bad input (exit 2)
    for flag, name in (("--x", args.x), ("--y", args.y)):
        check_param(model, flag, name)
    if args.coarse < 2 or args.coarse > args.resolution:
        raise argparse.ArgumentTypeError(f"--coarse {args.coarse}: expected 2 <= coarse <= --resolution "
                                         f"{args.resolution}")
    params = parse_assignments(args.set)
    starts = None
    if args.x0:
        starts = tuple(tuple(parse_floats(s, "--x0")) for s in args.x0)
        for s in starts:
            if len(s) != model.n_states:
                raise argparse.ArgumentTypeError(f"--x0 {','.join(map(str, s))}: {len(s)} values; expected "
                                                 f"{model.n_states} ({', '.join(model.state_names)})")
    opts = PhaseDiagramOptions(resolution=args.resolution, coarse=args.coarse, starts=starts, trace=args.trace,
                               classify=ClassifyOptions(transient=args.transient, T=args.T))
    if args.serial:
        ex = make_executor("serial")
    elif args.workers is not None or args.scheduler is not None:
        try:
            ex = make_executor("dask", workers=args.workers, scheduler=args.scheduler)
        except ValueError as exc:
            if args.scheduler is None:
                raise
            msg, own = str(exc), f"scheduler = {args.scheduler!r}"
            msg = msg[len(own):].lstrip(":; ") if msg.startswith(own) else msg
            raise argparse.ArgumentTypeError(f"--scheduler {args.scheduler}: {msg}") from None
    else:
        ex = make_executor("process")
    with ex:
        pd = phase_diagram(args.model, params, args.x, args.x_range, args.y, args.y_range, options=opts,
                           executor=ex, out=args.out, resume=args.resume, progress=args.progress)
    doc = pd.to_dict()
    doc["model"] = model.name
    out = Path(args.out)
    (out / "phase_diagram.json").write_text(json.dumps(_clean(doc), indent=1))
    if pd.status == "complete":
        plot_phase_diagram(pd, out / "phase_diagram.png", title=f"{model.name}: {pd.message}")
    if args.json:
        print_json(doc)
    else:
        print(f"model {model.name}: {pd.message} ({pd.seconds:.1f} s)")
        for b in pd.boundaries:
            print(f"  {b['type']:8s} {' / '.join(b['between'])}: {len(b['points'])} points")
    return 0 if pd.status == "complete" else 130
