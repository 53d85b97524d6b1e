"""What the figures and branch files show (issue 10 items 15 and 16)."""
import numpy as np
import pytest

from bifurc.cli.main import main
from bifurc.io import load_diagram


def _brusselator(t, u, A, B):
    x, y = u
    return [A - (B + 1) * x + x * x * y, B * x - x * x * y]


def test_cycle_branch_files_hold_each_orbit_and_period_is_plotted(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["continue", "brusselator", "--cycle", "--set", "A=1,B=1.5", "--vary", "B", "--range", "1.5:2.3",
                 "--from-hopf", "--out", str(out), "--plot-state", "period"]) == 0
    capsys.readouterr()
    assert (out / "branch.png").stat().st_size > 1000
    d = load_diagram(out)
    cyc = d.branches[1]
    phase, X = cyc.meta["profile_phase"], cyc.meta["profile_x"]
    assert X.shape == (len(cyc), len(phase), 2) and phase[0] == 0 and phase[-1] == 1
    # the last orbit (B = 2.3) against scipy on the hand-written equations: the same points at the same
    # phases, and its max and min of x (what the plot draws) far from the equilibrium x = A = 1
    from scipy.integrate import solve_ivp
    i = int(np.argmax(cyc.lam))
    T = cyc.u[i, -1]
    sol = solve_ivp(_brusselator, (0, T), X[i, 0], args=(1.0, cyc.lam[i]), t_eval=phase * T, method="DOP853",
                    rtol=1e-12, atol=1e-13)
    assert X[i] == pytest.approx(sol.y.T, abs=1e-7)
    assert X[i, :, 0].max() > 1.5 and X[i, :, 0].min() < 0.7


def test_legends_say_what_lines_mean_and_key_the_fixed_points():
    import matplotlib.pyplot as plt

    from bifurc import run
    from bifurc.plot import plot_diagram, return_map_axes
    res = run.continue_equilibria("brusselator", "B", (0.5, 3.0), params={"A": 1, "B": 1},
                                  start=run.EquilibriumStart([1, 1]))
    ax = plot_diagram(res.diagram, state_names=res.model.state_names)
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    assert texts == ["equilibrium in B", "solid: stable", "dashed: unstable"]
    plt.close(ax.figure)
    # circle map at K = 0.5, Omega = 0.01: one stable and one unstable fixed point (|Omega| < K / 2 pi)
    rm = run.compute_return_map("circle_map", "x", params={"Omega": 0.01, "K": 0.5}, n=200, fixed_points=6)
    ax = return_map_axes(rm)
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "diagonal" in texts and "stable fixed point (period 1)" in texts
    plt.close(ax.figure)


def test_a_1d_map_gets_its_graph_and_a_cobweb():
    import matplotlib.pyplot as plt

    from bifurc import run
    from bifurc.plot import return_map_axes
    rm = run.compute_return_map("circle_map", "x", params={"Omega": 0.3, "K": 0.9}, n=100, fixed_points=0)
    u, fu = rm.graph
    # the circle map by hand, reduced into [-1/2, 1/2)
    f = (u + 0.3 - 0.9 / (2 * np.pi) * np.sin(2 * np.pi * u) + 0.5) % 1 - 0.5
    ok = np.isfinite(fu)
    assert ok.mean() > 0.99 and fu[ok] == pytest.approx(f[ok], abs=1e-12)
    ax = return_map_axes(rm)
    assert len(ax.figure.axes) == 2
    texts = [t.get_text() for t in ax.figure.axes[1].get_legend().get_texts()]
    assert texts[0] == "graph x -> f(x)" and texts[1] == "diagonal" and texts[2].startswith("cobweb")
    plt.close(ax.figure)
    flow = run.compute_return_map("adler", "psi", params={"nu": 1.5, "K": 1}, section="psi=1", n=4, fixed_points=0)
    assert flow.graph is None
