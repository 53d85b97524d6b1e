"""Classification against known truth: a published Lyapunov exponent, closed-form torus flows,
the Brusselator's Hopf, and the capsule's modes at the seed paper's example points."""
import math

import numpy as np
import pytest

import bifurc
from bifurc.scan.classify import ClassifyOptions, classify
from bifurc.scan.lyapunov import LyapunovOptions, lyapunov_spectrum
from bifurc.scan.modes import capsule_modes


def test_lorenz_largest_exponent_is_the_published_one():
    # sigma = 10, rho = 28, beta = 8/3: lambda_1 = 0.9056 (Sprott, Chaos and Time-Series Analysis, 2003)
    r = lyapunov_spectrum("lorenz", None, [1.0, 1.0, 1.0], LyapunovOptions(T=1000.0, transient=50.0))
    assert r.ok
    assert r.exponents[0] == pytest.approx(0.9056, abs=0.02)
    assert abs(r.exponents[1]) < 0.02  # the flow direction
    # the exponents sum to the mean divergence, -(sigma + 1 + beta), exactly for Lorenz
    assert r.exponents.sum() == pytest.approx(-(10 + 1 + 8 / 3), abs=1e-6)


def test_merged_renormalisations_give_the_same_exponents():
    # the sums of log|R_ii| telescope: renormalising less often (where the frame stretches slowly) changes
    # rounding only; the reference renormalises every dt (spread = 1)
    p = {"k_e": 1.0, "eta_in": 6.0, "gamma": 1.2}
    x0 = [0.3, 0.3, 0.0]
    ref = lyapunov_spectrum("capsule", p, x0, LyapunovOptions(T=100.0, transient=100.0, spread=1.0))
    got = lyapunov_spectrum("capsule", p, x0, LyapunovOptions(T=100.0, transient=100.0))
    assert ref.ok and got.ok
    assert np.max(np.abs(got.exponents - ref.exponents)) < 1e-8
    assert np.max(np.abs(got.errors - ref.errors)) < 1e-8
    n_ref, n_got = (int(r.message.split(",")[1].split()[0]) for r in (ref, got))
    assert n_ref == 200 and n_got < n_ref / 5
    # Lorenz stretches by ~1e3 per dt = 0.5 (exponents 0.9 and -14.6): at most pairs of intervals merged
    lz = lyapunov_spectrum("lorenz", None, [1.0, 1.0, 1.0], LyapunovOptions(T=20.0, transient=10.0))
    assert int(lz.message.split(",")[1].split()[0]) >= 20


def test_lorenz_is_chaotic():
    c = classify("lorenz", None, [[1.0, 1.0, 1.0]], options=ClassifyOptions(transient=50.0, T=200.0))
    assert c.label == "chaotic"
    assert c.attractors[0].evidence["lyapunov"][0] > 0.8


def _kuramoto_freqs(w1, w2, K):
    s = math.sqrt((w2 - w1) ** 2 - 4 * K * K) / 2
    m = (w1 + w2) / 2
    return (m - s) / (2 * math.pi), (m + s) / (2 * math.pi)


def test_torus_flow_irrational_ratio_is_quasi_periodic():
    p = {"omega1": 1.0, "omega2": 1.5, "K": 0.1}
    c = classify("coupled_phases", p, [[0.0, 0.0]], options=ClassifyOptions(transient=100.0, T=2000.0))
    a = c.attractors[0]
    assert c.label == "quasi-periodic"
    f1, f2 = _kuramoto_freqs(**{"w1": 1.0, "w2": 1.5, "K": 0.1})
    assert a.evidence["frequencies"]["th1"] == pytest.approx(f1, rel=1e-6)
    assert a.evidence["ratio_estimate"] == pytest.approx(f1 / f2, rel=1e-6)
    assert a.evidence["ratio_error"] < 1e-5


def test_torus_flow_rational_ratio_is_locked():
    # |omega2 - omega1| = 0.5 <= 2K: the phases lock 1:1, phase difference arcsin(0.5 / (2K))
    p = {"omega1": 1.0, "omega2": 1.5, "K": 0.3}
    c = classify("coupled_phases", p, [[0.0, 0.0]], options=ClassifyOptions(transient=100.0, T=1000.0))
    a = c.attractors[0]
    assert a.kind == "locked" and a.evidence["ratio"] == [1, 1]
    assert a.evidence["period"] == pytest.approx(2 * math.pi / 1.25, rel=1e-9)  # common frequency (w1+w2)/2
    d = a.x[1] - a.x[0]
    assert math.sin(d) == pytest.approx(0.5 / 0.6, abs=1e-9)


def test_brusselator_equilibrium_below_and_cycle_above_its_hopf():
    below = classify("brusselator", {"A": 1.0, "B": 1.5}, [[1.0, 1.0]])
    a = below.attractors[0]
    assert below.label == "equilibrium" and np.allclose(a.x, [1.0, 1.5], atol=1e-10)
    above = classify("brusselator", {"A": 1.0, "B": 2.05}, [[1.0, 1.0]])
    a = above.attractors[0]
    assert above.label == "periodic"
    # near the Hopf at B = 1 + A^2 the period tends to 2 pi / A
    assert a.evidence["period"] == pytest.approx(2 * math.pi, rel=0.02)
    assert max(abs(complex(*m)) for m in a.evidence["multipliers"]) < 1


def test_start_on_an_unstable_equilibrium_is_undecided_not_chaotic():
    c = classify("brusselator", {"A": 1.0, "B": 3.0}, [[1.0, 3.0]])
    assert c.label == "undecided" and "unstable equilibrium" in c.attractors[0].evidence["message"]


