"""Defects the tryout rounds found and left alone, each test failing before its fix."""
import time

import pytest

from bifurc.cli.main import main


@pytest.mark.parametrize("argv, flag", [
    (["rotation", "circle_map", "--T", "1e12"], "--T 1e+12 with --transient 1000"),
    (["rotation", "circle_map", "--transient", "1e300"], "--T 4000 with --transient 1e+300"),
    (["staircase", "circle_map", "--vary", "Omega", "--range", "0:1", "--T", "1e9", "--no-progress"],
     "--T 1e+09 with --transient 1000"),
    (["return-map", "circle_map", "--coord", "x", "--n", "1000000000000", "--no-progress"], "--n 1000000000000"),
    (["return-map", "circle_map", "--coord", "x", "--transient", "1e9", "--no-progress"],
     "--n 2000 with --transient 1e+09"),
    (["return-map", "adler", "--coord", "psi", "--section", "psi=0", "--n", "1000000000", "--no-progress"],
     "--n 1000000000")])
def test_iteration_and_crossing_counts_beyond_the_budget_are_refused_up_front(argv, flag, capsys):
    """``bifurc rotation circle_map --T 1e12`` (and a map's --transient, staircase's --T, return-map's --n)
    iterated on, keeping every iterate, until the memory ran out (2.6 GB after 30 s); ``return-map adler ...
    --n 1e9`` collected crossings for hours. Now: exit 2 at once, naming the flag, its value and the bound
    of 10**7 iterations or crossings."""
    t0 = time.perf_counter()
    rc = main(argv)
    err = capsys.readouterr().err
    assert rc == 2 and flag in err and "at most 10000000" in err, err
    assert time.perf_counter() - t0 < 10


def test_iterate_map_refuses_more_iterations_than_the_budget():
    """The library's own bound (``iterate_map``, which keeps every iterate), with ``n + transient`` named;
    a count within it is iterated (the circle map at K = 0 rotates by Omega an iteration)."""
    from bifurc.maps import iterate_map
    from bifurc.maps.options import MAX_COUNT
    with pytest.raises(ValueError, match=f"n \\+ transient = {MAX_COUNT} \\+ 1: expected at most {MAX_COUNT}"):
        iterate_map("circle_map", [0.0], MAX_COUNT, {"K": 0.0}, transient=1)
    orb = iterate_map("circle_map", [0.0], 10, {"K": 0.0, "Omega": 0.25}, transient=2)
    assert orb.ok and orb.x[-1][0] == pytest.approx(3.0)


def test_circle_map_cobweb_is_broken_where_the_angle_wraps():
    """``bifurc return-map circle_map --coord x --set Omega=0.3,K=0.9 --out DIR``: the cobweb beside the
    pairs joined iterates on either side of the wrap x = 1/2 -> -1/2 by lines across the whole panel. Truth:
    the lift ``x_{n+1} = x_n + Omega - K/(2 pi) sin(2 pi x_n)`` iterated here: the cobweb is one vertical and
    one horizontal move of ``x_{n+1} - x_n`` a step, so its drawn length is twice the sum of the steps, and
    every drawn point lies in the reduction interval [-1/2, 1/2]."""
    import matplotlib.pyplot as plt
    import numpy as np

    from bifurc.plot import return_map_axes
    from bifurc.run import compute_return_map
    om, K, steps = 0.3, 0.9, 40
    run = compute_return_map("circle_map", "x", params={"Omega": om, "K": K}, n=200, fixed_points=0)
    ax = return_map_axes(run)
    fig = ax.figure
    cob = next(ln for a in fig.axes for ln in a.get_lines() if "cobweb" in str(ln.get_label()))
    x, y = np.asarray(cob.get_xdata(), float), np.asarray(cob.get_ydata(), float)
    plt.close(fig)
    lift = [float(run.return_map.lifts[0])]
    for _ in range(steps):
        lift.append(lift[-1] + om - K / (2 * np.pi) * np.sin(2 * np.pi * lift[-1]))
    expected = 2 * np.sum(np.abs(np.diff(lift)))
    ok = np.isfinite(x[1:]) & np.isfinite(x[:-1])
    drawn = np.sum(np.hypot(np.diff(x), np.diff(y))[ok])
    assert drawn == pytest.approx(expected, rel=1e-9)
    fin = np.isfinite(x)
    assert np.all((x[fin] >= -0.5 - 1e-12) & (x[fin] <= 0.5 + 1e-12) & (y[fin] >= -0.5 - 1e-12)
                  & (y[fin] <= 0.5 + 1e-12))
    assert np.isnan(x).sum() >= 2  # the orbit goes round: the path is broken at the wraps


