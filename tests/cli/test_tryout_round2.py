"""Defects found by trying bifurc as a new user, second round (one test per defect, each failing before
its fix). The models are written here, with their closed forms."""
from __future__ import annotations

import json

import numpy as np
import pytest

from bifurc.cli.main import main

#: The Bautin normal form in Cartesian coordinates, with a decoupled third state:
#: r' = r (mu + c r^2 - r^4), theta' = omega, z' = -z + x^2. Hopf at mu = 0, with (MatCont's
#: normalisation <q, q> = 1, so that r^2 = 2 |z|^2) l1 = 2 c / omega and, at c = 0, l2 = -4 / omega;
#: cycles r^2 = (c +- sqrt(c^2 + 4 mu)) / 2, their fold (LPC) at mu = -c^2 / 4, r^2 = c / 2, period
#: 2 pi / omega, multipliers 1 and exp(-2 pi / omega).
BAUTIN = """
name = "bautin3d"
kind = "flow"
[states]
x = 0.0
y = 0.0
z = 0.0
[parameters]
mu = {default = -0.1, min = -2, max = 2}
omega = 1.0
c = 1.0
[definitions]
r2 = "x**2 + y**2"
[equations]
x = "(mu + c*r2 - r2**2)*x - omega*y"
y = "omega*x + (mu + c*r2 - r2**2)*y"
z = "-z + x**2"
"""


@pytest.fixture
def bautin(tmp_path):
    f = tmp_path / "bautin.toml"
    f.write_text(BAUTIN)
    return str(f)


def test_bautin_point_prints_l2(bautin, capsys):
    """The README says the Hopf curve's Bautin point (GH) comes 'with the second Lyapunov coefficient l2',
    and diagram.json has it, but the table printed only 'omega=1'."""
    assert main(["continue", bautin, "--vary", "mu", "--range", "-1:1", "--second", "c", "--range", "-1:2",
                 "--no-progress"]) == 0
    gh, = [line for line in capsys.readouterr().out.splitlines() if line.startswith("GH")]
    assert "l2=-4 " in gh + " ", gh


def test_interrupted_continuation_exits_130(monkeypatch, tmp_path, capsys):
    """Ctrl-C during ``bifurc continue`` kept the points ('ends: interrupted; points so far kept') but the
    exit status was 0, as for a complete branch; every other subcommand exits 130 when interrupted."""
    import bifurc.continuation.engine as engine
    real, calls = engine._Walker.advance, []

    def advance(self, walk, counters):
        calls.append(1)
        if len(calls) == 6:
            raise KeyboardInterrupt
        return real(self, walk, counters)

    monkeypatch.setattr(engine._Walker, "advance", advance)
    rc = main(["continue", "brusselator", "--set", "A=1,B=1", "--vary", "B", "--range", "0.5:3", "--start", "1,1",
               "--no-progress", "--out", str(tmp_path / "o")])
    cap = capsys.readouterr()
    assert "interrupted" in cap.out
    assert rc == 130, rc
    assert "interrupted" in cap.err
    assert (tmp_path / "o" / "branch_0.npz").exists()  # the points so far are still written


