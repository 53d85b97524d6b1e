"""Branches and diagrams: save/load round trip, shared nodes, plotting."""
import json

import numpy as np
import pytest

import bifurc
from bifurc.continuation import ContinuationOptions, continuation, switch_branch
from bifurc.continuation.equilibria import EquilibriumProblem
from bifurc.diagram import BifurcationDiagram
from bifurc.io import load_branch, load_diagram, save_branch, save_diagram
from bifurc.plot import plot_diagram, save_figure


@pytest.fixture(scope="module")
def lorenz_diagram():
    m = bifurc.load_model("lorenz")
    opts = ContinuationOptions(direction=0, lam_min=0.0, lam_max=30.0, ds=0.05, ds_max=1.0)
    prob = EquilibriumProblem(m, "rho", {"rho": 0.5}, x0=[0, 0, 0])
    origin = continuation(prob, options=opts)
    c = switch_branch(prob, origin.points_of("BP")[0], options=opts)
    d = BifurcationDiagram()
    d.add_branch(origin, "origin")
    d.add_branch(c, "C+-")
    return m, d


def test_branch_round_trip(tmp_path, lorenz_diagram):
    _, d = lorenz_diagram
    b = d.branches[1]
    path = save_branch(b, tmp_path / "c")
    doc = json.loads(path.read_text())
    assert doc["format"] == "bifurc-branch" and (tmp_path / "c.npz").exists()
    b2 = load_branch(path)
    for name in ("u", "lam", "s", "state", "params", "eigenvalues", "stable"):
        assert np.array_equal(getattr(b, name), getattr(b2, name)), name
    assert b2.status is b.status and b2.param_names == b.param_names
    assert [s.kind for s in b2.special_points] == [s.kind for s in b.special_points]
    hb, hb2 = b.points_of("HB")[0], b2.points_of("HB")[0]
    assert hb2.lam == hb.lam and hb2.data["l1"] == hb.data["l1"]
    assert np.array_equal(hb2.data["eigenvalues"], hb.data["eigenvalues"])


def test_diagram_joins_branches_at_the_branch_point(tmp_path, lorenz_diagram):
    m, d = lorenz_diagram
    bps = d.special_points("BP")
    assert len(bps) == 1 and sorted(bps[0]["branches"]) == [0, 1]
    assert d.graph.degree(bps[0]["id"]) == 4  # two branches pass through it
    assert len(d.special_points("HB")) == 2
    save_diagram(d, tmp_path)
    d2 = load_diagram(tmp_path)
    assert sorted(d2.graph.nodes(data="kind")) == sorted(d.graph.nodes(data="kind"))
    assert d2.graph.number_of_edges() == d.graph.number_of_edges()
    png = save_figure(plot_diagram(d2, y="x", state_names=m.state_names), tmp_path / "d.png")
    assert png.stat().st_size > 1000


def test_saved_figures_keep_tick_labels_apart(tmp_path):
    """Issue 10 item 16: parameter values in a narrow range print with many digits; the saved figure
    has no two tick labels overlapping (checked on the drawn canvas)."""
    import matplotlib.pyplot as plt
    import numpy as np
    from bifurc.plot import _overlapping, save_figure
    fig, ax = plt.subplots(figsize=(6, 4))
    x = np.linspace(5.74848163, 5.74848171, 50)
    ax.plot(x, np.sin(1e7 * x))
    ax.ticklabel_format(useOffset=False)
    fig.set_dpi(120)
    fig.tight_layout()
    fig.canvas.draw()
    assert _overlapping(ax.get_xticklabels(), fig.canvas.get_renderer())  # the defaults collide here
    save_figure(ax, tmp_path / "t.png")
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    FigureCanvasAgg(fig).draw()  # save_figure closed the figure: draw it again as it was saved
    assert not _overlapping(ax.get_xticklabels(), fig.canvas.get_renderer())
    assert not _overlapping(ax.get_yticklabels(), fig.canvas.get_renderer())
    assert (tmp_path / "t.png").stat().st_size > 0
