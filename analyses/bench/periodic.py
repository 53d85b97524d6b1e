"""Benchmark: the capsule's tank-treading (0:1) orbit by shooting vs scipy ``solve_bvp``.

Orbit at (eta_in, gamma, k_e) = (5.5, 1.2, 1): phi turns once (winding
phi = -1) per period while theta and alpha oscillate. The guess comes from a
long integration (not timed in the shooting column). Reported, each the
median of ``--repeat`` runs after a warm-up run (compilation, caches):

- single and multiple shooting from the integration guess to residual 1e-12,
  *including* the Floquet multipliers (periodic QR);
- the whole pipeline (integration, return detection, shooting, multipliers);
- for scale, one continuation in eta_in up to the NS point (not timed by the issue);
- scipy ``solve_bvp`` on ``x' = T f(x)`` over [0, 1] with ``x(1) = x(0) +
  shift`` and the same phase condition, from the same guess (no multipliers);
  its error is measured by re-integrating its x(0) over its T with heyoka.

Usage: ``python analyses/bench/periodic.py [--quick] [--out DIR]`` (7 repeats, quick 2; solve_bvp tol
1e-6 and 1e-9).
Target (issue 4): shooting with multipliers <= 20 ms after warm-up.
"""
from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", ".."))

from bifurc import load_model  # noqa: E402
from bifurc.bench import Section, Table, WorkPrecision, script_main  # noqa: E402
from bifurc.bench import median_time as _median  # noqa: E402
from bifurc.periodic import (CycleGuess, CycleProblem, MultipleShooting, SingleShooting, guess_from_integration,  # noqa: E402
                             solve_cycle)

SECTION_NAME = "periodic"
ORDER = 40
PARAMS = {"eta_in": 5.5, "gamma": 1.2, "k_e": 1.0}


def median_time(fn, repeat):
    """Median wall time of ``repeat`` runs after a warm-up, and the last result."""
    w, _, out = _median(fn, repeat)
    return w, out


def bvp(model, problem, guess, tol, nodes):
    from scipy.integrate import solve_bvp
    f = model.numeric.raw("f")
    J = model.numeric.raw("J")
    p = problem.p.tolist()
    x_ref = guess.x0.copy()
    f_ref = model.rhs(x_ref, problem.p)
    shift = problem.shift

    def rhs(s, y, par):
        T = par[0]
        return T * np.array([f(y[:, k].tolist(), p) for k in range(y.shape[1])]).T

    def jac(s, y, par):
        T = par[0]
        dfdy = np.array([T * J(y[:, k].tolist(), p) for k in range(y.shape[1])]).transpose(1, 2, 0)
        dfdp = np.array([f(y[:, k].tolist(), p) for k in range(y.shape[1])]).T[:, None, :]
        return dfdy, dfdp

    def bc(ya, yb, par):
        return np.concatenate((yb - ya - shift, [f_ref @ (ya - x_ref)]))

    # A coarse initial mesh (``nodes`` points of the integration guess): the
    # dense guess would already be the answer to sampling accuracy.
    idx = np.unique(np.linspace(0, len(guess.times) - 1, nodes).round().astype(int))
    ts = np.append(guess.times[idx], guess.period) / guess.period
    ys = np.vstack((guess.mesh[idx], guess.x0 + shift)).T
    sol = solve_bvp(rhs, bc, ts, ys, p=[guess.period], fun_jac=jac, tol=tol, max_nodes=100000)
    return sol


