"""Weighted and plain Birkhoff averages against closed forms (Adler, Kuramoto pair, rigid rotation)."""
import numpy as np
import pytest

from bifurc import integrate, load_model
from bifurc.rotation import AverageOptions, frequencies, mean_frequencies, weighted_average
from bifurc.rotation.birkhoff import weight, weight_integral


def test_weight_integral_against_scipy():
    from scipy.integrate import quad
    val, _ = quad(lambda s: np.exp(-1 / (s * (1 - s))), 1e-9, 1 - 1e-9, epsabs=1e-16, epsrel=1e-12, limit=400)
    assert weight_integral() == pytest.approx(val, rel=1e-10)
    assert weight(np.array([-0.1, 0.0, 1.0, 1.5])).tolist() == [0.0, 0.0, 0.0, 0.0]


def test_weighted_average_of_a_quasiperiodic_sequence():
    """cos(2 pi n alpha) with alpha the golden mean has mean 0: the weighted average reaches 1e-13 with
    1000 terms, the plain one stays at ~1/N."""
    n = np.arange(1000)
    v = np.cos(2 * np.pi * n * (np.sqrt(5) - 1) / 2)
    assert abs(weighted_average(v)) < 1e-12
    assert abs(np.mean(v)) > 1e-5


@pytest.mark.parametrize("nu", [1.5, -2.0])
def test_adler_unlocked_frequency(nu):
    """psi' = nu - K sin psi, |nu| > K: mean frequency sign(nu) sqrt(nu^2 - K^2)/(2 pi) turns per unit time."""
    truth = np.sign(nu) * np.sqrt(nu ** 2 - 1.0) / (2 * np.pi)
    w = frequencies("adler", {"nu": nu, "K": 1.0}, options=AverageOptions(T=400.0, transient=20.0))
    assert w.ok and w.frequencies["psi"] == pytest.approx(truth, abs=1e-11)
    assert w.errors["psi"] < 1e-6  # the T vs T/2 estimate is small ...
    pl = frequencies("adler", {"nu": nu, "K": 1.0},
                     options=AverageOptions(T=400.0, transient=20.0, estimator="plain"))
    err = abs(pl.frequencies["psi"] - truth)
    assert 1e-6 < err < 3 * pl.errors["psi"]  # ... and the plain one's error bar covers its (large) error


def test_coupled_phases_closed_form():
    """d = th2 - th1 obeys d' = dw - 2K sin d; unlocked: frequencies (w1 + w2)/2 -+ sqrt(dw^2 - 4K^2)/2 (rad)."""
    w1, w2, K = 1.0, 1.5, 0.1
    res = frequencies("coupled_phases", {"omega1": w1, "omega2": w2, "K": K},
                      options=AverageOptions(T=2000.0, transient=50.0))
    s = np.sqrt((w2 - w1) ** 2 - 4 * K ** 2) / 2
    assert res.frequencies["th1"] == pytest.approx(((w1 + w2) / 2 - s) / (2 * np.pi), abs=1e-11)
    assert res.frequencies["th2"] == pytest.approx(((w1 + w2) / 2 + s) / (2 * np.pi), abs=1e-11)


def test_circle_map_lift_against_long_plain_average():
    """Sine circle map at K = 0.5 (invertible, smooth): weighted rotation number from 4000 iterates
    agrees with a plain average over 1e6 iterates (an independent loop, error < 1/N)."""
    Om, K = 0.2, 0.5
    res = frequencies("circle_map", {"Omega": Om, "K": K}, options=AverageOptions(T=4000, transient=100))
    import math
    x, N = 0.0, 1000000
    for _ in range(N):  # |x_N - x_0 - N rho| < 1 for a circle homeomorphism: error < 1/N
        x = x + Om - K / (2 * math.pi) * math.sin(2 * math.pi * x)
    assert res.frequencies["x"] == pytest.approx(x / N, abs=2e-6)


def test_mean_frequencies_of_a_trajectory():
    m = load_model("adler")
    tr = integrate(m, [0.0], 200.0, {"nu": 1.5, "K": 1.0})
    f = mean_frequencies(m, tr, transient=10.0)["psi"]
    assert f == pytest.approx(np.sqrt(1.25) / (2 * np.pi), abs=2e-3)


def test_options_validate():
    with pytest.raises(ValueError, match="valid"):
        AverageOptions.from_dict({"T": 10, "window": 3})
    with pytest.raises(ValueError, match="estimator"):
        AverageOptions(estimator="median")
    with pytest.raises(ValueError, match="T = -1"):
        AverageOptions(T=-1)
    with pytest.raises(ValueError, match="not an angle"):
        frequencies("capsule", angles=["alpha"])
