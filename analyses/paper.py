"""Run every figure script of the seed paper's reproduction and collect paper vs computed values.

Usage: ``python analyses/paper.py [--quick] [--readme] [figNN ...]``. Each script prints its values
and its time and writes ``analyses/out/figNN.png`` and ``figNN.json``; this driver writes
``analyses/out/results.json`` (all rows) and prints the table. ``--readme`` (a full run of every
figure, not ``--quick``) also keeps the rows in ``analyses/results.json`` and writes the table into
``analyses/README.md`` between its two table markers: the README's numbers are the scripts' output,
never typed by hand (tests/analyses/test_paper_table.py checks it). ``python analyses/paper.py
--readme-only`` rewrites the README's table from ``analyses/results.json`` without running anything.
"""
import importlib
import json
import shutil
import sys
import time
from pathlib import Path

from _paper import HERE, OUT, QUICK

FIGURES = ["fig02", "fig03", "fig04", "fig05", "fig06a", "fig06e", "fig07", "fig09", "fig10", "fig11", "fig12",
           "fig13"]
RESULTS = HERE / "results.json"
README = HERE / "README.md"
BEGIN = "<!-- paper table: written by `python analyses/paper.py --readme` from analyses/results.json -->"
END = "<!-- end of the paper table -->"


def fmt(v):
    """A table cell: floats to 6 significant digits, '|' escaped."""
    s = f"{v:.6g}" if isinstance(v, float) else str(v)
    return s.replace("|", "\\|").replace("\n", " ")


def table(rows) -> str:
    """The markdown table of ``rows`` (the scripts' records): figure, quantity, paper value, computed,
    method, difference, note."""
    out = ["| figure | quantity | paper value | computed | method | difference | note |",
           "|---|---|---|---|---|---|---|"]
    for r in rows:
        d = "" if r["difference"] is None else f"{r['difference']:+.3g}"
        out.append(f"| {r['figure']} | {fmt(r['quantity'])} | {fmt(r['paper'])} | {fmt(r['computed'])} | "
                   f"{fmt(r['method'])} | {d} | {fmt(r.get('note', ''))} |")
    return "\n".join(out) + "\n"


def times_line(results) -> str:
    secs = results["seconds"]
    return (f"Times of the run that wrote this table: " + ", ".join(f"{k} {v:.1f} s" for k, v in secs.items())
            + f" (total {results['total']:.1f} s wall" + (f", {results['cpu']:.1f} s CPU of all processes"
                                                          if "cpu" in results else "") + ").\n")


def write_readme(results, readme: Path = README) -> None:
    """Replace the README's text between BEGIN and END by the table of ``results``."""
    text = readme.read_text()
    if BEGIN not in text or END not in text:
        raise SystemExit(f"{readme} lacks the markers {BEGIN!r} ... {END!r}")
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    readme.write_text(head + BEGIN + "\n\n" + times_line(results) + "\n" + table(results["rows"]) + "\n" + END + tail)


def _cpu():
    import resource
    s, c = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return s.ru_utime + s.ru_stime + c.ru_utime + c.ru_stime


def main(argv=None):
    import argparse
    ap = argparse.ArgumentParser(prog="python analyses/paper.py",
                                 description="Run the seed paper's figure scripts and collect paper vs computed values.")
    ap.add_argument("figures", nargs="*", metavar="figNN", help=f"figures to run (default all: {' '.join(FIGURES)})")
    ap.add_argument("--quick", action="store_true", help="coarser sweeps and diagrams (read by the scripts)")
    ap.add_argument("--readme", action="store_true", help="after a full run, write the table into analyses/README.md")
    ap.add_argument("--readme-only", action="store_true", help="rewrite the README's table from analyses/results.json")
    args = ap.parse_args(sys.argv[1:] if argv is None else argv)
    if args.readme_only:
        write_readme(json.loads(RESULTS.read_text()))
        return
    names = args.figures or FIGURES
    bad = [n for n in names if n not in FIGURES]
    if bad:
        ap.error(f"unknown figure(s) {bad}; expected some of {FIGURES}")
    readme = args.readme
    if readme and (QUICK or names != FIGURES):
        raise SystemExit("--readme needs the full run of every figure (no --quick, no figure names)")
    t0, c0 = time.perf_counter(), _cpu()
    rows, times = [], {}
    for n in names:
        mod = importlib.import_module(n)
        times[n] = mod.main()
        rows.extend(json.loads((OUT / f"{n}.json").read_text())["rows"])
    total = time.perf_counter() - t0
    results = {"quick": QUICK, "seconds": times, "total": total, "cpu": _cpu() - c0, "rows": rows}
    (OUT / "results.json").write_text(json.dumps(results, indent=1, default=str))
    print("\n" + table(rows))
    print(f"all figures: {total:.1f} s wall, {results['cpu']:.1f} s CPU (all processes) "
          + ", ".join(f"{k} {v:.1f} s" for k, v in times.items()))
    if readme:
        shutil.copyfile(OUT / "results.json", RESULTS)
        write_readme(results)
        print(f"wrote {RESULTS} and the table in {README}")


if __name__ == "__main__":
    main()
