"""How accurate the printed points of a cycle branch are: each re-solved at its own printed parameters.

For the cycle tasks of ``vs_auto.py`` (T2, T3) every branch point and special point prints its
parameters, state, period and multipliers. Here each point's orbit is solved again by single shooting
at exactly its printed parameters from its printed state and period (Newton to 1e-13, multipliers by
periodic QR on 8 slices), and the largest differences of the printed period and multipliers from that
re-solve are reported, for the reference (``vs_auto_reference.json``) and for this checkout's output.
Points that cannot be re-solved at fixed parameters (a fold of cycles, where the fixed-parameter
problem is singular) are named and skipped.

Usage: ``python analyses/bench/cycle_branch_resolve.py [T2] [T3]`` (from the checkout to measure).
"""
from __future__ import annotations

import io
import json
import shlex
import sys
from contextlib import redirect_stdout
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from vs_auto import CYCLE_TASKS, REFERENCE, TASKS  # noqa: E402


def resolve_errors(doc: dict):
    """``(multiplier errors, period errors, skipped)`` of the points of a task's JSON document."""
    from bifurc import load_model
    from bifurc.newton import NewtonOptions
    from bifurc.periodic import CycleGuess, CycleProblem, SingleShooting, solve_cycle
    from bifurc.periodic.shooting import ShootingOptions
    model = load_model(doc["model"])
    opts = ShootingOptions(newton=NewtonOptions(tol=1e-13, step_tol=1e-12, max_iter=30))
    pts = [dict(p, kind="point") for p in doc["branches"][0]["points"]]
    pts += [dict(sp, period=sp["data"]["period"], multipliers=sp["data"]["multipliers"], kind=sp["type"])
            for sp in doc["special_points"]]
    em, ep, skipped = [], [], []
    for pt in pts:
        prob = CycleProblem(model, pt["params"], doc["winding"])
        o = solve_cycle(prob, CycleGuess(np.array(pt["state"]), pt["period"]), SingleShooting(), opts)
        if not o.converged:
            skipped.append(f"{pt['kind']} at {pt['params']}: {o.message}")
            continue
        mu = np.array([complex(*v) for v in pt["multipliers"]])
        em.append(float(np.max(np.abs(mu - o.multipliers) / np.maximum(1.0, np.abs(mu)))))
        ep.append(abs(o.period - pt["period"]))
    return np.array(em), np.array(ep), skipped


def run_task(name: str) -> dict:
    from bifurc.cli.main import main
    with redirect_stdout(io.StringIO()) as out:
        main(shlex.split(TASKS[name]))
    return json.loads(out.getvalue())


def main(argv=None):
    import argparse
    parser = argparse.ArgumentParser(description="Re-solve each printed point of vs_auto.py's cycle tasks at its "
                                                 "own printed parameters (reference and this checkout).")
    parser.add_argument("tasks", nargs="*", metavar="TASK", help=f"one of {', '.join(CYCLE_TASKS)} (default: all)")
    args = parser.parse_args(argv)
    bad = [t for t in args.tasks if t not in CYCLE_TASKS]
    if bad:
        parser.error(f"unknown task(s) {', '.join(bad)}: expected some of {', '.join(CYCLE_TASKS)}")
    names = args.tasks or list(CYCLE_TASKS)
    ref = json.loads(REFERENCE.read_text())
    for name in names:
        for label, doc in (("reference", ref[name]), ("this checkout", run_task(name))):
            em, ep, skipped = resolve_errors(doc)
            print(f"{name} {label:14s} multipliers: max {em.max():.2e} median {np.median(em):.2e} | "
                  f"period: max {ep.max():.2e} median {np.median(ep):.2e} ({len(em)} points)")
            for s in skipped:
                print(f"    not re-solved: {s}")


if __name__ == "__main__":
    main()
