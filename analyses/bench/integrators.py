"""Work-precision of every integrator on the capsule at several parameter points.

bifurc's heyoka Taylor backend (tol 1e-9, 1e-12, 1e-15), its scipy backend
(DOP853), RK4 (the paper's method, fixed step) and scipy ``solve_ivp`` called
directly (RK45, DOP853, LSODA, Radau with the analytic Jacobian) on the
capsule (Noguchi, PRE 81, 061920) from (alpha, theta, phi) = (0.3, 0, 0) to
``s = T`` at (eta_in, gamma, k_e) = (5, 0.05, 1), (5, 0.01, 1) (stiff shape
relaxation) and (5, 0.05, 100) (stiff membrane). Error: max norm of the final
state against heyoka in quadruple precision (real128, tol 1e-24;
:func:`bifurc.bench.reference.quad_reference`). Speed: each time over the
baseline ``solve_ivp(DOP853, rtol=1e-10, atol=1e-12)`` at the same point, in
the same run.

Usage: ``python analyses/bench/integrators.py [--quick] [--out DIR]``.
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

import bifurc  # noqa: E402
from bifurc.bench import Section, Table, WorkPrecision, median_time, script_main  # noqa: E402
from bifurc.bench.reference import quad_reference  # noqa: E402

SECTION_NAME = "integrators"
ORDER = 10
X0 = np.array([0.3, 0.0, 0.0])
POINTS = [{"eta_in": 5.0, "gamma": 0.05, "k_e": 1.0}, {"eta_in": 5.0, "gamma": 0.01, "k_e": 1.0},
          {"eta_in": 5.0, "gamma": 0.05, "k_e": 100.0}]
BASELINE = "solve_ivp DOP853"


def _rows(model, pt, T, quick):
    """(family, tolerance label, callable returning the final state) for every method."""
    from scipy.integrate import solve_ivp
    p = model.param_vector(pt)
    f, J = model.numeric.raw("f"), model.numeric.raw("J")
    pl = p.tolist()
    fun = lambda t, y: f(y.tolist(), pl)  # noqa: E731 - what a user would write
    jac = lambda t, y: J(y.tolist(), pl)  # noqa: E731

    def direct(method, rtol, atol):
        def call():
            kw = {"jac": jac} if method in ("Radau", "LSODA") else {}
            s = solve_ivp(fun, (0.0, T), X0, method=method, rtol=rtol, atol=atol, **kw)
            if s.status != 0:
                raise RuntimeError(s.message)
            return s.y[:, -1]
        return call

    def ours(method, **kw):
        return lambda: bifurc.integrate(model, X0, T, pt, method=method, **kw).x[-1]

    out = [("bifurc taylor (heyoka)", f"tol {t:g}", ours("taylor", tol=t)) for t in (1e-9, 1e-12, 1e-15)]
    out += [("bifurc scipy backend DOP853", f"rtol {r:g}", ours("dop853", rtol=r, atol=r * 1e-2))
            for r in (1e-8, 1e-10, 1e-12)]
    out += [("bifurc rk4 (paper)", f"h {h:g}", ours("rk4", h=h)) for h in ((0.01,) if quick else (0.02, 0.01))]
    tols = {"RK45": (1e-6, 1e-8, 1e-10), "DOP853": (1e-8, 1e-10, 1e-12), "LSODA": (1e-6, 1e-9),
            "Radau": (1e-6, 1e-9)}
    for meth, rs in tols.items():
        out += [(f"solve_ivp {meth}", f"rtol {r:g}", direct(meth, r, r * 1e-2)) for r in rs]
    return out


def run(quick: bool) -> Section:
    """The integrators section (see the module docstring)."""
    T = 20.0 if quick else 200.0
    repeat = 1 if quick else 3
    model = bifurc.load_model("capsule")
    sec = Section("Integrators: work-precision on the capsule", notes=[
        f"From x0 = (0.3, 0, 0) to s = {T:g}. Error: max norm of the final state against heyoka real128 "
        "(tol 1e-24) on the same double-rounded system. Time: median wall time of "
        f"{repeat} run(s) after a warm-up, and the CPU time of this process; *vs baseline* is that time over `solve_ivp(DOP853, rtol=1e-10, "
        "atol=1e-12)` at the same point (a user calling scipy directly on bifurc's generated right-hand "
        "side); the diagrams use CPU time. atol = rtol/100 throughout; Radau and LSODA get the analytic Jacobian."])
    for pt in POINTS:
        label = ", ".join(f"{k} = {v:g}" for k, v in pt.items())
        print(f"  integrators: {label}", file=sys.stderr, flush=True)
        ref = quad_reference(model, X0, model.param_vector(pt), T)
        res = []
        for fam, tol, call in _rows(model, pt, T, quick):
            try:
                w, c, x = median_time(call, repeat, budget_s=20.0)
                err = float(np.max(np.abs(np.asarray(x) - ref)))
                res.append((fam, tol, w, c, err, ""))
            except Exception as exc:  # a failing method is a result of the benchmark
                res.append((fam, tol, float("nan"), float("nan"), float("nan"),
                            f"{type(exc).__name__}: {str(exc)[:80]}"))
        base, base_c = next((r[2], r[3]) for r in res if r[0] == BASELINE and r[1] == "rtol 1e-10")
        sec.tables.append(Table(f"capsule at {label}",
                                ("method", "tolerance", "wall [s]", "CPU [s]", "wall vs baseline", "CPU vs baseline",
                                 "error", "note"),
                                [(fam, tol, w, c, w / base, c / base_c, e, n) for fam, tol, w, c, e, n in res]))
        series = {}
        for fam, tol, w, c, e, n in res:  # CPU time: what other jobs on a shared machine disturb least
            series.setdefault(fam, []).append((c / base_c, e))
        tag = f"ke{pt['k_e']:g}_g{pt['gamma']:g}".replace(".", "p")
        sec.figures.append(WorkPrecision(f"wp_{tag}", f"capsule {label}, s = {T:g}", series,
                                         xlabel="CPU time / baseline (solve_ivp DOP853 rtol 1e-10)",
                                         ylabel="max abs error of the final state vs real128"))
    return sec


if __name__ == "__main__":
    sys.exit(script_main(run, SECTION_NAME, description=__doc__.splitlines()[0]))