def run(quick: bool) -> Section:
    """Single against multiple shooting against scipy ``solve_bvp`` (see the module docstring)."""
    repeat = 2 if quick else 7
    tol = 1e-6
    model = load_model("capsule")
    probe = CycleProblem(model, PARAMS)
    print("  periodic: guess from integration", file=sys.stderr, flush=True)
    t_guess, guess = median_time(lambda: guess_from_integration(probe, transient=1000), repeat)
    problem = CycleProblem(model, PARAMS, guess.winding)
    rows = []
    ref = None
    print("  periodic: shooting", file=sys.stderr, flush=True)
    for meth in (SingleShooting(), MultipleShooting(4), MultipleShooting(8)):
        t, orb = median_time(lambda: solve_cycle(problem, guess, meth), repeat)
        if not orb.converged:
            raise RuntimeError(f"{orb.method}: {orb.message}")
        ref = ref or orb
        rows.append((f"{orb.method} + multipliers", t, orb.residual, abs(orb.period - ref.period),
                     f"{orb.iterations} Newton its"))

    def pipeline():
        g = guess_from_integration(probe, transient=1000)
        return solve_cycle(CycleProblem(model, PARAMS, g.winding), g)
    t_all, _ = median_time(pipeline, max(1, repeat // 2))
    rough = CycleGuess([0.3, 0.0, 0.0], 12.0)  # the model's initial state and a round period
    t_r, orb_r = median_time(lambda: solve_cycle(problem, rough), repeat)
    rows.append(("single shooting from a rough guess (0.3,0,0), T=12", t_r, orb_r.residual,
                 abs(orb_r.period - ref.period), f"{orb_r.iterations} Newton its, {orb_r.status}"))
    be = problem.get_backend()
    print("  periodic: solve_bvp", file=sys.stderr, flush=True)
    for btol, nodes in ((tol, 24), (tol * 1e-3, 24), (tol * 1e-3, 200)):
        t_b, sol = median_time(lambda: bvp(model, problem, guess, btol, nodes), max(1, repeat // 2))
        T_b = float(sol.p[0])
        x0 = sol.sol(0.0)
        closing = float(np.max(np.abs(be.flow(x0, T_b, problem.p) - x0 - problem.shift)))
        rows.append((f"scipy solve_bvp tol={btol:g}, {nodes} initial nodes", t_b, closing, abs(T_b - ref.period),
                     f"{sol.x.size} nodes, status {sol.status}; no multipliers"))
    t_single = rows[0][1]
    sec = Section("Periodic orbits: single vs multiple shooting vs scipy solve_bvp", notes=[
        f"Capsule 0:1 (tank-treading) orbit at {PARAMS}: winding {ref.winding}, period {ref.period:.15g}; "
        "multipliers " + ", ".join(f"{m.real:.10f}{m.imag:+.10f}i" for m in ref.multipliers) + ". "
        f"Guess from integration (transient 1000 + return detection): {t_guess * 1e3:.2f} ms; whole pipeline "
        f"(integration + detection + single shooting + multipliers): {t_all * 1e3:.2f} ms. Closing residual "
        "of solve_bvp: its x(0) re-integrated over its T with heyoka. Target (issue 4): single shooting with "
        f"multipliers <= 20 ms: {t_single * 1e3:.2f} ms ({'met' if t_single <= 0.02 else 'NOT met'})."])
    sec.tables.append(Table(f"median of {repeat} after a warm-up; baseline: single shooting",
                            ("method", "wall [ms]", "closing residual", "abs(T - T_ref)", "vs baseline", "notes"),
                            [(n, t * 1e3, r, dT, t / t_single, note) for n, t, r, dT, note in rows]))
    sec.figures.append(WorkPrecision("wp_cycle", "capsule 0:1 cycle: time against closing residual",
                                     {n: [(t / t_single, r)] for n, t, r, dT, note in rows},
                                     xlabel="time / single shooting", ylabel="closing residual max |phi_T(x0) - x0 - shift|"))
    if not quick:
        # For scale: one continuation with its NS point (the TT/SW boundary).
        print("  periodic: continuation to NS", file=sys.stderr, flush=True)
        from bifurc.periodic import continue_cycle
        t0 = time.perf_counter()
        br = continue_cycle(problem, ref, "eta_in", lam_range=(5.5, 5.8), direction=1)
        t_cont = time.perf_counter() - t0
        ns = br.points_of("NS")
        sec.notes.append(f"Cycle continuation in eta_in 5.5 -> 5.8: {len(br)} points in {t_cont:.2f} s "
                         f"({1e3 * t_cont / max(len(br), 1):.1f} ms/point); "
                         + (f"NS at eta_in = {ns[0].lam:.10f} (paper: 5.7484)" if ns else "no NS found"))
    return sec


if __name__ == "__main__":
    sys.exit(script_main(run, SECTION_NAME, description=__doc__.splitlines()[0]))
