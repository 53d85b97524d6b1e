"""Work and CPU time of issue 14's equilibrium tasks T1 and T1' (run: ``python analyses/bench/eq_work.py``).

The machine these run on is shared and its speed varies ~2x between processes, so besides the
time this prints what does not vary: the work each run does, counted in a fresh process of each
checkout (points of the branch and the curve, corrections, evaluations of the residual and
Jacobian, evaluations of the root finder that locates special points and ends). Times: the CPU time (``time.process_time``) of
``run.continue_equilibria`` (what the CLI's ``wall_s`` covers) and the ``wall_s`` itself, in a
fresh process per run (caches warm, bytecode cached), medians over ``--rounds`` rounds that
alternate this checkout with ``--baseline DIR`` (e.g. ``git -C /work/main archive main | tar -x
-C DIR``), so that their ratio compares like with like.

Options: ``--baseline DIR``, ``--rounds N`` (default 7), ``--tasks T1,T1'``.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(Path(__file__).resolve().parent))
from vs_auto import EQUILIBRIUM_TASKS, TASKS  # noqa: E402  (the task commands, one definition)

#: One run in a fresh process: the work counters and the times, as JSON on the last line.
CHILD = r"""
import contextlib, io, json, sys, time
from bifurc import run as R
from bifurc.continuation import engine as EN, tests as TS
from bifurc.continuation.equilibria import EquilibriumProblem
from bifurc.continuation.curves import CurveProblem
from bifurc.cli.main import main
count = {"corrections": 0, "residual_jacobian": 0, "located_evaluations": 0}
W = EN._Walker
correct, locate = W.correct, W.locate
def counted_correct(self, *a, **k):
    count["corrections"] += 1
    return correct(self, *a, **k)
def counted_locate(self, zP, tP, h, g, gP, gQ):
    def g2(pt):
        count["located_evaluations"] += 1
        return g(pt)
    return locate(self, zP, tP, h, g2, gP, gQ)
W.correct, W.locate = counted_correct, counted_locate
for cls in (EquilibriumProblem, CurveProblem):
    for name in ("residual_jacobian", "residual_jacobian_rows"):
        fn = getattr(cls, name, None)
        if fn is None or name not in cls.__dict__:
            continue
        def wrapped(self, u, lam, fn=fn):
            count["residual_jacobian"] += 1
            return fn(self, u, lam)
        setattr(cls, name, wrapped)
orig, box = R.continue_equilibria, {}
def timed(*a, **k):
    c = time.process_time()
    out = orig(*a, **k)
    box["cpu_s"] = time.process_time() - c
    return out
R.continue_equilibria = timed
buf = io.StringIO()
with contextlib.redirect_stdout(buf):
    main(sys.argv[1:])
d = json.loads(buf.getvalue())
print(json.dumps(dict(count, points=[len(b["points"]) for b in d["branches"]], cpu_s=box["cpu_s"],
                      wall_s=d["wall_s"])))
"""


def one(root, task, cache, pycache):
    env = dict(os.environ, PYTHONPATH=str(root), BIFURC_CACHE=str(cache), PYTHONPYCACHEPREFIX=str(pycache))
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    proc = subprocess.run([sys.executable, "-c", CHILD, *TASKS[task].split()], env=env, capture_output=True,
                          text=True, cwd=root)
    if proc.returncode:
        raise RuntimeError(f"{task} in {root} failed:\n{proc.stderr[-2000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", help="another checkout, timed in the same rounds")
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--tasks", default=",".join(EQUILIBRIUM_TASKS),
                    help=f"comma-separated, of {', '.join(EQUILIBRIUM_TASKS)}")
    a = ap.parse_args(argv)
    tasks = a.tasks.split(",")
    bad = [t for t in tasks if t not in EQUILIBRIUM_TASKS]
    if bad:
        ap.error(f"--tasks {', '.join(bad)}: expected some of {', '.join(EQUILIBRIUM_TASKS)}")
    trees = {"this": ROOT} if a.baseline is None else {"baseline": Path(a.baseline).resolve(), "this": ROOT}
    tmp = Path(tempfile.mkdtemp(prefix="eq_work_"))
    rows = {}
    for k in range(a.rounds + 1):  # round 0 warms the caches
        for task in tasks:
            for name, root in trees.items():
                r = one(root, task, tmp / f"cache-{name}", tmp / f"pyc-{name}")
                if k:
                    rows.setdefault((task, name), []).append(r)
    print("| task | tree | points | corrections | residual+Jacobian | located evaluations | CPU s (median) "
          "| wall_s (median) |")
    print("|---|---|---|---|---|---|---|---|")
    for task in tasks:
        for name in trees:
            r = rows[(task, name)]
            w = r[0]
            print(f"| {task} | {name} | {' + '.join(map(str, w['points']))} | {w['corrections']} | "
                  f"{w['residual_jacobian']} | {w['located_evaluations']} | "
                  f"{statistics.median(x['cpu_s'] for x in r):.4f} | {statistics.median(x['wall_s'] for x in r):.4f} |")
        if a.baseline is not None:
            cpu = {n: statistics.median(x["cpu_s"] for x in rows[(task, n)]) for n in trees}
            print(f"| {task} | this / baseline CPU | | | | | {cpu['this'] / cpu['baseline']:.3f} | |")


if __name__ == "__main__":
    main()
