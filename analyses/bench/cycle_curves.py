"""Benchmark: the gradients of the defining function of cycle curves (LPC, PD, NS), per curve point.

The capsule's 1:1 locked orbit (theta and phi each turn once per period) at
``eta_in = 5, k_e = 1`` lies at gamma ~ 0.036-0.042 (a scan of
``guess_from_integration`` gives winding theta = -1, phi = -1 there; the 1:2
orbit is at gamma ~ 0.05 and tank-treading above 0.068). Its family in gamma
ends at the two folds (LPC) of the tongue. The first fold is continued in
``(gamma, k_e)`` with :class:`bifurc.periodic.codim2.CycleCurveProblem`, with
``gradient="directional"`` (the default: the flow's second derivatives along
the null vector from one more first-order integration per segment),
``"exact"`` (second-order variational equations, one per shooting segment and
Jacobian) and ``"fd"`` (forward differences of g: ``N n + 3`` extra
evaluations of every segment), in the same run, with the same options. Reported:

- time (wall and CPU) per curve point and per Jacobian, first-order integrations per point;
- the error of g's gradient at the fold, each way, against central
  differences of g;
- the accuracy of every curve point against a tightly converged reference of
  the same point: Newton at its fixed ``k_e`` on the same defining system with
  exact gradients to ``|F| <= 1e-13`` and a relative step of 1e-14 (the fold
  set of cycles does not depend on the borders or the phase section, so the
  converged ``gamma(k_e)`` is the curve's);
- with ``--segments N`` the same on multiple shooting;
- a PD curve (the Rossler system's first flip, in ``(c, a)`` over ``a`` in
  [0.1, 0.3]) and an NS curve (the capsule's swinging-orbit torus point at
  ``gamma = 1.2``, in ``(eta_in, gamma)`` over ``gamma`` in [1.15, 1.25]): per
  point, each gradient, and whether the curve reached both ends;
- against issue 14's floor (20 ms per point of an LPC/PD/NS curve of a 3- or
  4-dimensional system).

Usage: ``python analyses/bench/cycle_curves.py [--quick] [--points 25] [--repeat 3] [--segments N]``.
"""
from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", ".."))

from bifurc import load_model  # noqa: E402
from bifurc.bench import flows  # noqa: E402
from bifurc.continuation import PALC, ContinuationOptions, continuation  # noqa: E402
from bifurc.newton import NewtonOptions, newton  # noqa: E402
from bifurc.periodic import (CycleContinuationProblem, CycleProblem, MultipleShooting,  # noqa: E402
                             SingleShooting, continue_cycle, guess_from_integration, solve_cycle)
from bifurc.periodic.codim2 import CycleCurveProblem  # noqa: E402

PARAMS = {"eta_in": 5.0, "gamma": 0.04, "k_e": 1.0}
FLOOR_MS = 20.0  # issue 14
GRADS = ("directional", "exact", "fd")

def log(*a):
    print(*a, flush=True)


def start(segments=1):
    """The 1:1 orbit (``segments`` shooting segments), its gamma family and the family's first
    fold (not timed)."""
    m = load_model("capsule")
    probe = CycleProblem(m, PARAMS)
    g = guess_from_integration(probe, transient=1000)
    if g.winding != {"theta": -1, "phi": -1}:
        raise SystemExit(f"expected the 1:1 orbit at {PARAMS}, found winding {g.winding}")
    pr = CycleProblem(m, probe.p, g.winding)
    o = solve_cycle(pr, g, SingleShooting() if segments == 1 else MultipleShooting(segments))
    log(f"1:1 orbit at {PARAMS}: period {o.period:.6f}, residual {o.residual:.1e}, "
        f"multipliers {np.round(o.multipliers, 6)}")
    br = continue_cycle(pr, o, "gamma", lam_range=(0.03, 0.046), direction=0)
    lpcs = br.points_of("LPC")
    log(f"gamma family: {len(br)} orbits, LPC at gamma = {[round(s.lam, 8) for s in lpcs]}")
    if not lpcs:
        raise SystemExit("no fold of cycles on the 1:1 family")
    return m, pr, o, lpcs[0]


class Counted(CycleCurveProblem):
    """The curve problem, counting its Jacobian evaluations."""

    calls = 0

    def residual_jacobian(self, u, lam):
        self.calls += 1
        return super().residual_jacobian(u, lam)


