"""Fig. 9: the tongue map in (k_e, gamma) at eta_in = 5, next to the paper's statements.

Paper: at eta_in = 5, "TB with no TT" (1:0) below, TT (0:1) above, the 1:2, 1:1 and 2:1 regions
between (shown at k_e = 5 among others); the transition from 1:0 to 0:1 is direct for k_e > 9.

Computed (bifurc.rotation.tongues, the map of analyses/bench/rotation.py): the staircase over gamma
at k_e = 1 (ratios up to 2, every plateau edge a located LPC), each edge traced as the LPC curve of
its p:q orbit in (k_e, gamma) to an identified end (a cusp of the fold curve, the orbit reaching
alpha = 0 where its winding changes, a bound). The tongues at k_e = 5 are read off the traced edges
(the crossings of k_e = 5), not sampled. A staircase at k_e = 10 (a bar on the map) gives the
direct transition, with the least |alpha| of the orbits on both sides of it; the boundary there is
a GR edge (the 1:0 orbit grazes alpha = 0 and turns into the 0:1 orbit), traced from k_e = 10 to lower
k_e as the orbit's grazing curve (coarse steps here, in full in the bench).
"""
import importlib.util
import time

import numpy as np
from _paper import HERE, QUICK, Figure

from bifurc import load_model
from bifurc.rotation import AverageOptions, RotationOptions
from bifurc.rotation.edge_ends import orbit_singularity
from bifurc.rotation.plots import plot_tongues
from bifurc.rotation.staircase import StaircaseOptions, staircase


