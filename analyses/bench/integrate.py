"""Integration benchmark of issue 2, section 6 (a script, not a timed test).

The capsule model (Noguchi, PRE 81, 061920) at ``(eta_in, gamma, k_e) =
(5, 0.05, 1)`` (the 1:2 locked tumbling of Fig. 5) from ``(alpha, theta, phi)
= (0.3, 0, 0)`` to ``s = 4000``, run by every integrator bifurc offers and by
the libraries underneath called directly:

- bifurc ``method="taylor"`` (heyoka) at ``tol`` 1e-15, 1e-12, 1e-9, and the
  backend's ``flow`` fast path at 1e-15;
- raw heyoka ``propagate_until`` on the very integrator object the backend
  compiled (``HeyokaBackend._integrator``), with and without continuous output;
- bifurc ``method="dop853"`` (scipy backend) at three tolerance pairs;
- :func:`scipy.integrate.solve_ivp` called directly with DOP853 at the same
  tolerances, on the generated right-hand side ``model.numeric.raw("f")`` and
  (at the tightest pair) on a plain :func:`sympy.lambdify` right-hand side;
- LSODA at ``rtol = 1e-3``, directly and through bifurc (which must refuse
  the NaN state that scipy reports as a success);
- bifurc ``method="rk4"`` at h = 0.01 and 0.005 (the paper's method).

Error: max norm of the final state against a reference computed by heyoka in
quadruple precision (``real128``, tol 1e-24; cross-checked against real128
at tol 1e-30 (full runs) and against 80-bit extended precision). The
reference integrates the same system as the double-precision runs: model
constants (0.9, 0.356, pi, 637/2000, ...) are rounded to double, so the
error measures the integrator alone, not the rounding of the model.

Time: median of ``--repeats`` runs (default 5) after a warm-up run over
``T/20`` that loads or compiles everything; rows whose single run exceeds
10 s and that no floor depends on are timed 3 times, and rows whose runs
take less than 6 s all told are repeated until they do (at most 51 runs):
the table says ``n``.
Pairs that a floor compares are timed interleaved, in alternating order
(A, B, B, A, ...), so that machine drift and order effects hit both alike. First-compile and cached-load times come from
fresh subprocesses on new, empty cache directories (bifurc's ``BIFURC_CACHE``
and heyoka's own on-disk cache of compiled code).

Floors (issue 2): the default backend at tol 1e-15 is at least 100x faster
than ``solve_ivp(method="DOP853", rtol=1e-12, atol=1e-14)`` and more accurate;
bifurc's wrapper adds at most 20 % to raw heyoka ``propagate_until``; the
scipy backend is no slower than ``solve_ivp`` called directly.

Usage::

    python analyses/bench/integrate.py [--quick] [--out DIR] [--repeats N] [--profile]

writes ``integrate.md`` (the tables), ``integrate.json`` (raw numbers) and
``integrate.png`` (run time against error, log-log) to ``analyses/bench/out/``.
``--quick`` (T = 400, 2 repeats, no lambdify row, no rk4 at h = 0.005) finishes in
under a minute on an idle 2-core machine; it is a smoke test, its ratios are noisy.
"""
from __future__ import annotations

import argparse
import cProfile
import io
import json
import os
import platform
import pstats
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
if str(ROOT) not in sys.path:  # run from a checkout without installing
    sys.path.insert(0, str(ROOT))

import bifurc  # noqa: E402
from bifurc.backends import get_backend  # noqa: E402
from bifurc.bench import Section, WorkPrecision  # noqa: E402
from bifurc.errors import IntegrationError  # noqa: E402

SECTION_NAME = "integrate"
ORDER = 15
IN_DEFAULT = False  # 12 minutes in full: run it with --only integrate
PARAMS = {"eta_in": 5.0, "gamma": 0.05, "k_e": 1.0}
X0 = np.array([0.3, 0.0, 0.0])
SLOW_S = 10.0  # a run longer than this (and in no floor) is timed 3 times only
FAST_BUDGET_S = 6.0  # rows faster than this over all repeats get more repeats ...
MAX_REPEATS = 51  # ... up to this many


# --------------------------------------------------------------------------- timing
def _timed(fn):
    """(wall s, CPU s of this process, fn()). CPU time is what other jobs on a shared
    machine disturb least; wall time is what a user waits."""
    t0, c0 = time.perf_counter(), time.process_time()
    out = fn()
    return time.perf_counter() - t0, time.process_time() - c0, out


def _more_if_fast(probe_s, repeats):
    """More rounds for runs much shorter than FAST_BUDGET_S: a shared machine's noise
    is larger than a 10 ms run; a median of many is the honest number."""
    if probe_s * repeats >= FAST_BUDGET_S or probe_s <= 0:
        return repeats
    return int(max(repeats, min(MAX_REPEATS, FAST_BUDGET_S / probe_s)))