def test_fold_of_cycles_marker_sits_on_the_max_curve(bautin):
    """branch.png of cycles draws max/min x over each orbit, but the LPC marker took the max at one
    neighbouring branch point (x = 0.664 on the Bautin cycles, where the curve's nose is sqrt(c/2) = 0.7071)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from bifurc import run
    from bifurc.plot import continuation_axes
    res = run.continue_cycles(bautin, "mu", (-1.0, 1.0), params={"mu": -0.1},
                              start=run.CycleStart(from_hopf=True, equilibrium=run.EquilibriumStart([0.0, 0.0, 0.0])))
    lpc, = res.branches[1].points_of("LPC")
    assert abs(lpc.lam + 0.25) < 1e-8  # mu = -c^2/4
    ax, _ = continuation_axes(res, "x")
    marks = [ln for ln in ax.lines if ln.get_marker() == "o" and len(ln.get_xdata()) == 1
             and abs(ln.get_xdata()[0] + 0.25) < 1e-8]
    plt.close(ax.figure)
    assert len(marks) == 1
    assert abs(marks[0].get_ydata()[0] - np.sqrt(0.5)) < 5e-3, marks[0].get_ydata()


def test_return_map_of_a_converged_orbit_is_not_zoomed_into_roundoff():
    """return_map.png of the van der Pol cycle after a long transient: the pairs agree to ~1e-13, and the
    axes spanned just that (tick labels '-1.001, -1.501' under an offset '1e-13-2.0086' printed over the
    axis label). A user expects the one point, with the diagonal, on a readable scale."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from bifurc import run
    from bifurc.plot import return_map_axes
    rm = run.compute_return_map("vanderpol", "y", params={"mu": 1.0}, section="x=0, up", n=8, transient=300.0)
    pairs = rm.return_map.pairs
    assert np.ptp(pairs) < 1e-9  # converged onto the cycle
    ax = return_map_axes(rm)
    ax.figure.canvas.draw()
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    offsets = ax.xaxis.get_offset_text().get_text() + ax.yaxis.get_offset_text().get_text()
    plt.close(ax.figure)
    u = float(pairs[0, 0])
    assert x0 < u < x1 and y0 < u < y1
    assert x1 - x0 >= 1e-3 * abs(u) and y1 - y0 >= 1e-3 * abs(u), (x0, x1)
    assert offsets == "", offsets


#: A forced van der Pol oscillator with the forcing phase as an angle: strongly forced (A = 3) it locks
#: 1:1 onto the forcing, a cycle of period 2 pi / w along which th turns once.
FORCED = """
name = "forced_vdp"
kind = "flow"
[states]
x = 1.0
y = 0.0
th = 0.0
[parameters]
mu = 1.0
A = 3.0
w = 1.1
[angles]
th = "2*pi"
[equations]
x = "y"
y = "mu*(1 - x**2)*y - x + A*cos(th)"
th = "w"
"""


@pytest.fixture
def forced(tmp_path):
    f = tmp_path / "forced.toml"
    f.write_text(FORCED)
    return str(f)


