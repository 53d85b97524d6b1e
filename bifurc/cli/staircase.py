"""``bifurc staircase``: the Devil's staircase over one parameter, every plateau edge a located fold."""
from __future__ import annotations

import argparse
from pathlib import Path

from ..run import ProgressBar, check_out, load_model
from ..rotation.staircase import StaircaseOptions, staircase
from .common import add_model_args, check_param, parse_assignments, parse_floats, parse_range, positive_int, print_json
from .rotation import add_rotation_args, against_section, parse_angles, rotation_options


def add_staircase_args(p: argparse.ArgumentParser):
    """Sampling arguments shared with ``bifurc tongues``."""
    p.add_argument("--samples", type=positive_int, default=12, help="initial uniform samples (default 12)")
    p.add_argument("--max-samples", dest="max_samples", type=positive_int, default=60,
                   help="budget of samples, bisections included (default 60)")
    p.add_argument("--bisections", type=int, default=3, help="bisection steps per edge before the fold (default 3)")
    p.add_argument("--start", action="append", default=[], metavar="X1,...,XN",
                   help="a further initial state tried at every sample (repeatable; with --x0 or the model's): "
                        "attractors that coexist are reported")
    p.add_argument("--no-follow", dest="follow", action="store_false",
                   help="start each sample only from --x0, not also from its neighbours' end states")
    p.add_argument("--progress", dest="progress", action=argparse.BooleanOptionalAction, default=True,
                   help="progress bar of the samples on stderr (default on; --no-progress: off, as in continue)")


def start_states(model, args) -> list:
    """The initial states of every sample: --x0 (or the model's), then each --start."""
    out = [model.x0 if args.x0 is None else parse_floats(args.x0, "--x0")]
    out += [parse_floats(s, "--start") for s in args.start]
    for x in out:
        if len(x) != model.n_states:
            raise argparse.ArgumentTypeError(f"initial state {[float(v) for v in x]}: expected {model.n_states} numbers "
                                             f"({', '.join(model.state_names)})")
    return out


def staircase_options(args, model) -> StaircaseOptions:
    """The sampling options of the flags (shared with ``bifurc tongues``), each checked against the others."""
    if args.bisections < 0:
        raise argparse.ArgumentTypeError(f"--bisections {args.bisections}: expected an integer >= 0")
    if args.samples < 2:
        raise argparse.ArgumentTypeError(f"--samples {args.samples}: expected an integer >= 2")
    if args.max_samples < args.samples:  # the budget includes the uniform samples: it was raised to them
        raise argparse.ArgumentTypeError(f"--max-samples {args.max_samples}: the budget includes the "
                                         f"--samples {args.samples} uniform samples; expected at least "
                                         f"{args.samples}")
    return StaircaseOptions(rotation=rotation_options(args, model, default_max_q=8), samples=args.samples,
                            max_samples=args.max_samples, bisections=args.bisections, follow=args.follow)


def register(sub):
    p = sub.add_parser("staircase", help="Devil's staircase over one parameter; plateau edges located as folds",
                       description="Ratios of the angles' frequencies over --range of --vary (adaptive "
                                   "sampling), plateaus p:q whose edges are the folds (LPC / LP) of the "
                                   "continued locked orbit, gaps, coexisting attractors; PNG in --out.")
    add_model_args(p)
    p.add_argument("--vary", required=True, help="the parameter varied")
    p.add_argument("--range", required=True, type=parse_range, metavar="A:B", help="its range")
    add_rotation_args(p)
    add_staircase_args(p)
    p.add_argument("--out", default=None, help="folder for staircase.png and staircase.json")
    p.add_argument("--json", action="store_true", help="print one JSON document")
    p.set_defaults(func=run)


def run(args):
    model = load_model(args.model)
    if args.out:
        check_out(args.out)  # before computing: an existing file or an unwritable place is bad input
    given = parse_assignments(args.set)
    check_param(model, "--vary", args.vary)
    lo, hi = args.range
    if args.vary in given and not lo <= given[args.vary] <= hi:
        raise argparse.ArgumentTypeError(f"--range {lo:g}:{hi:g} does not contain the sample "
                                         f"{args.vary}={given[args.vary]:g} given with --set")
    params = model.param_dict(given)
    angles = parse_angles(model, args.angles)
    if not model.angles:
        raise ValueError(f"model {model.name!r} has no angle states; a staircase needs one")
    if args.section and model.kind == "map":
        raise ValueError("--section is for flows; a map's oscillations are its iterates")
    against = against_section(model, angles, args.section)
    if args.section and against is None:
        raise argparse.ArgumentTypeError(f"--section {args.section[0]!r}: a section is the second frequency of "
                                         "one angle; with two angles compared, give --angles with one")
    starts = start_states(model, args)
    opts = staircase_options(args, model)
    with ProgressBar("staircase samples", unit="sample", total=opts.max_samples, enabled=args.progress) as bar:
        st = staircase(model, params, args.vary, (lo, hi), angles=angles, starts=starts, options=opts,
                       against=against, progress=bar)
    doc = st.to_dict()
    doc["model"] = model.name
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        from ..rotation.plots import plot_staircase
        plot_staircase(st, out / "staircase.png")
        import json
        from .common import _clean
        (out / "staircase.json").write_text(json.dumps(_clean(doc), indent=1))
    # Ctrl-C: what finished is written and printed as usual, and the exit status is the shell's 130
    rc = 130 if st.status == "interrupted" else 0
    if args.json:
        print_json(doc)
        return rc
    print(f"model {model.name}: {st.message} over {args.vary} in [{lo:g}, {hi:g}] ({st.seconds:.1f} s)")
    for pl in st.plateaus:
        print(f"  {pl.p}:{pl.q}  [{pl.lo:.10g}, {pl.hi:.10g}]  edges: {pl.lo_end} / {pl.hi_end}")
    for g in st.gaps:
        print(f"  gap ({g['lo']:.8g}, {g['hi']:.8g}): {', '.join(g['statuses']) or 'no sample'}")
        for note in g.get("intermittent", []):
            print(f"      {note['value']:.8g}: {note['evidence']}")
    for c in st.coexistence:
        print(f"  coexisting at {args.vary} = {c['value']:.8g}: ratios {c['ratios']}")
    return rc
