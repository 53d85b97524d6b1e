"""Fig. 13: the phase diagram (k3, gamma) at eta_in = 5, k_e = 10 (the cubic term F_3 restores the
energy minimum at alpha < 0).

Paper (caption and text): the synchronized and intermittent regions reappear as k3 increases; two
limit cycles coexist, TT (0:1) and TB with TT (1:1), around (k3, gamma) = (0.3, 0.3).

Computed: the diagram by bifurc.scan.phase_diagram; along gamma lines the TT orbit's lower edge
and the 1:1 orbit's stable interval by cycle continuation in gamma (coexistence = an overlap of the
two intervals).
"""
from _paper import QUICK, Figure, continue_attractor, diagram, special, stable_interval

import bifurc
from bifurc.scan.classify import ClassifyOptions
from bifurc.scan.modes import capsule_modes

K = {"k_e": 10.0, "eta_in": 5.0}
OPTS = ClassifyOptions(transient=300.0, T=400.0)
BOTH = ("TB with TT", "Sync 1", "Sync 2", "Sync 3", "Sync 4", "Sync 5", "SW+TB")


def main():
    fig = Figure("fig13", "(k3, gamma) phase diagram at eta_in = 5, k_e = 10")
    m = bifurc.load_model("capsule")
    marks = []
    for k3 in ((0.5,) if QUICK else (0.3, 0.5)):
        lab, w, br = continue_attractor(m, {**K, "k3": k3, "gamma": 0.35}, "gamma", (0.15, 0.45), options=OPTS,
                                        ds=0.002, ds_max=0.01, max_points=300)
        (lo, klo), (hi, khi) = stable_interval(br, 0.35)
        fig.rec(f"k3 = {k3:g}: TT (0:1) stable down to gamma", "(figure)", lo,
                f"{lab} orbit {w} continued in gamma from 0.35: stable on [{lo:.5f} ({klo}), {hi:.5f} ({khi})]; "
                + ", ".join(f"{k} {v:.5f}" for k, v, _ in special(br)))
        marks.append((k3, lo))
    lab, w, br = continue_attractor(m, {**K, "k3": 0.5, "gamma": 0.25}, "gamma", (0.15, 0.45), options=OPTS,
                                    ds=0.002, ds_max=0.01, max_points=300)
    (lo1, k1), (hi1, k2) = stable_interval(br, 0.25)
    fig.rec("k3 = 0.5: 1:1 orbit stable on gamma", "(figure)", f"[{lo1:.5f} ({k1}), {hi1:.5f} ({k2})]",
            f"the orbit {w} ({lab}) at gamma = 0.25 continued in gamma")
    tt_lo = dict(marks)[0.5]
    fig.rec("coexistence of TT (0:1) and 1:1 (gamma overlap at k3 = 0.5)", "around (0.3, 0.3)",
            hi1 - tt_lo, "1:1 upper edge minus TT lower edge (> 0: both stable there)",
            "a negative value: a gap, not an overlap, at k3 = 0.5")
    cl = capsule_modes(m, {**K, "k3": 0.3, "gamma": 0.3}, options=OPTS,
                       starts=((0.3, 0.3, 0.0), (0.3, -1.2, 1.4), (0.2, 0.0, 0.8), (-0.2, 0.5, 0.0)))
    fig.rec("mode at (k3, gamma) = (0.3, 0.3)", "TT | TB with TT 1:1 (coexistence)", cl.label,
            "bifurc.scan.capsule_modes, four starts")
    pd = diagram(fig, K, "k3", (0.0, 1.0), "gamma", (0.15, 0.45), resolution=9 if QUICK else 17, options=OPTS,
                 title="Fig. 13 recomputed (eta_in = 5, k_e = 10)",
                 paper_labels="TT, TB with no TT, Sync 1:1 and other synchronized, SW+TB, coexistence",
                 reference=[("paper: coexistence (0.3, 0.3)", [0.3], [0.3]),
                            ("TT lower edge (continuation)", [p[0] for p in marks], [p[1] for p in marks])])
    cols = {}
    for c in pd.cells:
        k3 = round(c["params"]["k3"], 6)
        cols.setdefault(k3, set()).add(c["label"])
    mixed = [k for k in sorted(cols) if any(b in l for l in cols[k] for b in BOTH)]
    fig.rec("smallest k3 with a TB-with-TT motion (synchronized or intermittent)", "reappear as k3 increases",
            mixed[0] if mixed else "none", "columns of the diagram's points")
    return fig.done()


if __name__ == "__main__":
    main()