def test_cycle_next_to_a_weakly_stable_focus_names_the_equilibrium(capsys):
    """``bifurc cycle vesicle --set eta_in=5.75,gamma=1.525`` (next to the Hopf curve of README's phase
    diagram) said 'the motion looks aperiodic ... may be chaotic or a torus': the integration spirals onto
    a stable focus too slowly to reach it in the transient. Now: status ``equilibrium`` (exit 1) naming it.
    Truth: the equilibrium by scipy's fsolve on the model's right-hand side, and a finite-difference
    Jacobian there with a complex pair of small negative real part."""
    import json
    import re

    import numpy as np
    from scipy.optimize import fsolve

    import bifurc
    rc = main(["cycle", "vesicle", "--set", "eta_in=5.75,gamma=1.525", "--json"])
    doc = json.loads(capsys.readouterr().out)
    assert rc == 1 and doc["status"] == "equilibrium", doc["message"]
    assert "slowly attracting equilibrium" in doc["message"] and "aperiodic" not in doc["message"]
    named = [float(v) for v in re.search(r"alpha = (\S+), theta = (\S+),", doc["message"]).groups()]
    m = bifurc.load_model("vesicle")
    p = m.param_dict({"eta_in": 5.75, "gamma": 1.525})
    f = lambda x: np.asarray(m.rhs(list(x), p), float)  # noqa: E731
    x = fsolve(f, named, xtol=1e-13)
    assert np.max(np.abs(f(x))) < 1e-12 and np.allclose(named, x, atol=1e-8)
    h = 1e-6
    J = np.column_stack([(f(x + h * e) - f(x - h * e)) / (2 * h) for e in np.eye(2)])
    ev = np.linalg.eigvals(J)
    assert np.all(ev.imag != 0) and np.all((-1e-3 < ev.real) & (ev.real < 0))


def test_cycle_on_a_chaotic_attractor_still_says_aperiodic(capsys):
    """The equilibrium test above leaves a chaotic attractor alone (the Lorenz system's equilibria are
    unstable at rho = 28)."""
    assert main(["cycle", "lorenz"]) == 1
    assert "no cycle: aperiodic" in capsys.readouterr().err


@pytest.mark.parametrize("method, atol", [("taylor", 1e-7), ("dop853", 1e-4)])
def test_integrate_interrupted_keeps_the_trajectory_so_far(method, atol, tmp_path, capsys):
    """``bifurc integrate lorenz --T 200000 --out DIR`` stopped by Ctrl-C kept nothing ('bifurc: interrupted',
    exit 130, no files), and with the Taylor method took the Ctrl-C only once the whole heyoka call had
    run to the end or to its 10**7-step budget. Now the steps so far are printed and written, exit 130,
    with status interrupted. A real SIGINT (Python's own handler) 1.5 s in; truth: the Stuart-Landau
    oscillator at mu = omega = 1, c = 0 from r0 = 0.1 is r(t) = (1 + 99 exp(-2t))^(-1/2) at angle t."""
    import json
    import os
    import signal
    import threading

    import numpy as np
    assert main(["integrate", "stuart_landau", "--T", "10", "--method", method]) == 0  # compiled beforehand
    capsys.readouterr()
    out = tmp_path / "run"
    timer = threading.Timer(1.5, os.kill, (os.getpid(), signal.SIGINT))
    t0 = time.perf_counter()
    timer.start()
    try:
        rc = main(["integrate", "stuart_landau", "--x0", "0.1,0", "--T", "1e8", "--method", method,
                   "--out", str(out), "--json"])
    finally:
        timer.cancel()
    cap = capsys.readouterr()
    assert rc == 130, cap.err
    assert time.perf_counter() - t0 < 60
    doc = json.loads(cap.out)
    assert doc["status"] == "interrupted" and "interrupted (KeyboardInterrupt) at t = " in cap.err
    assert "the trajectory so far is printed and written" in cap.err
    data = np.load(out / "integrate.npz")
    t, x = data["t"], data["x"]
    assert len(t) > 100 and 10 < t[-1] < 1e8 and doc["T"] == t[-1] and np.all(np.diff(t) > 0)
    assert [doc["final_state"]["x"], doc["final_state"]["y"]] == x[-1].tolist()
    r = 1 / np.sqrt(1 + 99 * np.exp(-2 * t))
    assert np.max(np.abs(x - np.column_stack([r * np.cos(t), r * np.sin(t)]))) < atol
    assert json.loads((out / "integrate.json").read_text())["status"] == "interrupted"


@pytest.mark.parametrize("method", ["taylor", "dop853"])
def test_integrate_out_of_its_step_budget_keeps_the_steps_it_took(method, monkeypatch, tmp_path, capsys):
    """An integration that ran out of its step budget (``max_steps``, 10**7: 'bifurc integrate lorenz --T
    1e6' reached it at t = 309099 after ~7 s) exited 2 keeping nothing. The error stands (exit 2, the
    budget named); the steps taken are now printed and written too. Here the budget is 300 steps, on van
    der Pol at mu = 0, x'' + x = 0: every kept state is the closed form (x, y) = (2 cos t, -2 sin t)."""
    import functools
    import json
    import numpy as np
    import importlib
    mod = importlib.import_module("bifurc.integrate")  # the module (bifurc.integrate is its function)
    monkeypatch.setattr(mod, "integrate", functools.partial(mod.integrate, max_steps=300))
    out = tmp_path / "run"
    rc = main(["integrate", "vanderpol", "--set", "mu=0", "--T", "1e5", "--method", method, "--out", str(out)])
    cap = capsys.readouterr()
    assert rc == 2 and "max_steps" in cap.err and "the trajectory to t = " in cap.err and "printed and written" in cap.err
    doc = json.loads((out / "integrate.json").read_text())
    assert doc["status"] == "integration_error" and doc["steps"] == 300
    z = np.load(out / "integrate.npz")
    t, x = z["t"], z["x"]
    assert len(t) > 100 and t[0] == 0.0 and 0 < t[-1] < 1e5 and np.all(np.diff(t) > 0)
    tol = 1e-12 if method == "taylor" else 1e-7
    np.testing.assert_allclose(x[:, 0], 2 * np.cos(t), atol=tol * (1 + t[-1]))
    np.testing.assert_allclose(x[:, 1], -2 * np.sin(t), atol=tol * (1 + t[-1]))
    assert f"integrated to T = {t[-1]:g}" in cap.out
