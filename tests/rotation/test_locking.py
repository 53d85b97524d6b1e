"""p:q named exactly and the locked orbit converged: Adler, Kuramoto pair, circle map, the capsule."""
import json
from fractions import Fraction

import numpy as np
import pytest

from bifurc.cli.main import main
from bifurc.rotation import AverageOptions, RotationOptions, rotation, simplest_fraction

FAST = RotationOptions(average=AverageOptions(T=400.0, transient=50.0))


def _brute_simplest(lo, hi, max_q):
    for q in range(1, max_q + 1):
        for p in range(0, int(np.floor(hi * q)) + 1):
            if lo <= p / q <= hi:
                return p, q
    return None


def test_simplest_fraction_against_brute_force():
    rng = np.random.default_rng(1)
    for _ in range(300):
        c = rng.uniform(0, 3)
        h = 10 ** rng.uniform(-6, -1)
        lo, hi = c - h, c + h
        got = simplest_fraction(max(lo, 0), hi, 40, 200)
        assert got == _brute_simplest(max(lo, 0), hi, 40), (lo, hi)
    assert simplest_fraction(0.0, 0.1) == (0, 1)
    assert simplest_fraction(1e12, np.inf, 50, 50) == (1, 0)
    f = Fraction(355, 113)
    assert simplest_fraction(float(f) - 1e-9, float(f) + 1e-9) == (355, 113)


def test_adler_locked_is_the_stable_equilibrium():
    """|nu| <= K: psi -> arcsin(nu/K), eigenvalue -sqrt(K^2 - nu^2); rotation 0:1."""
    r = rotation("adler", {"nu": 0.6, "K": 1.0}, options=FAST)
    assert r.locked and r.ratio == (0, 1) and r.status == "locked"
    assert np.mod(r.orbit["state"][0], 2 * np.pi) == pytest.approx(np.arcsin(0.6), abs=1e-10)
    assert r.orbit["eigenvalues"][0][0] == pytest.approx(-0.8, abs=1e-10)
    u = rotation("adler", {"nu": 1.2, "K": 1.0}, options=FAST)
    # outside the tongue a one-angle flow rotates periodically (one frequency, no second to be
    # incommensurate with): not 'quasi-periodic'; the period is 2 pi / sqrt(nu^2 - K^2) (closed form)
    assert not u.locked and u.status == "periodic rotation" and u.ratio is None
    assert u.estimate == pytest.approx(np.sqrt(1.2 ** 2 - 1) / (2 * np.pi), abs=1e-10)
    assert u.error < 1e-7
    assert u.orbit.period == pytest.approx(2 * np.pi / np.sqrt(1.2 ** 2 - 1), rel=1e-10)


def test_coupled_phases_one_one_orbit_and_multiplier():
    """|w2 - w1| <= 2K: 1:1 with period 2 pi / ((w1 + w2)/2), multiplier exp(-2K cos d* T)."""
    w1, w2, K = 1.0, 1.15, 0.1
    r = rotation("coupled_phases", {"omega1": w1, "omega2": w2, "K": K}, options=FAST)
    T = 2 * np.pi / ((w1 + w2) / 2)
    d = np.arcsin((w2 - w1) / (2 * K))
    assert r.locked and r.ratio == (1, 1) and r.winding == {"th1": 1, "th2": 1}
    assert r.orbit.period == pytest.approx(T, rel=1e-10)
    assert r.multipliers[0].real == pytest.approx(np.exp(-2 * K * np.cos(d) * T), rel=1e-7)
    u = rotation("coupled_phases", {"omega1": w1, "omega2": 1.5, "K": K}, options=FAST)
    s = np.sqrt(0.5 ** 2 - 4 * K ** 2) / 2
    assert u.status == "quasi-periodic" and u.error < 1e-6
    assert abs(u.estimate - (1.25 - s) / (1.25 + s)) < 3 * u.error  # the error bar covers the error


def test_circle_map_zero_tongue_and_half():
    """0/1 inside |Omega| <= K/(2 pi) with the fixed point sin(2 pi x) = 2 pi Omega/K and multiplier
    1 - K cos(2 pi x); Omega = 1/2 is the 1/2 plateau's centre by symmetry."""
    K, Om = 0.8, 0.1
    r = rotation("circle_map", {"Omega": Om, "K": K}, options=FAST)
    x = np.arcsin(2 * np.pi * Om / K) / (2 * np.pi)
    assert r.locked and r.ratio == (0, 1)
    assert np.mod(r.orbit.x[0], 1.0) == pytest.approx(x, abs=1e-10)
    assert r.multipliers[0] == pytest.approx(1 - K * np.cos(2 * np.pi * x), abs=1e-10)
    h = rotation("circle_map", {"Omega": 0.5, "K": K}, options=FAST)
    assert h.locked and h.ratio == (1, 2) and h.orbit.period == 2