def time_group(calls, repeats, warmups=()):
    """Time several callables interleaved: warm-ups, then ``repeats`` rounds of each.

    Parameters
    ----------
    calls : dict of str to callable
        Each returns ``(x_final (n,), nfev, nsteps, note)``.
    repeats : int
    warmups : sequence of callable
        Run once each, untimed, first.

    Returns
    -------
    dict of str to dict
        ``times`` (list of s), ``x`` (last final state), ``nfev``, ``nsteps``, ``note``.
    """
    for w in warmups:
        w()
    res = {k: {"times": [], "cpu_times": []} for k in calls}
    repeats = _more_if_fast(sum(_timed(fn)[0] for fn in calls.values()), repeats)
    for i in range(repeats):
        # A B ... then ... B A: whoever runs first in a round (warmer caches, or a neighbour's
        # burst) is not always the same one.
        for k, fn in (list(calls.items()) if i % 2 == 0 else list(calls.items())[::-1]):
            dt, ct, (x, nfev, nsteps, note) = _timed(fn)
            r = res[k]
            r["times"].append(dt)
            r["cpu_times"].append(ct)
            r.update(x=np.asarray(x, float), nfev=int(nfev), nsteps=int(nsteps), note=note)
    return res


def time_one(fn, repeats, warmup=None, in_floor=False):
    """Like :func:`time_group` for one callable; slow rows outside floors get 3 runs."""
    if warmup is not None:
        warmup()
    times, cpu, out = [], [], None
    repeats = _more_if_fast(_timed(fn)[0], repeats)
    for i in range(repeats):
        dt, ct, out = _timed(fn)
        times.append(dt)
        cpu.append(ct)
        if i == 0 and dt > SLOW_S and not in_floor:
            repeats = min(repeats, 3)
        if i + 1 >= repeats:
            break
    x, nfev, nsteps, note = out
    return {"times": times, "cpu_times": cpu, "x": np.asarray(x, float), "nfev": int(nfev), "nsteps": int(nsteps),
            "note": note}


# --------------------------------------------------------------------------- reference
def reference(model, p, T, full):
    """Final state in quadruple precision, with a cross-check; returns (x (n,) str, info)."""
    import heyoka as hy
    be = get_backend(model, "heyoka")
    sys_, _ = be._system()  # the backend's own translation: the identical system

    def run(fp, tol):
        t0 = time.perf_counter()
        ta = hy.taylor_adaptive(sys_, [fp(float(v)) for v in X0], pars=[fp(float(v)) for v in p],
                                tol=fp(tol), fp_type=fp, compact_mode=True)
        t1 = time.perf_counter()
        res = ta.propagate_until(fp(T))
        if res[0] != hy.taylor_outcome.time_limit:
            raise RuntimeError(f"reference run stopped with {res[0]}")
        return [str(v) for v in ta.state], {"compile_s": t1 - t0, "run_s": time.perf_counter() - t1,
                                            "steps": int(res[3]), "order": int(ta.order)}

    have_q = hasattr(hy, "real128") and hy._with_real128()
    checks = {}
    if have_q:
        fp_ref, tol_ref, prec = hy.real128, "1e-24", "real128 (quadruple, 113-bit mantissa)"
    else:  # pragma: no cover - heyoka built without quadmath
        fp_ref, tol_ref, prec = np.longdouble, "1e-19", "long double (x87 extended, 64-bit mantissa)"
    x_ref, info = run(fp_ref, tol_ref)
    conv = hy.real128 if have_q else np.longdouble
    ref_q = [conv(v) for v in x_ref]

    def diff(xs):
        return float(max(abs(conv(a) - b) for a, b in zip(xs, ref_q)))

    if have_q:
        x_ld, i_ld = run(np.longdouble, "1e-19")
        checks["long double, tol 1e-19"] = {"max_abs_diff": diff(x_ld), **i_ld}
        if full:
            x_q2, i_q2 = run(hy.real128, "1e-30")
            checks["real128, tol 1e-30"] = {"max_abs_diff": diff(x_q2), **i_q2}
    return x_ref, {"precision": prec, "tol": tol_ref, **info, "checks": checks}, ref_q, conv


# --------------------------------------------------------------------------- cold start
_COLD = r"""
import json, sys, time
t0 = time.perf_counter()
sys.path.insert(0, {root!r})
import bifurc
t1 = time.perf_counter()
import heyoka
if {hy_cache!r}:  # heyoka >= 7 keeps its own on-disk cache of compiled code
    heyoka.llvm_state.set_diskcache_path({hy_cache!r})
m = bifurc.load_model("capsule")
t2 = time.perf_counter()
tr = bifurc.integrate(m, [0.3, 0.0, 0.0], {T!r}, {params!r}, method="taylor", tol=1e-15)
t3 = time.perf_counter()
from bifurc.backends import get_backend
be = get_backend(m, "heyoka")
print(json.dumps({{"import_s": t1 - t0, "load_model_s": t2 - t1, "first_integrate_s": t3 - t2,
                  "heyoka": be.timings, "codegen": m.numeric.timings}}))
"""


