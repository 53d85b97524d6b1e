"""The phase diagram's figure: labelled regions and the traced (or sampled) boundaries."""
from __future__ import annotations

import numpy as np

__all__ = ["plot_phase_diagram"]


def _segments(P, scale, gap=4.0):
    """Split a polyline where consecutive points are more than ``gap`` lattice cells apart."""
    if len(P) < 2:
        return [P]
    d = np.linalg.norm(np.diff(P, axis=0) / scale, axis=1)
    cuts = np.nonzero(d > gap)[0] + 1
    return np.split(P, cuts)


def plot_phase_diagram(pd, path, *, title=None, reference=None):
    """Write the PNG of a :class:`~bifurc.scan.phase_diagram.PhaseDiagram`.

    Regions are coloured by the label of the nearest computed point (the
    quadtree leaves whole cells to their agreeing corners); traced boundaries
    are solid lines named by type, sampled ones dotted. ``reference``: an
    optional list of ``(label, xs, ys)`` drawn as crosses (e.g. the paper's
    values).
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap
    from scipy.spatial import cKDTree

    lat = pd.lattice
    keys = np.array([c["key"] for c in pd.cells], float)
    labels = [c["label"] for c in pd.cells]
    names = sorted(set(labels))
    idx = np.array([names.index(l) for l in labels])
    m = min(lat.n + 1, 401)
    g = np.linspace(0, lat.n, m)
    G = np.stack(np.meshgrid(g, g), axis=-1).reshape(-1, 2)
    _, near = cKDTree(keys).query(G)
    img = idx[near].reshape(m, m)
    cmap = ListedColormap(plt.get_cmap("tab20").colors[:max(len(names), 1)])
    fig, ax = plt.subplots(figsize=(7.5, 5.5))
    ext = (*pd.x_range, *pd.y_range)
    ax.imshow(img, origin="lower", extent=ext, aspect="auto", cmap=cmap, vmin=-0.5, vmax=len(names) - 0.5,
              interpolation="nearest", alpha=0.55)
    for k, nme in enumerate(names):
        sel = idx == k
        xy = np.array([lat.value(tuple(int(v) for v in key)) for key in keys[sel]])
        cx, cy = np.median(xy, axis=0)
        ax.text(cx, cy, nme, ha="center", va="center", fontsize=8,
                bbox=dict(boxstyle="round", fc="white", alpha=0.7, lw=0))
    scale = np.array(lat.spacing)
    styles = {"LP": "k-", "HB": "r-", "LPC": "b-", "PD": "m-", "NS": "g-"}
    shown = set()
    for b in pd.boundaries:
        P = np.asarray(b["points"], float).reshape(-1, 2)
        if not len(P):
            continue
        lab = f"{b['type']} ({' / '.join(b['between'])})"
        if b["type"] == "sampled":
            ax.plot(P[:, 0], P[:, 1], ".", color="0.3", ms=3, label=lab if lab not in shown else None)
        else:
            for seg in _segments(P, scale):
                ax.plot(seg[:, 0], seg[:, 1], styles.get(b["type"], "k-"), lw=1.6,
                        label=lab if lab not in shown else None)
                shown.add(lab)
        shown.add(lab)
    for lab, xs, ys in reference or ():
        ax.plot(xs, ys, "kx", ms=6, label=lab)
    ax.set_xlim(*pd.x_range)
    ax.set_ylim(*pd.y_range)
    ax.set_xlabel(pd.x)
    ax.set_ylabel(pd.y)
    if title:
        ax.set_title(title, fontsize=9)
    if shown or reference:
        ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    from ..plot import keep_ticks_apart
    keep_ticks_apart(fig)
    fig.savefig(path, dpi=120)
    plt.close(fig)
