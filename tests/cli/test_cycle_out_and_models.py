"""``bifurc cycle --out``, ``bifurc models NAME`` and help text for every option (issue 10 item 18)."""
import argparse
import json

import numpy as np
import pytest

from bifurc.cli.main import build_parser, main


def test_cycle_out_writes_the_orbit_profile(tmp_path, capsys):
    assert main(["cycle", "stuart_landau", "--set", "mu=1,omega=1,c=0", "--guess", "1.1,0,6",
                 "--out", str(tmp_path), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert sorted(doc["files"]) == sorted(str(tmp_path / f) for f in ("cycle.json", "cycle.npz", "cycle.png"))
    with np.load(tmp_path / "cycle.npz") as z:
        t, x, T = z["t"], z["x"], float(z["period"])
    # Stuart-Landau with mu = omega = 1, c = 0: the unit circle, period 2 pi (closed form)
    assert T == pytest.approx(2 * np.pi, rel=1e-12) and t[-1] == pytest.approx(T)
    assert np.hypot(x[:, 0], x[:, 1]) == pytest.approx(np.ones(len(t)), abs=1e-9)
    assert x[-1] == pytest.approx(x[0], abs=1e-9)
    assert json.loads((tmp_path / "cycle.json").read_text())["period"] == pytest.approx(T)
    assert (tmp_path / "cycle.png").stat().st_size > 1000


def test_models_name_describes_the_model(capsys):
    assert main(["models", "capsule"]) == 0
    out = capsys.readouterr().out
    assert "alpha' = " in out and "theta' = " in out and "phi' = " in out
    # MODEL.md: theta and phi are angles of period pi; |alpha| < alpha_max; gamma > 0
    assert "angles (period): theta mod 3.141592654, phi mod 3.141592654" in out
    assert "domain: |alpha| < alpha_max" in out and "alpha_max = 0.356" in out
    assert any(l.split()[:3] == ["gamma", "1", "(0,"] for l in out.splitlines()), out
    assert main(["models", "circle_map", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["kind"] == "map" and d["angles"] == {"x": 1.0}
    assert {p["name"] for p in d["parameters"]} == {"Omega", "K"}
    assert main(["models", "nosuchmodel"]) == 2


def test_every_option_has_help():
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    missing = [(name, a.option_strings or a.dest) for name, p in sub.choices.items() for a in p._actions
               if not isinstance(a, argparse._HelpAction) and not a.help]
    assert not missing, missing