def cold_start(T):
    """First-compile and cached-load timings from fresh subprocesses.

    Two caches matter: bifurc's (``BIFURC_CACHE``: generated Python code and
    pickled heyoka integrators) and, since heyoka 7, heyoka's own on-disk
    cache of compiled LLVM code. Runs, in order: both caches empty (a true
    first compile); bifurc's cache warm (the everyday case); bifurc's cache
    empty but heyoka's warm (what a user sees after deleting only bifurc's).
    """
    out = {}
    with tempfile.TemporaryDirectory(prefix="bifurc_bench_cache_") as tmp:
        caches = [Path(tmp) / "bifurc_a", Path(tmp) / "bifurc_b", Path(tmp) / "heyoka"]
        runs = [("first (both caches empty)", caches[0]), ("second (bifurc cache warm)", caches[0]),
                ("bifurc cache empty, heyoka disk cache warm", caches[1])]
        for label, bcache in runs:
            env = dict(os.environ, BIFURC_CACHE=str(bcache))
            code = _COLD.format(root=str(ROOT), T=float(T), params=PARAMS, hy_cache=str(caches[2]))
            t0 = time.perf_counter()
            cp = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                                text=True, cwd=str(ROOT), timeout=600)
            wall = time.perf_counter() - t0
            if cp.returncode != 0:
                out[label] = {"error": cp.stderr[-2000:]}
                continue
            d = json.loads(cp.stdout.strip().splitlines()[-1])
            d["process_wall_s"] = wall
            out[label] = d
    return out


