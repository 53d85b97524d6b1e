"""Fig. 7: k_e = 1, gamma = 1.2: the modes and frequencies f_theta, f_phi, f_psi against eta_in.

Paper (caption and text): TT for eta_in < 5.7484, SW 5.7484-6.127, TB with TT 6.127-6.154, SW+TB
6.154-6.219, TB with TT above 6.219; Sync SW 0:2:1 from 6.094 to 6.154.

Two methods: (1) the edges of the locked orbits located by continuation (bifurc.periodic.continue_cycle:
the TT orbit's torus bifurcation NS, the 0:2:1 and 1:1 orbits' folds/torus points); (2) a sweep of
bifurc.scan.capsule_modes with every change of label bisected (to 2e-4 in eta_in, 1e-3 with --quick).
"""
import numpy as np

from _paper import QUICK, Figure, continue_attractor, special, stable_interval, sweep_labels

import bifurc
from bifurc.scan.classify import ClassifyOptions
from bifurc.scan.executors import ProcessExecutor
from bifurc.scan.modes import capsule_modes

P = {"k_e": 1.0, "gamma": 1.2}
OPTS = ClassifyOptions(transient=500.0, T=1000.0)


def _edges(fig, m, eta, rng, what):
    """Special points of the stable orbit at eta continued over rng."""
    lab, _, br = continue_attractor(m, {**P, "eta_in": eta}, "eta_in", rng, options=OPTS, ds=0.005, ds_max=0.01)
    if br is not None and what == "1:1":
        (lo, klo), (hi, khi) = stable_interval(br, eta)
        fig.rec("1:1 region at the TB-SW boundary: width in eta_in (gamma = 1.2)", 0.04, hi - lo,
                f"stable interval of the 1:1 orbit continued in eta_in: [{lo:.5f} ({klo}), {hi:.5f} ({khi})]",
                "the paper does not say at which gamma its 0.04 is read")
    return lab, [(k, v) for k, v, _ in special(br)]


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
    with ProcessExecutor() as ex:
        res, changes = sweep_labels(ex, P, "eta_in", etas, tol, OPTS)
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
