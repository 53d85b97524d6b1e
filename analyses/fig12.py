"""Fig. 12: k_e = 100: maxima and minima of alpha, theta and phi against eta_in at gamma = 2 and 4.

Paper (text): only TT (0:1) and TB with no TT (1:0) remain; theta and phi never rotate together;
the transition happens where the trajectory reaches alpha = 0; in TT the amplitudes of theta and
alpha grow smoothly with eta_in (0:1:1 where the swing reaches (0, 0.2)) and the line where the
minimum of theta crosses 0 is not a phase boundary. No transition value is printed.

Computed: (1) the TT orbit (0:1) continued in eta_in until it grazes alpha = 0 (a GR end: the
orbit's minimum of |alpha| -> 0), and the TB orbit (1:0) continued down to its own end, so that
both sides of the transition are orbits; (2) a sweep of trajectories (transient 300, then 100 shear
units sampled every 0.025) for the maxima and minima (angles reduced to [-pi/2, pi/2)); (3) where
min theta = 0 on the TT branch, by bisection of that minimum.
"""
import numpy as np

from _paper import QUICK, Figure, continue_attractor, plt, special, wrap

import bifurc
from bifurc.scan.classify import ClassifyOptions
from bifurc.scan.modes import capsule_modes

OPTS = ClassifyOptions(transient=200.0, T=300.0)


def extremes(m, p, x0=(0.3, 0.3, 0.0)):
    """``(x_end, [min/max of alpha, theta, phi])`` on the attractor reached from x0."""
    tr = bifurc.integrate(m, np.asarray(x0, float), 300.0, p)
    tr = bifurc.integrate(m, tr.x[-1], 100.0, p, t_eval=np.linspace(0.0, 100.0, 4001))
    a, th, ph = tr.x[:, 0], wrap(tr.x[:, 1]), wrap(tr.x[:, 2])
    return tr.x[-1], [a.min(), a.max(), th.min(), th.max(), ph.min(), ph.max()]


def min_theta_zero(m, p, lo, hi, tol=1e-4):
    """eta_in in (lo, hi) where the TT attractor's minimum of theta crosses 0 (bisection), or None."""
    f = lambda e: extremes(m, {**p, "eta_in": e})[1][2]
    flo, fhi = f(lo), f(hi)
    if not (flo > 0 > fhi):
        return None
    while hi - lo > tol:
        c = 0.5 * (lo + hi)
        lo, hi = (c, hi) if f(c) > 0 else (lo, c)
    return 0.5 * (lo + hi)


def main():
    fig = Figure("fig12", "k_e = 100: extremes of alpha, theta, phi against eta_in (gamma = 2, 4)")
    m = bifurc.load_model("capsule")
    etas = np.round(np.arange(1.0, 10.0 + 1e-9, 0.5 if QUICK else 0.2), 6)
    pyplot = plt()
    f, axs = pyplot.subplots(3, 1, figsize=(6, 8), sharex=True)
    for g, style in ((2.0, "--"), (4.0, "-")):
        p = {"k_e": 100.0, "gamma": g}
        # the two sides of the transition, each continued to its end
        gr = {}
        for eta0, rng, name in ((1.5 if g == 2 else 3.0, (1.0, 10.0), "TT"), (9.0, (1.0, 10.0), "TB with no TT")):
            lab, w, br = continue_attractor(m, {**p, "eta_in": eta0}, "eta_in", rng, options=OPTS, ds=0.02, ds_max=0.1)
            sps = special(br)
            fig.rec(f"gamma = {g:g}: special points of the {lab} orbit {w} continued in eta_in", "(none printed)",
                    "; ".join(f"{k} {v:.6f}" for k, v, _ in sps) or "none",
                    "bifurc.periodic.continue_cycle from the attractor at eta_in = "
                    f"{eta0:g}; GR = the orbit grazes alpha = 0")
            gr[name] = [v for k, v, _ in sps if k == "GR"]
        if gr["TT"]:
            e = gr["TT"][0]
            fig.rec(f"gamma = {g:g}: TT -> TB with no TT transition eta_in", "where the orbit reaches alpha = 0",
                    e, "GR end of the 0:1 orbit continued in eta_in (min |alpha| -> 0)")
            below = capsule_modes(m, {**p, "eta_in": e - 0.01}, options=OPTS).label
            above = capsule_modes(m, {**p, "eta_in": e + 0.01}, options=OPTS).label
            fig.rec(f"gamma = {g:g}: modes at the GR point -/+ 0.01", "TT / TB with no TT", f"{below} / {above}",
                    "bifurc.scan.capsule_modes (two starts)")
        if gr["TB with no TT"] and gr["TT"]:
            fig.rec(f"gamma = {g:g}: 1:0 orbit's own end vs the 0:1 orbit's graze", "one transition (no coexistence)",
                    gr["TB with no TT"][0] - gr["TT"][0],
                    "difference of the two GR ends in eta_in (0: the two orbits meet at one grazing orbit)")
        ex = []
        x0 = (0.3, 0.3, 0.0)
        # the sweep's points, with two beside the grazing point (the extremes jump there)
        es = np.array(sorted(set(etas.tolist()) | {round(v + d, 6) for v in gr["TT"][:1] for d in (-0.01, 0.01)}))
        for e in es:
            pe = {**p, "eta_in": float(e)}
            x0, v = extremes(m, pe, x0)
            ex.append(v)
        ex = np.array(ex)
        for k, (ax, name) in enumerate(zip(axs, ("alpha", "theta", "phi"))):
            ax.plot(es, ex[:, 2 * k], "k" + style, lw=1, label=f"gamma = {g:g}")
            ax.plot(es, ex[:, 2 * k + 1], "k" + style, lw=1)
            ax.set_ylabel(f"{name} max / min")
            for e in gr["TT"]:
                ax.axvline(e, color="r", ls=style, lw=0.6)
        lo = es[(ex[:, 2] > 0)]
        hi = es[(ex[:, 2] < 0) & (es < (gr["TT"][0] if gr["TT"] else 99))]
        z = min_theta_zero(m, p, float(lo.max()), float(hi.min())) if len(lo) and len(hi) and lo.max() < hi.min() else None
        fig.rec(f"gamma = {g:g}: min theta crosses 0 (the dashed line)", "not a phase boundary",
                z if z is not None else "not crossed in the sweep",
                "bisection of the attractor's minimum of theta (label on both sides: "
                + (f"{capsule_modes(m, {**p, 'eta_in': z - 0.05}, options=OPTS).label} / "
                   f"{capsule_modes(m, {**p, 'eta_in': z + 0.05}, options=OPTS).label})" if z else "-)"))
    axs[0].legend(fontsize=8)
    axs[-1].set_xlabel("eta_in")
    axs[0].set_title("Fig. 12 recomputed (k_e = 100); red: the TT orbit's grazing (GR) point", fontsize=8)
    f.tight_layout()
    f.savefig(fig.path(".png"), dpi=110)
    return fig.done()


if __name__ == "__main__":
    main()
