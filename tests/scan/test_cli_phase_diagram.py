"""``bifurc phase-diagram``: files, the JSON document, resume, bad input."""
import json

import numpy as np

from bifurc.cli.main import main

ARGS = ["phase-diagram", "brusselator", "--x", "A", "--x-range", "0.6:1.4", "--y", "B", "--y-range", "1.2:3.4",
        "--resolution", "5", "--coarse", "3", "--transient", "100", "-T", "200", "--serial"]


def test_cli_writes_png_and_json_and_resumes(tmp_path, capsys):
    out = tmp_path / "pd"
    assert main(ARGS + ["--out", str(out), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["x"] == "A" and doc["y"] == "B"
    assert all(set(c) == {"params", "label", "evidence"} for c in doc["cells"])
    hb = [b for b in doc["boundaries"] if b["type"] == "HB"]
    assert hb and hb[0]["between"] == ["equilibrium", "periodic"]
    P = np.array(hb[0]["points"])
    assert np.max(np.abs(P[:, 1] - 1 - P[:, 0] ** 2)) < 1e-8
    assert (out / "phase_diagram.png").stat().st_size > 1000
    assert json.loads((out / "phase_diagram.json").read_text())["cells"] == doc["cells"]
    # a second run into the same folder must say --resume; with it nothing is computed again
    assert main(ARGS + ["--out", str(out)]) == 2
    assert "--resume" in capsys.readouterr().err
    assert main(ARGS + ["--out", str(out), "--resume", "--json"]) == 0
    again = json.loads(capsys.readouterr().out)
    assert again["cells"] == doc["cells"]


def test_cli_refuses_bad_axes(tmp_path, capsys):
    bad = list(ARGS)
    bad[bad.index("B")] = "Q"
    assert main(bad + ["--out", str(tmp_path / "x")]) == 2
    assert "--y 'Q'" in capsys.readouterr().err
    assert main(ARGS + ["--coarse", "9", "--out", str(tmp_path / "y")]) == 2
    assert "--coarse" in capsys.readouterr().err
