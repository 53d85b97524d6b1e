"""Branches of cycles under several largest steps: points, flows and special points against each other.

For each case (a model, its continuation parameter and range, a start) the run layer's
``run.continue_cycles`` is run with ``Steps(ds_max=...)`` for each value asked (``default``: the run
layer's own, :data:`bifurc.run.options.CYCLE_DS_MAX_MIN`; ``previous``: the default before it,
``max(range / 25, 0.05)``), and reported: the points of the cycle
branch, the plain and variational flows it took (``HeyokaBackend.flow`` / ``flow_jacobian`` calls),
its statuses and its special points (kind, parameter, period). The special points of every value
are compared with those of the first value given: same kinds, parameters to 1e-10 (relative to
``max(1, |lam|)``); a case whose special points differ is marked ``DIFFERS``.

Cases: issue 14's T2 and T3 (capsule), the capsule's swinging orbit in ``k_e`` and its 1:1 locked
orbit (a closed family between two folds of cycles), the Brusselator's cycles from its Hopf point,
Rossler's period-1 orbit (a period doubling), AUTO-07p's demos tor (PD, NS, LPC and the Hopf end close
together) and plp (two folds of cycles and a Hopf end), and FitzHugh-Nagumo's canard family (its
period grows to ~70 between two Hopf points), and van der Pol's family from its degenerate Hopf point
mu = 0 (a linear centre: the family is vertical there, and ends ``VERTICAL`` after a few steps; before,
it ran to 2000 points with ~1300 false LPC points at every step).

With ``--control previous`` each value is also run under the step control of cycle branches before
their turning control (a first step of a 200th of the range, growth by 1.5, no ``target_turn`` and no
``bound_overshoot``; :data:`bifurc.run.cycles.CYCLE_TARGET_TURN`), and its special points compared.

Usage: ``python analyses/bench/cycle_steps.py [--cases T2,T3,...] [--ds-max previous,default,0.4]
[--control default,previous]``.
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from bifurc import run
from bifurc.bench import flows

CASES = {
    "T2": ("capsule", "eta_in", (5.5, 6.0), {"eta_in": 5.5, "gamma": 1.2, "k_e": 1},
           run.CycleStart(from_integration=500)),
    "T3": ("capsule", "gamma", (0.05, 0.1), {"eta_in": 5, "gamma": 0.1, "k_e": 1}, run.CycleStart(from_integration=3000)),
    "capsule-k_e": ("capsule", "k_e", (0.5, 2.0), {"eta_in": 5.5, "gamma": 1.2, "k_e": 1},
                    run.CycleStart(from_integration=500)),
    "capsule-1:1": ("capsule", "gamma", (0.03, 0.05), {"eta_in": 5, "gamma": 0.04, "k_e": 1},
                    run.CycleStart(from_integration=2000)),
    "brusselator": ("brusselator", "B", (1.5, 4.0), {"A": 1.0, "B": 1.5}, run.CycleStart(from_hopf=True)),
    "rossler": ("rossler", "c", (2.5, 6.0), {"c": 2.5}, run.CycleStart(from_integration=300)),
    "tor": ("tor", "rn", (-0.7, -0.4), {"rn": -0.6}, run.CycleStart(from_integration=1000, x0=[0.1, 0.1, 0.1])),
    "plp": ("plp", "rho", (0.5, 6.0), {"rho": 2.021628},
            run.CycleStart(from_hopf=True, equilibrium=run.EquilibriumStart([45.55974, 177.7987]))),
    "fitzhugh-nagumo": ("fitzhugh_nagumo", "I", (0.2, 1.6), {"I": 0.2}, run.CycleStart(from_hopf=True)),
    "vanderpol-centre": ("vanderpol", "mu", (-1.0, 3.0), {"mu": -1.0}, run.CycleStart(from_hopf=True)),
}

#: The run layer's step control of cycle branches before their turning control (``--control previous``).
PREVIOUS_CONTROL = {"CYCLE_FIRST_STEP": None, "CYCLE_GROW": None, "CYCLE_TARGET_TURN": None,
                    "CYCLE_BOUND_OVERSHOOT": None}


def run_case(case: str, ds_max, control: str = "default") -> dict:
    """One case at one ``ds_max`` (None: the run layer's default; "previous": ``max(range / 25, 0.05)``)
    under ``control`` ("default", or "previous": :data:`PREVIOUS_CONTROL`): points, flows, statuses,
    special points."""
    from bifurc.run import cycles as run_cycles
    if control == "previous":
        saved = {k: getattr(run_cycles, k) for k in PREVIOUS_CONTROL}
        for k, v in PREVIOUS_CONTROL.items():
            setattr(run_cycles, k, v)
        try:
            return run_case(case, ds_max)
        finally:
            for k, v in saved.items():
                setattr(run_cycles, k, v)
    flows.count_flows()
    model, vary, lam_range, params, start = CASES[case]
    if ds_max == "previous":
        ds_max = max((lam_range[1] - lam_range[0]) / 25, 0.05)
    flows.reset()
    t0 = time.perf_counter()
    res = run.continue_cycles(model, vary, lam_range, params=params, start=start, steps=run.Steps(ds_max=ds_max))
    wall = time.perf_counter() - t0
    cycles = [b for b in res.branches if not b.kind.startswith("equilibrium")]
    return {"points": sum(len(b) for b in cycles), "flows": {k: flows.FLOWS[k] for k in ("flow", "flow_jacobian")}, "wall": wall,
            "status": [(b.status.name, getattr(b.status_backward, "name", None)) for b in cycles],
            "specials": [(sp.kind, float(sp.lam), float(sp.data.get("period", np.nan)))
                         for b in cycles for sp in b.special_points]}


def same_specials(a: list, b: list, tol: float = 1e-10) -> bool:
    """Whether two lists of (kind, lam, period) hold the same kinds at the same parameters."""
    if sorted(k for k, *_ in a) != sorted(k for k, *_ in b):
        return False
    ka = sorted(a, key=lambda s: (s[0], s[1]))
    kb = sorted(b, key=lambda s: (s[0], s[1]))
    return all(abs(x[1] - y[1]) <= tol * max(1.0, abs(x[1])) for x, y in zip(ka, kb))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", default=",".join(CASES), help=f"comma-separated, of {', '.join(CASES)}")
    ap.add_argument("--ds-max", default="previous,default",
                    help="comma-separated values, 'default' or 'previous' (the default before CYCLE_DS_MAX_MIN)")
    ap.add_argument("--control", default="default",
                    help="comma-separated, of 'default' and 'previous' (the step control before CYCLE_TARGET_TURN)")
    a = ap.parse_args(argv)
    values = []
    for v in a.ds_max.split(","):
        try:
            values.append(None if v == "default" else v if v == "previous" else float(v))
        except ValueError:
            ap.error(f"--ds-max {v}: expected a number, 'default' or 'previous'")
    controls = a.control.split(",")
    bad = [c for c in controls if c not in ("default", "previous")]
    if bad:
        ap.error(f"--control {', '.join(bad)}: expected 'default' or 'previous'")
    cases = a.cases.split(",")
    bad = [c for c in cases if c not in CASES]
    if bad:
        ap.error(f"--cases {', '.join(bad)}: expected some of {', '.join(CASES)}")
    print("| case | ds_max | control | points | plain + variational flows | wall s | statuses | special points |")
    print("|---|---|---|---|---|---|---|---|")
    for case in cases:
        first = None
        for v, control in [(v, c) for v in values for c in controls]:
            r = run_case(case, v, control)
            first = first or r
            mark = "" if same_specials(r["specials"], first["specials"]) else " DIFFERS"
            sp = ", ".join(f"{k} {lam:.10g}" for k, lam, _ in r["specials"][:8])
            if len(r["specials"]) > 8:
                sp += f", ... ({len(r['specials'])})"
            st = "; ".join(f"{f}/{b}" if b else f for f, b in r["status"])
            print(f"| {case} | {'default' if v is None else v} | {control} | {r['points']} | {r['flows']['flow']} + "
                  f"{r['flows']['flow_jacobian']} | {r['wall']:.2f} | {st} | {sp}{mark} |", flush=True)


if __name__ == "__main__":
    main()
