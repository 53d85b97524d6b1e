"""Figures of the staircase (the paper's Fig. 5a) and of the tongue map (its Fig. 9); matplotlib only here."""
from __future__ import annotations

import numpy as np

__all__ = ["plot_staircase", "plot_tongues"]

_COLORS = ["#f4a582", "#92c5de", "#a6dba0", "#c2a5cf", "#fddbc7", "#d1e5f0", "#fee08b", "#e0e0e0"]


def plot_staircase(st, path):
    """Frequencies (absolute, turns per unit) and the ratio ``rho = |f_a|/(|f_a| + |f_b|)`` against the
    parameter, the plateaus shaded between their located edges and labelled ``p:q``; writes ``path``."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from .staircase import rho_of
    ss = st.samples
    v = np.array([s.value for s in ss])
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for a in st.angles:
        f = np.array([abs(s.main.frequencies.get(a, np.nan)) for s in ss])
        ax1.plot(v, f, ".-", label=f"|f_{a}|", ms=3, lw=0.8)
    ax1.set_ylabel("frequency (turns per unit)")
    ax1.legend(fontsize=8)
    ax2.plot(v, [rho_of(s.main) for s in ss], ".-k", ms=3, lw=0.8)
    ax2.set_ylabel(f"|f_{st.angles[0]}| / (|f_{st.angles[0]}| + |f_{st.angles[-1]}|)" if len(st.angles) == 2
                   else "rotation number")
    for i, p in enumerate(st.plateaus):
        for ax in (ax1, ax2):
            ax.axvspan(p.lo, p.hi, color=_COLORS[i % len(_COLORS)], alpha=0.6, lw=0)
        if p.hi - p.lo < 0.015 * (st.range[1] - st.range[0]):
            continue  # too narrow to label legibly (the JSON lists every plateau)
        ax2.annotate(f"{p.p}:{p.q}", ((p.lo + p.hi) / 2, 1.0), xycoords=("data", "axes fraction"),
                     ha="center", va="bottom", fontsize=7)
    ax2.set_xlabel(st.parameter)
    fig.suptitle("staircase: plateaus between located folds", fontsize=9)
    fig.tight_layout()
    from ..plot import keep_ticks_apart
    keep_ticks_apart(fig)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def plot_tongues(tm, path):
    """The tongue map: each tongue's two fold curves in ``(x, y)``, the region between them shaded."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6.5, 5))
    for i, t in enumerate(tm.tongues):
        col = _COLORS[i % len(_COLORS)]
        curves = [np.asarray(e.points, float) for e in t.edges if len(e.points) >= 2]
        for c in curves:
            ax.plot(c[:, 0], c[:, 1], "-", color="k", lw=0.8)
        if len(curves) == 2:
            a, b = (c[np.argsort(c[:, 0])] for c in curves)
            xs = np.linspace(max(a[0, 0], b[0, 0]), min(a[-1, 0], b[-1, 0]), 200)
            if len(xs) and xs[-1] > xs[0]:
                ax.fill_between(xs, np.interp(xs, a[:, 0], a[:, 1]), np.interp(xs, b[:, 0], b[:, 1]),
                                color=col, alpha=0.7, lw=0)
        if curves:
            c = np.vstack(curves)
            j = int(np.argmin(np.abs(c[:, 0] - np.median(c[:, 0]))))
            ax.annotate(f"{t.p}:{t.q}", c[j], fontsize=8, ha="center")
    ax.set_xlim(*tm.x_range)
    ax.set_ylim(*tm.y_range)
    ax.set_xlabel(tm.x)
    ax.set_ylabel(tm.y)
    ax.set_title("tongues: fold curves of the p:q orbits", fontsize=9)
    fig.tight_layout()
    from ..plot import keep_ticks_apart
    keep_ticks_apart(fig)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
