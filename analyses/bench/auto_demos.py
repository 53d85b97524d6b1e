"""AUTO-07p's own demos run through bifurc: the cycle curves (LPC, PD, NS) of demo ``tor``, LPC of ``plp``.

Demo ``tor`` (auto-07p/auto-07p ``demos/tor``: ``tor.f90``, ``tor.auto``, ``c.tor*``; the
electronic oscillator of Freire, Rodriguez-Luis, Gamero and Ponce, Physica D 62, 1993), as
``models/tor.toml``. AUTO's script: the origin in ``rn`` (PAR 1) over [-0.9, -0.4], its Hopf
point, the symmetric cycles, their branch point, the bifurcating (asymmetric) cycles and their
torus point TR, whose curve it follows in ``(rn, be)`` (ISW = 2, ``NMX = 100`` twice). bifurc
starts on the asymmetric cycle from an integration at ``rn = -0.6`` (it is the attractor there)
and continues it in ``rn`` over [-0.7, -0.4] (below -0.72 the family spirals into a Shilnikov
loop at rn ~ -0.729: its 2000 points are not the point here); on it bifurc locates PD, NS
(AUTO's TR), LPC and the end at the origin's Hopf point, and follows each of PD, NS and LPC in
``(rn, be)`` with rn in AUTO's [-0.9, -0.4] and be in [0, 2], with the default steps of a
cycle curve (``continue_cycle_curve``).

Reported, per curve: points, time per point (wall and CPU), how each end ended (a bound of
either parameter, a codimension-two point, closing, or the point limit), its codimension-two
points; against issue 14's floor (20 ms per point of an LPC/PD/NS curve of a 3- or
4-dimensional system, the curves reaching their ends). Checked against independent truth:

- the origin's Hopf point against Routh-Hurwitz on the linear part (``a1 a2 = a3``, brentq);
- each located point (and each curve's end points) by scipy's DOP853 (rtol = atol = 1e-12):
  the return ``|phi_T(x0) - x0|`` and the monodromy from the variational equations (the
  Jacobian by central differences of the right-hand side), whose
  eigenvalues must show the multiplier -1 (PD), a pair on the unit circle (NS) or a second
  multiplier 1 (LPC, a double one: its error is the square root of the integration's);
- MATCONT's manual values for the same system with its symmetry broken (``z' = y + 0.001``:
  LPC -0.5844928, NS -0.5957506, PD -0.6146817) are printed beside, for orientation only.

``--baseline`` also runs the curves with the previous default steps (``ds_max = 0.05``, the
engine's Newton with 8 halvings, 2000 points as the run layer allows), in the same run (the
one-segment NS test from periodic QR, the other change, is not switchable). Usage: ``python analyses/bench/auto_demos.py [--quick] [--baseline] [--out DIR]``;
writes ``auto_demos.md`` and ``auto_demos.json`` to ``analyses/bench/out`` (or ``--out``).
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", ".."))

FLOOR_MS = 20.0  # issue 14
TOR = {"model": "tor", "start": {"rn": -0.6}, "x0": [0.1, 0.1, 0.1], "first": "rn", "branch_range": (-0.7, -0.4),
       "first_range": (-0.9, -0.4), "second": "be", "second_range": (0.0, 2.0)}
MATCONT = {"LPC": -0.5844928, "NS": -0.5957506, "PD": -0.6146817}  # symmetry broken by 0.001


def log(*a):
    print(*a, flush=True)


def hopf_routh_hurwitz(p):
    """The origin's Hopf value of rn from the linear part (written out here, not from the model)."""
    from scipy.optimize import brentq

    def a1a2_a3(rn):
        be, ga, r = p["be"], p["ga"], p["r"]
        A = np.array([[-(be + rn) / r, be / r, 0.0], [be, -(be + ga), -1.0], [0.0, 1.0, 0.0]])
        a1 = -np.trace(A)
        a2 = sum(np.linalg.det(A[np.ix_(ij, ij)]) for ij in ([0, 1], [0, 2], [1, 2]))
        a3 = -np.linalg.det(A)
        return a1 * a2 - a3
    return brentq(a1a2_a3, -0.7, -0.5, xtol=1e-14)


