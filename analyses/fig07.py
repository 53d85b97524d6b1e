"""Fig. 7: k_e = 1, gamma = 1.2: the modes and frequencies f_theta, f_phi, f_psi against eta_in.

Paper (caption and text): TT for eta_in < 5.7484, SW 5.7484-6.127, TB with TT 6.127-6.154, SW+TB
6.154-6.219, TB with TT above 6.219; Sync SW 0:2:1 from 6.094 to 6.154.

Two methods: (1) the edges of the locked orbits located by continuation (bifurc.periodic.continue_cycle:
the TT orbit's torus bifurcation NS, the 0:2:1 and 1:1 orbits' folds/torus points); (2) a sweep of
bifurc.scan.capsule_modes with every change of label bisected (to 2e-4 in eta_in, 1e-3 with --quick).
"""
import numpy as np

from _paper import QUICK, Figure

import bifurc
from bifurc.periodic import CycleGuess, CycleProblem, continue_cycle, solve_cycle
from bifurc.scan.classify import ClassifyOptions
from bifurc.scan.executors import ProcessExecutor
from bifurc.scan.modes import capsule_modes
from bifurc.scan.phase_diagram import evaluate_point

P = {"k_e": 1.0, "gamma": 1.2}
OPTS = ClassifyOptions(transient=500.0, T=1000.0)


def _task(eta, i):
    return {"key": (i, 0), "model": "capsule", "params": {**bifurc.load_model("capsule").defaults, **P, "eta_in": eta},
            "axes": ("eta_in", "gamma"), "names": "capsule", "starts": None,
            "options": {f: getattr(OPTS, f) for f in OPTS.__dataclass_fields__}}


def _edges(fig, m, eta, rng, what):
    """Special points of the stable orbit at eta continued over rng."""
    cl = capsule_modes(m, {**P, "eta_in": eta}, options=OPTS)
    a = cl.attractors[0]
    if "period" not in a.evidence:
        return cl.label, []
    pr = CycleProblem(m, {**P, "eta_in": eta}, a.evidence["winding"])
    orb = solve_cycle(pr, CycleGuess(a.x, a.evidence["period"]))
    br = continue_cycle(pr, orb, "eta_in", lam_range=rng, ds=0.005, ds_max=0.01, max_points=200)
    return cl.label, [(s.kind, float(s.lam)) for s in br.special_points if s.kind != "EP"]


def main():
    fig = Figure("fig07", "k_e = 1, gamma = 1.2: modes against eta_in")
    m = bifurc.load_model("capsule")
    lab, sps = _edges(fig, m, 5.6, (5.5, 5.9), "TT")
    ns = [v for k, v in sps if k == "NS"]
    fig.rec("TT/SW transition eta_in", 5.7484, ns[0] if ns else "none",
            f"NS (torus bifurcation) of the TT orbit ({lab}) continued in eta_in")
    lab, sps = _edges(fig, m, 6.12, (6.05, 6.2), "0:2:1")
    fig.rec("Sync SW 0:2:1 region", "6.094 - 6.154", "; ".join(f"{k} {v:.5f}" for k, v in sps) or "none",
            f"special points of the {lab} orbit continued in eta_in (fixed winding)")
    lab, sps = _edges(fig, m, 6.14, (6.1, 6.25), "1:1")
    fig.rec("TB with TT (Sync 1:1) region", "6.127 - 6.154", "; ".join(f"{k} {v:.5f}" for k, v in sps) or "none",
            f"special points of the {lab} orbit continued in eta_in (fixed winding)")
    # Fig. 8: the trajectories' modes
    for eta, label in ((5.748, "TT"), (5.7486, "SW (unsynchronized)"), (5.75, "SW"), (6.12, "Sync SW 0:2:1"),
                       (6.14, "TB, Sync 1:1")):
        cl = capsule_modes(m, {**P, "eta_in": eta}, options=OPTS)
        fig.rec(f"Fig. 8 mode at eta_in = {eta:g}", label, cl.label, "bifurc.scan.capsule_modes (two starts)")
    # the sweep, every label change bisected
    etas = np.round(np.arange(5.65, 6.35 + 1e-9, 0.05 if QUICK else 0.025), 6)
    tol = 1e-3 if QUICK else 2e-4
    res = {}
    with ProcessExecutor() as ex:
        for t, r in ex.run(evaluate_point, [_task(e, i) for i, e in enumerate(etas)]):
            res[float(t["params"]["eta_in"])] = r
        changes = []
        pairs = [(a, b) for a, b in zip(etas[:-1], etas[1:]) if res[float(a)]["label"] != res[float(b)]["label"]]
        while pairs:
            nxt = []
            tasks = [_task(0.5 * (a + b), i) for i, (a, b) in enumerate(pairs)]
            for t, r in ex.run(evaluate_point, tasks):
                res[float(t["params"]["eta_in"])] = r
            for a, b in pairs:
                c = 0.5 * (a + b)
                la, lb, lc = res[float(a)]["label"], res[float(b)]["label"], res[float(c)]["label"]
                for lo, hi, l1, l2 in ((a, c, la, lc), (c, b, lc, lb)):
                    if l1 != l2:
                        (nxt if hi - lo > tol else changes).append((lo, hi) if hi - lo > tol else (lo, hi, l1, l2))
            pairs = nxt
    changes.sort()
    for lo, hi, l1, l2 in changes:
        fig.rec(f"label change {l1} -> {l2}", "(see caption)", 0.5 * (lo + hi),
                f"capsule_modes sweep, bisected to {hi - lo:.1e}")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    xs = sorted(res)
    f, ax = plt.subplots(figsize=(7, 4))
    for key, style in (("f_theta", "k-"), ("f_phi", "b--"), ("f_psi", "r:")):
        ys = []
        for x in xs:
            ev = res[x]["evidence"]["attractors"][0]["evidence"]
            ys.append(np.nan if ev.get(key) is None else ev[key])
        ax.plot(xs, ys, style, marker=".", ms=3, label=key)
    for v in (5.7484, 6.094, 6.127, 6.154, 6.219):
        ax.axvline(v, color="0.7", lw=0.6)
    ax.set_xlabel("eta_in")
    ax.set_ylabel("rotations per shear unit")
    ax.set_title("Fig. 7c recomputed (k_e=1, gamma=1.2); grey: the paper's transitions", fontsize=8)
    ax.legend(fontsize=8)
    f.tight_layout()
    f.savefig(fig.path(".png"), dpi=110)
    return fig.done()


if __name__ == "__main__":
    main()