def test_cycle_profile_starts_at_the_reduced_angle(forced, tmp_path, capsys):
    """``bifurc cycle`` printed 'th = 0.4426 (mod 6.28319, winding 1)' but cycle.png and cycle.npz had th
    from 1100 to 1106 (the lift after the default 1000 time units of transient)."""
    out = tmp_path / "cyc"
    assert main(["cycle", forced, "--out", str(out), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert abs(doc["period"] - 2 * np.pi / 1.1) < 1e-9
    d = np.load(out / "cycle.npz")
    th = d["x"][:, 2]
    assert -np.pi <= th[0] < np.pi, th[0]
    assert np.allclose(d["x"][0], doc["state_reduced"], atol=1e-9)
    assert abs(th[-1] - th[0] - 2 * np.pi) < 1e-9  # one turn per period


def test_no_poincare_fixed_point_at_an_equilibrium(bautin, capsys):
    """Bautin at mu = -0.5 (c = 1) has no cycle (r^2 = (1 +- sqrt(1 + 4 mu))/2 is not real); the trajectory
    spirals into the origin. ``return-map --section x=0`` reported 'fixed point: y = 2.6e-23  T = 6.225
    multipliers [0.0433, 0.00198] stable': Newton converged onto the equilibrium, where the flow vanishes."""
    rc = main(["return-map", bautin, "--set", "mu=-0.5", "--x0", "0.1,0,0", "--section", "x=0", "--coord", "y",
               "--n", "10", "--json", "--no-progress"])
    doc = json.loads(capsys.readouterr().out)
    assert rc == 0
    assert doc["fixed_points"] == [], doc["fixed_points"]


@pytest.mark.parametrize("flag", ["--at", "--stop-at"])
def test_user_point_on_a_parameter_that_is_not_varied_is_refused(bautin, capsys, flag):
    """``--stop-at c=0.5`` on a branch in mu (c is 1 all along it) was accepted and did nothing: the branch
    ran to its bounds. A flag that would be ignored is refused (exit 2), naming it and the varied parameter."""
    assert main(["continue", bautin, "--vary", "mu", "--range", "-1:1", flag, "c=0.5", "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "c=0.5" in err and "mu" in err, err


def test_from_a_folder_with_no_diagram_is_bad_input(tmp_path, capsys):
    """``--from nodir --label 1`` ended in a FileNotFoundError traceback with exit 1; bad input exits 2 with
    the flag and the value named."""
    rc = main(["continue", "brusselator", "--from", str(tmp_path / "nodir"), "--label", "1", "--vary", "B",
               "--range", "0.5:3"])
    err = capsys.readouterr().err
    assert rc == 2, err
    assert "--from" in err and "nodir" in err and "Traceback" not in err


def test_phase_diagram_takes_T_and_no_progress_as_the_other_subcommands(tmp_path, capsys):
    """``bifurc phase-diagram ... --T 50 --no-progress`` was refused ('unrecognized arguments'): its window
    was spelled -T only and it had no --no-progress, unlike integrate, rotation, staircase and continue."""
    argv = ["phase-diagram", "vesicle", "--x", "eta_in", "--x-range", "4:8", "--y", "gamma", "--y-range", "0.5:2",
            "--resolution", "2", "--coarse", "2", "--transient", "10", "--T", "50", "--serial", "--no-trace",
            "--no-progress", "--out", str(tmp_path / "pd"), "--json"]
    assert main(argv) == 0
    cap = capsys.readouterr()
    assert len(json.loads(cap.out)["cells"]) == 4
    assert "phase diagram:" not in cap.err  # no progress bar


def test_branch_running_to_a_log_singularity_raises_no_overflow_warning(tmp_path):
    """x' = sqrt(mu) - x, y' = log(x) - y: the equilibria x = sqrt(mu), y = log(mu)/2 run off to y = -inf as
    mu -> 0. Following them printed 'RuntimeWarning: overflow encountered in scalar multiply' (the product
    of two test-function values, compared with 0 to see a sign change) to the user."""
    import warnings

    from bifurc import run
    f = tmp_path / "logm.toml"
    f.write_text('name = "logm"\n[states]\nx = 1.0\ny = 0.0\n[parameters]\nmu = 1.0\n'
                 '[equations]\nx = "sqrt(mu) - x"\ny = "log(x) - y"\n')
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        res = run.continue_equilibria(str(f), "mu", (-1.0, 2.0), params={"mu": 1.0},
                                      start=run.EquilibriumStart([1.0, 0.0]))
    b = res.branches[0]
    mu = b.param("mu")
    # where mu is a normal float: below it (the subnormals, reached by longer steps) mu has too few
    # digits for the closed form to hold at every point (many x share one mu there)
    normal = mu >= np.finfo(float).tiny
    assert np.allclose(b.state[normal, 0], np.sqrt(mu[normal]), rtol=1e-8)
    assert np.allclose(b.state[normal, 1], 0.5 * np.log(mu[normal]), rtol=1e-8, atol=1e-8)
    assert mu.min() < 1e-100  # it did follow the branch far down
    bad = [str(w.message) for w in caught if issubclass(w.category, RuntimeWarning)]
    assert not bad, bad


def test_constant_period_is_not_plotted_as_magnified_roundoff(bautin):
    """The Bautin cycles all have period 2 pi / omega; ``--plot-state period`` drew branch.png on a y axis
    spanning 1e-13 (offset '1e-13+6.283185307'), the roundoff of the period drawn as spikes."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from bifurc import run
    from bifurc.plot import continuation_axes
    res = run.continue_cycles(bautin, "mu", (-1.0, 1.0), params={"mu": 0.5},
                              start=run.CycleStart(guess=(1.17, 0.0, 0.5, 6.28)))
    T = res.branches[0].u[:, -1]
    assert np.allclose(T, 2 * np.pi, rtol=1e-11)
    ax, _ = continuation_axes(res, "period")
    ax.figure.canvas.draw()
    y0, y1 = ax.get_ylim()
    offset = ax.yaxis.get_offset_text().get_text()
    plt.close(ax.figure)
    assert y0 < 2 * np.pi < y1 and y1 - y0 > 1e-3, (y0, y1)
    assert offset == "", offset


def test_equilibrium_at_zero_to_newton_accuracy_is_drawn_at_zero(bautin):
    """The Bautin origin found by Newton from (0.1, 0, 0) is x ~ 5e-24: branch.png's y axis ran over
    [-2e-24, 5e-24] (offset '1e-24') and drew the residual as a curve."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from bifurc import run
    from bifurc.plot import continuation_axes
    res = run.continue_equilibria(bautin, "mu", (-1.0, 1.0), start=run.EquilibriumStart([0.1, 0.0, 0.0]))
    x = res.branches[0].state[:, 0]
    assert np.max(np.abs(x)) < 1e-12
    ax, _ = continuation_axes(res, "x")
    ax.figure.canvas.draw()
    y0, y1 = ax.get_ylim()
    offset = ax.yaxis.get_offset_text().get_text()
    plt.close(ax.figure)
    assert y0 <= -0.01 and y1 >= 0.01 and offset == "", (y0, y1, offset)


def test_interrupted_phase_diagram_message_has_no_empty_parentheses(tmp_path):
    """Ctrl-C in ``bifurc phase-diagram`` printed 'interrupted () after 42 new points' (a KeyboardInterrupt
    has no text, yet the exception object is truthy, so the 'Ctrl-C' fallback never showed)."""
    from bifurc.scan.executors import SerialExecutor
    from bifurc.scan.phase_diagram import PhaseDiagramOptions, phase_diagram

    class Interrupting(SerialExecutor):
        def run(self, fn, tasks):
            raise KeyboardInterrupt

    pd = phase_diagram("vesicle", {}, "eta_in", (4.0, 8.0), "gamma", (0.5, 2.0),
                       options=PhaseDiagramOptions(resolution=2, coarse=2), executor=Interrupting(),
                       out=str(tmp_path / "pd"))
    assert pd.status == "interrupted"
    assert "()" not in pd.message and "Ctrl-C" in pd.message, pd.message


def test_stable_line_ends_at_the_period_doubling(capsys):
    """Henon (b = 0.3): the fixed point is stable for -(1-b)^2/4 < a < 3(1-b)^2/4 = 0.3675 (closed form).
    branch.png drew the solid line on to the first unstable point, a = 0.4186, one step past the PD."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from bifurc import run
    from bifurc.plot import continuation_axes
    res = run.continue_equilibria("henon", "a", (-1.0, 1.0), params={"a": 0.1, "b": 0.3},
                                  steps=run.Steps(max_points=100))
    pd, = res.branches[0].points_of("PD")
    assert abs(pd.lam - 0.3675) < 1e-9
    ax, _ = continuation_axes(res, "x")
    solid = [ln for ln in ax.lines if ln.get_linestyle() == "-" and len(ln.get_xdata()) > 1]
    dashed = [ln for ln in ax.lines if ln.get_linestyle() == "--" and len(ln.get_xdata()) > 1]
    plt.close(ax.figure)
    xs = np.concatenate([ln.get_xdata() for ln in solid])
    assert abs(xs.max() - 0.3675) < 1e-9, xs.max()  # the stable part ends at the PD
    assert abs(xs.min() + 0.1225) < 1e-9, xs.min()  # and starts at the fold
    xd = np.concatenate([ln.get_xdata() for ln in dashed])
    assert np.any(np.abs(xd - 0.3675) < 1e-9)  # the unstable part starts there


def test_set_naming_a_parameter_twice_is_refused(bautin, capsys):
    """``--set mu=1,mu=2`` ran with mu = 2 and said nothing; which value was meant is unknown: exit 2."""
    assert main(["integrate", bautin, "--set", "mu=1,mu=2", "--T", "1"]) == 2
    err = capsys.readouterr().err
    assert "mu" in err and "twice" in err, err


def test_repeated_set_flags_add_up(bautin, capsys):
    """``--set mu=1 --set c=2`` ran with mu = -0.1 (the default): the second --set replaced the first."""
    assert main(["integrate", bautin, "--set", "mu=1", "--set", "c=2", "--T", "1", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["params"] == {"mu": 1.0, "omega": 1.0, "c": 2.0}
    assert main(["integrate", bautin, "--set", "mu=1", "--set", "mu=2", "--T", "1"]) == 2  # one name twice


def test_initial_step_above_the_largest_step_is_refused(capsys):
    """``--ds 0.5 --ds-max 0.1`` ran 6 points with steps of 0.5: the largest step was raised to --ds without a
    word. Contradictory steps are bad input (exit 2), naming both."""
    from bifurc import run
    with pytest.raises(ValueError, match="ds_max"):
        run.Steps(ds=0.5, ds_max=0.1)
    assert main(["continue", "brusselator", "--vary", "B", "--range", "0.5:3", "--start", "1,3", "--ds", "0.5",
                 "--ds-max", "0.1", "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "0.5" in err and "0.1" in err
    run.Steps(ds=0.1, ds_max=0.1)  # equal is fine


def test_tongues_text_output_has_no_python_dict_reprs(capsys):
    """``bifurc tongues`` printed how each edge ended as Python dicts: "{'edge': 'lo', 'ends': ['reached the
    parameter bound K = 1', ...]}"; the text output is sentences, the JSON has the structure."""
    argv = ["tongues", "circle_map", "--x", "K", "--x-range", "0.9:1", "--y", "Omega", "--y-range", "0.45:0.55",
            "--set", "K=1", "--T", "200", "--transient", "10", "--samples", "3", "--max-samples", "3",
            "--max-points", "3", "--no-progress"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "1:2" in out and "lo edge" in out and "hi edge" in out, out
    assert "{'" not in out and "['" not in out, out


def test_branch_legend_keys_are_solid_colour_samples(bautin):
    """The legend keys each branch by its colour, then says 'solid: stable, dashed: unstable'; but a branch
    whose first run was unstable (the Bautin cycles from the subcritical Hopf point) had a dashed key, which
    read as 'this branch is unstable'."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from bifurc import run
    from bifurc.plot import continuation_axes
    res = run.continue_cycles(bautin, "mu", (-1.0, 1.0), params={"mu": -0.1},
                              start=run.CycleStart(from_hopf=True, equilibrium=run.EquilibriumStart([0.0, 0.0, 0.0])))
    ax, _ = continuation_axes(res, "x")
    leg = ax.get_legend()
    keys = {t.get_text(): h for t, h in zip(leg.get_texts(), leg.legend_handles)}
    plt.close(ax.figure)
    cyc = [k for k in keys if k.startswith("periodic orbit")]
    assert len(cyc) == 1
    assert keys[cyc[0]].get_linestyle() == "-", keys[cyc[0]].get_linestyle()
    assert keys["dashed: unstable"].get_linestyle() == "--"


def test_rotation_x0_of_the_wrong_length_names_the_flag_and_the_states(forced, capsys):
    """``bifurc rotation forced.toml --x0 1,2`` said 'x0 has shape (2,); expected (3,)'; the other subcommands
    name the flag and the states ('--x0 1, 2: expected 3 numbers (x, y, th)')."""
    assert main(["rotation", forced, "--x0", "1,2"]) == 2
    err = capsys.readouterr().err
    assert "--x0" in err and "(x, y, th)" in err, err


def test_plot_state_period_without_cycles_is_refused(bautin, tmp_path, capsys):
    """``--plot-state period`` on equilibria (no --cycle) wrote an empty branch.png (axes 0..1, no line) and
    exited 0; equilibria have no period, so the flag is bad input there, refused before computing."""
    out = tmp_path / "o"
    rc = main(["continue", bautin, "--vary", "mu", "--range", "-1:1", "--start", "0,0,0", "--plot-state", "period",
               "--out", str(out), "--no-progress"])
    err = capsys.readouterr().err
    assert rc == 2 and "--plot-state" in err and "--cycle" in err, err
    assert not out.exists()


def test_period_one_point_found_as_a_fixed_point_of_the_square_is_named_so(capsys):
    """Henon (b = 0.3) at a = 0.2 < 3 (1 - b)^2 / 4 has no period-2 orbit, only the fixed point
    x* = (b - 1 + sqrt((1 - b)^2 + 4 a)) / (2 a) = 1.0894542. ``return-map henon --period 2`` printed it as
    'orbit 0 (period 2)'."""
    a, b = 0.2, 0.3
    xs = (b - 1 + np.sqrt((1 - b) ** 2 + 4 * a)) / (2 * a)
    argv = ["return-map", "henon", "--set", f"a={a},b={b}", "--coord", "x", "--n", "100", "--transient", "100",
            "--period", "2"]
    assert main(argv + ["--json"]) == 0
    fps = json.loads(capsys.readouterr().out)["fixed_points"]
    assert fps and all(abs(fp["coord"] - xs) < 1e-9 for fp in fps)
    assert all(fp["period"] == 2 and fp["minimal_period"] == 1 for fp in fps)
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "(period 2)" not in out and "fixed point" in out, out