def trace(pr, o, lpc, gradient, k_range, points, ds):
    prob = Counted(CycleContinuationProblem(pr, "gamma", o), lpc, "k_e", "LPC", gradient=gradient)
    opts = ContinuationOptions(direction=1, ds=ds, ds_max=ds, max_points=points, check_counts=False,
                               lam_min=k_range[0], lam_max=k_range[1])
    flows.reset()
    t0, c0 = time.perf_counter(), time.process_time()
    br = continuation(prob, PALC(), opts)
    dt, dc = time.perf_counter() - t0, time.process_time() - c0
    prob.flows, prob.cpu = flows.weighted(), dc
    return br, dt, prob


def reference_errors(prob, br):
    """|gamma - gamma_ref| and |T - T_ref| at every point (reference: see module docstring)."""
    ref = CycleCurveProblem(prob.base, _as_sp(prob, br), "k_e", "LPC", gradient="exact")
    opts = NewtonOptions(tol=1e-13, step_tol=1e-14, max_iter=20)
    eg, eT = [], []
    for u, lam in zip(br.u, br.lam):
        ref.phase = (ref.phase[0], u[:ref.base.n_states].copy())  # a section through the point

        def fj(z, lam=lam):
            F, J, _ = ref.residual_jacobian(z, lam)
            return F, J
        r = newton(None, None, u.copy(), opts, fun_jac=fj)
        if not r.converged:
            eg.append(np.nan), eT.append(np.nan)
            continue
        eg.append(abs(u[-1] - r.x[-1]))
        eT.append(abs(u[-2] - r.x[-2]))
    return np.array(eg), np.array(eT)


def _as_sp(prob, br):
    from bifurc.continuation import SpecialPoint
    p = prob.params(br.u[0], br.lam[0])
    return SpecialPoint("LPC", br.u[0][:-1].copy(), float(br.u[0][-1]), br.u[0][:prob.base.n_states].copy(), p)


def gradient_errors(pr, o, lpc):
    """Relative errors of the exact and FD rows of g's gradient at the fold, against central
    differences of g (step 1e-6 relative: truncation ~1e-12, rounding ~1e-16/1e-6 ~ 1e-10)."""
    probs = {g: CycleCurveProblem(CycleContinuationProblem(pr, "gamma", o), lpc, "k_e", "LPC", gradient=g)
             for g in GRADS}
    ex = probs["exact"]
    z = np.append(ex.u0, ex.lam0)
    rows = {}
    for g, prob in probs.items():
        _, J, Jl = prob.residual_jacobian(z[:-1], z[-1])
        rows[g] = np.append(J[-1], Jl[-1])
    c = np.zeros(len(z))
    for j in range(len(z)):
        h = 1e-6 * max(1.0, abs(z[j]))
        zp, zm = z.copy(), z.copy()
        zp[j] += h
        zm[j] -= h
        c[j] = (ex._g(ex._eval(zp[:-1], zp[-1])) - ex._g(ex._eval(zm[:-1], zm[-1]))) / (2 * h)
    scale = np.max(np.abs(c))
    return {g: float(np.max(np.abs(r - c)) / scale) for g, r in rows.items()}


