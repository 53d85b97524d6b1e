"""Fig. 4: the k_e = 1 phase diagram (eta_in, gamma) with its enlargements: (a) the synchronized
region, (b) high eta_in, (c) low gamma.

Paper (text): the diagram splits into a high-shear region (gamma >~ 0.8, panels a-b: TT, SW, Sync
SW 0:2:1, TB with TT, SW+TB, with synchronized slits) and a low-shear region (gamma <~ 0.1, panel
c: TB with no TT below ~0.02, the Devil's staircase, TT above gamma_tt; the values on the line
eta_in = 5 are checked in fig05.py, those on gamma = 1.2 in fig07.py).

Computed: bifurc.scan.phase_diagram on coarse quadtrees, one per panel (the 10-minute floor of
analyses/paper.py allows no finer at k_e = 1, where points on tori cost 2-5 s each); panel (a)
also carries the edges located by continuation on gamma = 1.2 (fig07.py's values, as crosses).
"""
from _paper import QUICK, Figure, diagram

from bifurc.scan.classify import ClassifyOptions

K = {"k_e": 1.0}
OPTS = ClassifyOptions(transient=200.0, T=300.0)


def main():
    fig = Figure("fig04", "k_e = 1 phase diagram (eta_in, gamma), enlargements (a)-(c)")
    res = 5 if QUICK else 9
    diagram(fig, K, "eta_in", (5.5, 8.0), "gamma", (0.8, 2.0), resolution=res, options=OPTS, suffix="b_high",
            title="Fig. 4b recomputed (k_e = 1, high eta_in)",
            paper_labels="TT, SW, Sync SW 0:2:1, TB with TT (Sync 1:1 and slits), SW+TB",
            reference=[("paper, gamma = 1.2: 5.7484, 6.094, 6.127, 6.154, 6.219", [5.7484, 6.094, 6.127, 6.154, 6.219],
                        [1.2] * 5)])
    diagram(fig, K, "eta_in", (3.0, 8.0), "gamma", (0.01, 0.1), resolution=res, options=OPTS, suffix="c_low",
            title="Fig. 4c recomputed (k_e = 1, low gamma)",
            paper_labels="TB with no TT, TB with TT (synchronized p:q), TT",
            reference=[("paper, eta_in = 5: 0.02, 0.05 (1:2), 0.068", [5, 5, 5], [0.02, 0.05, 0.068])])
    if not QUICK:
        diagram(fig, K, "eta_in", (6.0, 6.3), "gamma", (1.0, 1.5), resolution=5, options=OPTS, suffix="a_sync",
                title="Fig. 4a recomputed (k_e = 1, synchronized region)",
                paper_labels="SW, Sync SW 0:2:1, TB with TT (Sync 1:1), SW+TB",
                reference=[("paper, gamma = 1.2: 6.094, 6.127, 6.154, 6.219", [6.094, 6.127, 6.154, 6.219], [1.2] * 4)])
    return fig.done()


if __name__ == "__main__":
    main()