# --------------------------------------------------------------------------- the rows
def build(model, p, T, full):
    """Run every row; returns a list of row dicts (label, backend, tolerance, result...)."""
    from scipy.integrate import solve_ivp
    import heyoka as hy
    pd = {**PARAMS}
    f = model.numeric.raw("f")
    pl = p.tolist()
    Tw = T / 20
    rows = []

    def add(label, backend, method, tol, res, key=None):
        rows.append({"key": key or label, "label": label, "backend": backend, "method": method,
                     "tolerance": tol, **res})
        print(f"  {label}, {tol}: median {np.median(res['times']):.4g} s over {len(res['times'])} runs",
              file=sys.stderr, flush=True)
    add.rows = rows

    def b_int(method, Tend=T, **kw):
        def call():
            tr = bifurc.integrate(model, X0, Tend, pd, method=method, **kw)
            return tr.x[-1], tr.nfev, tr.nsteps, tr.status
        return call

    # -- heyoka: wrapper, flow, raw -------------------------------------------------
    be = get_backend(model, "heyoka")
    ta = be._integrator(1e-15)  # the same compiled object integrate() uses

    def raw(c_output):
        def call():
            ta.time = 0.0
            ta.state[:] = X0
            ta.pars[:] = p
            ta.reset_cooldowns()
            r = ta.propagate_until(float(T), c_output=c_output)
            if r[0] != hy.taylor_outcome.time_limit:
                raise RuntimeError(f"raw heyoka stopped with {r[0]}")
            return ta.state.copy(), r[3], r[3], "time_limit"
        return call

    def flow():
        return be.flow(X0, T, p, tol=1e-15), 0, 0, "flow fast path"

    g = time_group({"taylor 1e-15": b_int("taylor", tol=1e-15), "raw": raw(False),
                    "flow": flow, "raw c_output": raw(True)}, REPEATS,
                   warmups=[b_int("taylor", Tw, tol=1e-15), raw(False), flow])
    add("bifurc integrate, taylor", "heyoka", "taylor", "tol 1e-15", g["taylor 1e-15"], key="taylor_1e-15")
    add("bifurc backend.flow, taylor", "heyoka", "taylor", "tol 1e-15", g["flow"], key="flow_1e-15")
    add("raw heyoka propagate_until", "heyoka", "taylor", "tol 1e-15", g["raw"], key="raw_1e-15")
    add("raw heyoka propagate_until(c_output=True)", "heyoka", "taylor", "tol 1e-15",
        g["raw c_output"], key="raw_cout_1e-15")
    for tol in (1e-12, 1e-9):
        add("bifurc integrate, taylor", "heyoka", "taylor", f"tol {tol:g}",
            time_one(b_int("taylor", tol=tol), REPEATS, warmup=b_int("taylor", Tw, tol=tol)),
            key=f"taylor_{tol:g}")

    # -- scipy DOP853: backend against solve_ivp --------------------------------------
    fun = lambda t, y: f(y.tolist(), pl)  # noqa: E731 - what a user would write

    def direct(rtol, atol, method="DOP853", rhs=fun, Tend=T):
        def call():
            s = solve_ivp(rhs, (0.0, Tend), X0, method=method, rtol=rtol, atol=atol)
            return s.y[:, -1], s.nfev, len(s.t) - 1, f"status {s.status}: {s.message}"
        return call

    tols = [(1e-12, 1e-14), (1e-10, 1e-12), (1e-8, 1e-10)]
    for i, (rt, at) in enumerate(tols):
        pair = {"backend": b_int("dop853", rtol=rt, atol=at), "direct": direct(rt, at)}
        warm = [b_int("dop853", Tw, rtol=rt, atol=at), direct(rt, at, Tend=Tw)]
        g = time_group(pair, REPEATS, warmups=warm)
        tol = f"rtol {rt:g}, atol {at:g}"
        add("bifurc integrate, dop853", "scipy", "DOP853", tol, g["backend"], key=f"dop853_{rt:g}")
        add("scipy solve_ivp, generated rhs", "scipy (direct)", "DOP853", tol, g["direct"],
            key=f"solve_ivp_{rt:g}")

    # A user's first try: sympy.lambdify on numpy (constants substituted); slow, so full runs only.
    if full:
        import sympy as sp
        eqs = [e.xreplace({s: model.constants[s.name] for s in model.constant_symbols})
               for e in model.equations]
        lam = sp.lambdify(list(model.state_symbols) + list(model.param_symbols), eqs, modules="numpy")
        fun_l = lambda t, y: np.array(lam(*y, *pl), dtype=float)  # noqa: E731
        add("scipy solve_ivp, sympy.lambdify rhs", "scipy (direct)", "DOP853", "rtol 1e-12, atol 1e-14",
            time_one(direct(1e-12, 1e-14, rhs=fun_l), REPEATS, warmup=direct(1e-12, 1e-14, rhs=fun_l, Tend=Tw)),
            key="solve_ivp_lambdify_1e-12")

    # -- LSODA at rtol 1e-3: scipy says success; bifurc must refuse -----------------
    add("scipy solve_ivp LSODA", "scipy (direct)", "LSODA", "rtol 1e-3, atol 1e-6",
        time_one(direct(1e-3, 1e-6, method="LSODA"), REPEATS), key="lsoda_direct")

    def b_lsoda():
        try:
            tr = bifurc.integrate(model, X0, T, pd, method="lsoda", rtol=1e-3, atol=1e-6)
            return tr.x[-1], tr.nfev, tr.nsteps, "returned (not refused)"
        except IntegrationError as e:
            return np.full(model.n_states, np.nan), 0, 0, f"IntegrationError: {e}"
    add("bifurc integrate, lsoda", "scipy", "LSODA", "rtol 1e-3, atol 1e-6",
        time_one(b_lsoda, REPEATS), key="lsoda_backend")

    return _rk4_rows(add, b_int, Tw, full)


def _rk4_rows(add, b_int, Tw, full):
    """Fixed-step RK4 (the paper's method); returns the finished row list."""
    for h in ((0.01, 0.005) if full else (0.01,)):
        add("bifurc integrate, rk4", "rk4", "RK4", f"h {h:g}",
            time_one(b_int("rk4", h=h), REPEATS, warmup=b_int("rk4", Tw, h=h)), key=f"rk4_{h:g}")
    return add.rows


# --------------------------------------------------------------------------- overheads
def _per_call(fn, n):
    """Median seconds per call of ``fn`` over 7 batches of ``n`` calls."""
    fn()
    out = []
    for _ in range(7):
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        out.append((time.perf_counter() - t0) / n)
    return float(np.median(out))


