"""``bifurc bench``: run the benchmarks of analyses/bench and write a work-precision report."""
import os
import sys
import time


def _names(text: str) -> list:
    names = [n.strip() for n in text.split(",")]
    if not text.strip() or any(not n for n in names):
        raise ValueError(f"--only {text!r}: expected section names separated by commas")
    return names


def register(sub):
    p = sub.add_parser("bench", help="run the benchmarks; write report.md with work-precision diagrams")
    p.add_argument("--quick", action="store_true", help="smoke run (under a minute; noisy ratios)")
    p.add_argument("--only", type=_names, default=None, metavar="NAME,...",
                   help="run only these sections (see --list)")
    p.add_argument("--out", default=None, metavar="DIR", help="folder for report.md and the PNGs")
    p.add_argument("--scripts", default=None, metavar="DIR",
                   help="folder of benchmark scripts (default: analyses/bench of this checkout)")
    p.add_argument("--list", action="store_true", help="list the sections and exit")
    p.set_defaults(func=run)


def run(args):
    from ..bench import discover, run_sections, write_report
    from ..bench.runner import select
    scripts = discover(args.scripts)
    if args.list:
        for s in scripts:
            print(f"{s.name:16s} {s.path.name:20s} {'default' if s.in_default else 'only with --only'}")
        return 0
    if args.out is None:
        raise ValueError("--out DIR is required (the folder for report.md and its figures)")
    chosen = select(scripts, args.only)
    t0, load0 = time.time(), os.getloadavg()
    sections = run_sections(chosen, quick=args.quick)
    path = write_report(sections, args.out, quick=args.quick, started=t0, load_start=load0)
    print(f"wrote {path} ({len(sections)} sections, {time.time() - t0:.0f} s)", file=sys.stderr)
    return 0 if all(s.status == "ok" for s in sections) else 1
