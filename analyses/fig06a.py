"""Fig. 6a: k_e = 1, eta_in = 6: the frequencies f_theta, f_phi, f_psi against gamma (TB to SW).

Paper (text): as gamma increases, TB with TT turns into an unsynchronized (intermittent) SW
oscillation whose frequency f_psi increases "while the total of the TB and SW frequencies is almost
constant"; Figs. 6b-d: TB with TT at 0.85, coexistence SW+TB at 0.95, SW at 1.05 (checked in
fig06e.py). No transition value is printed.

Computed: a sweep of bifurc.scan.capsule_modes in gamma, every change of label bisected; the sum
f_theta + f_psi over the SW+TB points.
"""
import numpy as np

from _paper import QUICK, Figure, plt, sweep_labels

from bifurc.scan.classify import ClassifyOptions
from bifurc.scan.executors import ProcessExecutor

P = {"k_e": 1.0, "eta_in": 6.0}
OPTS = ClassifyOptions(transient=300.0, T=600.0)


def freqs(rec):
    ev = rec["evidence"]["attractors"][0]["evidence"]
    return [np.nan if ev.get(k) is None else float(ev[k]) for k in ("f_theta", "f_phi", "f_psi")]


def main():
    fig = Figure("fig06a", "k_e = 1, eta_in = 6: f_theta, f_phi, f_psi against gamma")
    gs = np.round(np.arange(0.75, 1.25 + 1e-9, 0.05 if QUICK else 0.025), 6)
    tol = 1e-2 if QUICK else 4e-3
    with ProcessExecutor() as ex:
        res, changes = sweep_labels(ex, P, "gamma", gs, tol, OPTS)
    for lo, hi, l1, l2 in changes:
        fig.rec(f"label change {l1} -> {l2} at gamma", "(figure only; 6b-d: TB with TT 0.85, SW+TB 0.95, SW 1.05)",
                0.5 * (lo + hi), f"capsule_modes sweep, bisected to {hi - lo:.1e}")
    xs = sorted(res)
    F = np.array([freqs(res[x]) for x in xs])
    mixed = [i for i, x in enumerate(xs) if res[x]["label"] == "SW+TB"]
    if mixed:
        tot = F[mixed, 0] + F[mixed, 2]
        fig.rec("SW+TB: f_theta + f_psi", "almost constant while f_psi increases",
                f"{tot.mean():.4f} +- {tot.std():.4f} (f_psi {np.nanmin(F[mixed, 2]):.4f} -> {np.nanmax(F[mixed, 2]):.4f})",
                f"mean and spread over the {len(mixed)} SW+TB points of the sweep")
    pyplot = plt()
    f, ax = pyplot.subplots(figsize=(7, 4))
    for k, (name, style) in enumerate((("f_theta", "k-"), ("f_phi", "b--"), ("f_psi", "r-."))):
        ax.plot(xs, F[:, k], style, marker=".", ms=3, label=name)
    for lo, hi, l1, l2 in changes:
        ax.axvline(0.5 * (lo + hi), color="0.7", lw=0.6)
    for x, y, t in ((0.85, 0.9, "6b"), (0.95, 0.9, "6c"), (1.05, 0.9, "6d")):
        ax.annotate(t, (x, y), xycoords=("data", "axes fraction"), fontsize=7, ha="center")
    ax.set_xlabel("gamma")
    ax.set_ylabel("rotations per shear unit")
    ax.set_title("Fig. 6a recomputed (k_e=1, eta_in=6); grey: label changes (bisected)", fontsize=8)
    ax.legend(fontsize=8)
    f.tight_layout()
    f.savefig(fig.path(".png"), dpi=110)
    return fig.done()


if __name__ == "__main__":
    main()
