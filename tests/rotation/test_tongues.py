"""Tongues: the circle map's edges against K/(2 pi) and an independent edge computation at other K;
the Kuramoto pair's 1:1 tongue edges omega2 = omega1 +- 2K (closed form); the Stern-Brocot tree."""
import json
from fractions import Fraction

import numpy as np
import pytest

from bifurc.cli.main import main
from bifurc.rotation import AverageOptions, RotationOptions
from bifurc.rotation.staircase import StaircaseOptions
from bifurc.rotation.tongues import TongueOptions, farey_tree, tongues
from rotation.circle_by_hand import edge_by_hand


def _so(T, tr, max_q, **kw):
    return StaircaseOptions(rotation=RotationOptions(average=AverageOptions(T=T, transient=tr), max_q=max_q),
                            follow=False, **kw)


def test_farey_tree_is_the_stern_brocot_tree():
    g = farey_tree(4, (0, 1), (1, 1))
    nodes = {Fraction(p, q) for p, q in g.nodes}
    assert nodes == {Fraction(p, q) for q in range(1, 5) for p in range(0, q + 1)}  # Farey sequence F4
    assert g.nodes[(1, 2)]["depth"] == 1 and g.nodes[(1, 3)]["depth"] == 2 and g.nodes[(1, 4)]["depth"] == 3
    assert set(g.successors((1, 2))) == {(1, 3), (2, 3)}
    h = farey_tree(2)  # ratios of two angles: 0/1 .. 1/0
    assert set(h.nodes) == {(0, 1), (1, 0), (1, 1), (1, 2), (2, 1)}
    with pytest.raises(ValueError, match="max_q"):
        farey_tree(0)


def test_circle_map_tongue_edges():
    tm = tongues("circle_map", {"K": 0.8}, "K", (0.0, 1.0), "Omega", (-0.2, 0.6),
                 options=TongueOptions(staircase=_so(600, 100, 3, samples=8, max_samples=40)))
    got = {(t.p, t.q): t for t in tm.tongues}
    assert set(got) == {(0, 1), (1, 3), (1, 2)}
    assert [(t.p, t.q) for t in tm.tongues] == [(0, 1), (1, 2), (1, 3)]  # Stern-Brocot order
    lo, hi = (np.asarray(e.points) for e in got[(0, 1)].edges)
    assert lo[:, 1] == pytest.approx(-lo[:, 0] / (2 * np.pi), abs=1e-10)  # |Omega| = K/(2 pi) all along
    assert hi[:, 1] == pytest.approx(hi[:, 0] / (2 * np.pi), abs=1e-10)
    assert lo[0, 0] == 0 and lo[-1, 0] == 1.0
    for (p, q) in ((1, 2), (1, 3)):
        t = got[(p, q)]
        a, b = (np.asarray(e.points) for e in t.edges)
        for K in (0.3, 1.0):
            ya, yb = np.interp(K, a[:, 0], a[:, 1]), np.interp(K, b[:, 0], b[:, 1])
            mid = 0.5 * (ya + yb)
            ia, ib = int(np.argmin(np.abs(a[:, 0] - K))), int(np.argmin(np.abs(b[:, 0] - K)))
            # the curves' own points (no interpolation) against the edges computed without bifurc
            assert a[ia, 1] == pytest.approx(edge_by_hand(p, q, a[ia, 0], mid - 0.1, mid, "lo"), abs=1e-9)
            assert b[ib, 1] == pytest.approx(edge_by_hand(p, q, b[ib, 0], mid, mid + 0.1, "hi"), abs=1e-9)
        assert any("closes" in str(e) for e in t.ends)  # both edges meet at K = 0, Omega = p/q
        assert a[0, 1] == pytest.approx(p / q, abs=1e-6)


def test_coupled_phases_one_one_tongue_closed_form():
    tm = tongues("coupled_phases", {"omega1": 1.0, "K": 0.1}, "K", (0.05, 0.2), "omega2", (0.6, 1.4),
                 options=TongueOptions(staircase=_so(300, 50, 2, samples=6, max_samples=16), max_points=25))
    (t,) = [t for t in tm.tongues if (t.p, t.q) == (1, 1)]
    lo, hi = (np.asarray(e.points) for e in t.edges)
    assert len(lo) > 5 and len(hi) > 5
    assert lo[:, 1] == pytest.approx(1.0 - 2 * lo[:, 0], abs=1e-8)
    assert hi[:, 1] == pytest.approx(1.0 + 2 * hi[:, 0], abs=1e-8)
    assert "continue_cycle_curve" in t.edges[0].method
    with pytest.raises(ValueError, match="gradient"):
        TongueOptions(gradient="second")


