"""One angle against a section's oscillation: a forced van der Pol oscillator with the forcing phase as the
angle, x'' + 0.1 (x^2 - 1) x' + x = A cos(th), th' = w.

Truth: a locked 1:1 response has the forcing's period 2 pi / w exactly (it repeats when the forcing does),
one counted upward crossing of x = 0 per period, and f_section = f_th = w / (2 pi); far from resonance
with weak forcing (A = 0.5, w = 1.3) the free oscillation (frequency ~ 1/(2 pi)) survives beside the
forcing, a torus: the ratio is not rational with small q, and |f_th| / f_section ~ w / 1."""
import json

import numpy as np
import pytest

from bifurc.cli.main import main
from bifurc.rotation import AverageOptions, RotationOptions, rotation
from bifurc.rotation.staircase import StaircaseOptions, staircase

FORCED = """name = "forced"
kind = "flow"
description = "forced van der Pol"
[states]
x = 0.5
v = 0.0
th = 0.0
[parameters]
A = 3.0
w = 1.0
[angles]
th = "2*pi"
[equations]
x = "v"
v = "-0.1*(x**2 - 1)*v - x + A*cos(th)"
th = "w"
"""
SECTION = "x=0, up"
FAST = RotationOptions(average=AverageOptions(T=400.0, transient=100.0))


@pytest.fixture
def forced(tmp_path):
    path = tmp_path / "forced.toml"
    path.write_text(FORCED)
    return str(path)


def test_locked_one_one_against_the_section(forced):
    r = rotation(forced, {"A": 3.0, "w": 1.0}, against=SECTION, options=FAST)
    assert r.locked and r.status == "locked" and r.ratio == (1, 1)
    assert r.winding == {"th": 1} and r.crossings == 1 and r.angles == ("th", SECTION)
    assert r.orbit.period == pytest.approx(2 * np.pi, rel=1e-10)
    assert np.max(np.abs(r.multipliers)) < 1
    assert r.frequencies[SECTION] == pytest.approx(1 / (2 * np.pi), rel=1e-9)
    # without the section: one frequency, the forcing's, a periodic rotation (no ratio claimed)
    one = rotation(forced, {"A": 3.0, "w": 1.0}, options=FAST)
    assert one.status == "periodic rotation" and one.ratio is None and one.estimate == pytest.approx(1 / (2 * np.pi))


def test_weak_forcing_off_resonance_is_quasi_periodic(forced):
    r = rotation(forced, {"A": 0.5, "w": 1.3}, against=SECTION,
                 options=RotationOptions(average=AverageOptions(T=2000.0, transient=300.0), max_q=8))
    assert r.status == "quasi-periodic" and r.ratio is None
    assert 1.1 < r.estimate < 1.5  # w / (free frequency ~ 1), pulled a little


def test_cli_rotation_with_a_section_finds_the_lock(forced, capsys):
    assert main(["rotation", forced, "--set", "A=3,w=1", "--section", SECTION, "--T", "400", "--transient",
                 "100", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["locked"] and doc["ratio"] == [1, 1] and doc["status"] == "locked" and doc["crossings"] == 1
    assert doc["estimate"] == pytest.approx(1.0, abs=1e-9)


def _multipliers(forced, A, w, x, T):
    from bifurc.model import load_model
    from bifurc.periodic import CycleGuess, CycleProblem, solve_cycle
    m = load_model(forced)
    orb = solve_cycle(CycleProblem(m, m.param_vector({"A": A, "w": w}), {"th": 1}), CycleGuess(np.asarray(x), T))
    assert orb.converged and orb.period == pytest.approx(2 * np.pi / w, rel=1e-9)
    return np.asarray(orb.multipliers)


def test_staircase_finds_the_one_one_plateau_with_torus_edges(forced):
    """A = 0.5: the 1:1 tongue in w ends where the locked response loses stability to a torus (a complex
    pair of multipliers crossing the unit circle), not at folds. Second method: the multipliers of the
    1:1 cycle solved at fixed w just inside (all |mu| < 1) and just outside (a complex pair |mu| > 1)."""
    st = staircase(forced, {"A": 0.5}, "w", (0.8, 1.3), against=SECTION,
                   options=StaircaseOptions(rotation=RotationOptions(average=AverageOptions(T=600.0, transient=200.0),
                                                                     max_q=4), samples=8, max_samples=30))
    assert st.angles == ("th", SECTION)
    (pl,) = st.plateaus
    assert (pl.p, pl.q) == (1, 1) and pl.lo_end == pl.hi_end == "torus (NS)"
    assert 0.8 < pl.lo < 0.82 and 1.14 < pl.hi < 1.18
    for pt, inward in ((pl.lo_point, 1), (pl.hi_point, -1)):
        assert pt["kind"] == "NS" and pt["in_bracket"]
        w, x = pt["value"], pt["state"]
        inside = _multipliers(forced, 0.5, w + inward * 2e-3, x, 2 * np.pi / w)
        outside = _multipliers(forced, 0.5, w - inward * 2e-3, x, 2 * np.pi / w)
        assert np.max(np.abs(inside)) < 1 < np.max(np.abs(outside))
        assert abs(outside[np.argmax(np.abs(outside))].imag) > 0.1
    for s in st.samples:  # the ratio is th against the section, never w/(2 pi) as a 'rotation number'
        assert s.ratio in ((1, 1), None)


def test_cli_staircase_with_a_section_strong_forcing_locks_throughout(forced, capsys):
    """The tryout's command: A = 3 locks 1:1 over all of [0.8, 1.3] (it said 0 plateaus)."""
    assert main(["staircase", forced, "--set", "A=3", "--vary", "w", "--range", "0.8:1.3", "--section", SECTION,
                 "--T", "400", "--transient", "100", "--samples", "4", "--max-samples", "6", "--no-progress",
                 "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    (pl,) = doc["plateaus"]
    assert [pl["p"], pl["q"]] == [1, 1] and pl["lo"] == 0.8 and pl["hi"] == 1.3
    assert all(s["ratio"] == [1, 1] and s["estimate"] == pytest.approx(1.0, abs=1e-8) for s in doc["samples"])
