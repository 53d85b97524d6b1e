"""Fig. 11: the phase diagrams (eta_in, gamma) at (a) k_e = 10 and (b) k_e = 100.

Paper (text): with k_e above k_e^c = 8.2 the TB-with-TT region shrinks and vanishes; at k_e = 100
only TT (0:1) and TB with no TT (1:0) remain, theta and phi never rotate together, and the
transition is where the trajectory reaches alpha = 0 (the k_e = 100 caption of the text says
"eta_in = 100", a misprint for k_e = 100: eta_in never exceeds ~10 in the paper's diagrams).

Computed: the two diagrams by bifurc.scan.phase_diagram (coarse quadtrees); at k_e = 100 the
TT/TB boundary located on gamma lines as the grazing (GR) end of the 0:1 orbit continued in eta_in
(drawn as crosses), and the modes found checked for simultaneous rotation.
"""
from _paper import QUICK, Figure, continue_attractor, diagram, special

import bifurc
from bifurc.scan.classify import ClassifyOptions

OPTS = ClassifyOptions(transient=200.0, T=300.0)
BOTH = ("TB with TT", "Sync", "SW+TB")  # names of motions where theta and phi both rotate


def main():
    fig = Figure("fig11", "k_e = 10 and 100 phase diagrams (eta_in, gamma)")
    m = bifurc.load_model("capsule")
    res = 9 if QUICK else 17
    diagram(fig, {"k_e": 10.0}, "eta_in", (3.0, 9.0), "gamma", (0.1, 2.5), resolution=res, options=OPTS,
            suffix="a_ke10", title="Fig. 11a recomputed (k_e = 10)",
            paper_labels="TT, TB with no TT, SW, SW+TB, (a narrow TB with TT)")
    grs = []
    for g in ((2.0, 4.0) if QUICK else (1.0, 2.0, 3.0, 4.0, 5.0)):
        start = 1.5 if g <= 2 else 3.0  # inside TT, not too far below its grazing (fewer steps)
        lab, w, br = continue_attractor(m, {"k_e": 100.0, "gamma": g, "eta_in": start}, "eta_in", (1.0, 10.0),
                                        options=OPTS, ds=0.02, ds_max=0.1)
        e = [v for k, v, _ in special(br, ("GR",))]
        if e:
            grs.append((e[0], g))
        fig.rec(f"k_e = 100, gamma = {g:g}: TT/TB boundary eta_in", "(figure; where the orbit reaches alpha = 0)",
                e[0] if e else "no GR", f"GR end of the {lab} orbit {w} continued in eta_in from {start:g}")
    pd = diagram(fig, {"k_e": 100.0}, "eta_in", (1.0, 10.0), "gamma", (0.5, 5.0), resolution=res, options=OPTS,
                 suffix="b_ke100", title="Fig. 11b recomputed (k_e = 100)", paper_labels="TT, TB with no TT",
                 reference=[("GR of the 0:1 orbit (continuation)", [p[0] for p in grs], [p[1] for p in grs])])
    both = sorted({c["label"] for c in pd.cells if any(b in c["label"] for b in BOTH)})
    fig.rec("k_e = 100: points where theta and phi rotate together", "none", ", ".join(both) or "none",
            "labels of the k_e = 100 diagram's points")
    return fig.done()


if __name__ == "__main__":
    main()