def test_cli_tongues_json_png_and_bad_input(tmp_path, capsys):
    assert main(["tongues", "circle_map", "--set", "K=0.8", "--x", "K", "--x-range", "0:1", "--y", "Omega",
                 "--y-range=-0.2:0.3", "--max-q", "1", "--T", "400", "--transient", "50", "--samples", "5",
                 "--max-samples", "12", "--no-follow", "--out", str(tmp_path), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["x"] == "K" and doc["y"] == "Omega"
    (t,) = doc["tongues"]
    assert (t["p"], t["q"]) == (0, 1) and len(t["edges"]) == 2 and t["ends"]
    xy = np.array(t["edges"][1])
    assert xy[:, 1] == pytest.approx(xy[:, 0] / (2 * np.pi), abs=1e-10)
    assert (tmp_path / "tongues.png").stat().st_size > 1000
    base = ["tongues", "circle_map", "--x", "K", "--x-range", "0:1", "--y", "Omega", "--y-range", "0:1"]
    assert main(base + ["--max-q", "0"]) == 2
    assert "--max-q 0" in capsys.readouterr().err
    assert main(base + ["--max-q", "2", "--set", "K=1.5"]) == 2
    assert "does not contain the sample K=1.5" in capsys.readouterr().err
    assert main(["tongues", "circle_map", "--x", "Kappa", "--x-range", "0:1", "--y", "Omega", "--y-range", "0:1",
                 "--max-q", "2"]) == 2
    assert "'Kappa'" in capsys.readouterr().err


def test_map_adapter_uses_continuation_curves_when_present(monkeypatch):
    """The one adapter hands map edges to bifurc.continuation.curves.continue_curve (the shared
    two-parameter entry point) once that module exists: problem, special point, second parameter, ranges."""
    import sys
    import types
    from bifurc.continuation import Branch, BranchStatus
    from bifurc.maps import MapFixedPointProblem
    calls = []

    def continue_curve(problem, sp, second, *, kind=None, first_range=None, second_range=None, **kw):
        calls.append((problem, sp, second, kind, first_range, second_range))
        ks = np.linspace(0.5, 0.9, 5)
        params = np.column_stack([ks / (2 * np.pi), ks])
        return Branch(np.zeros((5, 2)), ks, ks, np.zeros((5, 1)), params, ("Omega", "K"), "K", None, None, [],
                      BranchStatus.BOUNDARY, "reached the bound", kind="LP curve")
    fake = types.ModuleType("bifurc.continuation.curves")
    fake.continue_curve = continue_curve
    monkeypatch.setitem(sys.modules, "bifurc.continuation.curves", fake)
    import bifurc.continuation as cont
    monkeypatch.setattr(cont, "curves", fake, raising=False)
    tm = tongues("circle_map", {"K": 0.8}, "K", (0.0, 1.0), "Omega", (0.0, 0.3),
                 options=TongueOptions(staircase=_so(300, 50, 1, samples=4, max_samples=8)))
    (t,) = tm.tongues
    assert calls and all(isinstance(c[0], MapFixedPointProblem) and c[2] == "K" and c[3] == "LP" for c in calls)
    assert calls[0][4] == (0.0, 0.3) and calls[0][5] == (0.0, 1.0)
    assert t.edges[1].method == "continuation.curves.continue_curve"
    assert np.asarray(t.edges[1].points)[:, 0] == pytest.approx(np.linspace(0.5, 0.9, 5))


def test_adler_tongue_edges_are_the_lp_curves_nu_equals_pm_k():
    """A one-angle flow locks at an equilibrium: its tongue's edges are the LP curves of the
    equilibria, nu = -K and nu = +K for psi' = nu - K sin psi (closed form)."""
    so = _so(200, 50, 1, samples=7, max_samples=16)
    tm = tongues("adler", {"K": 1.0}, "K", (0.2, 2.0), "nu", (-3.0, 3.0),
                 options=TongueOptions(staircase=so, max_points=30))
    (t,) = tm.tongues
    assert (t.p, t.q) == (0, 1)
    lo, hi = (np.asarray(e.points) for e in t.edges)
    assert len(lo) > 5 and len(hi) > 5
    assert lo[:, 1] == pytest.approx(-lo[:, 0], abs=1e-9)
    assert hi[:, 1] == pytest.approx(hi[:, 0], abs=1e-9)
    assert lo[0, 0] == pytest.approx(0.2) and lo[-1, 0] == pytest.approx(2.0)
    assert {e["type"] for e in t.ends if e["edge"] in ("lo", "hi")} == {"bound"}
    assert "continue_codim2" in t.edges[0].method


def test_circle_map_cp_at_the_tip_is_the_tongue_tip():
    """The 1/3 tongue's edges meet at K = 0, Omega = 1/3 (the map is a rotation there and every
    point is a fold): a CP reported there is the tongue's tip, not a cusp."""
    tm = tongues("circle_map", {"K": 0.8}, "K", (0.0, 1.0), "Omega", (-0.2, 0.6),
                 options=TongueOptions(staircase=_so(600, 100, 3, samples=8, max_samples=40)))
    for t in tm.tongues:
        types = [e["type"] for e in t.ends]
        assert "cusp" not in types and "codimension-two point" not in types
        (c,) = [e for e in t.ends if e["type"] == "tongue closes"]
        assert c["at"][0] == pytest.approx(0.0, abs=1e-6) and c["at"][1] == pytest.approx(t.p / t.q, abs=1e-6)


def test_a_second_seed_traces_only_edges_not_traced_yet():
    """The circle map's tongues are traced whole from K = 0.8: a staircase at K = 0.5 finds the same
    plateaus, whose folds lie on those curves (|Omega| = K/(2 pi) for 0/1), so it adds no tongue."""
    opts = TongueOptions(staircase=_so(400, 100, 2, samples=6, max_samples=20))
    one = tongues("circle_map", {"K": 0.8}, "K", (0.0, 1.0), "Omega", (-0.2, 0.3), options=opts)
    two = tongues("circle_map", {"K": 0.8}, "K", (0.0, 1.0), "Omega", (-0.2, 0.3), at=[0.8, 0.5], options=opts)
    assert two.seeds == (0.8, 0.5) and len(two.staircases) == 2
    assert [(t.p, t.q) for t in two.tongues] == [(t.p, t.q) for t in one.tongues]
    assert all(t.at == 0.8 for t in two.tongues)
    assert {(p.p, p.q) for p in two.staircases[1].plateaus} >= {(0, 1)}
    with pytest.raises(ValueError, match="does not contain the sample K = 1.5"):
        tongues("circle_map", {"K": 0.8}, "K", (0.0, 1.0), "Omega", (-0.2, 0.3), at=[0.8, 1.5], options=opts)
