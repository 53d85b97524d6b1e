"""The phase diagram's picture: quadtree cells filled by label, disagreeing cells split by the traced curve.

Truth: the Brusselator's Hopf curve B = 1 + A^2 (closed form): below it the equilibrium is stable,
above it the limit cycle.
"""
import sys
from pathlib import Path

import numpy as np
import pytest

from bifurc.scan.executors import SerialExecutor
from bifurc.scan.figure import label_image, plot_phase_diagram
from bifurc.scan.grid import leaf_cells
from bifurc.scan.phase_diagram import phase_diagram

sys.path.insert(0, str(Path(__file__).parent))
from diagram_case import CASE, options  # noqa: E402


@pytest.fixture(scope="module")
def diagram():
    return phase_diagram(*CASE, options=options(), executor=SerialExecutor())


def test_leaves_tile_the_square(diagram):
    lat = diagram.lattice
    area = sum(s * s for _, _, s in leaf_cells(lat, diagram.labels()))
    assert area == lat.n ** 2


def test_pixels_take_the_side_of_the_hopf_curve(diagram, tmp_path):
    assert any(b["type"] == "HB" for b in diagram.boundaries)
    m = 160
    img, names = label_image(diagram, m)
    (x0, x1), (y0, y1) = diagram.x_range, diagram.y_range
    A = x0 + (x1 - x0) * (np.arange(m) + 0.5) / m
    B = y0 + (y1 - y0) * (np.arange(m) + 0.5) / m
    AA, BB = np.meshgrid(A, B)
    lat = diagram.lattice
    labels = diagram.labels()
    # pixels of cells whose corners are all 'equilibrium' or 'periodic' (not the undecided ones near
    # the Hopf curve), further than two pixels from the curve
    ok = np.zeros((m, m), bool)
    for i, j, s in leaf_cells(lat, labels):
        corners = [labels.get(c) for c in ((i, j), (i + s, j), (i, j + s), (i + s, j + s))]
        if set(corners) <= {"equilibrium", "periodic"}:
            ci = (AA - x0) / (x1 - x0) * lat.n
            cj = (BB - y0) / (y1 - y0) * lat.n
            ok |= (ci >= i) & (ci < i + s) & (cj >= j) & (cj < j + s)
    far = np.abs(BB - (1 + AA ** 2)) > 2 * (y1 - y0) / m
    sel = ok & far
    assert sel.sum() > 0.5 * m * m
    want = np.where(BB < 1 + AA ** 2, names.index("equilibrium"), names.index("periodic"))
    assert np.array_equal(img[sel], want[sel])
    # and some of those pixels lie in cells whose corners disagree: the traced curve split them
    split = np.zeros((m, m), bool)
    for i, j, s in leaf_cells(lat, labels):
        corners = {labels.get(c) for c in ((i, j), (i + s, j), (i, j + s), (i + s, j + s))}
        if corners == {"equilibrium", "periodic"}:
            ci = (AA - x0) / (x1 - x0) * lat.n
            cj = (BB - y0) / (y1 - y0) * lat.n
            split |= (ci >= i) & (ci < i + s) & (cj >= j) & (cj < j + s)
    assert (split & far).sum() > 20
    plot_phase_diagram(diagram, tmp_path / "pd.png")
    assert (tmp_path / "pd.png").stat().st_size > 10_000
