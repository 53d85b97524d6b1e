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


def _interrupt_inside_the_engine(monkeypatch, branch_fn, k_branch, k_eval=8):
    """Ctrl-C as it really lands: inside a continuation's walk, where the engine catches it and ends
    the walk INTERRUPTED instead of raising. From the ``k_branch``-th call of ``sc.<branch_fn>`` on,
    the map problem's ``residual_jacobian`` raises KeyboardInterrupt at its ``k_eval``-th call."""
    from bifurc.maps import MapFixedPointProblem
    inner, calls = getattr(sc, branch_fn), []
    rj = MapFixedPointProblem.residual_jacobian

    def wrapped(*a, **kw):
        calls.append(1)
        if len(calls) == k_branch:
            evals = []

            def cut(self, u, lam):
                evals.append(1)
                if len(evals) == k_eval:
                    raise KeyboardInterrupt
                return rj(self, u, lam)
            monkeypatch.setattr(MapFixedPointProblem, "residual_jacobian", cut)
        return inner(*a, **kw)
    monkeypatch.setattr(sc, branch_fn, wrapped)
    return calls


def test_ctrl_c_inside_a_fold_continuation_stops_the_staircase(monkeypatch, tmp_path, capsys):
    """``timeout -s INT 6 bifurc staircase capsule ... --max-q 2`` (the README's run, 8 s) printed
    '60 samples, 5 plateaus' and exited 0 about 2 s after the Ctrl-C: the signal landed in a plateau's
    fold continuation, whose engine ends the walk INTERRUPTED and returns, and the staircase went on
    with the next plateaus as if nothing had been asked. Truth: the circle map's 0/1 edges
    +-K/(2 pi) for the plateau located before the Ctrl-C; the cut plateau must not be reported."""
    K = 0.9
    calls = _interrupt_inside_the_engine(monkeypatch, "_map_branch", 2)  # the 2nd plateau's walk is cut
    out = tmp_path / "st"
    rc = main(["staircase", "circle_map", "--set", f"K={K}", "--vary", "Omega", "--range", "-0.2:0.6",
               "--max-q", "3", "--T", "600", "--transient", "100", "--samples", "8", "--max-samples", "40",
               "--no-follow", "--no-progress", "--out", str(out), "--json"])
    assert rc == 130
    assert len(calls) == 2  # nothing was located after the Ctrl-C
    doc = json.loads(capsys.readouterr().out)
    assert doc["status"] == "interrupted" and "interrupted" in doc["message"]
    assert json.loads((out / "staircase.json").read_text())["status"] == "interrupted"
    (pl,) = doc["plateaus"]
    assert (pl["p"], pl["q"]) == (0, 1) and pl["lo_end"] == pl["hi_end"] == "fold"
    assert pl["lo"] == pytest.approx(-K / (2 * np.pi), abs=1e-9) and pl["hi"] == pytest.approx(K / (2 * np.pi), abs=1e-9)


def test_ctrl_c_in_a_map_iteration_stops_the_staircase(monkeypatch, tmp_path, capsys):
    """``timeout -s INT 3 bifurc tongues circle_map --set K=0.8 ... --max-q 8 --T 400000`` ran on for
    156 s after the signal: iterate_map catches the KeyboardInterrupt (keeping the iterates, status
    'interrupted'), the average called that sample 'failed' and the staircase took the next one. Here
    the Ctrl-C lands inside the third sample's iterations (the domain check of one iterate). Truth:
    the kept samples' rotation numbers against a plain iteration of the circle map written here."""
    from bifurc.model.model import Model
    inner, calls = Model.domain_violation, []

    def cut(self, *a, **kw):
        calls.append(1)
        if len(calls) == 2 * 701 + 300:  # 1 + 100 + 600 checks per sample (x0, transient, window)
            raise KeyboardInterrupt
        return inner(self, *a, **kw)
    monkeypatch.setattr(Model, "domain_violation", cut)
    K, out = 0.9, tmp_path / "st"
    rc = main(["staircase", "circle_map", "--set", f"K={K}", "--vary", "Omega", "--range", "-0.2:0.6",
               "--T", "600", "--transient", "100", "--samples", "8", "--no-follow", "--no-progress",
               "--out", str(out), "--json"])
    assert rc == 130
    doc = json.loads(capsys.readouterr().out)
    assert doc["status"] == "interrupted" and doc["plateaus"] == []
    assert [s["value"] for s in doc["samples"]] == pytest.approx(list(np.linspace(-0.2, 0.6, 8)[:2]))
    for s in doc["samples"]:
        x = 0.0
        for _ in range(20000):
            x += s["value"] - K / (2 * np.pi) * np.sin(2 * np.pi * x)
        x1 = x
        for _ in range(20000):
            x1 += s["value"] - K / (2 * np.pi) * np.sin(2 * np.pi * x1)
        assert s["frequencies"]["x"] == pytest.approx((x1 - x) / 20000, abs=2e-4)