def overheads(model, p):
    """Costs that end-to-end medians on a busy machine blur, measured one by one.

    Returns a dict: heyoka fixed cost per call (a run to s = 1, a few steps)
    of raw ``propagate_until`` with and without ``c_output``, ``backend.flow``
    and ``integrate``; and the per-step checks the scipy backend adds to a
    solver step (seconds each).
    """
    import heyoka as hy
    be = get_backend(model, "heyoka")
    ta = be._integrator(1e-15)

    def raw(c):
        ta.time = 0.0
        ta.state[:] = X0
        ta.pars[:] = p
        ta.propagate_until(1.0, c_output=c)
    fixed = {"raw propagate_until": _per_call(lambda: raw(False), 200),
             "raw propagate_until(c_output=True)": _per_call(lambda: raw(True), 100),
             "backend.flow": _per_call(lambda: be.flow(X0, 1.0, p), 200),
             "integrate(taylor)": _per_call(lambda: bifurc.integrate(model, X0, 1.0, PARAMS), 100)}
    y = X0 + 0.01
    dom = model.numeric.raw("domain")
    pl = p.tolist()
    import math

    def old_check():  # scipy_backend._solve before commit 66f086f
        return bool(np.all(np.isfinite(y))) and model.domain_violation(y, p) is None

    def list_check():  # scipy_backend._solve since 66f086f: one list serves both checks
        yl = y.tolist()
        return all(map(math.isfinite, yl)) and all(g > 0 for g in dom(yl, pl))

    def min_check():  # the same without the generator
        yl = y.tolist()
        return all(map(math.isfinite, yl)) and dom(yl, pl).min() > 0
    step = {"np.isfinite + model.domain_violation (before 66f086f)": _per_call(old_check, 20000),
            "tolist + math.isfinite + generator over domain() (66f086f)": _per_call(list_check, 20000),
            "same with domain().min()": _per_call(min_check, 20000),
            "y.copy() (recording the step)": _per_call(lambda: y.copy(), 20000)}
    del hy
    return {"heyoka_fixed_per_call_s": fixed, "scipy_per_step_s": step}


# --------------------------------------------------------------------------- profile
def profile(model, p, T):
    """cProfile of the wrapped Taylor run and of the scipy backend (top entries)."""
    be = get_backend(model, "heyoka")
    out = {}
    for name, call in [("integrate taylor 1e-15", lambda: bifurc.integrate(model, X0, T, PARAMS, tol=1e-15)),
                       ("integrate dop853 1e-10", lambda: bifurc.integrate(
                           model, X0, T / 10, PARAMS, method="dop853", rtol=1e-10, atol=1e-12))]:
        call()
        pr = cProfile.Profile()
        pr.enable()
        call()
        pr.disable()
        s = io.StringIO()
        pstats.Stats(pr, stream=s).sort_stats("tottime").print_stats(15)
        out[name] = s.getvalue()
    del be
    return out


# --------------------------------------------------------------------------- report
def _fmt(v, spec=".3g"):
    return "-" if v is None or (isinstance(v, float) and not np.isfinite(v)) else format(v, spec)


def analyse(rows, ref_q, conv):
    for r in rows:
        x = r.pop("x")
        r["x_final"] = [float(v) for v in x]
        r["median_s"] = float(np.median(r["times"]))
        r["median_cpu_s"] = float(np.median(r["cpu_times"]))
        if np.all(np.isfinite(x)):
            r["error"] = float(max(abs(conv(float(a)) - b) for a, b in zip(x, ref_q)))
        else:
            r["error"] = None
    by = {r["key"]: r for r in rows}
    fl = {}
    tay, dop = by["taylor_1e-15"], by["solve_ivp_1e-12"]
    sp_ratio = dop["median_s"] / tay["median_s"]
    more_accurate = bool(tay["error"] is not None and dop["error"] is not None and tay["error"] < dop["error"])
    fl["speed"] = {"what": "solve_ivp DOP853 (1e-12/1e-14) time / bifurc taylor (1e-15) time",
                   "ratio": sp_ratio, "needed": ">= 100 and smaller error",
                   "error_taylor": tay["error"], "error_dop853": dop["error"],
                   "holds": bool(sp_ratio >= 100 and more_accurate)}
    fl["speed"]["ratio_cpu"] = dop["median_cpu_s"] / tay["median_cpu_s"]
    fl["speed"]["holds_cpu"] = bool(fl["speed"]["ratio_cpu"] >= 100 and more_accurate)
    raw = by["raw_1e-15"]["median_s"]
    ov = tay["median_s"] / raw - 1
    fl["wrapper"] = {"what": "bifurc integrate(taylor, 1e-15) time / raw propagate_until time - 1",
                     "overhead": ov, "needed": "<= 20 %", "holds": bool(ov <= 0.20),
                     "flow_overhead": by["flow_1e-15"]["median_s"] / raw - 1,
                     "vs_c_output_overhead": tay["median_s"] / by["raw_cout_1e-15"]["median_s"] - 1,
                     "c_output_overhead": by["raw_cout_1e-15"]["median_s"] / raw - 1,
                     "overhead_cpu": tay["median_cpu_s"] / by["raw_1e-15"]["median_cpu_s"] - 1,
                     "flow_overhead_cpu": by["flow_1e-15"]["median_cpu_s"] / by["raw_1e-15"]["median_cpu_s"] - 1}
    fl["wrapper"]["holds_cpu"] = bool(fl["wrapper"]["overhead_cpu"] <= 0.20)
    ratios = {rt: by[f"dop853_{rt}"]["median_s"] / by[f"solve_ivp_{rt}"]["median_s"]
              for rt in ("1e-12", "1e-10", "1e-08")}
    fl["scipy"] = {"what": "bifurc dop853 time / solve_ivp DOP853 time (same tolerances)",
                   "ratio": ratios["1e-12"], "ratios_by_rtol": ratios, "needed": "<= 1",
                   "holds": bool(ratios["1e-12"] <= 1.0),
                   "ratio_cpu": by["dop853_1e-12"]["median_cpu_s"] / by["solve_ivp_1e-12"]["median_cpu_s"]}
    fl["scipy"]["holds_cpu"] = bool(fl["scipy"]["ratio_cpu"] <= 1.0)
    lso = by["lsoda_direct"]
    fl["lsoda"] = {"direct_final_state": lso["x_final"], "direct_note": lso["note"],
                   "bifurc": by["lsoda_backend"]["note"],
                   "refused": by["lsoda_backend"]["note"].startswith("IntegrationError")}
    return fl