def scipy_monodromy(model, x0, T, params, h=1e-6, tol=1e-12):
    """``(|phi_T(x0) - x0|, eigenvalues of the monodromy)`` by DOP853 on the variational equations,
    the right-hand side's Jacobian by central differences of ``model.rhs`` (not bifurc's generated
    Jacobian, nor its integrator). (Differences of the flow itself lose digits on the strongly
    contracting orbits near the demo's saddle: 2e-2 in a multiplier at T = 12.9.)"""
    from scipy.integrate import solve_ivp
    p = model.param_dict(params) if not isinstance(params, dict) else params
    x0 = np.asarray(x0, float)
    n = len(x0)

    def jac(x):
        J = np.zeros((n, n))
        for j in range(n):
            e = np.zeros(n)
            e[j] = h * max(1.0, abs(x[j]))
            J[:, j] = (np.asarray(model.rhs(x + e, p)) - np.asarray(model.rhs(x - e, p))) / (2 * e[j])
        return J

    def rhs(t, y):
        x, Phi = y[:n], y[n:].reshape(n, n)
        return np.concatenate([np.asarray(model.rhs(x, p), float), (jac(x) @ Phi).ravel()])
    s = solve_ivp(rhs, (0.0, float(T)), np.concatenate([x0, np.eye(n).ravel()]), method="DOP853",
                  rtol=tol, atol=tol)
    end = s.y[:, -1]
    return float(np.max(np.abs(end[:n] - x0))), np.linalg.eigvals(end[n:].reshape(n, n))


def multiplier_error(kind, mu):
    """How far the scipy multipliers ``mu`` (trivial one included) are from a ``kind`` point."""
    mu = np.asarray(mu, complex)
    rest = np.delete(mu, int(np.argmin(np.abs(mu - 1.0))))  # the trivial multiplier
    if kind == "PD":
        return float(np.min(np.abs(rest + 1.0)))
    if kind == "NS":  # the pair mu_i mu_j = 1 (a neutral saddle past R1 too)
        return float(np.min([abs(rest[i] * rest[j] - 1.0) for i in range(len(rest)) for j in range(i + 1, len(rest))]))
    if kind == "LPC":
        return float(np.min(np.abs(rest - 1.0)))
    raise ValueError(kind)


def check(model, kind, u, params):
    ret, mu = scipy_monodromy(model, u[:model.n_states], u[model.n_states], params)
    return {"return": ret, "multiplier_error": multiplier_error(kind, mu), "multipliers": mu}


def setup(demo):
    import bifurc
    from bifurc import run
    from bifurc.continuation import ContinuationOptions
    from bifurc.periodic import CycleContinuationProblem
    from bifurc.periodic.segments import continue_cycle_adaptive
    model = bifurc.load_model(demo["model"])
    found = run.find_cycle(model, demo["start"], run.CycleStart(from_integration=1000, x0=demo["x0"]))
    prob = CycleContinuationProblem(found.problem, demo["first"], found.orbit)
    lo, hi = demo["branch_range"]
    t0, c0 = time.perf_counter(), time.process_time()
    branch, prob = continue_cycle_adaptive(prob, options=ContinuationOptions(
        lam_min=lo, lam_max=hi, direction=0, ds=0.005, ds_max=0.05, max_points=400))
    return model, prob, branch, (time.perf_counter() - t0, time.process_time() - c0)


def trace(prob, sp, demo, **steps):
    from bifurc.periodic.cycle_curves import continue_cycle_curve
    t0, c0 = time.perf_counter(), time.process_time()
    cb = continue_cycle_curve(prob, sp, demo["second"], first_range=demo["first_range"],
                              second_range=demo["second_range"], **steps)
    return cb, time.perf_counter() - t0, time.process_time() - c0


def curve_row(model, kind, cb, wall, cpu, label):
    ends = [(str(cb.status_backward), cb.message_backward), (str(cb.status), cb.message)]
    codim2 = [(s.kind, float(s.params[model.param_index("rn")]), float(s.lam)) for s in cb.special_points
              if s.kind != "EP"]
    reached = all(st != "max_points" for st, _ in ends)
    end_checks = [check(model, kind, cb.u[i], cb.params[i]) for i in (0, -1)]
    return {"curve": kind, "steps": label, "points": len(cb), "wall_s": wall, "cpu_s": cpu,
            "ms_per_point_wall": 1e3 * wall / len(cb), "ms_per_point_cpu": 1e3 * cpu / len(cb),
            "ends": ends, "reached_ends": reached, "codim2": codim2,
            "end_rows": [{"rn": float(cb.u[i, -1]), "be": float(cb.lam[i]), "period": float(cb.u[i, -2]),
                          "scipy_return": c["return"], "scipy_multiplier_error": c["multiplier_error"]}
                         for i, c in zip((0, -1), end_checks)],
            "floor_ok": reached and 1e3 * cpu / len(cb) <= FLOOR_MS}


