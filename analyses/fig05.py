"""Fig. 5: k_e = 1, eta_in = 5: frequencies f_theta, f_phi against gamma (the Devil's staircase) and the
modes at gamma = 0.025, 0.05, 0.07.

The staircase is bifurc.rotation.staircase: adaptive samples of the ratio f_theta : f_phi, plateaus
p:q whose edges are located as folds (LPC) of the continued locked orbit. Paper values: TB with no
TT at gamma <~ 0.02; 1:2 locking at 0.05; TT above gamma_tt = 0.068.
"""
from _paper import QUICK, Figure

from bifurc.rotation import AverageOptions, RotationOptions
from bifurc.rotation.plots import plot_staircase
from bifurc.rotation.staircase import StaircaseOptions, staircase
from bifurc.scan.modes import capsule_modes


def main():
    fig = Figure("fig05", "k_e = 1, eta_in = 5: Devil's staircase in gamma")
    o = StaircaseOptions(rotation=RotationOptions(average=AverageOptions(T=1000, transient=500), max_q=6),
                         samples=8 if QUICK else 10, max_samples=14 if QUICK else 24, bisections=2)
    st = staircase("capsule", {"k_e": 1.0, "eta_in": 5.0}, "gamma", (0.015, 0.1), angles=("theta", "phi"),
                   starts=[[0.3, 0.3, 0.0]], options=o)
    plot_staircase(st, fig.path(".png"))
    pl = {(p.p, p.q): p for p in st.plateaus}
    if (0, 1) in pl:
        fig.rec("gamma_tt (TT above)", 0.068, float(pl[(0, 1)].lo),
                f"lower edge of the 0:1 plateau, located as a {pl[(0, 1)].lo_end}")
    if (1, 0) in pl:
        fig.rec("TB with no TT below gamma", "<~ 0.02", float(pl[(1, 0)].hi),
                f"upper edge of the 1:0 plateau, located as a {pl[(1, 0)].hi_end}",
                "the paper's '<~ 0.02' is an upper bound from its grid; the 1:0 orbit persists to here")
    if (1, 2) in pl:
        fig.rec("1:2 locking at gamma = 0.05", "1:2 at 0.05",
                f"1:2 on [{pl[(1, 2)].lo:.5f}, {pl[(1, 2)].hi:.5f}]", "plateau edges located as folds")
    others = sorted(k for k in pl if k not in ((0, 1), (1, 0)))
    fig.rec("plateaus between (text: 'integer ratios')", "1:2, ... (Fig. 5a)", ", ".join(f"{p}:{q}" for p, q in others),
            f"staircase, {len(st.samples) if hasattr(st, 'samples') else ''} samples, max_q = 6")
    for g, label in ((0.025, "TB with no TT"), (0.05, "Sync 1:2"), (0.07, "TT")):
        cl = capsule_modes("capsule", {"k_e": 1.0, "eta_in": 5.0, "gamma": g})
        fig.rec(f"mode at gamma = {g:g}", label, cl.label, "bifurc.scan.capsule_modes (two starts)")
    return fig.done()


if __name__ == "__main__":
    main()
