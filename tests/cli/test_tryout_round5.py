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
