"""Fig. 3: the fluid vesicle (k_e = 0): phase diagram (eta_in, gamma) and the modes at (6, 1), (6, 1.2), (5, 1).

Computed with bifurc.scan.phase_diagram on the vesicle model (the capsule's (alpha, theta) at
k_e = 0): TT is the equilibrium, its TT/TB boundary the fold curve, TT/SW the Hopf curve (both
traced by continuation); SW/TB (orbits grazing alpha = 0) stays sampled. Paper values: eta_c = 5.27
(the fold as gamma -> 0), the labels at the three example points.
"""
import numpy as np

from _paper import QUICK, Figure

import bifurc
from bifurc.continuation import continue_equilibrium
from bifurc.scan.classify import ClassifyOptions
from bifurc.scan.executors import ProcessExecutor
from bifurc.scan.figure import plot_phase_diagram
from bifurc.scan.modes import capsule_modes
from bifurc.scan.phase_diagram import PhaseDiagramOptions, phase_diagram


def main():
    fig = Figure("fig03", "fluid vesicle phase diagram (eta_in, gamma)")
    m = bifurc.load_model("vesicle")
    b = continue_equilibrium(m, "eta_in", {"eta_in": 1.0, "gamma": 1e-3}, x0=[0.33, 0.5], lam_range=(0.5, 12),
                             ds_max=0.5)
    fig.rec("eta_c (TT saddle-node, gamma -> 0)", 5.27, float(b.points_of("LP")[0].lam),
            "LP of the TT equilibrium continued in eta_in at gamma = 1e-3")
    for (eta, g), label in (((6.0, 1.0), "TB"), ((6.0, 1.2), "SW"), ((5.0, 1.0), "TT")):
        cl = capsule_modes("capsule", {"k_e": 0.0, "eta_in": eta, "gamma": g})
        fig.rec(f"mode at (eta_in, gamma) = ({eta:g}, {g:g})", label, cl.label,
                "bifurc.scan.capsule_modes on the full capsule at k_e = 0 (two starts)")
    res = 9 if QUICK else 17
    opts = PhaseDiagramOptions(resolution=res, coarse=5, classify=ClassifyOptions(transient=300.0, T=400.0))
    with ProcessExecutor() as ex:
        pd = phase_diagram("vesicle", None, "eta_in", (3.0, 9.0), "gamma", (0.05, 2.0), options=opts, executor=ex)
    plot_phase_diagram(pd, fig.path(".png"), title=f"Fig. 3a recomputed (vesicle): {pd.message}",
                       reference=[("paper's example points", [6, 6, 5], [1, 1.2, 1])])
    kinds = {tuple(b["between"]): b["type"] for b in pd.boundaries if b["type"] != "sampled"}
    fig.rec("TT/TB boundary", "fold (saddle-node) curve", kinds.get(("TB", "TT"), "not traced"),
            "phase_diagram: LP located on a differing edge, continued in (eta_in, gamma)")
    fig.rec("TT/SW boundary", "(Hopf) curve", kinds.get(("SW", "TT"), "not traced"),
            "phase_diagram: HB located on a differing edge, continued in (eta_in, gamma)")
    for b in pd.boundaries:
        if b["type"] == "HB":
            P = np.array(b["points"])
            i = int(np.argmin(np.abs(P[:, 1] - 1.2)))
            fig.rec("TT/SW boundary eta_in at gamma ~ 1.2", "(not printed)", float(P[i, 0]),
                    f"Hopf curve point at gamma = {P[i, 1]:.4f}")
    return fig.done()


if __name__ == "__main__":
    main()
