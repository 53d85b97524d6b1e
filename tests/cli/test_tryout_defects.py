"""Defects found by trying the CLI as a new user (one test per defect, each failing before its fix)."""
from __future__ import annotations

import pytest

from bifurc.cli.main import main

QUICK = ["--T", "50", "--transient", "10", "--samples", "2", "--max-samples", "2"]


@pytest.mark.parametrize("argv", [
    ["staircase", "circle_map", "--vary", "Omega", "--range", "0:1"] + QUICK,
    ["tongues", "circle_map", "--x", "K", "--x-range", "0:1", "--y", "Omega", "--y-range", "0:1",
     "--max-q", "1"] + QUICK,
])
def test_rotation_out_onto_a_file_is_bad_input(tmp_path, capsys, argv):
    """--out onto an existing file: exit 2 with the flag named, before computing (was a traceback, exit 1)."""
    f = tmp_path / "afile"
    f.write_text("keep me")
    assert main(argv + ["--out", str(f)]) == 2
    err = capsys.readouterr().err
    assert "--out" in err and "existing file" in err and "Traceback" not in err
    assert f.read_text() == "keep me"
