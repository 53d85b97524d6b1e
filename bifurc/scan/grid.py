"""The adaptive quadtree of a two-parameter scan: start coarse, refine only where corners disagree.

Points live on an integer lattice ``(i, j)``, ``0 <= i, j <= N`` with
``N = (coarse - 1) * 2**levels``, mapped linearly onto ``x_range`` and
``y_range``. The coarse grid has ``coarse`` points per axis (spacing
``N / (coarse - 1)``). A cell whose four corners carry different labels is
split into four: its edge midpoints and centre are computed, and each child
is examined in turn, down to spacing 1 (the requested resolution). Nothing is
computed inside a cell whose corners agree, so features smaller than the
coarse spacing and enclosed by one label can be missed: the coarse grid sets
what is found, the levels how sharply it is drawn.

The refinement depends only on the labels, so the set of points computed —
and the diagram — is the same whichever executor computed them and in
whatever order they finished.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from .._checks import is_integer

__all__ = ["Lattice", "lattice_for", "coarse_points", "refine", "leaf_cells", "disagreeing_edges"]


@dataclass(frozen=True)
class Lattice:
    """The integer lattice of a scan.

    Attributes
    ----------
    x_range, y_range : (float, float)
    coarse : int
        Points per axis of the starting grid (>= 2).
    levels : int
        Number of halvings of the coarse spacing.
    """

    x_range: tuple
    y_range: tuple
    coarse: int
    levels: int

    @property
    def n(self) -> int:
        """Lattice intervals per axis."""
        return (self.coarse - 1) * 2 ** self.levels

    def value(self, key):
        """``(x, y)`` of lattice point ``key = (i, j)``."""
        i, j = key
        (x0, x1), (y0, y1), n = self.x_range, self.y_range, self.n
        return x0 + (x1 - x0) * i / n, y0 + (y1 - y0) * j / n

    @property
    def spacing(self):
        """Finest spacing ``(dx, dy)`` in parameter units."""
        return ((self.x_range[1] - self.x_range[0]) / self.n, (self.y_range[1] - self.y_range[0]) / self.n)


def lattice_for(x_range, y_range, resolution: int, coarse: int = 5) -> Lattice:
    """The lattice whose finest spacing is at most ``1/(resolution - 1)`` of each range.

    Parameters
    ----------
    resolution : int
        Points per axis a uniform grid of the finest spacing would have (>= 2).
    coarse : int
        Points per axis of the starting grid (2 <= coarse <= resolution).
    """
    for name, r in (("x_range", x_range), ("y_range", y_range)):
        if not (len(r) == 2 and all(math.isfinite(float(v)) for v in r) and float(r[0]) < float(r[1])):
            raise ValueError(f"{name} = {r!r}; expected two finite numbers A < B")
    if not (is_integer(resolution) and resolution >= 2):
        raise ValueError(f"resolution = {resolution!r}; expected an integer >= 2")
    if not (is_integer(coarse) and 2 <= coarse <= resolution):
        raise ValueError(f"coarse = {coarse!r}; expected an integer with 2 <= coarse <= resolution = {resolution}")
    levels = max(0, math.ceil(math.log2((resolution - 1) / (coarse - 1)) - 1e-12))
    return Lattice((float(x_range[0]), float(x_range[1])), (float(y_range[0]), float(y_range[1])), coarse, levels)


def coarse_points(lat: Lattice):
    """Keys of the starting grid, row by row."""
    s = 2 ** lat.levels
    return [(i * s, j * s) for j in range(lat.coarse) for i in range(lat.coarse)]


def _cells(lat: Lattice):
    s = 2 ** lat.levels
    return [(i * s, j * s, s) for j in range(lat.coarse - 1) for i in range(lat.coarse - 1)]


def refine(lat: Lattice, labels: dict):
    """The points still needed, given the labels known so far (one refinement sweep).

    Walks the quadtree from the coarse cells: a cell with all four corners
    labelled and agreeing is left alone; one that disagrees, of spacing > 1,
    needs its five children points; where those are labelled, its children
    are walked in turn.

    Parameters
    ----------
    lat : Lattice
    labels : dict
        ``key -> label`` of every point computed so far.

    Returns
    -------
    list of (int, int)
        Keys to compute next (empty: the tree is complete), sorted.
    """
    need = set()
    stack = _cells(lat)
    while stack:
        i, j, s = stack.pop()
        corners = [(i, j), (i + s, j), (i, j + s), (i + s, j + s)]
        missing = [c for c in corners if c not in labels]
        if missing:
            need.update(missing)
            continue
        if len({labels[c] for c in corners}) == 1 or s == 1:
            continue
        h = s // 2
        kids = [(i + h, j), (i, j + h), (i + h, j + h), (i + s, j + h), (i + h, j + s)]
        todo = [k for k in kids if k not in labels]
        if todo:
            need.update(todo)
            continue
        stack.extend([(i, j, h), (i + h, j, h), (i, j + h, h), (i + h, j + h, h)])
    return sorted(need)


def leaf_cells(lat: Lattice, labels: dict):
    """The leaves of the quadtree the labels define: ``(i, j, s)`` cells of side ``s`` (lattice units).

    A cell is a leaf when its corners agree, when it has spacing 1, or when
    a corner or child point is missing (an interrupted run); the leaves tile
    the lattice's square. The same walk as :func:`refine`.
    """
    out = []
    stack = _cells(lat)
    while stack:
        i, j, s = stack.pop()
        corners = [(i, j), (i + s, j), (i, j + s), (i + s, j + s)]
        if any(c not in labels for c in corners) or s == 1 or len({labels[c] for c in corners}) == 1:
            out.append((i, j, s))
            continue
        h = s // 2
        kids = [(i + h, j), (i, j + h), (i + h, j + h), (i + s, j + h), (i + h, j + s)]
        if any(k not in labels for k in kids):
            out.append((i, j, s))
            continue
        stack.extend([(i, j, h), (i + h, j, h), (i, j + h, h), (i + h, j + h, h)])
    return sorted(out)


def disagreeing_edges(lat: Lattice, labels: dict):
    """Neighbouring computed points with different labels (where the sampled boundary runs).

    Returns the pairs ``(key_a, key_b)`` of computed points, adjacent along x
    or y with no computed point between them, whose labels differ: the
    sampled boundary runs through their midpoints.
    """
    keys = set(labels)
    out = []
    for (i, j) in sorted(keys):
        for di, dj in ((1, 0), (0, 1)):
            s = 1
            while s <= lat.n:
                k = (i + di * s, j + dj * s)
                if k in keys:
                    if labels[k] != labels[(i, j)]:
                        out.append(((i, j), k))
                    break
                s *= 2
    return out
