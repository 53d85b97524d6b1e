"""Benchmark of the continuation engine (``python analyses/bench/continuation.py [--quick] [--out DIR]``).

1. Lorenz (sigma = 10, beta = 8/3): the C+ branch from rho = 2 through its
   subcritical Hopf point at rho = 470/19, up to rho = 30.
2. Vesicle (k_e = 0) at gamma = 0.001: the tank-treading branch in eta_in
   through its fold, which tends to B(alpha_min, eta_c) = 1 (eta_c = 5.26957)
   as gamma -> 0.
3. The vesicle's fold and Hopf curves over gamma in [0.05, 3] (the anchor:
   AUTO-07p takes 0.33-0.41 s of its own time, 0.9 s wall with its Python
   front end, on this machine; the floor is the same two curves in no more
   wall time than 0.9 s with compiled code cached).

Each continuation is compared with a naive scan: scipy.optimize.fsolve (with
the analytic Jacobian, started from the previous solution) at the same
parameter values, locating the special point as the nearest grid value
where the eigenvalue test changes sign. Everything is timed in this one run
(best of ``REPEAT`` after a warm-up that fills the code caches); ratios are
printed against the anchor and the scan.
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np
from scipy.optimize import brentq, fsolve

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

import bifurc  # noqa: E402
from bifurc.bench import Section, Table, script_main  # noqa: E402
from bifurc.continuation import ContinuationOptions  # noqa: E402
from bifurc.continuation.codim2 import continue_codim2  # noqa: E402
from bifurc.continuation.equilibria import continue_equilibrium  # noqa: E402

SECTION_NAME = "continuation"
ORDER = 50
REPEAT = 5  # best of (quick: 1)
AUTO_WALL = 0.9
AUTO_OWN = (0.33, 0.41)


def best(fn, repeat=None):
    """Best wall time of ``repeat`` runs (default ``REPEAT``) after a warm-up, and the last result."""
    fn()  # warm-up: code generation and disk caches
    ts, out = [], None
    for _ in range(repeat or REPEAT):
        t0 = time.perf_counter()
        out = fn()
        ts.append(time.perf_counter() - t0)
    return min(ts), out


def naive_scan(model, param, params, x0, grid, test):
    """fsolve at each grid value from the previous solution; first sign change of ``test``."""
    p = model.param_vector(params)
    k = model.param_index(param)
    x = np.asarray(x0, float)
    prev, found, n_ok = None, None, 0
    for lam in grid:
        p[k] = lam
        x, info, ier, _ = fsolve(lambda z: model.numeric.f(z, p), x, fprime=lambda z: model.numeric.J(z, p),
                                 full_output=True, xtol=1e-12)
        if ier != 1:
            break
        n_ok += 1
        t = test(model.numeric.J(x, p))
        if prev is not None and found is None and prev[1] * t < 0:
            found = 0.5 * (prev[0] + lam)
        prev = (lam, t)
    return found, n_ok


def eta_c_limit():
    force = lambda a: 30 * a - 820 * a ** 5 - 1.7 / np.sqrt(0.356 - a) + 1.7 / np.sqrt(0.356)
    a = brentq(force, 0.2, 0.35)
    f0, f1 = (1 - a * a) / (1 + a * a), 2 * a / (1 - a * a)
    f2 = 0.3185 + 0.6 * a ** 2 + 14 * a ** 6 + np.exp(124 * (a - 0.39))
    return brentq(lambda e: f0 * (f1 + 1 / (f1 * (1 + f2 * (e - 1)))) - 1, 1, 20)


def hopf_test_fn(J):
    ev = np.linalg.eigvals(J)
    return float(np.prod([ev[i] + ev[j] for i in range(len(ev)) for j in range(i + 1, len(ev))]).real)


def run(quick: bool) -> Section:
    """Time per point and accuracy of located special points (see the module docstring)."""
    global REPEAT
    REPEAT = 1 if quick else 5
    notes = []
    rows = []
    # 1. Lorenz through its Hopf point
    print("  continuation: lorenz", file=sys.stderr, flush=True)
    lor = bifurc.load_model("lorenz")
    b8 = 8 / 3
    x2 = np.sqrt(b8 * (2 - 1))
    run = lambda: continue_equilibrium(lor, "rho", {"rho": 2.0}, x0=[x2, x2, 1.0], lam_range=(2, 30),
                                       direction=1, ds=0.1, ds_max=1.0)
    t, br = best(run)
    hb = br.points_of("HB")[0]
    err = abs(hb.lam - 470 / 19)
    grid = np.sort(br.lam)
    ts, (scan, n_ok) = best(lambda: naive_scan(lor, "rho", {"rho": 2.0}, [x2, x2, 1.0], grid, hopf_test_fn))
    rows.append(("lorenz C+ through HB", len(br), t, err, ts, abs(scan - 470 / 19) if scan else np.nan))

    # 2. Vesicle through its fold
    print("  continuation: vesicle fold", file=sys.stderr, flush=True)
    ves = bifurc.load_model("vesicle")
    eta_c = eta_c_limit()
    run = lambda: continue_equilibrium(ves, "eta_in", {"eta_in": 1.0, "gamma": 0.001}, x0=[0.33, 0.5],
                                       lam_range=(0.5, 12), ds_max=0.5)
    t, br = best(run)
    lp = br.points_of("LP")[0]
    err = abs(lp.lam - eta_c)
    det = abs(np.linalg.det(ves.jacobian(lp.state, lp.params)))
    # reference fold: fsolve on the standard system [f = 0, det f_x = 0] in (alpha, theta, eta_in)
    pv = ves.param_vector({"eta_in": 1.0, "gamma": 0.001})
    ke = ves.param_index("eta_in")

    def ext(z):
        q = pv.copy()
        q[ke] = z[2]
        return np.append(ves.numeric.f(z[:2], q), np.linalg.det(ves.numeric.J(z[:2], q)) * 1e-3)
    z_ref = fsolve(ext, np.append(lp.state + 1e-3, lp.lam + 1e-3), xtol=1e-13)
    err_ref = abs(lp.lam - z_ref[2])
    # the scan can only follow the stable (upper) half up to the fold: same eta values on that half
    half = np.sort(br.lam[br.state[:, 1] > lp.state[1]])
    ts, (scan, n_ok) = best(lambda: naive_scan(ves, "eta_in", {"eta_in": 1.0, "gamma": 0.001}, [0.33, 0.5],
                                               half, lambda J: np.linalg.det(J)))
    scan_err = abs(half[n_ok - 1] - eta_c) if n_ok else np.nan  # the last converged value: the scan's fold
    rows.append(("vesicle TT fold (gamma=1e-3)", len(br), t, err, ts, scan_err))

    notes.append(f"Vesicle fold: |err| above is against eta_c(gamma -> 0) = {eta_c:.10f} (the gamma = 1e-3 fold "
          f"differs from the limit by O(gamma^2)); against fsolve on [f, det f_x] = 0: {err_ref:.1e}; "
          f"det J at the located fold = {det:.1e}.")

    # 3. Fold and Hopf curves of the vesicle over gamma in [0.05, 3]
    def curves():
        b1 = continue_equilibrium(ves, "eta_in", {"eta_in": 1.0, "gamma": 0.05}, x0=[0.33, 0.5],
                                  lam_range=(0.5, 12), ds_max=0.5)
        b2 = continue_equilibrium(ves, "eta_in", {"eta_in": 1.0, "gamma": 1.0}, x0=[0.33, 0.5],
                                  lam_range=(0.5, 12), ds_max=0.5)
        opts = ContinuationOptions(direction=0, lam_min=0.05, lam_max=3.0, ds=0.01, ds_max=0.1)
        fold = continue_codim2(ves, b1.points_of("LP")[0], "eta_in", "gamma", options=opts, first_range=(0.5, 12))
        hopf = continue_codim2(ves, b2.points_of("HB")[0], "eta_in", "gamma", options=opts, first_range=(0.5, 12))
        return fold, hopf

    print("  continuation: fold and Hopf curves", file=sys.stderr, flush=True)
    t, (fold, hopf) = best(curves)
    n = len(fold) + len(hopf)
    notes.append(f"Vesicle fold + Hopf curves over gamma in [0.05, 3] (incl. the two 1-parameter runs that find "
                 f"their starts): {t:.3f} s wall, {n} points ({1e3 * t / n:.2f} ms/point); vs the AUTO-07p "
                 f"anchor (measured once, on the machine of issue 3, not in this run): {t / AUTO_WALL:.2f} x its "
                 f"0.9 s wall, {t / AUTO_OWN[0]:.2f}-{t / AUTO_OWN[1]:.2f} x its own 0.33-0.41 s.")
    for c in (fold, hopf):
        notes.append(f"{c.kind}: " + ", ".join(f"{sp.kind} at (eta_in, gamma) = ({sp.params[0]:.8f}, "
                                              f"{sp.params[1]:.8f})" for sp in c.special_points if sp.kind != "EP"))
    sec = Section("Continuation: time per point and located special points", notes=[__doc__.split("\n\n")[1]
                                                                                    .replace("\n", " ")] + notes)
    sec.tables.append(Table(f"best of {REPEAT} after a warm-up; baseline: the naive fsolve scan on the same "
                            "parameter values", ("case", "points", "wall [s]", "ms/point", "abs error of the point",
                                                  "scan wall [s]", "ours vs scan", "scan abs error"),
                            [(nm, k, t, 1e3 * t / k, e, ts, t / ts, se) for nm, k, t, e, ts, se in rows],
                            note="Errors: Lorenz Hopf against rho = 470/19; vesicle fold against the "
                                 "gamma -> 0 limit eta_c (the check against fsolve on [f, det f_x] is in the notes above)."))
    return sec


if __name__ == "__main__":
    sys.exit(script_main(run, SECTION_NAME, description=__doc__.splitlines()[0]))
