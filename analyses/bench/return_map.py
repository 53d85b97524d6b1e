"""Benchmark: section crossings per second for the capsule's Fig. 6e return map.

Capsule at (k_e, eta_in, gamma) = (1, 6, 0.95), section "theta=0,alpha>0.2"
(the paper's Fig. 6e), from (0.3, 0, 0) after a transient of 500. Each row
collects ``--n`` counted crossings (default 2e4; ``--quick``: 2e3) and
reports the wall time (median of ``--repeat`` runs after a warm-up run that
compiles or loads the integrators) and crossings per second:

- baseline: bifurc ``section_crossings`` along one trajectory at tol 1e-15
  (what the paper does: one long run);
- raw heyoka ``propagate_until`` of the same compiled scalar integrator with
  the same non-terminal event, no filtering, over the same time span (for
  reference: what one trajectory costs without bifurc's chunking);
- bifurc: one trajectory at tol 1e-12; ensembles of 4 and 8 trajectories
  (heyoka SIMD batch) at tol 1e-15 and 1e-12; 16 trajectories over 2
  processes (``workers=2``, process start-up included);
- bifurc with scipy DOP853 (rtol 1e-12), on n/50 crossings (quick: n/200).

Ratios are speeds (crossings per second) over the baseline's, measured in the
same run.
Usage: ``python analyses/bench/return_map.py [--quick] [--n N] [--repeat R] [--out DIR]``
(quick: n = 2000, one run, no multi-process rows).
Target (issue 5): >= 1e5 crossings in a few seconds.
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", ".."))

from bifurc import get_backend, load_model  # noqa: E402
from bifurc.bench import BenchScript, Section, Table, run_sections, write_report  # noqa: E402
from bifurc.maps import IntegratorOptions, ReturnMapOptions, parse_section, section_crossings  # noqa: E402

SECTION_NAME = "return_map"
ORDER = 45
PARAMS = {"k_e": 1.0, "eta_in": 6.0, "gamma": 0.95}
SECTION = "theta=0,alpha>0.2"
X0 = [0.3, 0.0, 0.0]
TRANSIENT = 500.0


def timed(fn, repeat, warm=None):
    (warm or fn)()  # warm-up: compile or load from the cache
    ts, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        ts.append(time.perf_counter() - t0)
    return float(np.median(ts)), float(min(ts)), float(max(ts)), out


def raw_heyoka(model, span, x_start):
    be = get_backend(model, "heyoka")
    sec = parse_section(SECTION, model)
    ta = be._integrator(1e-15, (sec.event(),))
    p = model.param_vector(PARAMS)

    def run():
        be._reset(ta, x_start, 0.0, p)
        ta.propagate_until(span)
        return len(ta.nt_events[0].callback.t)
    return run


def run(quick: bool, n: int | None = None, repeat: int | None = None) -> Section:
    """Crossings per second against the one-trajectory baseline (see the module docstring)."""
    n = n or (2000 if quick else 20000)
    repeat = repeat or (1 if quick else 3)
    model = load_model("capsule")
    rows = []

    def bifurc_run(B, tol=None, method="taylor", nn=n, rtol=None, workers=1):
        integ = IntegratorOptions(method=method, tol=tol, rtol=rtol, atol=None if rtol is None else rtol * 1e-2)
        opts = ReturnMapOptions(n=nn, transient=TRANSIENT, trajectories=B, integrator=integ, workers=workers)
        return lambda: section_crossings(model, SECTION, X0, PARAMS, opts)

    print("  return_map: baseline", file=sys.stderr, flush=True)
    med, lo, hi, cr = timed(bifurc_run(1, 1e-15), repeat, bifurc_run(1, 1e-15, nn=200))
    span = cr.t_end - TRANSIENT
    x_start = get_backend(model, "heyoka").flow(np.array(X0), TRANSIENT, model.param_vector(PARAMS))
    bmed, blo, bhi, nraw = timed(raw_heyoka(model, span, x_start), repeat)
    rows.append(("bifurc, 1 trajectory, tol 1e-15 (baseline)", len(cr.t), med, lo, hi))
    rows.append(("raw heyoka propagate_until, 1 trajectory, same span", n, bmed, blo, bhi))
    variants = ((1, 1e-12, 1), (4, 1e-15, 1), (8, 1e-15, 1), (4, 1e-12, 1), (8, 1e-12, 1))
    if not quick:  # process start-up would dominate a short run
        variants += ((16, 1e-15, 2), (16, 1e-12, 2))
    for B, tol, w in variants:
        print(f"  return_map: {B} trajectories, tol {tol:g}, {w} process(es)", file=sys.stderr, flush=True)
        med, lo, hi, c = timed(bifurc_run(B, tol, workers=w), repeat, bifurc_run(B, tol, nn=200, workers=w))
        if not c.ok:
            raise RuntimeError(c.message)
        name = (f"bifurc, {B} trajectories (SIMD batch), tol {tol:g}" if B > 1 else
                f"bifurc, 1 trajectory, tol {tol:g}")
        rows.append((name + (f", {w} processes" if w > 1 else ""), len(c.t), med, lo, hi))
    med, lo, hi, c = timed(bifurc_run(1, method="dop853", nn=max(10, n // (200 if quick else 50)), rtol=1e-12), 1)
    rows.append(("bifurc, 1 trajectory, scipy dop853 rtol 1e-12", len(c.t), med, lo, hi))
    base_rate = rows[0][1] / rows[0][2]
    sec = Section("Return map: section crossings per second", notes=[
        f"Capsule {PARAMS}, section {SECTION!r} (Fig. 6e), transient {TRANSIENT:g}, n = {n} crossings, median of "
        f"{repeat} after a warm-up; the baseline spans t = {span:.0f} ({nraw} raw zeros). Target (issue 5): "
        ">= 1e5 crossings in a few seconds."])
    sec.tables.append(Table("crossings per second; baseline: bifurc, one trajectory, tol 1e-15",
                            ("variant", "crossings", "wall [s]", "min [s]", "max [s]", "crossings/s",
                             "time per 1e5 crossings [s]", "speed vs baseline"),
                            [(nm, k, md, a, b, k / md, 1e5 * md / k, (k / md) / base_rate)
                             for nm, k, md, a, b in rows]))
    return sec


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--n", type=int, default=None)
    ap.add_argument("--repeat", type=int, default=None)
    ap.add_argument("--out", default=str(Path(__file__).resolve().parent / "out" / SECTION_NAME))
    a = ap.parse_args(argv)
    secs = run_sections([BenchScript(SECTION_NAME, Path(__file__), True, ORDER, type("M", (), {
        "run": staticmethod(lambda quick: run(quick, a.n, a.repeat))}))], a.quick, log=sys.stdout)
    path = write_report(secs, a.out, quick=a.quick)
    print(path.read_text())
    return 0 if secs[0].status == "ok" else 1


if __name__ == "__main__":
    sys.exit(main())
