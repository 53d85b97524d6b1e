"""Fig. 6e: k_e = 1, eta_in = 6, gamma = 0.95: the return map of phi at crossings of theta = 0 (mod pi)
with alpha > 0.2 (downward), and the modes at gamma = 0.85, 0.95, 1.05 (Figs. 6b-d).

Paper: 0.85 TB accompanied by TT phi rotation; 0.95 coexistence of TB and SW (one attractor mixing
them: the paper's SW+TB); 1.05 SW.
"""
import numpy as np

from _paper import QUICK, Figure

from bifurc.maps.return_maps import return_map
from bifurc.maps.options import ReturnMapOptions
from bifurc.scan.modes import capsule_modes


def main():
    fig = Figure("fig06e", "k_e = 1, eta_in = 6: return map of phi at gamma = 0.95")
    p = {"k_e": 1.0, "eta_in": 6.0, "gamma": 0.95}
    n = 150 if QUICK else 600
    rm = return_map("capsule", "theta=0,alpha>0.2,down", "phi", x0=[0.3, 0.3, 0.0], params=p,
                    options=ReturnMapOptions(n=n, transient=500.0))
    v = np.asarray(rm.values, float)
    pairs = np.asarray(rm.pairs, float)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    f, ax = plt.subplots(figsize=(4.5, 4.5))
    ax.plot(pairs[:, 0], pairs[:, 1], "k.", ms=2)
    lo, hi = float(rm.lo), float(rm.lo) + float(rm.period)
    ax.plot([lo, hi], [lo, hi], "k--", lw=0.7)
    ax.set_xlabel("phi_n")
    ax.set_ylabel("phi_{n+1}")
    ax.set_title("Fig. 6e recomputed: theta = 0, alpha > 0.2 (k_e=1, eta=6, gamma=0.95)", fontsize=8)
    f.tight_layout()
    f.savefig(fig.path(".png"), dpi=110)
    fig.rec("return map points at gamma = 0.95", "(figure)", int(len(v)), "bifurc.maps.return_map, Taylor integrator")
    for g, label in ((0.85, "TB with TT"), (0.95, "SW+TB"), (1.05, "SW")):
        cl = capsule_modes("capsule", {**p, "gamma": g})
        fig.rec(f"mode at gamma = {g:g}", label, cl.label, "bifurc.scan.capsule_modes (two starts)")
    return fig.done()


if __name__ == "__main__":
    main()