@pytest.mark.parametrize("gamma, ratio, winding", [(0.02, (1, 0), {"theta": -1, "phi": 0}),
                                                   (0.05, (1, 2), {"theta": -1, "phi": -2}),
                                                   (0.07, (0, 1), {"theta": 0, "phi": -1})])
def test_capsule_paper_modes(gamma, ratio, winding):
    """k_e = 1, eta_in = 5 (the paper): TB with no TT at 0.02, 1:2 at 0.05, TT above 0.068."""
    opts = RotationOptions(average=AverageOptions(T=4000.0, transient=5000.0))
    r = rotation("capsule", {"eta_in": 5.0, "k_e": 1.0, "gamma": gamma}, options=opts)
    assert r.locked and r.ratio == ratio and r.winding == winding and r.orbit.stable
    assert r.senses["theta"] == (-1 if ratio[0] else 0)


def test_cli_json_and_bad_input(capsys):
    assert main(["rotation", "adler", "--set", "nu=1.5,K=1", "--T", "400", "--transient", "20", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert set(doc) >= {"frequencies", "errors", "ratio", "estimate", "error", "locked", "orbit"}
    assert doc["frequencies"]["psi"] == pytest.approx(np.sqrt(1.25) / (2 * np.pi), abs=1e-10)
    assert doc["ratio"] is None and doc["locked"] is False and doc["status"] == "periodic rotation"
    assert doc["orbit"]["period"] == pytest.approx(2 * np.pi / np.sqrt(1.25), rel=1e-10)
    assert main(["rotation", "capsule", "--angles", "theta,chi"]) == 2
    assert "'chi'" in capsys.readouterr().err
    assert main(["rotation", "circle_map", "--max-q", "0"]) == 2
    assert "--max-q 0" in capsys.readouterr().err


def test_adler_unlocked_at_a_simple_frequency_is_not_undecided():
    """A one-angle flow's frequency has units: at nu = sqrt(1 + pi^2) the Adler phase turns sqrt(nu^2 - 1)/(2 pi)
    = 1/2 per unit time. That was named a 1:2 'ratio' and then called 'chaotic or undecided'; it is the
    same unlocked rotation as at any other nu > K."""
    nu = np.sqrt(1.0 + np.pi ** 2)
    u = rotation("adler", {"nu": nu, "K": 1.0}, options=FAST)
    assert u.estimate == pytest.approx(0.5, abs=1e-10)
    assert not u.locked and u.ratio is None and u.status == "periodic rotation"


def test_cli_adler_outside_the_tongue_is_a_periodic_rotation(capsys):
    """The tryout's `bifurc rotation adler --set nu=1.5,K=1` said 'quasi-periodic': one angle has one frequency,
    sqrt(nu^2 - K^2)/(2 pi) = sqrt(1.25)/(2 pi) turns per unit time."""
    assert main(["rotation", "adler", "--set", "nu=1.5,K=1", "--T", "400", "--transient", "20"]) == 0
    out = capsys.readouterr().out
    assert "quasi-periodic" not in out and "periodic rotation:" in out
    assert f"{np.sqrt(1.25) / (2 * np.pi):.12g}" in out


def test_resonant_torus_is_not_locked():
    """Kuramoto pair outside the tongue, |omega2 - omega1| = 0.5 > 2K = 0.4: the mean frequencies are
    (omega1 + omega2)/2 -+ sqrt(0.25 - 0.16)/2 = 0.9, 0.6 (closed form), a 3:2 ratio; but every orbit of
    the torus is periodic then (the multiplier is exactly 1): nothing locks, so it is not 'locked'."""
    res = rotation("coupled_phases", {"omega1": 1.0, "omega2": 0.5, "K": 0.2}, options=FAST)
    f1, f2 = (abs(res.frequencies[a]) * 2 * np.pi for a in ("th1", "th2"))
    assert f1 == pytest.approx(0.9, abs=1e-6) and f2 == pytest.approx(0.6, abs=1e-6)
    assert res.candidate == (3, 2) and not res.locked and res.status == "resonant"
    assert res.ratio is None and "neutral" in res.message
