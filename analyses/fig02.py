"""Fig. 2: the free-energy potential F(alpha_D) at phi = 0 and pi/2 (k_e = 0, 10; k3 = 0, 1).

Paper values checked (text of Secs. II-III, MODEL.md "Checks"): the shrinkage barrier
F(0) - F(alpha_0) = 0.97 at k_e = 1 (0.919 bending + 0.053 shear), the phi-rotation barrier 0.21 at
phi = pi/2 (k_e = 1), and k_e^c = 8.2 above which F(alpha, 0) has no minimum at alpha < 0.
"""
import numpy as np
from scipy.optimize import brentq, minimize_scalar

from _paper import Figure

import bifurc


def F(m, a, phi, k_e, k3=0.0):
    return m.output_values([a, 0.0, phi], {"k_e": k_e, "k3": k3})["F"]


def main():
    fig = Figure("fig02", "free-energy potential F(alpha_D)")
    m = bifurc.load_model("capsule")
    a0 = 0.325
    # the prolate minimum and the barriers at k_e = 1
    amin = minimize_scalar(lambda a: F(m, a, 0.0, 1.0), bounds=(0.2, 0.35), method="bounded").x
    fig.rec("shrinkage barrier F(0) - F(min), k_e = 1", 0.97, F(m, 0.0, 0.0, 1.0) - F(m, amin, 0.0, 1.0),
            "model outputs F, bounded minimisation in alpha")
    # phi rotation at fixed shape (alpha at the prolate minimum): F(amin, pi/2) - F(amin, 0)
    fixed = F(m, amin, np.pi / 2, 1.0) - F(m, amin, 0.0, 1.0)
    path = [minimize_scalar(lambda a: F(m, a, ph, 1.0), bounds=(0.0, 0.355), method="bounded").fun
            for ph in np.linspace(0, np.pi / 2, 91)]
    fig.rec("phi-rotation barrier at phi = pi/2, k_e = 1", 0.21, fixed,
            "F(alpha_min, pi/2) - F(alpha_min, 0), shape held at the prolate minimum",
            f"with alpha relaxed in [0, alpha_max] at each phi: {max(path) - path[0]:.3f} (a path through "
            "alpha < 0, the oblate side, would cross at about half of it)")
    # k_e^c: the local minimum of F(alpha, 0) at alpha < 0 merges with the saddle
    def has_negative_min(k):
        a = np.linspace(-0.355, -0.001, 4000)
        f = np.array([F(m, v, 0.0, k) for v in a])
        return bool(np.any((f[1:-1] < f[:-2]) & (f[1:-1] < f[2:])))
    lo, hi = 1.0, 20.0
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if has_negative_min(mid) else (lo, mid)
    fig.rec("k_e^c (no minimum of F(alpha, 0) at alpha < 0 above it)", 8.2, 0.5 * (lo + hi),
            "bisection on the existence of a local minimum (4000-point grid)")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    a = np.linspace(-0.355, 0.355, 600)
    fig_, ax = plt.subplots(figsize=(6, 4))
    for k_e, k3, ls in ((0.0, 0.0, "-"), (10.0, 0.0, "--"), (10.0, 1.0, ":")):
        ax.plot(a, [F(m, v, 0.0, k_e, k3) for v in a], "k" + ls, label=f"k_e={k_e:g}, k3={k3:g}")
    ax.axvline(0, color="0.8", lw=0.5)
    ax.set_xlabel("alpha_D  (F(-alpha, 0) = F(alpha, pi/2))")
    ax.set_ylabel("F* at phi = 0")
    ax.set_title("Fig. 2 recomputed; paper: barrier 0.97 (k_e=1), k_e^c = 8.2", fontsize=9)
    ax.legend(fontsize=8)
    fig_.tight_layout()
    fig_.savefig(fig.path(".png"), dpi=110)
    return fig.done()


if __name__ == "__main__":
    main()