def _bench():
    spec = importlib.util.spec_from_file_location("bench_rotation", HERE / "bench" / "rotation.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


#: steps of the figure's GR curve (k_e from 10 down, ~0.7 s CPU per point)
FIG_GRAZE_STEPS = {"max_points": 18, "ds": 0.4, "ds_max": 0.4}


def crossings(points, x0):
    """The y values where the polyline ``points`` (k, 2) crosses x = x0 (linear between points)."""
    P = np.asarray(points, float).reshape(-1, 2)
    out = []
    for a, b in zip(P[:-1], P[1:]):
        if (a[0] - x0) * (b[0] - x0) <= 0 and a[0] != b[0]:
            out.append(float(a[1] + (b[1] - a[1]) * (x0 - a[0]) / (b[0] - a[0])))
    return out


def _min_alpha(model, res):
    if res.orbit is None or not hasattr(res.orbit, "mesh"):
        return float("nan")
    u = np.concatenate([np.asarray(res.orbit.x0, float), [res.orbit.period]])
    return orbit_singularity(model, u, res.orbit.p).get("min_abs", {}).get("alpha", float("nan"))


def _edge_orbits(model, sk):
    """For each plateau edge that is not a located fold, the least |alpha| on the locked orbit of the
    plateau's sample nearest that edge (a tiny one: the orbit passes alpha = 0 there)."""
    out = []
    for p in sk.plateaus:
        for side, end, edge in (("lower", p.lo_end, p.lo), ("upper", p.hi_end, p.hi)):
            if end == "fold" or end == "bound":
                continue
            inside = [s for s in sk.samples if s.main.locked and s.main.ratio == (p.p, p.q) and p.lo <= s.value <= p.hi]
            if not inside:
                continue
            s = min(inside, key=lambda s: abs(s.value - edge))
            out.append(f"{p.p}:{p.q} {side} edge ({end}): least |alpha| {_min_alpha(model, s.main):.2e} on the "
                       f"orbit at {s.value:.5f}")
    return out


def main():
    fig = Figure("fig09", "eta_in = 5: the tongue map in (k_e, gamma)")
    model = load_model("capsule")
    c0 = time.process_time()
    bench = _bench()
    # the GR edge of the 1:0 | 0:1 boundary only, in coarse steps (the bench traces it and the 1:1
    # region's upper GR edge in full: ~4 s CPU per point of the latter, over this figure's budget)
    tm = bench.tongue_map(model, grazes=bench.graze_seeds()[:1], graze_steps=FIG_GRAZE_STEPS)
    cpu_map = time.process_time() - c0
    by = {(t.p, t.q): t for t in tm.tongues}
    st = tm.staircase
    fig.rec("k_e = 1: plateaus (p:q [lo, hi] in gamma)", "1:0 below ~0.02, 1:2 at 0.05, 0:1 above 0.068",
            ", ".join(f"{p.p}:{p.q} [{p.lo:.5f}, {p.hi:.5f}]" for p in st.plateaus),
            "staircase at k_e = 1, edges located as LPCs")
    # the tongues at k_e = 5, read off the traced edges
    cells = []
    for t in tm.tongues:
        lo = crossings(t.edges[0].points, 5.0) if len(t.edges[0].points) else [tm.y_range[0]]
        hi = crossings(t.edges[1].points, 5.0) if len(t.edges[1].points) else [tm.y_range[1]]
        if lo and hi:
            cells.append((min(lo), max(hi), t))
    cells.sort(key=lambda c: c[0])
    w21 = [b - a for a, b, t in cells if (t.p, t.q) == (2, 1)]
    fig.rec("k_e = 5: regions between 1:0 and 0:1", "1:2, 1:1, 2:1 (Fig. 9)",
            ", ".join(f"{t.p}:{t.q} [{a:.4f}, {b:.4f}]" for a, b, t in cells if (t.p, t.q) not in ((1, 0), (0, 1))),
            "crossings of k_e = 5 by the traced LPC edges",
            "last round's staircase at k_e = 5 (T = 1000, <= 20 samples) missed the 2:1 tongue"
            + (f", {w21[0]:.4f} wide there" if w21 else ""))
    mids = [t for t in tm.tongues if (t.p, t.q) not in ((1, 0), (0, 1))]
    ends = [(t, e) for t in mids for e in t.ends if e["type"] in ("cusp", "singular orbit") and e["at"]]
    kmax = max((e["at"][0] for _, e in ends), default=float("nan"))
    fig.rec("largest k_e of the 2:1, 1:1, 1:2 tongues", "they give way to a direct 1:0 -> 0:1 transition for k_e > 9",
            kmax, "ends of the traced edges",
            "; ".join(f"{t.p}:{t.q} {e['edge']}: {e['type']} at ({e['at'][0]:.4f}, {e['at'][1]:.4f})" for t, e in ends)
            + ". The edges traced from k_e = 1 end by k_e ~ 6.5 (past them: regions bounded by orbits through "
              "alpha = 0, and fold pieces that a second seed finds, bifurc tongues --at 1,6.8)")
    for key, side in (((1, 0), 1), ((0, 1), 0)):
        if key in by:
            e = by[key].edges[side]
            P = np.asarray(e.points)
            if len(P):
                j = int(np.argmax(P[:, 0]))
                fig.rec(f"{key[0]}:{key[1]} {'upper' if side else 'lower'} edge: its largest k_e", "(Fig. 9)",
                        f"({P[j, 0]:.4f}, {P[j, 1]:.4f})", "traced LPC edge",
                        "; ".join(f"{d['direction']}: {d['type']}" for d in e.ends))
    for g in tm.grazes:
        e, sd = g["edge"], g["seed"]
        P = np.asarray(e.points)
        fig.rec(f"GR edge {sd['before']} -> {sd['after']} (orbit through alpha = 0)",
                "the direct 1:0 -> 0:1 transition (k_e > 9) and its continuation to lower k_e",
                (f"k_e {P[0, 0]:.4f} .. {P[-1, 0]:.4f}, gamma {P[0, 1]:.5f} .. {P[-1, 1]:.5f} ({e.computed} points, "
                 f"{e.cpu_seconds:.1f} s CPU)") if len(P) else "no curve",
                "GR curve (bifurc.periodic.grazing_curve) from the 1:0 orbit's graze at k_e = 10, gamma = "
                f"{sd['at'][1]:.6f}",
                "; ".join(f"{d['direction']}: {d['type']} at ({d['at'][0]:.4f}, {d['at'][1]:.5f})" if d["at"] else
                          f"{d['direction']}: {d['type']}" for d in e.ends)
                + ". Coarse steps here; the bench (analyses/bench/rotation.py) traces it in full and the 1:1 "
                  "region's upper GR edge")
    # a staircase past the traced edges' ends: k_e = 10 (direct transition). (One at k_e = 8, where
    # the 1:1 region lies between edges that are no folds, costs ~40 s more: over this figure's budget.)
    o = StaircaseOptions(rotation=RotationOptions(average=AverageOptions(T=1000, transient=1000), max_q=2),
                         samples=6, max_samples=10 if QUICK else 14, bisections=3)
    marks, cpu_st = [], 0.0
    from bifurc.rotation.plots import _COLORS  # the bars in their tongues' colours
    colors = {(t.p, t.q): _COLORS[i % len(_COLORS)] for i, t in enumerate(tm.tongues)}
    for k_e, rng in ((10.0, (0.29, 0.34)),):
        c1 = time.process_time()
        sk = staircase(model, {"k_e": k_e, "eta_in": 5.0}, "gamma", rng, angles=("theta", "phi"),
                       starts=[[0.3, 0.3, 0.0]], options=o)
        cpu_st += time.process_time() - c1
        pl = {(p.p, p.q): p for p in sk.plateaus}
        mids_k = [p for p in sk.plateaus if (p.p, p.q) not in ((1, 0), (0, 1))]
        for p in sk.plateaus:
            marks.append({"at": (k_e, 0.5 * (p.lo + p.hi)), "span": (p.lo, p.hi), "color": colors.get((p.p, p.q), "k"),
                          "label": "", "text": f"{p.p}:{p.q}"})
        fig.rec(f"k_e = {k_e:g}: plateaus over gamma in {rng}", "direct 1:0 -> 0:1 (k_e > 9)" if k_e > 9 else
                "TB with TT regions between 1:0 and 0:1 (k_e < 9)",
                ", ".join(f"{p.p}:{p.q} [{p.lo:.5f}, {p.hi:.5f}] ({p.lo_end} / {p.hi_end})" for p in sk.plateaus),
                "staircase (T = 1000)", "; ".join(_edge_orbits(model, sk)))
        if k_e > 9 and (1, 0) in pl and (0, 1) in pl and not mids_k:
            below = max((s for s in sk.samples if s.main.locked and s.main.ratio == (1, 0)), key=lambda s: s.value)
            above = min((s for s in sk.samples if s.main.locked and s.main.ratio == (0, 1)), key=lambda s: s.value)
            ma, mb = _min_alpha(model, below.main), _min_alpha(model, above.main)
            fig.rec("k_e = 10: 1:0 -> 0:1 transition", "direct (k_e > 9)",
                    f"direct at gamma = {0.5 * (below.value + above.value):.5f} (bracket [{below.value:.5f}, "
                    f"{above.value:.5f}])", "staircase at k_e = 10",
                    f"least |alpha| on the 1:0 orbit at {below.value:.5f}: {ma:.2e}, on the 0:1 orbit at "
                    f"{above.value:.5f}: {mb:.2e}: no fold; the orbit passes alpha = 0 and turns 1:0 -> 0:1")
    marks.append({"at": (9.9, 0.1), "label": "", "marker": "none",
                  "text": "bar at k_e = 10: a staircase; past the fold edges' ends\nthe edges are orbits through "
                          "alpha = 0 (GR, orange), not folds"})
    plot_tongues(tm, fig.path(".png"), marks=marks)
    fig.rec("time", "-", f"tongue map {tm.seconds:.1f} s wall / {cpu_map:.1f} s CPU, staircase at k_e = 10 "
            f"{cpu_st:.1f} s CPU", "time.perf_counter, time.process_time")
    return fig.done()


if __name__ == "__main__":
    main()
