"""Run every figure script of the seed paper's reproduction and collect paper vs computed values.

Usage: ``python analyses/paper.py [--quick] [figNN ...]``. Each script prints its values and its time
and writes ``analyses/out/figNN.png`` and ``figNN.json``; this driver writes ``analyses/out/results.json``
(all rows) and prints the table that analyses/README.md reproduces.
"""
import importlib
import json
import sys
import time

from _paper import OUT, QUICK

FIGURES = ["fig02", "fig03", "fig04", "fig05", "fig06a", "fig06e", "fig07", "fig09", "fig10", "fig11", "fig12",
           "fig13"]


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    names = [a for a in argv if not a.startswith("--")] or FIGURES
    bad = [n for n in names if n not in FIGURES]
    if bad:
        raise SystemExit(f"unknown figure(s) {bad}; expected some of {FIGURES}")
    t0 = time.perf_counter()
    rows, times = [], {}
    for n in names:
        mod = importlib.import_module(n)
        times[n] = mod.main()
        rows.extend(json.loads((OUT / f"{n}.json").read_text())["rows"])
    total = time.perf_counter() - t0
    (OUT / "results.json").write_text(json.dumps({"quick": QUICK, "seconds": times, "total": total,
                                                  "rows": rows}, indent=1, default=str))
    print("\n| figure | quantity | paper value | computed | method | difference |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        c = f"{r['computed']:.6g}" if isinstance(r["computed"], float) else r["computed"]
        d = "" if r["difference"] is None else f"{r['difference']:+.3g}"
        cell = lambda v: str(v).replace("|", "\\|")
        print(f"| {r['figure']} | {cell(r['quantity'])} | {cell(r['paper'])} | {cell(c)} | {r['method']} | {d} |")
    print(f"\nall figures: {total:.1f} s " + ", ".join(f"{k} {v:.1f} s" for k, v in times.items()))


if __name__ == "__main__":
    main()
