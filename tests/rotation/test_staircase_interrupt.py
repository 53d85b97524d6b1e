"""Ctrl-C in a staircase keeps what finished. Simulated by a KeyboardInterrupt raised inside the run.
Truth: the Adler equation's closed form (locked for |nu| <= K, else sqrt(nu^2 - K^2)/(2 pi) turns per unit
time) for every kept sample; the circle map's 0/1 plateau edges +-K/(2 pi) for the plateau kept."""
import json
import math

import numpy as np
import pytest

import bifurc.rotation.staircase as sc
from bifurc.cli.main import main
from bifurc.rotation import AverageOptions, RotationOptions
from bifurc.rotation.staircase import StaircaseOptions, staircase


def _interrupt_at(monkeypatch, target, k):
    """Make ``sc.<target>`` raise KeyboardInterrupt at its k-th call."""
    inner, calls = getattr(sc, target), []

    def wrapped(*a, **kw):
        calls.append(1)
        if len(calls) == k:
            raise KeyboardInterrupt
        return inner(*a, **kw)
    monkeypatch.setattr(sc, target, wrapped)
    return calls


def test_cli_interrupted_staircase_writes_the_finished_samples(monkeypatch, tmp_path, capsys):
    _interrupt_at(monkeypatch, "rotation", 5)  # --no-follow: one rotation per sample; the 5th is cut
    out = tmp_path / "st"
    rc = main(["staircase", "adler", "--set", "K=0.7", "--vary", "nu", "--range", "-1.5:1.5", "--samples", "7",
               "--T", "200", "--transient", "20", "--no-follow", "--no-progress", "--out", str(out), "--json"])
    assert rc == 130
    printed = json.loads(capsys.readouterr().out)
    doc = json.loads((out / "staircase.json").read_text())
    assert doc["status"] == printed["status"] == "interrupted" and "interrupted" in doc["message"]
    assert [s["value"] for s in doc["samples"]] == pytest.approx(list(np.linspace(-1.5, 1.5, 7)[:4]))
    for s in doc["samples"]:
        nu = s["value"]
        if abs(nu) <= 0.7:
            assert s["ratio"] == [0, 1]
        else:
            assert s["ratio"] is None
            err = abs(abs(s["frequencies"]["psi"]) - math.sqrt(nu ** 2 - 0.49) / (2 * math.pi))
            assert err < 3 * s["errors"]["psi"] + 1e-12 and s["errors"]["psi"] < 1e-4
    assert doc["plateaus"] == []  # the sampling was cut: no edge was located
    assert (out / "staircase.png").exists()


def test_interrupted_while_locating_keeps_the_located_plateaus(monkeypatch):
    K = 0.9
    _interrupt_at(monkeypatch, "locate_edges", 2)  # the first plateau (0/1) located, the second cut
    opts = StaircaseOptions(rotation=RotationOptions(average=AverageOptions(T=600.0, transient=100.0), max_q=3),
                            samples=8, max_samples=40, follow=False)
    st = staircase("circle_map", {"K": K}, "Omega", (-0.2, 0.6), options=opts)
    assert st.status == "interrupted"
    (pl,) = st.plateaus
    assert (pl.p, pl.q) == (0, 1) and pl.lo_end == pl.hi_end == "fold"
    assert pl.lo == pytest.approx(-K / (2 * np.pi), abs=1e-9) and pl.hi == pytest.approx(K / (2 * np.pi), abs=1e-9)
    assert len(st.samples) >= 8