def plp_demo():
    """AUTO's demo plp (``models/plp.toml``, 2 states): the equilibria in rho from the demo's start,
    the cycles from the first Hopf point, their first fold (LP1) followed in (rho, s0), s0 in [100, 120]
    (AUTO's UZSTOP s0 = 109 on one side), on the cycle problem of the branch."""
    import bifurc
    from bifurc import run
    from bifurc.continuation import ContinuationOptions
    from bifurc.periodic.continuation import CycleContinuationProblem, start_at_hopf
    from bifurc.periodic.cycle_curves import continue_cycle_curve
    from bifurc.periodic.segments import continue_cycle_adaptive
    m = bifurc.load_model("plp")
    eq = run.continue_equilibria(m, "rho", (0.5, 6.0), params={"rho": 2.021628},
                                 start=run.EquilibriumStart([45.55974, 177.7987]))
    hb = eq.branches[0].points_of("HB")[0]
    problem, orbit, phase, direction = start_at_hopf(m, hb.params, "rho", hb.state)
    prob = CycleContinuationProblem(problem, "rho", orbit, phase)
    br, prob = continue_cycle_adaptive(prob, options=ContinuationOptions(
        lam_min=0.5, lam_max=6.0, direction=direction, ds=0.01, ds_max=0.2, max_points=500))
    sp = br.points_of("LPC")[0]
    c = check(m, "LPC", sp.u, sp.params)
    t0, c0 = time.perf_counter(), time.process_time()
    cb = continue_cycle_curve(prob, sp, "s0", first_range=(0.5, 6.0), second_range=(100.0, 120.0))
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    ends = [(str(cb.status_backward), cb.message_backward), (str(cb.status), cb.message)]
    return {"curve": "LPC (plp)", "steps": "default", "points": len(cb), "wall_s": wall, "cpu_s": cpu,
            "ms_per_point_wall": 1e3 * wall / len(cb), "ms_per_point_cpu": 1e3 * cpu / len(cb), "ends": ends,
            "reached_ends": all(st != "max_points" for st, _ in ends), "codim2": [],
            "located_rho": float(sp.lam), "located_multiplier_error": c["multiplier_error"],
            "floor_ok": all(st != "max_points" for st, _ in ends) and 1e3 * cpu / len(cb) <= FLOOR_MS}


