"""Floquet multipliers down to 1e-20 and below, against Liouville's formula.

Van der Pol ``x'' - mu (1 - x^2) x' + x = 0`` at mu = 1 ... 4 (quick: 1, 3, 4):
a planar limit cycle, so its one nontrivial multiplier is, by Liouville's
formula, ``exp(int_0^T div f dt)`` (the trivial one is 1), and it falls from
8.6e-4 at mu = 1 to below 1e-20 at mu = 4. The integral of ``div f = trace
J(x(t))`` is taken by 16-point Gauss-Legendre on 200 slices of the orbit
(states from heyoka at tol 1e-15), which is exact to ~1e-13 in the exponent.

Methods: bifurc's periodic QR on the transition matrices of 8 and 32 slices
of the orbit (:func:`bifurc.periodic.orbit_factors`,
:func:`bifurc.periodic.multipliers`), against the baseline, the eigenvalues of
the monodromy matrix from one variational run (``numpy.linalg.eigvals``).
Error: relative error of the multiplier, ``abs(ln mu - int div f)``; time
includes the variational integration.

Usage: ``python analyses/bench/floquet.py [--quick] [--out DIR]``.
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

import bifurc  # noqa: E402
from bifurc.bench import Section, Table, WorkPrecision, median_time, script_main  # noqa: E402
from bifurc.bench.reference import liouville_exponent  # noqa: E402
from bifurc.periodic import CycleProblem, MultipleShooting, cycle_from_integration, multipliers, orbit_factors  # noqa: E402

SECTION_NAME = "floquet"
ORDER = 30


def run(quick: bool) -> Section:
    """The Floquet section (see the module docstring)."""
    model = bifurc.load_model("vanderpol")
    mus = (1.0, 3.0, 4.0) if quick else (1.0, 2.0, 3.0, 3.5, 4.0)
    repeat = 1 if quick else 5
    rows, series = [], {"monodromy eigvals (baseline)": [], "periodic QR, 8 slices": [],
                        "periodic QR, 32 slices": []}
    for mu in mus:
        print(f"  floquet: mu = {mu:g}", file=sys.stderr, flush=True)
        prob = CycleProblem(model, {"mu": mu})
        orb, _ = cycle_from_integration(prob, transient=200.0, method=MultipleShooting(16))
        if orb.status != "converged":
            raise RuntimeError(f"van der Pol mu = {mu}: no cycle ({orb.message})")
        L = liouville_exponent(model, orb.x0, orb.period, prob.p)
        fx = model.rhs(orb.x0, prob.p)
        be = prob.get_backend()

        def plain():
            _, M = be.flow_jacobian(orb.x0, orb.period, prob.p, tol=1e-15)
            ev = np.linalg.eigvals(M)
            return ev[np.argmin(np.abs(ev))]  # the nontrivial one: the trivial one is ~1

        def pqr(k):
            def call():
                fac, pts = orbit_factors(prob, orb.x0, orb.period, segments=k, tol=1e-15)
                flows = [model.rhs(x, prob.p) for x in pts[:-1]]
                return multipliers(fac, fx, flow_directions=flows).multipliers[0]
            return call

        base_w, base_c, m0 = median_time(plain, repeat)
        res = [("monodromy eigvals (baseline)", base_w, base_c, m0)]
        for k in (8, 32):
            w, c, m = median_time(pqr(k), repeat)
            res.append((f"periodic QR, {k} slices", w, c, m))
        for name, w, c, m in res:
            m = complex(m)
            err = abs(np.log(abs(m)) - L) if abs(m) > 0 and np.isfinite(m) else float("inf")
            neg = " (sign wrong)" if m.real <= 0 else ""
            rows.append((mu, orb.period, float(np.exp(L)), name, f"{m.real:.6e}{neg}", err, w * 1e3, c * 1e3,
                         w / base_w, c / base_c))
            series[name].append((c / base_c, err))
    sec = Section("Floquet multipliers against Liouville's formula", notes=[__doc__.split("\n\n")[1].replace(
        "\n", " "), __doc__.split("\n\n")[2].replace("\n", " ")])
    sec.tables.append(Table("van der Pol limit cycle: the nontrivial multiplier",
                            ("mu", "period", "exp(int div f) (Liouville)", "method", "multiplier",
                             "abs(ln mu - int div f)", "wall [ms]", "CPU [ms]", "wall vs baseline",
                             "CPU vs baseline"), rows))
    sec.figures.append(WorkPrecision("wp_vdp", "van der Pol cycle multipliers, mu = " +
                                     ", ".join(f"{m:g}" for m in mus), series,
                                     xlabel="CPU time / baseline (monodromy eigvals)",
                                     ylabel="relative error of the multiplier"))
    return sec


if __name__ == "__main__":
    sys.exit(script_main(run, SECTION_NAME, description=__doc__.splitlines()[0]))
