"""Defects found by the fifth tryout (the torus commands and the I/O), each test failing before its fix."""
import pytest

from bifurc.cli.main import main

PD = ["phase-diagram", "adler", "--x", "nu", "--x-range", "0:1", "--y", "K", "--y-range", "0.5:1",
      "--coarse", "2", "--resolution", "2", "--serial", "--no-progress"]


@pytest.mark.parametrize("where", ["file", "under_file", "unwritable"])
def test_phase_diagram_out_that_cannot_be_written_is_bad_input(where, tmp_path, capsys):
    """``bifurc phase-diagram adler ... --out /proc/x`` ended with a FileNotFoundError traceback and exit
    1 (the other subcommands check --out before computing: exit 2 naming the folder)."""
    f = tmp_path / "a_file"
    f.write_text("x")
    out = {"file": f, "under_file": f / "sub", "unwritable": "/proc/bifurc_out"}[where]
    assert main(PD + ["--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"--out {out}" in err and "Traceback" not in err
    assert f.read_text() == "x"


@pytest.mark.parametrize("cmd", [["rotation", "circle_map"],
                                 ["staircase", "circle_map", "--vary", "Omega", "--range", "0:0.5"],
                                 ["tongues", "circle_map", "--x", "K", "--x-range", "0:1", "--y", "Omega",
                                  "--y-range", "0:0.5"]])
@pytest.mark.parametrize("flags", [["--T", "10.5"], ["--transient", "0.5"], ["--T", "1"]])
def test_a_maps_window_and_transient_are_whole_iterations(cmd, flags, capsys):
    """``bifurc rotation circle_map --T 10.5 --transient 0.5`` averaged over 10 iterates, discarded none
    and printed 'weighted average over T = 10 after 0.5'; ``--T 1`` averaged over 2."""
    assert main(cmd + flags + ["--no-progress"] * (cmd[0] != "rotation")) == 2
    err = capsys.readouterr().err
    assert f"{flags[0]} {flags[1]}" in err and "number of iterations" in err and "Traceback" not in err


def test_a_maps_whole_window_is_taken(capsys):
    """The check does not refuse what is right: T = 10 iterations of the circle map at K = 0 (a rigid
    rotation by Omega) gives the rotation number Omega exactly."""
    assert main(["rotation", "circle_map", "--set", "K=0,Omega=0.25", "--T", "10", "--transient", "3"]) == 0
    out = capsys.readouterr().out
    assert "T = 10 after 3" in out and "f[x] =  0.25 " in out


@pytest.mark.parametrize("cmd", [["staircase", "adler", "--vary", "nu", "--range", "0:1"],
                                 ["tongues", "circle_map", "--x", "K", "--x-range", "0:1", "--y", "Omega",
                                  "--y-range", "0:0.5"]])
def test_max_samples_below_the_uniform_samples_is_refused(cmd, capsys):
    """``bifurc staircase adler --vary nu --range 0:1 --max-samples 1`` ran 12 samples and more (the
    budget was silently raised to --samples, default 12)."""
    assert main(cmd + ["--max-samples", "5", "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "--max-samples 5" in err and "--samples 12" in err
