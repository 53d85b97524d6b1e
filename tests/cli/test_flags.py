"""Every flag is honoured or refused, the same way in every subcommand (issue 10 item 11)."""
import json

import numpy as np
import pytest

from bifurc.cli.main import main

BR = ["continue", "brusselator", "--set", "A=1,B=1", "--vary", "B", "--range", "0.5:3", "--start", "1,1"]


def _rc(argv, capsys):
    try:
        rc = main(argv)
    except SystemExit as exc:
        rc = exc.code
    return rc, capsys.readouterr().err


@pytest.mark.parametrize("argv, flag", [
    (BR + ["--from-hopf"], "--from-hopf"),
    (BR + ["--guess", "1,2,6"], "--guess"),
    (BR + ["--segments", "3"], "--segments"),
    (BR + ["--curve", "HB"], "--curve"),
    (BR + ["--plot-state", "x"], "--plot-state"),
    (BR + ["--winding", "x=1"], "--winding"),
    (["continue", "circle_map", "--set", "Omega=0,K=0.5", "--vary", "Omega", "--range=-0.2:0.2",
      "--winding", "y=1"], "--winding y"),
    (["continue", "brusselator", "--cycle", "--set", "A=1,B=2.1", "--vary", "B", "--range", "2:2.2",
      "--guess", "1,2.5,6.3", "--period", "6.3"], "--period"),
    (["continue", "brusselator", "--cycle", "--set", "A=1,B=2.1", "--vary", "B", "--range", "2:2.2",
      "--guess", "1,2.5,6.3", "--start", "1,2"], "--start"),
    (["continue", "brusselator", "--cycle", "--set", "A=1,B=1.5", "--vary", "B", "--range", "1.5:2.5",
      "--from-hopf", "--winding", "x=0"], "--winding"),
    (["cycle", "vanderpol", "--guess", "2,0,6.6", "--x0", "1,1"], "--x0"),
    (["cycle", "vanderpol", "--guess", "2,0", "--period", "6.6"], "--period"),
    (["integrate", "vanderpol", "--T", "1", "--h", "0.1"], "--h"),
    (["integrate", "vanderpol", "--T", "1", "--method", "dop853", "--tol", "1e-9"], "--tol"),
    (["integrate", "vanderpol", "--T", "1", "--rtol", "1e-9"], "--rtol"),
    (["return-map", "circle_map", "--coord", "x", "--n", "5", "--trajectories", "4"], "--trajectories"),
    (["return-map", "circle_map", "--coord", "x", "--n", "5", "--method", "dop853"], "--method"),
])
def test_a_flag_that_would_be_ignored_is_refused(argv, flag, capsys):
    rc, err = _rc(argv, capsys)
    assert rc == 2 and flag in err and "Traceback" not in err, err


def test_period_is_a_maps_iterate_in_continue(capsys):
    # the circle map at Omega = 0.5: x = 0 maps to 0.5 and back to 1 = 0 + 1, a period-2 point with
    # winding 1; every point of its branch must satisfy f(f(x)) = x + 1 (checked on model.rhs, the map)
    from bifurc.model import load_model
    m = load_model("circle_map")
    assert main(["continue", "circle_map", "--set", "Omega=0.5,K=0.5", "--vary", "Omega", "--range", "0.45:0.55",
                 "--start", "0", "--period", "2", "--winding", "x=1", "--json"]) in (0, 1)
    pts = json.loads(capsys.readouterr().out)["branches"][0]["points"]
    assert len(pts) > 5
    for p in pts[::5]:
        x = np.array(p["state"], float)
        pr = p["params"]
        x2 = m.rhs(m.rhs(x, pr), pr)
        assert x2 == pytest.approx(x + 1, abs=1e-10)


def test_integrate_out_writes_the_trajectory(tmp_path, capsys):
    assert main(["integrate", "vanderpol", "--set", "mu=0", "--x0", "1,0", "--T", "3", "--out", str(tmp_path)]) == 0
    with np.load(tmp_path / "integrate.npz") as z:
        t, x = z["t"], z["x"]
    # mu = 0: the harmonic oscillator x = cos t, y = -sin t (a closed form)
    assert x[:, 0] == pytest.approx(np.cos(t), abs=1e-10) and x[:, 1] == pytest.approx(-np.sin(t), abs=1e-10)
    assert (tmp_path / "integrate.png").stat().st_size > 1000
