"""Benchmark: points per second of a capsule phase diagram, the classifier's shortcuts against none.

The capsule's (eta_in, gamma) diagram over (3, 9) x (0.05, 2) at k_e = 1 and 10
(the paper's Figs. 4 and 11), a quadtree of 5 x 5 coarse points refined to 9 x 9,
sampling only (no tracing), serially, twice in the same run: with the
classifier's defaults and with its shortcuts off (``ClassifyOptions(reuse=False,
periodic_tol=1e300, lyapunov_spread=1)``: every start classified from scratch,
the doubled orbit sought wherever a ratio is named, the Lyapunov frame
renormalised every 0.5 time units). Reported: points, CPU seconds and points per
CPU second of each, their ratio, and how many points got a different label
(the shortcuts must change none).

Usage: ``python analyses/bench/phase_diagram.py [--quick] [--out DIR]`` (quick: k_e = 1 only, 5 x 5).
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", ".."))

from bifurc.scan.classify import ClassifyOptions  # noqa: E402
from bifurc.scan.executors import SerialExecutor  # noqa: E402
from bifurc.scan.phase_diagram import PhaseDiagramOptions, phase_diagram  # noqa: E402

SECTION_NAME = "phase_diagram"
BASELINE = ClassifyOptions(reuse=False, periodic_tol=1e300, lyapunov_spread=1.0)


def _diagram(k_e, resolution, classify):
    opts = PhaseDiagramOptions(resolution=resolution, coarse=5, trace=False, classify=classify)
    t0, c0 = time.perf_counter(), time.process_time()
    pd = phase_diagram("capsule", {"k_e": k_e}, "eta_in", (3.0, 9.0), "gamma", (0.05, 2.0), options=opts,
                       executor=SerialExecutor())
    return pd, time.perf_counter() - t0, time.process_time() - c0


def measure(quick: bool = False, out_dir=None):
    """The rows (one per k_e): points, CPU s and points per CPU s with and without the shortcuts."""
    rows = []
    for k_e in ((1.0,) if quick else (1.0, 10.0)):
        res = 5 if quick else 9
        new, wn, cn = _diagram(k_e, res, ClassifyOptions())
        old, wo, co = _diagram(k_e, res, BASELINE)
        ln, lo = new.labels(), old.labels()
        rows.append({"case": f"capsule k_e = {k_e:g}, (eta_in, gamma), {res} x {res} quadtree",
                     "points": len(ln), "points_baseline": len(lo),
                     "cpu_s": cn, "cpu_s_baseline": co, "wall_s": wn, "wall_s_baseline": wo,
                     "points_per_cpu_s": len(ln) / cn, "points_per_cpu_s_baseline": len(lo) / co,
                     "speedup_cpu": (len(ln) / cn) / (len(lo) / co),
                     "labels_differing": sum(1 for k in set(ln) | set(lo) if ln.get(k) != lo.get(k))})
        print(json.dumps(rows[-1]), flush=True)
    out = os.path.join(os.path.dirname(__file__), "out", "phase_diagram") if out_dir is None else out_dir
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "phase_diagram.json"), "w") as fh:
        json.dump(rows, fh, indent=1)
    return rows


def run(quick: bool = False, out_dir=None):
    """The report section of ``bifurc bench``."""
    from bifurc.bench import Section, Table
    rows = measure(quick, out_dir)
    sec = Section("Phase diagrams: points per second", notes=[__doc__.split("\n\n")[1]])
    cols = ("case", "points", "pts / CPU s", "baseline pts / CPU s", "speed-up", "labels differing")
    sec.tables.append(Table("capsule diagrams", cols,
                            [(r["case"], r["points"], f"{r['points_per_cpu_s']:.3g}",
                              f"{r['points_per_cpu_s_baseline']:.3g}", f"{r['speedup_cpu']:.2f}",
                              r["labels_differing"]) for r in rows]))
    return sec


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="k_e = 1 only, a 5 x 5 quadtree")
    ap.add_argument("--out", default=None, help="output folder (default analyses/bench/out/phase_diagram)")
    args = ap.parse_args(argv)
    measure(args.quick, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
