"""Fig. 9 (partial): eta_in = 5, the TB-TT transition against gamma at k_e = 5 and 10.

Paper: at eta_in = 5 the transition from TB with no TT (1:0) to TT (0:1) is direct for k_e > 9
(no intermediate synchronized or unsynchronized TB-with-TT region); at k_e <~ 5 the 1:2, 1:1, 2:1
regions lie between. Computed: the staircase in gamma (bifurc.rotation.staircase, plateau edges
located as folds) at each k_e; the full (k_e, gamma) diagram is not computed here.
"""
from _paper import QUICK, Figure

from bifurc.rotation import AverageOptions, RotationOptions
from bifurc.rotation.plots import plot_staircase
from bifurc.rotation.staircase import StaircaseOptions, staircase


def main():
    fig = Figure("fig09", "eta_in = 5: TB-TT transition at k_e = 5 and 10")
    o = StaircaseOptions(rotation=RotationOptions(average=AverageOptions(T=1000, transient=500), max_q=4),
                         samples=8, max_samples=12 if QUICK else 20, bisections=2)
    for k_e, rng in ((10.0, (0.2, 0.6)),) if QUICK else ((5.0, (0.05, 0.5)), (10.0, (0.2, 0.6))):
        st = staircase("capsule", {"k_e": k_e, "eta_in": 5.0}, "gamma", rng, angles=("theta", "phi"),
                       starts=[[0.3, 0.3, 0.0]], options=o)
        plot_staircase(st, fig.path(f"_ke{k_e:g}.png"))
        pl = {(p.p, p.q): p for p in st.plateaus}
        mid = sorted(k for k in pl if k not in ((1, 0), (0, 1)))
        fig.rec(f"k_e = {k_e:g}: ratios between 1:0 and 0:1", "none (direct) for k_e > 9" if k_e > 9 else
                "1:2, 1:1, 2:1 (Fig. 9)", ", ".join(f"{a}:{b}" for a, b in mid) or "none (direct)",
                f"staircase over gamma in {rng}, max_q = 4")
        if (1, 0) in pl and (0, 1) in pl:
            fig.rec(f"k_e = {k_e:g}: 1:0 upper / 0:1 lower edge in gamma", "(Fig. 9, read from the plot)",
                    f"{pl[(1, 0)].hi:.5f} / {pl[(0, 1)].lo:.5f}", f"fold edges ({pl[(1, 0)].hi_end} / {pl[(0, 1)].lo_end})")
        gaps = [f"({g['lo']:.4f}, {g['hi']:.4f}): {', '.join(g['statuses'])}" for g in st.gaps]
        if gaps:
            fig.rec(f"k_e = {k_e:g}: gaps (no plateau)", "-", "; ".join(gaps), "staircase gaps")
    return fig.done()


if __name__ == "__main__":
    main()
