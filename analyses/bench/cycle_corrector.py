"""The cycle corrector (``bifurc.periodic.corrector``) against exact Newton on the cycle tasks of ``vs_auto.py``.

Run: ``python analyses/bench/cycle_corrector.py [T2] [T3] [--repeat K]``.

In one Python session each task (T2, T3) runs with the problem's own corrector (chord steps on plain
flows, then one variational flow) and with the engine's exact Newton
(``CycleContinuationProblem.corrector = None``), alternating, ``K`` times each after a first run of
both (models and integrators loaded); printed: the median CPU time (``time.process_time``) of the run
and of the paired ratio, the variational and plain flows a run, its points, and the largest
difference of the printed values (states, periods, multipliers, special points) between the two.
Paired runs in one process compare like with like on a shared machine.
"""
from __future__ import annotations

import argparse
import contextlib
import io
import json
import shlex
import statistics
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from vs_auto import CYCLE_TASKS, TASKS, strip_timings  # noqa: E402


def _values(obj, out):
    """Every number of a task's JSON (less timings) in document order."""
    if isinstance(obj, dict):
        for v in obj.values():
            _values(v, out)
    elif isinstance(obj, list):
        for v in obj:
            _values(v, out)
    elif isinstance(obj, (int, float)) and not isinstance(obj, bool):
        out.append(float(obj))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("tasks", nargs="*", default=list(CYCLE_TASKS), metavar="TASK",
                    help=f"some of {', '.join(CYCLE_TASKS)} (default: all)")
    ap.add_argument("--repeat", type=int, default=9)
    args = ap.parse_args(argv)
    bad = [t for t in args.tasks if t not in CYCLE_TASKS]
    if bad:
        ap.error(f"unknown task(s) {', '.join(bad)}: expected some of {', '.join(CYCLE_TASKS)}")
    from bifurc.backends.heyoka_backend import HeyokaBackend
    from bifurc.cli.main import main as cli
    from bifurc.periodic.continuation import CycleContinuationProblem as C
    own = C.corrector
    counts = {"variational": 0, "plain": 0}
    fj, fl = HeyokaBackend.flow_jacobian, HeyokaBackend.flow

    def counted_fj(self, *a, **k):
        counts["variational"] += 1
        return fj(self, *a, **k)

    def counted_fl(self, *a, **k):
        counts["plain"] += 1
        return fl(self, *a, **k)
    HeyokaBackend.flow_jacobian, HeyokaBackend.flow = counted_fj, counted_fl

    def run(task, corrector):
        C.corrector = corrector
        counts.update(variational=0, plain=0)
        buf = io.StringIO()
        c0 = time.process_time()
        with contextlib.redirect_stdout(buf):
            cli(shlex.split(TASKS[task]))
        cpu = time.process_time() - c0
        doc = json.loads(buf.getvalue())
        return cpu, dict(counts), doc

    try:
        for task in args.tasks:
            first = {k: run(task, c) for k, c in (("chord", own), ("newton", None))}
            rows = {"chord": [], "newton": []}
            for _ in range(args.repeat):
                for k, c in (("chord", own), ("newton", None)):
                    rows[k].append(run(task, c)[0])
            a = _values(strip_timings(first["chord"][2]), [])
            b = _values(strip_timings(first["newton"][2]), [])
            diff = max((abs(x - y) / max(1.0, abs(y)) for x, y in zip(a, b)), default=0.0) if len(a) == len(b) \
                else float("inf")
            ratio = statistics.median(x / y for x, y in zip(rows["chord"], rows["newton"]))
            for k in ("chord", "newton"):
                cpu, n, doc = first[k]
                print(f"{task} {k:6s}: CPU {statistics.median(rows[k]) * 1e3:6.1f} ms (median of {args.repeat}), "
                      f"{n['variational']} variational + {n['plain']} plain flows, "
                      f"{len(doc['branches'][0]['points'])} points")
            print(f"{task} chord / newton CPU: {ratio:.3f} (median of paired runs); largest difference of the "
                  f"printed values {diff:.1e} (relative to max(1, |value|))")
    finally:
        C.corrector = own
        HeyokaBackend.flow_jacobian, HeyokaBackend.flow = fj, fl


if __name__ == "__main__":
    main()