def plp_run_layer():
    """The same curve as :func:`plp_demo` the way the CLI runs it (``run.continue_cycles`` from the Hopf
    point, the run layer's steps). It stalled at the curve's turn (rho ~ 5.679, s0 ~ 106.746) until the
    point limit, 2071 points, before the section stopped moving where the phase shift dominates the
    tangent (``CycleCurveProblem._phase_shift_dominates``); then it turned there and walked back over
    itself to s0 = 100 (254 points). That turn is the equilibrium's Bautin point, where the curve's
    cycles shrink onto it: the curve ends there (:mod:`bifurc.periodic.collapse`)."""
    from bifurc import run
    t0, c0 = time.perf_counter(), time.process_time()
    r = run.continue_cycles("plp", "rho", (0.5, 6.0), params={"rho": 2.021628},
                            start=run.CycleStart(from_hopf=True, equilibrium=run.EquilibriumStart([45.55974, 177.7987])),
                            second=run.SecondParameter("s0", (100.0, 120.0), "LPC"))
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    cb = r.branches[-1]
    ends = [(str(cb.status_backward), cb.message_backward), (str(cb.status), cb.message)]
    ok = all(st != "max_points" for st, _ in ends)
    return {"curve": "LPC (plp, run layer)", "steps": "run layer", "points": len(cb), "wall_s": wall, "cpu_s": cpu,
            "ms_per_point_wall": 1e3 * wall / len(cb), "ms_per_point_cpu": 1e3 * cpu / len(cb), "ends": ends,
            "reached_ends": ok, "codim2": [], "floor_ok": ok and 1e3 * cpu / len(cb) <= FLOOR_MS}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="the curves once (default: the fastest of 3)")
    ap.add_argument("--baseline", action="store_true", help="also the previous default steps (ds_max = 0.05)")
    ap.add_argument("--out", default=str(Path(__file__).with_name("out")))
    a = ap.parse_args(argv)
    demo = TOR
    model, prob, branch, (bw, bc) = setup(demo)
    log(f"tor: cycle branch in rn over {demo['branch_range']}: {len(branch)} points, {bw:.2f} s wall, "
        f"{bc:.2f} s CPU; ends {branch.status_backward} / {branch.status}")
    hb_truth = hopf_routh_hurwitz(model.param_dict(branch.params[0]))
    located = []
    for sp in branch.special_points:
        if sp.kind not in ("PD", "NS", "LPC", "HB"):
            continue
        row = {"kind": sp.kind, "rn": float(sp.lam), "period": float(sp.u[-1])}
        if sp.kind == "HB":
            row.update(truth=hb_truth, error=abs(sp.lam - hb_truth), truth_from="Routh-Hurwitz a1 a2 = a3")
        else:
            c = check(model, sp.kind, sp.u, sp.params)
            row.update(scipy_return=c["return"], scipy_multiplier_error=c["multiplier_error"],
                       matcont_perturbed=MATCONT.get(sp.kind))
        located.append(row)
        log(f"  {sp.kind:>3} at rn = {sp.lam:.10f}, T = {sp.u[-1]:.8f}: "
            + ", ".join(f"{k} {v:.2e}" if isinstance(v, float) else f"{k} {v}" for k, v in row.items()
                        if k not in ("kind", "rn", "period")))
    rows = []
    repeats = 1 if a.quick else 3
    from bifurc.continuation import ContinuationOptions
    before = {"ds_max": 0.05, "max_points": 2000, "newton": ContinuationOptions().newton}
    configs = [("default", {})] + ([("before: ds_max 0.05, engine Newton", before)] if a.baseline else [])
    for kind in ("PD", "NS", "LPC"):
        sp = branch.points_of(kind)[0]
        for label, steps in configs:
            best = None
            for _ in range(repeats if label == "default" else 1):
                cb, wall, cpu = trace(prob, sp, demo, **steps)
                if best is None or cpu < best[2]:
                    best = (cb, wall, cpu)
            r = curve_row(model, kind, *best, label)
            rows.append(r)
            log(f"{kind:>3} curve ({label}): {r['points']} points, {r['ms_per_point_wall']:.1f} ms/point wall, "
                f"{r['ms_per_point_cpu']:.1f} ms CPU; ends: {r['ends'][0][1]} / {r['ends'][1][1]}; "
                f"codim-2 {[(k, round(x, 6), round(y, 6)) for k, x, y in r['codim2']]}; end rows' scipy "
                f"multiplier errors {['%.1e' % e['scipy_multiplier_error'] for e in r['end_rows']]}; "
                f"floor {'met' if r['floor_ok'] else 'NOT met'}")
    plp = plp_demo()
    rows.append(plp)
    log(f"plp LPC curve in (rho, s0): {plp['points']} points, {plp['ms_per_point_wall']:.1f} ms/point wall, "
        f"{plp['ms_per_point_cpu']:.1f} ms CPU; ends: {plp['ends'][0][1]} / {plp['ends'][1][1]}; LPC at rho = "
        f"{plp['located_rho']:.8f} (scipy multiplier error {plp['located_multiplier_error']:.1e})")
    rl = plp_run_layer()
    rows.append(rl)
    log(f"plp LPC curve via run.continue_cycles: {rl['points']} points, {rl['ms_per_point_cpu']:.1f} ms CPU/point "
        f"(with its branch); ends: {rl['ends'][0][1]} / {rl['ends'][1][1]}")
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    doc = {"demo": "tor", "branch": {"points": len(branch), "wall_s": bw, "cpu_s": bc}, "located": located,
           "curves": rows, "floor_ms": FLOOR_MS, "quick": a.quick}
    (out / "auto_demos.json").write_text(json.dumps(doc, indent=1, default=lambda o: str(o)))
    md = ["# AUTO-07p demos through bifurc (issue 14)", "", f"Demo tor; {'quick, one run' if a.quick else 'fastest of 3'}.",
          "", "| point | rn | period | check |", "|---|---|---|---|"]
    for r in located:
        chk = (f"Routh-Hurwitz {r['truth']:.10f} (error {r['error']:.1e})" if r["kind"] == "HB" else
               f"scipy return {r['scipy_return']:.1e}, multiplier error {r['scipy_multiplier_error']:.1e}; "
               f"MATCONT (perturbed) {r['matcont_perturbed']}")
        md.append(f"| {r['kind']} | {r['rn']:.10f} | {r['period']:.8f} | {chk} |")
    md += ["", "| curve | steps | points | ms/point wall | ms/point CPU | ends | codim-2 | floor |", "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        md.append(f"| {r['curve']} | {r['steps']} | {r['points']} | {r['ms_per_point_wall']:.1f} | {r['ms_per_point_cpu']:.1f} | "
                  f"{r['ends'][0][1]}; {r['ends'][1][1]} | {', '.join(f'{k} ({x:.6f}, {y:.6f})' for k, x, y in r['codim2'])} | "
                  f"{'met' if r['floor_ok'] else 'not met'} |")
    (out / "auto_demos.md").write_text("\n".join(md) + "\n")
    log(f"wrote {out / 'auto_demos.md'} and {out / 'auto_demos.json'}")


if __name__ == "__main__":
    main()
