"""Benchmark: adaptive multiple shooting vs orthogonal collocation on hard periodic orbits (issue 11).

Cases, each continued once by each method from the same starting orbit, with the same
continuation options (PALC, ``ds = 0.01``, ``ds_max = 0.5``):

- van der Pol, ``mu`` from 1 to 10 (relaxation sets in);
- van der Pol, ``mu`` from 10 to 100 (strong relaxation: jumps over ~1/mu^2 of the period);
- FitzHugh-Nagumo ``v' = v - v^3/3 - w + I``, ``w' = 0.08 (v + 0.7 - 0.8 w)`` from its Hopf point
  through the canard explosion (an exponentially thin interval of I near 0.3241785) to the
  relaxation cycles and the range's end ``I = 0.34``.

Methods: :func:`bifurc.periodic.segments.continue_cycle_adaptive` (shooting, segments adapted to
the growth of the segment matrices; heyoka Taylor, tol 1e-15) and
:func:`bifurc.periodic.collocation.continue_cycle_collocation` (Gauss collocation, ``m = 4``,
``N = 40`` intervals (80 at mu = 100), mesh re-equidistributed along the branch).

Reported per case and method: points, wall and CPU time, points per CPU second, the smallest step
in the parameter between rows, whether the family was traversed (reached the range's end; the
canard: also its fold of cycles located), the LPC value, the last period; and the accuracy of the
last period (collocation at its N against the shooting orbit, whose Taylor integration is accurate
to ~1e-13). BLAS runs on one thread (``OPENBLAS_NUM_THREADS=1`` set here): collocation solves
dense systems of ~N m n unknowns, which oversubscribed threads on a shared machine slow ~10x.

Usage: ``python analyses/bench/hard_orbits.py [--quick] [--out DIR]`` (quick: the mu 1 -> 10 case
and the canard only).
"""
from __future__ import annotations

import os
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", ".."))

from bifurc import load_model  # noqa: E402
from bifurc.bench import Section, Table, script_main  # noqa: E402
from bifurc.continuation import ContinuationOptions  # noqa: E402

SECTION_NAME = "hard_orbits"
ORDER = 45




def log(*a):
    print(*a, flush=True)


def _vdp(mu0):
    from bifurc.periodic import CycleProblem, cycle_from_integration
    m = load_model("vanderpol")
    pr = CycleProblem(m, {"mu": mu0})
    orb, _ = cycle_from_integration(pr, np.array([2.0, 0.0]), 50.0 + 20 * mu0)
    return pr, orb, None, 1


def _fhn():
    from bifurc.periodic.continuation import start_at_hopf
    m = load_model("fitzhugh_nagumo")
    v = -np.sqrt(1 - 0.064)  # Hopf: trace 1 - v^2 - 0.064 = 0
    w = (v + 0.7) / 0.8
    pr, orb, ph, d = start_at_hopf(m, {"I": w - v + v ** 3 / 3}, "I", np.array([v, w]))
    return pr, orb, ph, d


CASES = {  # name: (start, parameter, range, collocation N, max points)
    "vdP mu 1 -> 10": (lambda: _vdp(1.0), "mu", (0.5, 10.0), 40, 400),
    "vdP mu 10 -> 100": (lambda: _vdp(10.0), "mu", (5.0, 100.0), 80, 400),
    "FHN canard": (_fhn, "I", (0.2, 0.34), 40, 400),
}


def _shooting(pr, orb, ph, d, param, rng, npts):
    from bifurc.periodic.continuation import CycleContinuationProblem
    from bifurc.periodic.segments import continue_cycle_adaptive
    prob = CycleContinuationProblem(pr, param, orb, ph)
    opts = ContinuationOptions(direction=d, lam_min=rng[0], lam_max=rng[1], ds=0.01, ds_max=0.5, max_points=npts)
    br, _ = continue_cycle_adaptive(prob, options=opts)
    return br, f"segments {min(br.meta['segments'])}-{max(br.meta['segments'])}"


def _collocation(pr, orb, ph, d, param, rng, npts, N):
    from bifurc.periodic.collocation import collocation_from_orbit, continue_cycle_collocation, solve_collocation
    cp = collocation_from_orbit(pr, param, orb.x0, orb.period, N=N)
    cp, _ = solve_collocation(cp, adapt=2)
    opts = ContinuationOptions(direction=d, lam_min=rng[0], lam_max=rng[1], ds=0.01, ds_max=0.5, max_points=npts)
    br = continue_cycle_collocation(cp, options=opts)
    return br, f"N = {N}, {len(br.meta['meshes'])} meshes"


def _row(case, method, br, wall, cpu, note, rng, canard):
    lam = np.asarray(br.lam)
    reached = bool(np.isclose(lam.max(), rng[1]) or np.isclose(lam.min(), rng[0]))
    lpc = [sp.lam for sp in br.special_points if sp.kind == "LPC"]
    traversed = reached and (len(lpc) >= 1 if canard else True)
    T_end = float(br.u[int(np.argmax(lam)), -1])
    step = float(np.min(np.abs(np.diff(lam)))) if len(lam) > 1 else float("nan")
    return (case, method, len(br), round(wall, 2), round(cpu, 2), round(len(br) / max(cpu, 1e-9), 1), step,
            "yes" if traversed else f"no ({br.status.name})", ", ".join(f"{v:.10f}" for v in lpc) or "-",
            T_end, note)


def run(quick: bool) -> Section:
    rows = []
    names = ["vdP mu 1 -> 10", "FHN canard"] if quick else list(CASES)
    for name in names:
        start, param, rng, N, npts = CASES[name]
        pr, orb, ph, d = start()
        for method in ("shooting", "collocation"):
            t0, c0 = time.perf_counter(), time.process_time()
            if method == "shooting":
                br, note = _shooting(pr, orb, ph, d, param, rng, npts)
            else:
                br, note = _collocation(pr, orb, ph, d, param, rng, npts, N)
            wall, cpu = time.perf_counter() - t0, time.process_time() - c0
            rows.append(_row(name, method, br, wall, cpu, note, rng, name.startswith("FHN")))
            log(rows[-1])
    cols = ("case", "method", "points", "wall s", "CPU s", "points / CPU s", "smallest step", "traversed",
            "LPC", "T at the end", "discretisation")
    by = {(r[0], r[1]): r for r in rows}
    verdict = []
    for name in names:
        s, c = by[(name, "shooting")], by[(name, "collocation")]
        verdict.append(f"{name}: collocation {c[5] / s[5]:.2f}x the points per CPU second of shooting; "
                       f"traversed: shooting {s[7]}, collocation {c[7]}")
    return Section("Hard periodic orbits: adaptive shooting vs collocation (issue 11)",
                   tables=[Table("Continuation of hard families", cols, rows,
                                 note="smallest step: min |delta lambda| between rows")],
                   notes=["; ".join(verdict) + "."])


if __name__ == "__main__":
    raise SystemExit(script_main(run, SECTION_NAME, description=__doc__.split("\n")[0]))
