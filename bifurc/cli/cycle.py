"""``bifurc cycle``: find one periodic orbit (with winding) and print period, residual, multipliers."""
from __future__ import annotations

import sys

from .. import run as runs
from .common import add_model_args, add_out_arg, format_state, parse_assignments, parse_floats, parse_winding, positive_float, \
    positive_int, print_json, write_files, write_cut


def register(sub):
    p = sub.add_parser("cycle", help="find one periodic orbit by shooting; print period and multipliers")
    add_model_args(p)
    p.add_argument("--winding", default=None, metavar="ANGLE=INT,...",
                   help="rotations of each angle per period, e.g. theta=1,phi=0 (default: 0, or as "
                        "detected with --from-integration)")
    p.add_argument("--segments", type=positive_int, default=1, help="shooting segments (1 = single shooting)")
    p.add_argument("--x0", default=None, metavar="X1,...,XN",
                   help="initial state of --from-integration (default: the model's)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--guess", default=None, metavar="X1,...,XN,T",
                   help="a point near the orbit followed by its period")
    g.add_argument("--from-integration", dest="from_integration", type=positive_float, default=None, metavar="T",
                   help="integrate for a transient T, then detect the return and the winding "
                        "(the default, with T = 1000)")
    add_out_arg(p, "folder for cycle.json, cycle.npz (the orbit profile over one period) and cycle.png")
    p.add_argument("--json", action="store_true", help="print one JSON document")
    p.set_defaults(func=run)


def run(args):
    model = runs.load_model(args.model)
    if args.out:
        runs.check_out(args.out)
    start = runs.CycleStart(guess=None if args.guess is None else parse_floats(args.guess, "--guess"),
                            from_integration=args.from_integration,
                            x0=None if args.x0 is None else parse_floats(args.x0, "--x0"),
                            winding=parse_winding(args.winding), segments=args.segments)
    found = runs.find_cycle(model, parse_assignments(args.set), start)
    orbit, params = found.orbit, found.params
    doc = runs.cycle_doc(found)
    cut = None
    if args.out:
        doc["files"], cut = write_files(runs.save_cycle, found, args.out, doc)
    if args.json:
        print_json(doc)
        return write_cut(cut) or (0 if orbit.converged else 1)
    print(f"model {model.name}  " + "  ".join(f"{k}={v:g}" for k, v in params.items()))
    if not orbit.converged:
        print(f"no cycle: {orbit.status}: {orbit.message}", file=sys.stderr)
        return write_cut(cut) or 1
    w = ", ".join(f"{k}={v}" for k, v in orbit.winding.items()) or "none (closed orbit)"
    print(f"{orbit.method}: {orbit.message}")
    print(f"period T = {orbit.period:.15g}")
    print(f"winding: {w}")
    reduced = doc.get("state_reduced", list(orbit.x0))
    print("state: " + format_state(model, orbit.x0, reduced, orbit.winding))
    print(f"residual = {orbit.residual:.3e}")
    print(f"trivial multiplier = {orbit.trivial_multiplier.real:.15g}")
    print("multipliers (|mu|):")
    for m in orbit.multipliers:
        print(f"  {m.real: .12e} {m.imag:+.12e}i   ({abs(m):.6e})")
    for f in doc.get("files", []):
        print(f"wrote {f}")
    print("stable" if orbit.stable else "unstable")
    return write_cut(cut)
