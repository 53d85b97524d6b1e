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


def test_bench_rotation_section_is_a_section(tmp_path, monkeypatch):
    """``bifurc bench``'s rotation section returned a list: the report said 'failed: TypeError ... expected a
    Section' and the exit status was 1. The heavy measurements are replaced by two rows; the conversion is real."""
    import bifurc.rotation.plots as plots
    from bifurc.bench import discover, run_sections
    from bifurc.bench.runner import select
    script, = select(discover(), ["rotation"])
    mod = script.module
    rows = [{"case": "c", "estimator": est, "T": 1.0, "seconds": 0.5, "wall_seconds": 0.5, "error": 1e-9,
             "error_bar": 1e-9} for est in ("weighted", "plain")]
    monkeypatch.setattr(mod, "estimators", lambda name, *a: (rows, {"case": name, "ratio": 2.0}))
    monkeypatch.setattr(mod, "capsule_state", lambda model: [0.3, 0.0, 0.0])
    monkeypatch.setattr(mod, "staircase_case", lambda model, quick: (None, {"case": "staircase", "samples": 3}))
    monkeypatch.setattr(plots, "plot_staircase", lambda st, path: None)
    monkeypatch.setattr(mod, "_plot", lambda rows, path: None)
    real = mod.measure
    monkeypatch.setattr(mod, "measure", lambda quick, out_dir=None: real(quick, tmp_path))
    sec, = run_sections([script], quick=True)
    assert sec.status == "ok", sec.status
    cases = [r[0] for r in sec.tables[0].rows]
    assert cases == ["capsule gamma = 0.045 (quasi-periodic)", "Kuramoto pair (closed form)", "staircase"]
    assert sec.figures[0].series["c: weighted"] == [(0.5, 1e-9), (0.5, 1e-9)]


def test_tongues_max_q_defaults_to_8(capsys):
    """``bifurc tongues --help`` says '--max-q (default ... staircase and tongues: 8)'; without the flag it
    refused with exit 2 ('--max-q Q is required')."""
    import json
    argv = ["tongues", "circle_map", "--x", "K", "--x-range", "0.9:1", "--y", "Omega", "--y-range", "0.45:0.55",
            "--set", "K=1", "--T", "200", "--transient", "10", "--samples", "3", "--max-samples", "3",
            "--max-points", "3", "--json"]
    assert main(argv) == 0
    doc = json.loads(capsys.readouterr().out)
    assert [(t["p"], t["q"]) for t in doc["tongues"]] == [(1, 2)]
    assert main(argv[:-1] + ["--max-q", "0"]) == 2


def test_rotation_same_angle_twice_is_bad_input(capsys):
    """``--angles th1,th1`` ran, failed to converge a '1:1 orbit' of th1 against itself and answered 'chaotic or
    undecided' with exit 0; it is bad input (exit 2, the angles named)."""
    assert main(["rotation", "coupled_phases", "--angles", "th1,th1", "--T", "50", "--transient", "10"]) == 2
    assert "two different angle states" in capsys.readouterr().err


@pytest.mark.parametrize("argv", [
    ["staircase", "circle_map", "--vary", "Omega", "--range", "0:1"] + QUICK,
    ["tongues", "circle_map", "--x", "K", "--x-range", "0.9:1", "--y", "Omega", "--y-range", "0.45:0.55",
     "--set", "K=1", "--max-q", "1", "--max-points", "3"] + QUICK,
])
def test_staircase_and_tongues_take_no_progress(capsys, argv):
    """``--no-progress`` (as in ``bifurc continue``) was an unrecognized argument (exit 2); with it stderr is empty."""
    assert main(argv + ["--no-progress"]) == 0
    assert capsys.readouterr().err == ""