def other_curves(repeat):
    """The Rossler PD curve and the capsule NS curve, each gradient: per-point cost and ends (see module
    docstring). Returns {(curve, gradient): (points, wall s, CPU s, flows, status, backward status)}."""
    from bifurc.periodic import continue_cycle
    out = {}
    cases = []
    for name, model, params, first, span, kind, second, rng in (
            ("PD Rossler (c, a)", load_model("rossler"), {"c": 2.5}, "c", (2.5, 3.2), "PD", "a", (0.1, 0.3)),
            ("NS capsule (eta_in, gamma)", load_model("capsule"), {"eta_in": 5.74, "gamma": 1.2, "k_e": 1.0},
             "eta_in", (5.74, 5.76), "NS", "gamma", (1.15, 1.25))):
        probe = CycleProblem(model, params)
        g = guess_from_integration(probe, transient=500)
        pr = CycleProblem(model, probe.p, g.winding)
        o = solve_cycle(pr, g)
        sp = continue_cycle(pr, o, first, lam_range=span, direction=1).points_of(kind)[0]
        cases.append((name, pr, o, first, sp, second, rng))
    for name, pr, o, first, sp, second, rng in cases:
        for rep in range(repeat + 1):  # the first run of each compiles / loads (not kept)
            for gradient in GRADS:
                prob = CycleCurveProblem(CycleContinuationProblem(pr, first, o), sp, second, sp.kind,
                                         gradient=gradient)
                opts = ContinuationOptions(direction=0, ds=0.005, ds_max=0.05, max_points=400,
                                           lam_min=rng[0], lam_max=rng[1])
                flows.reset()
                t0, c0 = time.perf_counter(), time.process_time()
                br = continuation(prob, PALC(), opts)
                dt, dc = time.perf_counter() - t0, time.process_time() - c0
                if rep and ((name, gradient) not in out or dc < out[(name, gradient)][2]):
                    out[(name, gradient)] = (len(br), dt, dc, flows.weighted(), br.status, br.status_backward)
        for gradient in GRADS:
            npts, dt, dc, fl, st, stb = out[(name, gradient)]
            log(f"{name} {gradient:>11}: {npts} points, {1e3 * dt / npts:.1f} ms/point wall, "
                f"{1e3 * dc / npts:.1f} ms CPU, {fl / npts:.1f} integrations/point (an order-2 one as 12), ends {st} / {stb}")
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="a short curve (a few points)")
    ap.add_argument("--points", type=int, default=None, help="curve points per run")
    ap.add_argument("--ds", type=float, default=0.02, help="fixed arclength step")
    ap.add_argument("--segments", type=int, default=1, help="shooting segments (1: single shooting)")
    ap.add_argument("--repeat", type=int, default=None, help="timed runs of each (default 1 quick, 3)")
    ap.add_argument("--no-other", action="store_true", help="only the LPC curve (no PD / NS curves)")
    a = ap.parse_args(argv)
    points = a.points or (5 if a.quick else 25)
    a.repeat = a.repeat or (1 if a.quick else 3)
    k_range = (0.5, 1.5)
    flows.count_flows()
    m, pr, o, lpc = start(a.segments)
    log(f"LPC at gamma = {lpc.lam:.10f}, period {lpc.u[-1]:.6f}; tracing {points} points in (gamma, k_e), "
        f"ds = {a.ds}")
    ge = gradient_errors(pr, o, lpc)
    log("gradient of g at the fold vs central differences (max error / max entry): "
        + ", ".join(f"{g} {ge[g]:.1e}" for g in GRADS))
    res = {}
    # a warm-up of each (compilation of the order-2 integrator, generated code)
    for gradient in GRADS:
        trace(pr, o, lpc, gradient, k_range, 2, a.ds)
    # alternating runs, the fastest of each kept (the machine is shared: the minimum is the
    # least disturbed; the runs take the same steps to the gradients' accuracy)
    for rep in range(a.repeat):
        for gradient in GRADS:
            br, dt, prob = trace(pr, o, lpc, gradient, k_range, points, a.ds)
            log(f"{gradient:>11} (run {rep + 1}): {len(br)} points in {dt:.2f} s = {1e3 * dt / len(br):.1f} ms/point "
                f"({1e3 * prob.cpu / len(br):.1f} ms CPU), {prob.calls} Jacobians ({1e3 * dt / prob.calls:.1f} ms "
                f"each), {prob.flows / len(br):.1f} integrations/point (an order-2 one as 12), status {br.status}")
            if gradient not in res or prob.cpu < res[gradient][2].cpu:
                res[gradient] = (br, dt, prob)
    for gradient in GRADS:
        br, dt, prob = res[gradient]
        log(f"reference corrections of the {gradient} points ...")
        eg, eT = reference_errors(prob, br)
        res[gradient] += (eg, eT)
        log(f"{gradient:>11}: max |gamma - ref| = {np.nanmax(eg):.2e}, max |T - ref| = {np.nanmax(eT):.2e}, "
            f"k_e in [{br.lam.min():.4f}, {br.lam.max():.4f}], gamma in [{br.u[:, -1].min():.6f}, "
            f"{br.u[:, -1].max():.6f}]")
    log("")
    per = {g: (1e3 * res[g][1] / len(res[g][0]), 1e3 * res[g][2].cpu / len(res[g][0])) for g in GRADS}
    log("LPC curve, time per point (wall / CPU): " + ", ".join(f"{g} {w:.1f} / {c:.1f} ms" for g, (w, c) in per.items())
        + f"; fd/directional CPU {per['fd'][1] / per['directional'][1]:.2f}, "
        f"exact/directional {per['exact'][1] / per['directional'][1]:.2f}")
    log(f"issue 14 floor {FLOOR_MS:.0f} ms/point (3-4 dimensional system): directional "
        f"{per['directional'][1] / FLOOR_MS:.2f}x the floor in CPU ({per['directional'][0] / FLOOR_MS:.2f}x wall)")
    if not a.no_other:
        log("")
        other_curves(1 if a.quick else a.repeat)


if __name__ == "__main__":
    main()
