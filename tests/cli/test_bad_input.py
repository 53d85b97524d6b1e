"""Bad command-line input: exit status 2 and a message naming the bad value and what was expected,
before anything is computed."""
import pytest

from bifurc.cli.common import parse_assignments, parse_floats
from bifurc.cli.main import main


def _err(argv, capsys):
    try:
        rc = main(argv)
    except SystemExit as exc:  # argparse's own errors
        rc = exc.code
    cap = capsys.readouterr()
    return rc, cap.err


ADLER = ["return-map", "adler", "--set", "nu=1.5,K=1", "--section", "psi=1", "--coord", "psi", "--n", "4"]


@pytest.mark.parametrize("argv, names", [
    (ADLER + ["--x0", "0.3", "--lo", "nan", "--json"], ["--lo", "'nan'", "finite"]),
    (ADLER + ["--lo", "inf"], ["--lo", "'inf'", "finite"]),
    (ADLER + ["--x0", "nan,0"], ["--x0", "'nan'", "finite"]),
    (ADLER + ["--fixed-points", "-1"], ["--fixed-points", "'-1'", ">= 0"]),
    (ADLER + ["--transient", "-5"], ["--transient", "'-5'", ">= 0"]),
    (ADLER + ["--trajectories", "0"], ["--trajectories", "'0'", ">= 1"]),
    (["integrate", "capsule", "--T", "0"], ["--T", "'0'", "> 0"]),
    (["integrate", "capsule", "--T", "nan"], ["--T", "'nan'", "> 0"]),
    (["integrate", "capsule", "--T", "10", "--transient", "-5"], ["--transient", "'-5'", ">= 0"]),
    (["integrate", "capsule", "--T", "10", "--transient", "20"], ["--transient 20", "< --T 10"]),
    (["integrate", "capsule", "--x0", "0.3,,0"], ["--x0", "'0.3,,0'", "item 2 is empty"]),
    (["integrate", "lorenz", "--set", "rho=nan"], ["--set", "'rho=nan'", "finite"]),
    (["cycle", "capsule", "--winding", "theta=x"], ["--winding item 'theta=x'", "not a number"]),
    (["cycle", "capsule", "--segments", "0"], ["--segments", "'0'", ">= 1"]),
    (["continue", "brusselator", "--set", "A=1,B=1", "--vary", "B", "--range", "0.5:3", "--start", "1,1",
      "--plot-state", "zz"], ["--plot-state 'zz'", "x, y", "A, B"]),
    (["continue", "brusselator", "--vary", "B", "--range", "0.5:3", "--ds", "-1"], ["--ds", "'-1'", "> 0"]),
    (["continue", "brusselator", "--vary", "B", "--range", "0.5:nan"], ["0.5:nan", "finite"]),
])
def test_bad_input_exits_2_naming_the_value(argv, names, capsys):
    rc, err = _err(argv, capsys)
    assert rc == 2
    for s in names:
        assert s in err, (s, err)
    assert "Traceback" not in err


def test_plot_state_is_checked_before_the_computation(capsys, tmp_path):
    # a bad --plot-state used to raise KeyError in plot.py after the whole continuation ran
    out = tmp_path / "o1"
    rc, err = _err(["continue", "brusselator", "--set", "A=1,B=1", "--vary", "B", "--range", "0.5:3",
                    "--start", "1,1", "--plot-state", "zz", "--out", str(out)], capsys)
    assert rc == 2 and "zz" in err and not out.exists()


def test_negative_range_start_is_accepted_in_both_spellings(capsys):
    import json
    docs = []
    for argv in (["--range", "-0.6:0.6"], ["--range=-0.6:0.6"]):
        rc = main(["continue", "adler", "--set", "nu=0,K=1", "--vary", "nu", *argv, "--json"])
        assert rc == 0
        docs.append(json.loads(capsys.readouterr().out))
    # adler psi' = nu - K sin psi: equilibria only for |nu| <= K, so the branch stays in [-0.6, 0.6]
    # and both spellings give the same document (up to the wall time)
    for d in docs:
        d.pop("wall_s", None)
    assert docs[0] == docs[1]


def test_parsers_name_the_flag_and_item():
    import argparse
    assert parse_assignments("a=1, b=2.5") == {"a": 1.0, "b": 2.5}
    assert parse_assignments("") == {}
    with pytest.raises(argparse.ArgumentTypeError, match=r"--winding item 'theta=x'"):
        parse_assignments("theta=x", "--winding")
    with pytest.raises(argparse.ArgumentTypeError, match=r"--set 'a=1,,b=2': empty item"):
        parse_assignments("a=1,,b=2")
    assert parse_floats("0.3, 0, -1e-3", "--x0").tolist() == [0.3, 0.0, -1e-3]
    with pytest.raises(argparse.ArgumentTypeError, match=r"--x0 '0.3,,0': item 2 is empty"):
        parse_floats("0.3,,0", "--x0")
    with pytest.raises(argparse.ArgumentTypeError, match=r"item 'inf' is not a finite number"):
        parse_floats("1,inf", "--start")


def test_cycle_guess_beyond_alpha_max_names_the_domain(capsys):
    # alpha = 0.5 > alpha_max = 0.356 (MODEL.md): not "the vector field vanishes" (review A7)
    rc = main(["cycle", "capsule", "--set", "eta_in=5.5,gamma=1.2,k_e=1", "--guess", "0.5,0,0,11"])
    cap = capsys.readouterr()
    assert rc == 1
    assert "domain" in cap.err + cap.out and "alpha_max" in cap.err + cap.out
    assert "vanishes" not in cap.err + cap.out


def test_negative_comma_lists_are_values(capsys):
    import json
    import numpy as np
    # --start: Lorenz's equilibrium C- = (-q, -q, rho - 1), q = sqrt(beta (rho - 1)), from a negative guess
    assert main(["continue", "lorenz", "--set", "rho=28", "--vary", "rho", "--range", "27:29",
                 "--start", "-8.5,-8.5,27", "--json"]) == 0
    pts = json.loads(capsys.readouterr().out)["branches"][0]["points"]
    assert len(pts) > 10
    for p in pts:
        q = np.sqrt(8 / 3 * (p["params"]["rho"] - 1))
        assert p["state"] == pytest.approx([-q, -q, p["params"]["rho"] - 1], abs=1e-9)
    # --x0 -1,1: the final state of x' = y, y' = -x... (vanderpol with mu = 0 is the harmonic oscillator:
    # from (-1, 1), after T = 2 pi the state is back at (-1, 1))
    assert main(["integrate", "vanderpol", "--set", "mu=0", "--x0", "-1,1", "--T", str(2 * np.pi), "--json"]) == 0
    fs = json.loads(capsys.readouterr().out)["final_state"]
    assert [fs["x"], fs["y"]] == [pytest.approx(-1, abs=1e-9), pytest.approx(1, abs=1e-9)]
    # --guess with negative items: stuart_landau's circle of radius 1, period 2 pi, from (-1.1, 0)
    assert main(["cycle", "stuart_landau", "--set", "mu=1,omega=1,c=0", "--guess", "-1.1,-0.1,6", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["period"] == pytest.approx(2 * np.pi, rel=1e-10)
