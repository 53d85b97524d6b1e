"""The phase diagram's figure: quadtree cells coloured by label, split by the traced boundaries.

Every leaf of the quadtree (:func:`bifurc.scan.grid.leaf_cells`) is drawn
as the rectangle it is: a cell whose four corners agree is filled with their
label; a cell whose corners disagree (at the finest spacing) is split
pixel by pixel, each pixel taking the label of the nearest corner *on its
side of the traced boundaries* (a corner counts only if the segment from the
pixel to it crosses no traced curve), and the nearest corner where no traced
curve passes the cell. Traced boundaries are drawn on top, solid, coloured and
named by type (LP, HB, LPC, PD, NS, GR, HOM); sampled ones as grey dots. The
legend lists the labels (patches) and the boundary types (lines).
"""
from __future__ import annotations

import numpy as np

from .grid import leaf_cells

__all__ = ["plot_phase_diagram", "label_image"]

#: Line colour of each traced boundary type.
BOUNDARY_COLOURS = {"LP": "black", "HB": "red", "LPC": "blue", "PD": "magenta", "NS": "green",
                    "GR": "darkorange", "HOM": "saddlebrown"}


def _segments(P, scale, gap=4.0):
    """Split a polyline where consecutive points are more than ``gap`` lattice cells apart."""
    if len(P) < 2:
        return [P]
    d = np.linalg.norm(np.diff(P, axis=0) / scale, axis=1)
    cuts = np.nonzero(d > gap)[0] + 1
    return np.split(P, cuts)


def _crosses(p, c, a, b):
    """Whether segment ``p[k] -> c`` (p: (m, 2), c: (2,)) crosses any of the segments ``a[s] -> b[s]``.

    Returns a bool array (m,): the proper-intersection test by orientations.
    """
    if len(a) == 0:
        return np.zeros(len(p), bool)
    P = p[:, None, :]
    d1 = c - P                      # (m, 1, 2)
    e = (b - a)[None, :, :]          # (1, s, 2)
    cr = lambda u, v: u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]
    o1 = cr(d1, a[None] - P)
    o2 = cr(d1, b[None] - P)
    o3 = cr(e, P - a[None])
    o4 = cr(e, c - a[None])
    return np.any((o1 * o2 < 0) & (o3 * o4 < 0), axis=1)


def label_image(pd, pixels: int = 480):
    """The label of every pixel of the diagram, and the label names.

    Parameters
    ----------
    pd : PhaseDiagram
    pixels : int
        Pixels per axis (at least 2 per finest cell where the lattice allows).

    Returns
    -------
    img : ndarray of int, shape (pixels, pixels)
        Index into ``names`` (row 0 at ``y_range[0]``); -1 where no point
        was computed.
    names : list of str
    """
    lat = pd.lattice
    labels = pd.labels()
    names = sorted(set(labels.values()))
    code = {k: names.index(v) for k, v in labels.items()}
    n = lat.n
    m = int(pixels)
    img = np.full((m, m), -1, int)
    centres = (np.arange(m) + 0.5) * n / m      # pixel centres in lattice units
    # traced boundary segments, in lattice units
    segs = []
    (x0, x1), (y0, y1) = lat.x_range, lat.y_range
    for b in pd.boundaries:
        if b["type"] == "sampled":
            continue
        P = np.asarray(b["points"], float).reshape(-1, 2)
        if len(P) < 2:
            continue
        Q = np.column_stack([(P[:, 0] - x0) / (x1 - x0) * n, (P[:, 1] - y0) / (y1 - y0) * n])
        for seg in _segments(Q, np.ones(2)):
            if len(seg) >= 2:
                segs.append(seg)
    A = np.concatenate([s[:-1] for s in segs]) if segs else np.zeros((0, 2))
    B = np.concatenate([s[1:] for s in segs]) if segs else np.zeros((0, 2))
    keys = np.array(list(code), float) if code else np.zeros((0, 2))
    vals = np.array(list(code.values()), int)
    for (i, j, s) in leaf_cells(lat, labels):
        cols = np.nonzero((centres >= i) & (centres < i + s))[0]
        rows = np.nonzero((centres >= j) & (centres < j + s))[0]
        if not len(cols) or not len(rows):
            continue
        corners = [(i, j), (i + s, j), (i, j + s), (i + s, j + s)]
        have = [c for c in corners if c in code]
        if have and len({code[c] for c in have}) == 1 and len(have) == 4:
            img[np.ix_(rows, cols)] = code[have[0]]
            continue
        X, Y = np.meshgrid(centres[cols], centres[rows])
        pts = np.column_stack([X.ravel(), Y.ravel()])
        if not have:  # an interrupted run: the nearest computed point
            if len(keys):
                d = np.linalg.norm(pts[:, None, :] - keys[None], axis=2)
                img[np.ix_(rows, cols)] = vals[np.argmin(d, axis=1)].reshape(X.shape)
            continue
        C = np.array(have, float)
        d = np.linalg.norm(pts[:, None, :] - C[None], axis=2)  # (m, corners)
        if len(A):
            lo, hi = np.array([i, j], float) - 1, np.array([i + s, j + s], float) + 1
            inside = np.all((np.maximum(A, B) >= lo) & (np.minimum(A, B) <= hi), axis=1)
            a, b = A[inside], B[inside]
            if len(a):
                for q, c in enumerate(C):
                    d[_crosses(pts, c, a, b), q] += 1e9  # across a traced curve: the other side's label
        lab = np.array([code[c] for c in have])
        img[np.ix_(rows, cols)] = lab[np.argmin(d, axis=1)].reshape(X.shape)
    return img, names


