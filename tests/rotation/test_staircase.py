"""Staircases: Adler and circle-map plateaus against closed forms and an independent edge computation;
the capsule's 1:2 plateau edges as folds checked on MODEL.md's hand-typed equations."""
import json
import math
from fractions import Fraction

import numpy as np
import pytest

from bifurc.cli.main import main
from bifurc.rotation import AverageOptions, RotationOptions
from bifurc.rotation.staircase import StaircaseOptions, staircase
from rotation.circle_by_hand import edge_by_hand


def _opts(T, transient, max_q, **kw):
    return StaircaseOptions(rotation=RotationOptions(average=AverageOptions(T=T, transient=transient),
                                                     max_q=max_q), **kw)


def test_adler_plateau_edges_are_folds_at_plus_minus_K():
    st = staircase("adler", {"K": 0.7}, "nu", (-1.5, 1.5), options=_opts(200, 20, 5, samples=7, max_samples=16))
    (pl,) = st.plateaus
    assert (pl.p, pl.q) == (0, 1)
    assert pl.lo == pytest.approx(-0.7, abs=1e-9) and pl.hi == pytest.approx(0.7, abs=1e-9)
    assert pl.lo_end == pl.hi_end == "fold" and pl.lo_point["kind"] == "LP"
    assert pl.lo_point["in_bracket"] and pl.hi_point["in_bracket"]
    # outside: unlocked samples with the closed-form frequency
    for s in st.samples:
        if abs(s.value) > 0.75:
            assert s.ratio is None
            err = abs(abs(s.main.frequencies["psi"]) - math.sqrt(s.value ** 2 - 0.49) / (2 * math.pi))
            assert err < 3 * s.main.errors["psi"] + 1e-12 and s.main.errors["psi"] < 1e-4


def test_circle_map_tongues_against_closed_form_and_second_method():
    K = 0.9
    st = staircase("circle_map", {"K": K}, "Omega", (-0.2, 0.6), options=_opts(600, 100, 4, samples=8,
                                                                                max_samples=60, follow=False))
    got = {(pl.p, pl.q): pl for pl in st.plateaus}
    # every Farey fraction with q <= 4 in the range's rotation interval is a plateau
    assert set(got) == {(0, 1), (1, 4), (1, 3), (1, 2)}
    z = got[(0, 1)]
    assert z.lo == pytest.approx(-K / (2 * np.pi), abs=1e-10) and z.hi == pytest.approx(K / (2 * np.pi), abs=1e-10)
    for (p, q), pl in got.items():
        if q == 1:
            continue
        assert pl.lo_end == pl.hi_end == "fold"
        assert pl.lo == pytest.approx(edge_by_hand(p, q, K, pl.lo - 0.01, (pl.lo + pl.hi) / 2, "lo"), abs=1e-9)
        assert pl.hi == pytest.approx(edge_by_hand(p, q, K, (pl.lo + pl.hi) / 2, pl.hi + 0.01, "hi"), abs=1e-9)
        for s in st.samples:  # samples inside a plateau are locked at its ratio
            if pl.lo + 1e-6 < s.value < pl.hi - 1e-6:
                assert s.ratio == (p, q)


def test_circle_map_critical_widths_approach_one():
    """K = 1: the locked intervals fill [0, 1) up to measure zero (Jensen, Bak, Bohr 1983): the summed
    widths of the plateaus with q <= Q grow towards 1 (Farey fractions with q <= 5 all found)."""
    st = staircase("circle_map", {"K": 1.0}, "Omega", (0.0, 1.0), options=_opts(600, 100, 5, samples=8,
                                                                                 max_samples=90, follow=False))
    fr = sorted(Fraction(pl.p, pl.q) for pl in st.plateaus)
    farey = sorted({Fraction(p, q) for q in range(1, 6) for p in range(0, q + 1)})
    assert fr == farey
    S = [sum(pl.hi - pl.lo for pl in st.plateaus if pl.q <= Q) for Q in range(1, 6)]
    assert S[0] == pytest.approx(1 / np.pi, abs=1e-9)  # 0/1 and 1/1: |Omega| <= 1/(2 pi) mod 1
    assert all(b > a for a, b in zip(S, S[1:])) and S[-1] < 1
    gaps = [1 - s for s in S]
    assert gaps[-1] < 0.75 * gaps[0]


