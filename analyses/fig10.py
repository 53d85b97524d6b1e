"""Fig. 10: the k_e = 5 phase diagram (eta_in, gamma), and the two numbers the text gives for it.

Paper (text): at k_e = 5 the TB-TT line comes close to the SW boundary; SW+TB is wider; the
synchronized 1:1 region at the TB-SW boundary grows from Delta eta_in = 0.04 (k_e = 1) to 0.4
(k_e = 5); a slit at eta_in = 6.9 is a 3:2 synchronized region. The paper does not say at which
gamma the widths are read.

Computed: (1) the diagram by bifurc.scan.phase_diagram on a coarse quadtree (the floor of
analyses/paper.py allows no finer); (2) the 1:1 region's two edges along gamma lines by cycle
continuation of the 1:1 orbit in eta_in: the stable interval around the start, ended by the
orbit's grazing of alpha = 0 (GR: below it the same orbit is the Sync SW 0:2:1) and by its fold
(LPC); (3) the 3:2 slit as the stable interval of the 3:2 orbit continued in eta_in from (6.9, 0.9).
"""
from _paper import QUICK, Figure, continue_attractor, diagram, special, stable_interval

import bifurc
from bifurc.scan.classify import ClassifyOptions

K = {"k_e": 5.0}
OPTS = ClassifyOptions(transient=300.0, T=400.0)


def interval(fig, m, start, rng, what, paper, quantity):
    lab, w, br = continue_attractor(m, {**K, **start}, "eta_in", rng, options=OPTS, ds=0.002, ds_max=0.01,
                                    max_points=300)
    if br is None:
        fig.rec(quantity, paper, f"no orbit ({lab})", "capsule_modes at the start")
        return None
    (lo, klo), (hi, khi) = stable_interval(br, start["eta_in"])
    fig.rec(quantity, paper, hi - lo,
            f"{what} orbit ({lab}, winding {w}) from {start} continued in eta_in: stable on [{lo:.5f} ({klo}), "
            f"{hi:.5f} ({khi})]; special points " + ", ".join(f"{k} {v:.5f}" for k, v, _ in special(br)))
    return lo, hi


def main():
    fig = Figure("fig10", "k_e = 5 phase diagram (eta_in, gamma)")
    m = bifurc.load_model("capsule")
    marks = []
    gl = (0.65,) if QUICK else (0.65, 0.9)
    for g in gl:
        r = interval(fig, m, {"eta_in": 6.25, "gamma": g}, (5.6, 7.0), "1:1", 0.4,
                     f"1:1 region at the TB-SW boundary: width in eta_in at gamma = {g:g}")
        if r:
            marks += [(r[0], g), (r[1], g)]
    r = interval(fig, m, {"eta_in": 6.9, "gamma": 0.9}, (6.7, 7.1), "3:2", "a slit at 6.9",
                 "3:2 slit: width in eta_in at gamma = 0.9")
    if r:
        fig.rec("3:2 slit: position (midpoint) in eta_in at gamma = 0.9", 6.9, 0.5 * (r[0] + r[1]),
                "midpoint of the 3:2 orbit's stable interval")
        marks += [(r[0], 0.9), (r[1], 0.9)]
    ref = [("paper: 3:2 slit eta_in = 6.9", [6.9], [0.9])]
    if marks:
        ref.append(("edges located by continuation", [p[0] for p in marks], [p[1] for p in marks]))
    diagram(fig, K, "eta_in", (5.0, 8.0), "gamma", (0.3, 2.3), resolution=9, coarse=5, options=OPTS,
            title="Fig. 10 recomputed (k_e = 5)", reference=ref,
            paper_labels="TT, SW, Sync SW, SW+TB, Sync 1:1, Sync 3:2 (slit), TB with TT")
    return fig.done()


if __name__ == "__main__":
    main()