def plot_phase_diagram(pd, path, *, title=None, reference=None, pixels: int = 480):
    """Write the PNG of a :class:`~bifurc.scan.phase_diagram.PhaseDiagram`.

    Regions: each quadtree leaf cell filled with its label, cells whose
    corners disagree split by the traced boundaries (:func:`label_image`).
    Traced boundaries are solid lines coloured by type and named at their
    middle; sampled ones grey dots. ``reference``: an optional list of
    ``(label, xs, ys)`` drawn as crosses (e.g. the paper's values).
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    img, names = label_image(pd, pixels)
    base = plt.get_cmap("tab20").colors
    colours = [base[k % len(base)] for k in range(max(len(names), 1))]
    cmap = ListedColormap(["white"] + colours)
    fig, ax = plt.subplots(figsize=(8.5, 5.5))
    ext = (*pd.x_range, *pd.y_range)
    ax.imshow(img + 1, origin="lower", extent=ext, aspect="auto", cmap=cmap, vmin=-0.5, vmax=len(names) + 0.5,
              interpolation="nearest", alpha=0.6)
    handles = [Patch(facecolor=colours[k], alpha=0.6, label=nme) for k, nme in enumerate(names)]
    scale = np.array(pd.lattice.spacing)
    kinds = set()
    sampled = False
    for b in pd.boundaries:
        P = np.asarray(b["points"], float).reshape(-1, 2)
        if not len(P):
            continue
        if b["type"] == "sampled":
            ax.plot(P[:, 0], P[:, 1], ".", color="0.3", ms=3)
            sampled = True
            continue
        colour = BOUNDARY_COLOURS.get(b["type"], "black")
        for seg in _segments(P, scale):
            ax.plot(seg[:, 0], seg[:, 1], "-", color=colour, lw=1.6)
        mid = P[len(P) // 2]
        ax.annotate(b["type"], mid, fontsize=7, color=colour, xytext=(3, 3), textcoords="offset points",
                    bbox=dict(boxstyle="round,pad=0.1", fc="white", alpha=0.7, lw=0))
        kinds.add(b["type"])
    from matplotlib.lines import Line2D
    handles += [Line2D([], [], color=BOUNDARY_COLOURS.get(k, "black"), lw=1.6, label=f"{k} (traced)")
                for k in sorted(kinds)]
    if sampled:
        handles.append(Line2D([], [], ls="", marker=".", color="0.3", label="sampled boundary"))
    for lab, xs, ys in reference or ():
        (h,) = ax.plot(xs, ys, "kx", ms=6, label=lab)
        handles.append(h)
    ax.set_xlim(*pd.x_range)
    ax.set_ylim(*pd.y_range)
    ax.set_xlabel(pd.x)
    ax.set_ylabel(pd.y)
    if title:
        ax.set_title(title, fontsize=9)
    ax.legend(handles=handles, fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0)
    fig.tight_layout()
    from ..plot import keep_ticks_apart
    keep_ticks_apart(fig)
    fig.savefig(path, dpi=120)
    plt.close(fig)