def test_coexistence_from_several_starts():
    # x' = x - x^3 has two attracting equilibria +-1
    m = bifurc.Model("bistable", {"x": 0.5}, {"a": 1.0}, {"x": "a*x - x**3"})
    c = classify(m, None, [[0.5], [-0.5], [2.0]])
    assert len(c.attractors) == 2 and c.attractors[0].evidence["starts"] == [0, 2]
    assert sorted(float(a.x[0]) for a in c.attractors) == pytest.approx([-1.0, 1.0])


def test_options_refuse_unknown_keys():
    with pytest.raises(ValueError, match="valid"):
        ClassifyOptions.from_dict({"transiant": 1.0})
    with pytest.raises(ValueError, match="lyapunov"):
        ClassifyOptions(lyapunov="sometimes")


@pytest.mark.parametrize("params, label", [
    # Fig. 3 (fluid vesicle, k_e = 0): the example points of its time series
    ({"k_e": 0.0, "eta_in": 6.0, "gamma": 1.0}, "TB"),
    ({"k_e": 0.0, "eta_in": 6.0, "gamma": 1.2}, "SW"),
    ({"k_e": 0.0, "eta_in": 5.0, "gamma": 1.0}, "TT"),
    # k_e = 1, eta_in = 5 (text and Fig. 5): TB with no TT at gamma <~ 0.02, 1:2 at 0.05, TT above 0.068
    ({"k_e": 1.0, "eta_in": 5.0, "gamma": 0.02}, "TB with no TT"),
    ({"k_e": 1.0, "eta_in": 5.0, "gamma": 0.05}, "Sync 1:2"),
    ({"k_e": 1.0, "eta_in": 5.0, "gamma": 0.1}, "TT"),
    # k_e = 1, gamma = 1.2 (Fig. 7): Sync SW 0:2:1 from 6.094 to 6.154, SW+TB 6.154-6.219
    ({"k_e": 1.0, "eta_in": 6.12, "gamma": 1.2}, "Sync SW 0:2:1"),
])
def test_capsule_modes_at_the_papers_points(params, label):
    c = capsule_modes("capsule", params)
    assert c.label == label
    a = c.attractors[0]
    assert {"f_theta", "f_phi", "f_psi"} <= set(a.evidence)


@pytest.mark.parametrize("kw, named", [({"lyapunov_spread": -1.0}, "ClassifyOptions.lyapunov_spread = -1.0"),
                                       ({"lyapunov_spread": float("nan")}, "ClassifyOptions.lyapunov_spread = nan"),
                                       ({"lyapunov_dt": 0.0}, "ClassifyOptions.lyapunov_dt = 0.0"),
                                       ({"lyapunov_T": 0.0}, "ClassifyOptions.lyapunov_T = 0.0"),
                                       ({"lyapunov_T": 1.0}, "expected at most lyapunov_T/4 = 0.25")])
def test_bad_lyapunov_options_are_refused_when_made(kw, named):
    """``ClassifyOptions(lyapunov_spread=-1)`` (or ``lyapunov_dt=0``, ``lyapunov_T=0``) was accepted, and the
    first point whose motion needed the exponents raised 'LyapunovOptions.spread = -1.0; expected a finite
    number >= 1' (a class the caller never made; in a phase diagram inside a worker, after the points before
    it). The frozen options refuse them when made, naming their own fields."""
    with pytest.raises(ValueError) as exc:
        ClassifyOptions(**kw)
    assert named in str(exc.value) and "LyapunovOptions" not in str(exc.value)


def test_slowly_attracting_focus_next_to_a_hopf_point_is_an_equilibrium():
    """``bifurc phase-diagram vesicle --x eta_in --x-range 4:8 --y gamma --y-range 0.1:2 --resolution 17``
    labelled five points left of the Hopf curve 'undecided' ('the motion looks aperiodic ... largest Lyapunov
    exponent -8.56e-05 +- 0.0031 is not clearly positive'), with two sampled boundaries beside the traced
    ones: at (eta_in, gamma) = (5.75, 1.525), 0.0016 before the Hopf point, the equilibrium attracts at
    Re(eigenvalue) = -2.5e-4, too slowly for the averages, the orbit search and the exponents. Now it is
    the equilibrium, with that evidence. Truth: scipy's fsolve on the raw field and the eigenvalues of its
    central-difference Jacobian (a stable focus: negative real part, ~ -2.47e-4)."""
    from scipy.optimize import fsolve
    m = bifurc.load_model("vesicle")
    pv = m.param_vector({"eta_in": 5.75, "gamma": 1.525})
    f, pl = m.numeric.raw("f"), pv.tolist()
    x = fsolve(lambda z: f(z.tolist(), pl), [0.2925, -0.068], xtol=1e-14)
    h = 1e-6
    J = np.array([(np.asarray(f((x + h * e).tolist(), pl)) - np.asarray(f((x - h * e).tolist(), pl))) / (2 * h)
                  for e in np.eye(2)]).T
    ev = np.linalg.eigvals(J)
    assert -3e-4 < ev.real.max() < -2e-4 and abs(ev.imag).max() > 0.1  # a weakly stable focus
    r = classify("vesicle", {"eta_in": 5.75, "gamma": 1.525})
    assert [a.kind for a in r.attractors] == ["equilibrium"], [a.evidence.get("message") for a in r.attractors]
    a = r.attractors[0]
    assert np.allclose(a.x, x, atol=1e-9) and "slowly attracting" in a.evidence["message"]
    # past the Hopf point (supercritical) the small orbit is still found
    past = classify("vesicle", {"eta_in": 5.8, "gamma": 1.525})
    assert [b.kind for b in past.attractors] == ["periodic"]
