"""Benchmark: rotation numbers (weighted vs plain averages), the capsule's staircase, its tongue map.

1. Error against time of both estimators of a frequency ratio
   - on a quasi-periodic capsule state (eta_in = 5, k_e = 1, gamma = 0.045, after a transient
     of 5000): the limit is the weighted average over 4x the longest window; the weighted windows
     every 250 time units from 2000 to 8000 (its error oscillates about 1e-10 up to T ~ 5300 there:
     the first T after which every window is within 1e-10 is what counts); plain averaging's error
     envelope c/T is taken over every window length of one trajectory in the timed windows' range
     (the timed windows alone sample its peaks coarsely), and the time it needs for 1e-6 is c/1e-6
     times its measured cost per unit time (extrapolated, said so in the table);
   - on the Kuramoto pair (omega1, omega2, K) = (1, 1.5, 0.1), a torus flow whose rotation
     number is known in closed form: ((w1 + w2)/2 - s)/((w1 + w2)/2 + s), s = sqrt(dw^2 - 4K^2)/2.
   Floor (issue 9): the weighted average within 1e-10 in at least 1000x less time than plain
   averaging needs for 1e-6.
2. The capsule's staircase over gamma in [0.02, 0.075] (eta_in = 5, k_e = 1, ratios up to 2),
   every edge a located fold (LPC): wall and CPU time (the machine is shared), and the edges alone
   (fold location from converged orbits). Floor: 20 s on 2 cores.
3. The tongue map of the paper's Fig. 9 (k_e, gamma) at eta_in = 5 (skipped with --quick):
   total time (wall and CPU; the staircase's and the edges' parts), and points per second per
   edge curve: each curve's computed points over its own CPU time (the points past a cusp that
   the walk computes before it stops count too), and all curves' points over their summed time;
   the GR edges (where the locked orbit grazes alpha = 0, past the fold edges' ends) from
   :func:`graze_seeds`: points, CPU time, span in k_e and ends.

Usage: ``python analyses/bench/rotation.py [--quick] [--out DIR]``; ``run(quick)`` returns the report
section of ``bifurc bench`` (``measure(quick)`` the table, a list of dicts, and the estimator rows).
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", ".."))

from bifurc import load_model  # noqa: E402
from bifurc.rotation import AverageOptions, RotationOptions, frequencies  # noqa: E402
from bifurc.rotation.locking import rotation  # noqa: E402
from bifurc.rotation.staircase import StaircaseOptions, locate_edges, staircase  # noqa: E402

CAPSULE = {"eta_in": 5.0, "k_e": 1.0, "gamma": 0.045}
KURAMOTO = {"omega1": 1.0, "omega2": 1.5, "K": 0.1}


def _ratio(fr, a, b):
    return abs(fr.frequencies[a]) / abs(fr.frequencies[b])


def _timed(fn, repeat):
    """(median CPU seconds, median wall seconds, last result) after a warm-up run: CPU time is what
    compares on a machine shared with other work."""
    fn()
    cs, ws, out = [], [], None
    for _ in range(repeat):
        c0, w0 = time.process_time(), time.perf_counter()
        out = fn()
        cs.append(time.process_time() - c0)
        ws.append(time.perf_counter() - w0)
    return float(np.median(cs)), float(np.median(ws)), out


def plain_envelope(model, params, x0, angles, ref, T_lo, T_hi, n=4000):
    """``c = max_T |plain ratio over T - ref| * T`` over ``n`` window lengths in ``[T_lo, T_hi]``.

    The plain error oscillates in ``T`` under an envelope ``c/T`` (the angles' oscillation over the
    window's ends); a few timed windows sample it coarsely and put ``c`` low (the T needed for 1e-6
    too short, plain averaging too fast). Every window length from one trajectory (the plain estimate
    over ``T`` is the lifts' change over ``T``) finds the envelope's peaks.
    """
    from bifurc.backends import get_backend
    a, b = (model.state_index(v) for v in angles)
    Ts = np.linspace(T_lo, T_hi, n)
    tr = get_backend(model).trajectory(np.asarray(x0, float), (0.0, T_hi), model.param_vector(params),
                                       t_eval=np.concatenate([[0.0], Ts]), tol=1e-15)
    X = np.asarray(tr.x)
    da = (X[1:, a] - X[0, a]) / model.angles[angles[0]]
    db = (X[1:, b] - X[0, b]) / model.angles[angles[1]]
    err = np.abs(np.abs(da) / np.abs(db) - ref)
    return float(np.max(err * Ts)), Ts, err


def estimators(name, model, params, x0, angles, truth, Ts_w, Ts_p, repeat):
    """Rows (estimator, T, cpu seconds, wall seconds, error) and the summary row of one case.

    Weighted: the smallest window whose error and every longer window's are <= 1e-10. Plain: its
    error oscillates under an envelope c/T, c from every window length in the timed windows' range
    (:func:`plain_envelope`); the T it needs for 1e-6 is c/1e-6, its cost that T times its measured
    CPU cost per unit time (extrapolated unless a measured window already reached 1e-6 with all
    longer ones).
    """
    rows = []
    a, b = angles
    ref = truth
    if ref is None:  # the limit: the weighted average over a window 4x the longest
        fr = frequencies(model, params, x0, angles=angles, options=AverageOptions(T=4 * max(Ts_w), transient=0.0))
        ref = _ratio(fr, a, b)
    for est, Ts in (("weighted", Ts_w), ("plain", Ts_p)):
        for T in Ts:
            opts = AverageOptions(T=T, transient=0.0, estimator=est)
            cpu, wall, fr = _timed(lambda: frequencies(model, params, x0, angles=angles, options=opts), repeat)
            rows.append({"case": name, "estimator": est, "T": T, "seconds": cpu, "wall_seconds": wall,
                         "error": abs(_ratio(fr, a, b) - ref), "error_bar": max(fr.errors[a], fr.errors[b])})

    def first_below(rr, tol):
        rr = sorted(rr, key=lambda r: r["T"])
        for i, r in enumerate(rr):
            if all(x["error"] <= tol for x in rr[i:]):
                return r
        return None
    w = first_below([r for r in rows if r["estimator"] == "weighted"], 1e-10)
    p = [r for r in rows if r["estimator"] == "plain"]
    c_timed = float(max(r["error"] * r["T"] for r in p))
    c_dense, _, _ = plain_envelope(model, params, x0, angles, ref, min(Ts_p), max(Ts_p))
    c = max(c_timed, c_dense)
    rate = float(np.median([r["seconds"] / r["T"] for r in p]))
    T6 = c / 1e-6
    m6 = first_below(p, 1e-6)
    t_plain = m6["seconds"] if m6 else rate * T6
    t_w = w["seconds"] if w else float("nan")
    summary = {"case": name, "weighted_T_for_1e-10": w["T"] if w else None, "weighted_cpu_s_for_1e-10": t_w,
               "weighted_wall_s_for_1e-10": w["wall_seconds"] if w else float("nan"),
               "plain_envelope_c": c, "plain_envelope_c_timed_windows": c_timed,
               "plain_T_for_1e-6": m6["T"] if m6 else T6,
               "plain_cpu_s_for_1e-6": t_plain, "plain_1e-6_measured": bool(m6),
               "ratio": t_plain / t_w if w else float("nan"), "floor": 1000.0, "reference": ref,
               "reference_is_closed_form": truth is not None}
    return rows, summary


def capsule_state(model):
    fr = frequencies(model, CAPSULE, None, options=AverageOptions(T=10.0, transient=5000.0, estimator="plain"))
    return fr.x_end  # (the state after the transient; the short window moves it by 10 time units)


def staircase_case(model, quick):
    opts = StaircaseOptions(rotation=RotationOptions(average=AverageOptions(T=4000.0, transient=5000.0), max_q=2),
                            max_samples=40)
    w0, c0 = time.perf_counter(), time.process_time()
    st = staircase(model, {"eta_in": 5.0, "k_e": 1.0}, "gamma", (0.02, 0.075), options=opts)
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    edges = [(pl, side) for pl in st.plateaus for side in ("lo", "hi")]
    inner = [(pl, s) for pl, s in edges if (s == "lo" and pl.lo > 0.02) or (s == "hi" and pl.hi < 0.075)]
    folds = sum(1 for pl, s in inner if (pl.lo_end if s == "lo" else pl.hi_end) == "fold")
    # the edges alone, from the converged orbits of the three tongues 2:1, 1:1, 1:2
    tongue = [pl for pl in st.plateaus if (pl.p, pl.q) in ((2, 1), (1, 1), (1, 2))]
    w1, c1 = time.perf_counter(), time.process_time()
    for pl in tongue:
        locate_edges(model, pl.locked, "gamma", (0.02, 0.075))
    e_wall, e_cpu = time.perf_counter() - w1, time.process_time() - c1
    return st, {"case": "capsule staircase gamma in [0.02, 0.075] (max_q 2)", "samples": len(st.samples),
                "plateaus": [f"{pl.p}:{pl.q} [{pl.lo:.8g}, {pl.hi:.8g}]" for pl in st.plateaus],
                "inner_edges": len(inner), "inner_edges_located_as_folds": folds, "wall_s": wall, "cpu_s": cpu,
                "floor_s": 20.0, "edges_of_2:1_1:1_1:2_from_orbits_wall_s": e_wall,
                "edges_of_2:1_1:1_1:2_from_orbits_cpu_s": e_cpu, "auto07p_reference_s": 2.2}


#: the tongue map of Fig. 9: the plane, the staircase's options, the edges' options
TONGUE_PLANE = {"x": "k_e", "x_range": (0.0, 10.0), "y": "gamma", "y_range": (0.015, 0.4), "at": 1.0}


def graze_seeds():
    """Where the map's GR edges start (no folds: the locked orbit grazes alpha = 0 and its winding switches):
    the 1:0 orbit at k_e = 10 continued up in gamma to its graze (the direct 1:0 | 0:1 boundary, 0.31480),
    and the 1:1 orbit at k_e = 8 continued up to the 1:1 region's upper graze (gamma 0.28048)."""
    from bifurc.rotation.graze_edges import GrazeSeed
    return (GrazeSeed(10.0, 0.305, 1, (0.3, 0.3, 0.0)), GrazeSeed(8.0, 0.26, 1, (0.3, 0.3, 0.0)))


#: GR curves' steps: the bench's full curves; analyses/fig09.py traces the first seed's only, coarser
GRAZE_STEPS = {"max_points": 40, "ds": 0.2, "ds_max": 0.4}


def tongue_map(model, grazes=None, graze_steps=None):
    """The tongue map of Fig. 9 (analyses/fig09.py draws the same): a staircase over gamma at
    k_e = 1 (ratios up to 2), each plateau's edges traced in (k_e, gamma); and the GR edges of
    ``grazes`` (default :func:`graze_seeds`, with :data:`GRAZE_STEPS`)."""
    from bifurc.rotation.tongues import TongueOptions, tongues
    so = StaircaseOptions(rotation=RotationOptions(average=AverageOptions(T=4000.0, transient=5000.0), max_q=2),
                          max_samples=40)
    P = TONGUE_PLANE
    return tongues(model, {"eta_in": 5.0, "k_e": P["at"]}, P["x"], P["x_range"], P["y"], P["y_range"],
                   options=TongueOptions(staircase=so, max_points=60, step=0.01, min_step=3e-4),
                   grazes=graze_seeds() if grazes is None else grazes,
                   graze_steps=GRAZE_STEPS if graze_steps is None else graze_steps)


def tongue_case(model):
    w0, c0 = time.perf_counter(), time.process_time()
    tm = tongue_map(model)
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    curves = [(t, side, e) for t in tm.tongues for side, e in zip(("lo", "hi"), t.edges) if len(e.points)]
    per = {f"{t.p}:{t.q} {side}": {"points": e.computed, "cpu_s": round(e.cpu_seconds, 2),
                                    "points_per_cpu_s": round(e.computed / max(e.cpu_seconds, 1e-9), 2),
                                    "ends": [f"{d['direction']}: {d['type']}" for d in e.ends]}
           for t, side, e in curves}
    pts = sum(e.computed for _, _, e in curves)
    e_cpu = sum(e.cpu_seconds for _, _, e in curves)
    e_wall = sum(e.seconds for _, _, e in curves)
    gr_cpu = sum(g["edge"].cpu_seconds for g in tm.grazes)
    return tm, {"case": "tongue map (k_e, gamma) at eta_in = 5 (Fig. 9), k_e in [0, 10], gamma in [0.015, 0.4]",
                "tongues": [f"{t.p}:{t.q}" for t in tm.tongues], "edge_curves": len(curves), "points": pts,
                "wall_s": wall, "cpu_s": cpu, "staircase_cpu_s": cpu - e_cpu - gr_cpu, "edges_cpu_s": e_cpu, "gr_edges_cpu_s": gr_cpu,
                "edges_wall_s": e_wall, "points_per_cpu_s_per_curve": pts / max(e_cpu, 1e-9),
                "points_per_wall_s_per_curve": pts / max(e_wall, 1e-9), "curves": per,
                "ends": {f"{t.p}:{t.q}": [f"{d['edge']} {d['direction']}: {d['type']} at {d['at']}"
                                          for d in t.ends] for t in tm.tongues},
                "gr_edges": [{"between": [g["seed"]["before"], g["seed"]["after"]], "seed_graze": g["seed"]["at"],
                              "points": g["edge"].computed, "cpu_s": round(g["edge"].cpu_seconds, 2),
                              "points_per_cpu_s": round(g["edge"].computed / max(g["edge"].cpu_seconds, 1e-9), 3),
                              "x_span": [float(g["edge"].points[0, 0]), float(g["edge"].points[-1, 0])]
                              if len(g["edge"].points) else None,
                              "ends": [f"{d['direction']}: {d['type']} at {d['at']} ({d['message'][-120:]})"
                                       for d in g["edge"].ends]} for g in tm.grazes]}


def run(quick: bool = False, out_dir=None):
    """The report section of ``bifurc bench`` (a :class:`bifurc.bench.Section`): the table of :func:`measure`
    as case/numbers rows, and both estimators' error against CPU time as a work-precision figure."""
    from bifurc.bench import Section, Table, WorkPrecision
    table, rows = measure(quick, out_dir)
    sec = Section("Rotation numbers, the capsule's staircase, its tongue map", notes=[__doc__.split("\n\n")[1]])
    sec.tables.append(Table("rotation", ("case", "numbers"),
                            [(r["case"], ", ".join(f"{k} = {v:.4g}" if isinstance(v, float) else f"{k} = {v}"
                                                   for k, v in r.items() if k != "case")) for r in table]))
    sec.figures.append(WorkPrecision("estimators", "frequency ratio: weighted vs plain averages",
                                     {f"{r['case']}: {r['estimator']}": [] for r in rows},
                                     xlabel="CPU seconds (integration of the window)",
                                     ylabel="error of the frequency ratio"))
    for r in rows:
        sec.figures[0].series[f"{r['case']}: {r['estimator']}"].append((r["seconds"], r["error"]))
    return sec


def measure(quick: bool = False, out_dir=None):
    """Run the benchmark; returns the table (list of dicts) and the estimator rows, and writes
    rotation.md/.json/.png."""
    model = load_model("capsule")
    x_cap = capsule_state(model)
    repeat = 1 if quick else 3
    table = []
    rows_c, sum_c = estimators("capsule gamma = 0.045 (quasi-periodic)", model, CAPSULE, x_cap, ("theta", "phi"),
                               None, list(np.arange(2000.0, 8001.0, 250.0)),
                               list(np.linspace(4000.0, 32000.0, 8 if quick else 15)), repeat)
    w1, w2, K = KURAMOTO["omega1"], KURAMOTO["omega2"], KURAMOTO["K"]
    s = np.sqrt((w2 - w1) ** 2 - 4 * K ** 2) / 2
    truth = ((w1 + w2) / 2 - s) / ((w1 + w2) / 2 + s)
    km = load_model("coupled_phases")
    rows_k, sum_k = estimators("Kuramoto pair (closed form)", km, KURAMOTO, [0.0, 0.0], ("th1", "th2"), truth,
                               [100.0, 200.0, 300.0, 400.0, 600.0, 800.0], list(np.linspace(1000.0, 16000.0, 6)), repeat)
    table += [sum_c, sum_k]
    st, row = staircase_case(model, quick)
    table.append(row)
    tm = None
    if not quick:
        tm, row = tongue_case(model)
        table.append(row)
    out = os.path.join(os.path.dirname(__file__), "out") if out_dir is None else out_dir
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "rotation.json"), "w") as fh:
        json.dump({"table": table, "estimator_rows": rows_c + rows_k}, fh, indent=1, default=str)
    with open(os.path.join(out, "rotation.md"), "w") as fh:
        fh.write("| case | numbers |\n|---|---|\n")
        for r in table:
            fh.write(f"| {r['case']} | " + ", ".join(f"{k} = {v:.4g}" if isinstance(v, float) else f"{k} = {v}"
                                                     for k, v in r.items() if k != "case") + " |\n")
    _plot(rows_c + rows_k, os.path.join(out, "rotation.png"))
    from bifurc.rotation.plots import plot_staircase, plot_tongues
    plot_staircase(st, os.path.join(out, "rotation_staircase.png"))
    if tm is not None:
        plot_tongues(tm, os.path.join(out, "rotation_tongues.png"))
    return table, rows_c + rows_k


def _plot(rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4))
    for case in sorted({r["case"] for r in rows}):
        for est, mk in (("weighted", "o-"), ("plain", "s--")):
            rr = [r for r in rows if r["case"] == case and r["estimator"] == est]
            ax.loglog([r["seconds"] for r in rr], [max(r["error"], 1e-17) for r in rr], mk, label=f"{case}: {est}")
    ax.set_xlabel("CPU seconds (integration of the window)")
    ax.set_ylabel("error of the frequency ratio")
    ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer windows and repeats, no tongue map")
    ap.add_argument("--out", default=None, help="output folder (default analyses/bench/out)")
    args = ap.parse_args(argv)
    table, _ = measure(args.quick, args.out)
    for r in table:
        print(json.dumps(r, default=str))
    return 0


if __name__ == "__main__":
    sys.exit(main())