def markdown(meta, rows, fl, cold, ref_info, ov=None):
    L = [f"# Integration benchmark: capsule at (eta_in, gamma, k_e) = (5, 0.05, 1), x0 = (0.3, 0, 0), "
         f"s = 0..{meta['T']:g}", "",
         f"{meta['when']} on {meta['machine']}; python {meta['python']}, heyoka {meta['heyoka']}, "
         f"scipy {meta['scipy']}, numpy {meta['numpy']}. Median of {meta['repeats']} runs after a warm-up "
         f"(or more, column n). Load average at start {meta['loadavg_start'][0]:.1f}, at end "
         f"{meta['loadavg_end'][0]:.1f}: above the core count, other jobs share the CPUs and wall times "
         "spread; the CPU-time ratios are then the steadier ones.",
         "",
         f"Reference: heyoka {ref_info['precision']} at tol {ref_info['tol']} "
         f"({ref_info['steps']} steps, order {ref_info['order']}, {ref_info['run_s']:.1f} s)."]
    for k, c in ref_info["checks"].items():
        L.append(f"Check against {k}: max abs difference {c['max_abs_diff']:.2g}.")
    L += ["Error = max abs difference of the final state (alpha, theta, phi) from the reference; the "
          f"angles end near {max(abs(v) for v in rows[0]['x_final'][1:]):.0f} rad, so double precision "
          "cannot do better than about 1e-13.", "",
          "| run | backend | tolerance / step | time [s] (median) | min-max [s] | n | error | rhs evals | steps | note |",
          "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        note = r["note"]
        if len(note) > 90:
            note = note[:87] + "..."
        note = note.replace("|", "/")
        L.append(f"| {r['label']} | {r['backend']} | {r['tolerance']} | {r['median_s']:.4g} | "
                 f"{min(r['times']):.4g}-{max(r['times']):.4g} | {len(r['times'])} | "
                 f"{_fmt(r['error'], '.2e') if r['error'] is not None else 'NaN / refused'} | "
                 f"{r['nfev'] if r['nfev'] else '-'} | {r['nsteps'] if r['nsteps'] else '-'} | {note} |")
    L += ["", "Heyoka rows count Taylor steps under 'rhs evals' (one step = one Taylor expansion).", "",
          "## Floors (ratios measured in this run)", "",
          "| floor | measured | needed | holds |", "|---|---|---|---|"]
    s = fl["speed"]
    L.append(f"| default backend vs solve_ivp DOP853 | {s['ratio']:.0f}x faster; error {_fmt(s['error_taylor'], '.1e')} "
             f"vs {_fmt(s['error_dop853'], '.1e')} | >= 100x and smaller error | {'yes' if s['holds'] else 'NO'} |")
    w = fl["wrapper"]
    L.append(f"| wrapper overhead over raw propagate_until | {100 * w['overhead']:+.1f} % (flow(): "
             f"{100 * w['flow_overhead']:+.1f} %; raw with c_output=True alone: "
             f"{100 * w['c_output_overhead']:+.1f} %; integrate over raw with c_output: "
             f"{100 * w['vs_c_output_overhead']:+.1f} %) | <= 20 % | integrate: {'yes' if w['holds'] else 'NO'}; "
             f"flow: {'yes' if w['flow_overhead'] <= 0.20 else 'NO'} |")
    c = fl["scipy"]
    rs = ", ".join(f"{k}: {v:.3f}" for k, v in c["ratios_by_rtol"].items())
    L.append(f"| scipy backend / direct solve_ivp | {c['ratio']:.3f} (by rtol: {rs}) | <= 1 | "
             f"{'yes' if c['holds'] else 'NO'} |")
    yn = lambda b: "yes" if b else "NO"  # noqa: E731
    L.append(f"| same three on CPU time of this process | {s['ratio_cpu']:.0f}x; {100 * w['overhead_cpu']:+.1f} % "
             f"(flow(): {100 * w['flow_overhead_cpu']:+.1f} %); {c['ratio_cpu']:.3f} | | "
             f"{yn(s['holds_cpu'])}; {yn(w['holds_cpu'])} (flow: {yn(w['flow_overhead_cpu'] <= 0.20)}); "
             f"{yn(c['holds_cpu'])} |")
    if ov is not None:
        by = {r["key"]: r for r in rows}
        d = by["solve_ivp_1e-12"]
        per_step = d["median_s"] / max(d["nsteps"], 1)
        st = ov["scipy_per_step_s"]
        rec = st["y.copy() (recording the step)"]
        old = st["np.isfinite + model.domain_violation (before 66f086f)"] + rec
        new = st["tolist + math.isfinite + generator over domain() (66f086f)"] + rec
        L += ["", "## Where the overhead goes (microbenchmarks, one cost at a time)", "",
              "heyoka, fixed cost of one call (a run to s = 1, a few steps): " + ", ".join(
                  f"{k} {1e6 * v:.0f} us" for k, v in ov["heyoka_fixed_per_call_s"].items()) + ".",
              "", "scipy backend, checks added to every solver step: " + ", ".join(
                  f"{k} {1e6 * v:.2f} us" for k, v in st.items())
              + f". A DOP853 step of solve_ivp at rtol 1e-12 costs {1e6 * per_step:.0f} us here, so "
              f"the checks predict +{100 * old / per_step:.1f} % before 66f086f and "
              f"+{100 * new / per_step:.1f} % since (plus the loop's own bookkeeping, ~1-2 %)."]
    lz = fl["lsoda"]
    nan_direct = not np.all(np.isfinite(lz["direct_final_state"]))
    verdict = ("refused it" if lz["refused"] else "did NOT refuse it") if nan_direct else (
        "refused it" if lz["refused"] else "returned a finite state too (nothing to refuse at this T)")
    L += ["", f"LSODA at rtol 1e-3: solve_ivp says `{lz['direct_note']}` and returns "
              f"{lz['direct_final_state']}; bifurc {verdict}: `{lz['bifurc'][:240]}`.", "", "## Start-up (fresh subprocesses; new BIFURC_CACHE and heyoka disk-cache directories)", "",
          "| process | import bifurc [s] | load_model [s] | first integrate (T) [s] | heyoka compile/load [s] | codegen [s] | process wall [s] |",
          "|---|---|---|---|---|---|---|"]
    for k, d in cold.items():
        if "error" in d:
            L.append(f"| {k} | failed: {d['error'][-200:]!r} | | | | | |")
            continue
        hy_t = ", ".join(f"{a} {b:.3f}" for a, b in d["heyoka"].items()) or "-"
        cg = ", ".join(f"{a} {b:.3f}" for a, b in d["codegen"].items()) or "-"
        L.append(f"| {k} | {d['import_s']:.3f} | {d['load_model_s']:.3f} | {d['first_integrate_s']:.3f} | "
                 f"{hy_t} | {cg} | {d['process_wall_s']:.2f} |")
    L.append(f"\n(steady-state integrate over the same T: {meta['steady_taylor_s']:.3f} s.)")
    return "\n".join(L) + "\n"


_SHORT = {"taylor": "taylor", "raw_1e-15": "raw heyoka", "dop853": "DOP853", "solve_ivp_lambdify": "lambdify",
          "solve_ivp": "solve_ivp", "lsoda_direct": "LSODA solve_ivp", "lsoda_backend": "LSODA", "rk4": "RK4"}


def plot(rows, path):
    """Run time against error, log-log, one point per method and tolerance."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fam = {"heyoka": ("C0", "o"), "scipy": ("C1", "s"), "scipy (direct)": ("C2", "^"), "rk4": ("C3", "D")}
    fig, ax = plt.subplots(figsize=(8, 5.5))
    for r in rows:
        if r["error"] is None or r["key"] in ("flow_1e-15", "raw_cout_1e-15"):  # same error as taylor 1e-15
            continue
        e = max(r["error"], 1e-18)
        col, mk = fam.get(r["backend"], ("k", "x"))
        ax.loglog(r["median_s"], e, mk, color=col, ms=7)
        name = next(v for k, v in _SHORT.items() if r["key"].startswith(k))
        tol = r["tolerance"].replace("rtol ", "").replace(", atol ", "/").replace("tol ", "")
        below = r["backend"] == "scipy (direct)" or r["key"].startswith("raw")
        ax.annotate(f"{name} {tol}", (r["median_s"], e), fontsize=7,
                    xytext=(5, -11 if below else 4), textcoords="offset points")
    for b, (col, mk) in fam.items():
        ax.plot([], [], mk, color=col, label={"heyoka": "bifurc taylor / raw heyoka",
                                              "scipy": "bifurc scipy backend",
                                              "scipy (direct)": "scipy solve_ivp direct",
                                              "rk4": "bifurc rk4"}[b])
    ax.set_xlabel("run time [s] (median, wall)")
    ax.set_ylabel("max abs error of final state vs real128 reference")
    ax.set_title("capsule (eta_in, gamma, k_e) = (5, 0.05, 1), x0 = (0.3, 0, 0)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


REPEATS = 5


def bench(quick, T):
    """Run everything at final time ``T``; returns (markdown, raw data dict, rows)."""
    full = not quick

    import heyoka
    import scipy
    model = bifurc.load_model("capsule")
    p = model.param_vector(PARAMS)
    load0 = os.getloadavg()
    print(f"capsule {PARAMS}, x0 = {X0.tolist()}, T = {T:g}, repeats = {REPEATS}", flush=True)
    cold = cold_start(T)
    print("start-up:", json.dumps(cold), flush=True)
    x_ref, ref_info, ref_q, conv = reference(model, p, T, full)
    print(f"reference ({ref_info['precision']}, tol {ref_info['tol']}): {x_ref}", flush=True)
    rows = build(model, p, T, full)
    fl = analyse(rows, ref_q, conv)
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as fh:
            cpu = next(l.split(":", 1)[1].strip() for l in fh if l.startswith("model name"))
    except (OSError, StopIteration):
        pass
    meta = {"T": T, "repeats": REPEATS, "quick": quick, "params": PARAMS, "x0": X0.tolist(),
            "when": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
            "machine": f"{cpu}, {os.cpu_count()} cores", "python": platform.python_version(),
            "heyoka": heyoka.__version__, "loadavg_start": load0, "scipy": scipy.__version__, "numpy": np.__version__,
            "steady_taylor_s": next(r["median_s"] for r in rows if r["key"] == "taylor_1e-15")}
    ov = overheads(model, p)
    meta["loadavg_end"] = os.getloadavg()
    md = markdown(meta, rows, fl, cold, ref_info, ov)
    data = {"meta": meta, "reference": {"x_final": x_ref, **ref_info}, "rows": rows, "floors": fl,
            "startup": cold, "overheads": ov}
    return md, data, rows


def run(quick: bool) -> Section:
    """The whole issue-2 benchmark as a report section (T = 400 quick, 4000 full; about 1 and 12 minutes)."""
    global REPEATS, FAST_BUDGET_S
    REPEATS, FAST_BUDGET_S = (2, 1.0) if quick else (5, 6.0)
    md, data, rows = bench(quick, 400.0 if quick else 4000.0)
    body = md.split("\n", 1)[1].replace("\n## ", "\n### ")  # its title becomes the section's
    series = {}
    for r in rows:
        if r["error"] is None or r["key"] in ("flow_1e-15", "raw_cout_1e-15"):
            continue
        series.setdefault(f"{r['label']} ({r['backend']})", []).append((r["median_s"], max(r["error"], 1e-18)))
    sec = Section(md.split("\n", 1)[0].lstrip("# "), notes=[body])
    sec.figures.append(WorkPrecision("wp_capsule", "capsule (5, 0.05, 1), x0 = (0.3, 0, 0)", series,
                                     ylabel="max abs error of the final state vs real128"))
    return sec


def main(argv=None):
    global REPEATS, FAST_BUDGET_S
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="T = 400, 2 repeats (about a minute)")
    ap.add_argument("--out", default=str(Path(__file__).resolve().parent / "out"))
    ap.add_argument("--repeats", type=int, default=None, help="timed runs per row (default 5, quick 2)")
    ap.add_argument("--T", type=float, default=None, help="final time (default 4000, quick 400)")
    ap.add_argument("--profile", action="store_true", help="also print cProfile of the wrapped runs")
    a = ap.parse_args(argv)
    T = a.T if a.T is not None else (400.0 if a.quick else 4000.0)
    REPEATS = a.repeats if a.repeats is not None else (2 if a.quick else 5)
    if a.quick:
        FAST_BUDGET_S = 1.0
    if REPEATS < 1 or not (T > 0):
        ap.error(f"--repeats = {REPEATS} and --T = {T}: expected a positive count and time")
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    t_all = time.perf_counter()
    md, data, rows = bench(a.quick, T)
    (out / "integrate.md").write_text(md)
    if a.profile:
        model = bifurc.load_model("capsule")
        data["profile"] = profile(model, model.param_vector(PARAMS), T)
        for k, v in data["profile"].items():
            print(f"--- cProfile: {k}\n{v}")
    (out / "integrate.json").write_text(json.dumps(data, indent=1, default=float))
    plot(rows, out / "integrate.png")
    print(md)
    print(f"wrote {out / 'integrate.md'}, integrate.json, integrate.png in {time.perf_counter() - t_all:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