TONGUES = ["tongues", "circle_map", "--set", "K=0.8", "--x", "K", "--x-range", "0:1", "--y", "Omega",
           "--y-range", "-0.2:0.6", "--max-q", "3", "--T", "600", "--transient", "100", "--samples", "8",
           "--max-samples", "40", "--no-follow", "--no-progress", "--json"]


def test_ctrl_c_in_an_edge_curve_stops_the_tongues(monkeypatch, tmp_path, capsys):
    """``bifurc tongues`` had no interrupted state: a Ctrl-C inside an edge's fold-curve continuation
    (the engine ends that walk INTERRUPTED and returns) left a half curve as the edge, and the run went
    on with the next tongues and exited 0. Now the tongue being traced is dropped, the ones before are
    kept, written and printed, and the exit status is 130. The Ctrl-C is raised in the engine's walk of
    the second tongue's first edge; truth: the kept 0:1 tongue's edges Omega = +-K/(2 pi)."""
    import bifurc.rotation.tongues as tg
    from bifurc.continuation import engine
    inner, calls = tg.map_fold_curve, []
    advance = engine._Walker.advance

    def wrapped(*a, **kw):
        calls.append(1)
        if len(calls) == 3:  # the 0:1 tongue's two edges done: Ctrl-C in the next walk

            def cut(self, *b, **kwb):
                raise KeyboardInterrupt
            monkeypatch.setattr(engine._Walker, "advance", cut)
        try:
            return inner(*a, **kw)
        finally:
            monkeypatch.setattr(engine._Walker, "advance", advance)
    monkeypatch.setattr(tg, "map_fold_curve", wrapped)
    out = tmp_path / "tg"
    assert main(TONGUES + ["--out", str(out)]) == 130
    assert len(calls) == 3  # no edge traced after the Ctrl-C
    doc = json.loads(capsys.readouterr().out)
    assert json.loads((out / "tongues.json").read_text())["status"] == doc["status"] == "interrupted"
    assert "interrupted" in doc["message"] and (out / "tongues.png").exists()
    (t,) = doc["tongues"]
    assert (t["p"], t["q"]) == (0, 1)
    lo, hi = (np.asarray(e) for e in t["edges"])
    assert len(lo) > 5 and len(hi) > 5
    assert lo[:, 1] == pytest.approx(-lo[:, 0] / (2 * np.pi), abs=1e-10)
    assert hi[:, 1] == pytest.approx(hi[:, 0] / (2 * np.pi), abs=1e-10)


def test_ctrl_c_in_the_staircase_of_tongues_exits_130(monkeypatch, capsys):
    """The staircase under ``bifurc tongues`` kept its samples on Ctrl-C and said 'interrupted', but
    tongues printed '0 tongues' and exited 0 as if the plane had none."""
    _interrupt_at(monkeypatch, "rotation", 3)
    assert main(TONGUES) == 130
    doc = json.loads(capsys.readouterr().out)
    assert doc["status"] == "interrupted" and doc["tongues"] == []
    assert "0 of 1 staircase" in doc["message"]