@pytest.mark.slow
def test_capsule_one_two_plateau_edges_are_folds_on_the_hand_typed_equations():
    """eta_in = 5, k_e = 1: the 1:2 plateau around gamma = 0.05 (the paper); at each located edge the
    orbit closes with winding (-1, -2) under scipy on MODEL.md's equations and its monodromy (finite
    differences of those integrations) has a double multiplier 1: a fold of cycles."""
    from scipy.integrate import solve_ivp

    from model.test_capsule_equations import capsule_by_hand
    st = staircase("capsule", {"eta_in": 5.0, "k_e": 1.0}, "gamma", (0.048, 0.053),
                   options=_opts(4000, 5000, 2, samples=4, max_samples=8, follow=False, bisections=1))
    (pl,) = [p for p in st.plateaus if (p.p, p.q) == (1, 2)]
    assert pl.lo < 0.05 < pl.hi and pl.lo_end == pl.hi_end == "fold"
    for pt in (pl.lo_point, pl.hi_point):
        P = {"eta_in": 5.0, "k_e": 1.0, "gamma": pt["value"]}
        x0, T = np.array(pt["state"]), pt["period"]

        def flow(x):
            s = solve_ivp(lambda t, y: capsule_by_hand(y, **P), (0, T), x, method="DOP853", rtol=1e-12, atol=1e-12)
            return s.y[:, -1]
        x1 = flow(x0)
        assert x1 - x0 == pytest.approx([0.0, -np.pi, -2 * np.pi], abs=1e-7)
        h = 1e-6
        M = np.column_stack([(flow(x0 + h * e) - flow(x0 - h * e)) / (2 * h) for e in np.eye(3)])
        mu = np.linalg.eigvals(M)
        mu = mu[np.argsort(np.abs(mu))]
        # a double multiplier 1 (trivial + fold, a Jordan block): finite differences split it into
        # 1 +- sqrt(eps), so test the pair's sum (the trace less the tiny third multiplier) and each loosely
        assert abs(mu[0]) < 1e-6
        assert (np.trace(M) - mu[0]).real == pytest.approx(2.0, abs=2e-5)
        assert np.abs(mu[1:] - 1).max() < 3e-3


def test_cli_staircase_json_png_and_bad_input(tmp_path, capsys):
    assert main(["staircase", "adler", "--set", "K=0.5", "--vary", "nu", "--range=-1:1", "--T", "200",
                 "--transient", "20", "--samples", "5", "--max-samples", "12", "--out", str(tmp_path),
                 "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["parameter"] == "nu" and len(doc["samples"]) >= 5
    s = doc["samples"][0]
    assert set(s) >= {"value", "frequencies", "ratio", "estimate", "error"}
    (pl,) = doc["plateaus"]
    assert set(pl) >= {"p", "q", "lo", "hi", "lo_point", "hi_point"}
    assert pl["lo"] == pytest.approx(-0.5, abs=1e-9) and pl["hi_point"]["value"] == pytest.approx(0.5, abs=1e-9)
    assert (tmp_path / "staircase.png").stat().st_size > 1000
    assert main(["staircase", "adler", "--set", "nu=2", "--vary", "nu", "--range", "0:1"]) == 2
    assert "does not contain the sample nu=2" in capsys.readouterr().err
    assert main(["staircase", "capsule", "--vary", "gamma", "--range", "0.02:0.03", "--angles", "psi"]) == 2
    assert "'psi'" in capsys.readouterr().err
    assert main(["staircase", "capsule", "--vary", "gamma", "--range", "0.02:0.03", "--max-q", "0"]) == 2
    assert "--max-q 0" in capsys.readouterr().err
