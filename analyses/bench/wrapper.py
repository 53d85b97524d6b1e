"""The cost of bifurc's wrapper over raw heyoka, at a short and a long span.

``bifurc.integrate(method="taylor", tol=1e-15)`` and the backend's ``flow``
fast path against raw heyoka ``propagate_until`` on the very integrator
object the backend compiled (``HeyokaBackend._integrator``), on the capsule
at (eta_in, gamma, k_e) = (5, 0.05, 1) from (0.3, 0, 0). Spans s = 1 (fixed
costs dominate) and s = 400 (quick: 40). The baseline is raw
``propagate_until`` without continuous output; pairs are timed interleaved so
that drift on a shared machine hits both alike.

Usage: ``python analyses/bench/wrapper.py [--quick] [--out DIR]``.
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

import bifurc  # noqa: E402
from bifurc.bench import Section, Table, script_main, timed  # noqa: E402

SECTION_NAME = "wrapper"
ORDER = 20
PARAMS = {"eta_in": 5.0, "gamma": 0.05, "k_e": 1.0}
X0 = np.array([0.3, 0.0, 0.0])


def _interleaved(calls, budget_s, min_rounds=3):
    """Median wall and CPU times of each callable, timed in alternating order until ``budget_s``."""
    for fn in calls.values():
        fn()
    res = {k: ([], []) for k in calls}
    t_end, i = time.perf_counter() + budget_s, 0
    while i < min_rounds or (time.perf_counter() < t_end and i < 2001):
        items = list(calls.items())
        for k, fn in (items if i % 2 == 0 else items[::-1]):
            w, c, _ = timed(fn)
            res[k][0].append(w)
            res[k][1].append(c)
        i += 1
    return {k: (float(np.median(w)), float(np.median(c)), len(w)) for k, (w, c) in res.items()}


def run(quick: bool) -> Section:
    """The wrapper-cost section (see the module docstring)."""
    import heyoka as hy
    model = bifurc.load_model("capsule")
    p = model.param_vector(PARAMS)
    be = bifurc.get_backend(model, "heyoka")
    ta = be._integrator(1e-15)  # the same compiled object integrate() uses

    def raw(T, c_output=False):
        def call():
            ta.time = 0.0
            ta.state[:] = X0
            ta.pars[:] = p
            r = ta.propagate_until(float(T), c_output=c_output)
            if r[0] != hy.taylor_outcome.time_limit:
                raise RuntimeError(f"raw heyoka stopped with {r[0]}")
            return ta.state.copy()
        return call

    sec = Section("Wrapper cost over raw heyoka", notes=[__doc__.split("\n\n")[1].replace("\n", " ")])
    rows = []
    for T in (1.0, 40.0 if quick else 400.0):
        print(f"  wrapper: s = {T:g}", file=sys.stderr, flush=True)
        calls = {"raw heyoka propagate_until (baseline)": raw(T),
                 "raw heyoka propagate_until(c_output=True)": raw(T, True),
                 "bifurc integrate()": lambda T=T: bifurc.integrate(model, X0, T, PARAMS, tol=1e-15).x[-1],
                 "bifurc backend.flow()": lambda T=T: be.flow(X0, T, p, tol=1e-15)}
        r = _interleaved(calls, 1.0 if quick else 6.0)
        base_w, base_c, _ = r["raw heyoka propagate_until (baseline)"]
        rows += [(f"{T:g}", k, w * 1e3, c * 1e3, w / base_w, c / base_c, n) for k, (w, c, n) in r.items()]
    sec.tables.append(Table("integrate() and flow() over raw propagate_until",
                            ("span s", "call", "wall [ms]", "CPU [ms]", "wall vs baseline", "CPU vs baseline",
                             "runs"), rows,
                            note="Ratios above 1 are the wrapper's cost: at s = 1 mostly fixed per-call work "
                                 "(argument checks, the trajectory record), at long spans the recording of "
                                 "every step."))
    return sec


if __name__ == "__main__":
    sys.exit(script_main(run, SECTION_NAME, description=__doc__.splitlines()[0]))
