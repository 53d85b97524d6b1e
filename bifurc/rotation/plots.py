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
                   else "rotation number" if getattr(st, "kind", "map") == "map"
                   else f"|f_{st.angles[0]}| (one angle of a flow: no ratio)")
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


def plot_tongues(tm, path, marks=()):
    """The tongue map: each tongue's two fold curves in ``(x, y)``, the region between them shaded.

    The map's ``GR`` edges (``tm.grazes``: where the locked orbit grazes its chart boundary and its
    winding switches, no fold) are drawn in orange, each labelled ``GR a:b|c:d`` (the ratios before and
    after the graze), an end where one meets a fold edge marked by a square.

    A tongue whose edge lies on a bound of the plane (the staircase's first or last plateau)
    is shaded to that bound. The curve traced past a cut (a cusp's other branch) is dashed; the
    ends are marked by type (cusp, singular orbit, codimension-two point, tongue closing); the
    staircase's line ``x = at`` is dotted. ``marks``: further points to draw, each a dict
    ``{"at": (x, y), "label": str}`` (optional ``"marker"``, ``"none"`` for a text only,
    ``"span": (y_lo, y_hi)`` for a bar from y_lo to y_hi at x (and its ``"color"``), and ``"text"``
    written next to it).
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 5.5))
    (x0, x1), (y0, y1) = tm.x_range, tm.y_range
    kinds = {"cusp": ("^", "cusp"), "singular orbit": ("x", "orbit through a singularity (winding changes)"),
             "codimension-two point": ("D", "codimension-two point"), "tongue closes": ("*", "tongue closes"),
             "tongue tip": ("*", "tongue closes")}
    seen = set()
    for i, t in enumerate(tm.tongues):
        col = _COLORS[i % len(_COLORS)]
        lo, hi = (np.asarray(e.points, float).reshape(-1, 2) for e in t.edges)
        for e in t.edges:
            c = np.asarray(e.points, float).reshape(-1, 2)
            if len(c) >= 2:
                ax.plot(c[:, 0], c[:, 1], "-", color="k", lw=0.9)
            for b in e.beyond:
                b = np.asarray(b, float)
                ax.plot(b[:, 0], b[:, 1], "--", color="0.45", lw=0.6)
        poly = _region(lo, hi, y0, y1)
        if poly is not None:
            mono = len(lo) >= 2 and len(hi) >= 2 and np.all(np.diff(lo[:, 0]) > 0) and np.all(np.diff(hi[:, 0]) > 0)
            if mono:  # shade only where both edges are known (not across the gap an edge leaves)
                xs = np.linspace(max(lo[0, 0], hi[0, 0]), min(lo[-1, 0], hi[-1, 0]), 300)
                ax.fill_between(xs, np.interp(xs, lo[:, 0], lo[:, 1]), np.interp(xs, hi[:, 0], hi[:, 1]),
                                color=col, alpha=0.75, lw=0)
            else:
                ax.fill(poly[:, 0], poly[:, 1], color=col, alpha=0.75, lw=0)
            lab = _label_at(lo, hi, t, tm, y0, y1)
            if lab is not None:
                ax.annotate(f"{t.p}:{t.q}", lab, fontsize=9, ha="center", va="center", weight="bold")
        for e in t.ends:
            m = kinds.get(e.get("type")) if isinstance(e, dict) else None
            if m is None or e.get("at") is None:
                continue
            ax.plot(*e["at"], m[0], color="C3", ms=6, mfc="none" if m[0] != "x" else "C3",
                    label=m[1] if m[1] not in seen else None)
            seen.add(m[1])
    for k, g in enumerate(getattr(tm, "grazes", ()) or ()):  # edges that are no folds: the orbit's graze
        c = np.asarray(g["edge"].points, float).reshape(-1, 2)
        if len(c) >= 2:
            ax.plot(c[:, 0], c[:, 1], "-", color="C1", lw=1.6,
                    label=None if k else "GR: the locked orbit grazes alpha = 0 (winding switches)")
            s = g["seed"]
            if s.get("before") and s.get("after"):
                xm = 0.5 * (c[:, 0].min() + c[:, 0].max())  # the label at the curve's middle in x
                o = np.argsort(c[:, 0])
                ax.annotate(f"GR {s['before'][0]}:{s['before'][1]}|{s['after'][0]}:{s['after'][1]}",
                            (xm, float(np.interp(xm, c[o, 0], c[o, 1]))), textcoords="offset points",
                            xytext=(2, -10), fontsize=6, color="C1")
        for e in g["edge"].ends:
            if e.get("type") == "meets fold edge" and e.get("at") is not None:
                lab = "GR edge meets a fold edge"
                ax.plot(*e["at"], "s", color="C1", ms=5, mfc="none", label=None if lab in seen else lab)
                seen.add(lab)
    seeds = tuple(getattr(tm, "seeds", ()) or (tm.at,))
    for k, v in enumerate(seeds):
        ax.axvline(v, color="0.3", ls=":", lw=0.8,
                   label=None if k else f"staircase{'s' if len(seeds) > 1 else ''} at {tm.x} = "
                                        f"{', '.join(f'{s:g}' for s in seeds)}")
    for mk in marks:
        if "span" in mk:  # an interval in y at one x (a plateau of another staircase)
            ax.plot([mk["at"][0]] * 2, mk["span"], "-", color=mk.get("color", "C0"), lw=4, solid_capstyle="butt",
                    label=mk["label"] or None)
        elif mk.get("marker", "o") != "none":
            ax.plot(*mk["at"], mk.get("marker", "o"), color="C0", ms=6, label=mk["label"])
        if mk.get("text"):
            ax.annotate(mk["text"], mk["at"], textcoords="offset points", xytext=(-6, 6), ha="right", fontsize=7)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_xlabel(tm.x)
    ax.set_ylabel(tm.y)
    ax.legend(fontsize=7, loc="upper right")
    ax.set_title("tongues: fold (LPC) curves of the p:q orbits (dashed: past a cusp)"
                 + ("; GR: grazing curves" if getattr(tm, "grazes", None) else ""), fontsize=9)
    fig.tight_layout()
    from ..plot import keep_ticks_apart
    keep_ticks_apart(fig)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def _region(lo, hi, y0, y1):
    """The polygon between a tongue's lower and upper edge; a missing edge is the plane's bound."""
    if len(lo) < 2 and len(hi) < 2:
        return None
    if len(lo) < 2:
        lo = np.array([[hi[0, 0], y0], [hi[-1, 0], y0]])
    if len(hi) < 2:
        hi = np.array([[lo[0, 0], y1], [lo[-1, 0], y1]])
    return np.vstack([lo, hi[::-1]])


def _label_at(lo, hi, t, tm, y0, y1):
    """Where the tongue's label goes: where it is widest along the staircase's x, inside the region."""
    if len(lo) < 2:
        return (float(np.mean(hi[:, 0])), y0 + 0.04 * (y1 - y0))
    if len(hi) < 2:
        return (float(np.mean(lo[:, 0])), y1 - 0.04 * (y1 - y0))
    a, b = lo[np.argsort(lo[:, 0])], hi[np.argsort(hi[:, 0])]
    xs = np.linspace(max(a[0, 0], b[0, 0]), min(a[-1, 0], b[-1, 0]), 200)
    if not len(xs) or xs[-1] <= xs[0]:
        return None
    ya, yb = np.interp(xs, a[:, 0], a[:, 1]), np.interp(xs, b[:, 0], b[:, 1])
    j = int(np.argmax((yb - ya)[:170]))  # widest, short of the edges' ends (their end marks)
    return (float(xs[j]), float(0.5 * (ya[j] + yb[j])))
