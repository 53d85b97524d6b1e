"""The integration guess of equilibria without an integrator library (bifurc.continuation.settle)."""
import math

import numpy as np
import pytest

import bifurc
from bifurc.continuation.equilibria import guess_from_integration
from bifurc.continuation.settle import settle
from bifurc.errors import IntegrationError


def test_settle_matches_the_closed_form_of_the_adler_flow():
    # psi' = -K sin psi (nu = 0): tan(psi/2) = tan(psi0/2) exp(-K t)
    m = bifurc.load_model("adler")
    for K, psi0, T in ((1.0, 1.0, 3.0), (2.5, 3.0, 0.7), (0.3, -2.0, 10.0)):
        x = settle(m, [psi0], T, m.param_vector({"nu": 0.0, "K": K}), rtol=1e-12, atol=1e-14)
        exact = 2 * math.atan(math.tan(psi0 / 2) * math.exp(-K * T))
        assert abs(x[0] - exact) < 1e-10


def test_settle_matches_the_closed_form_of_the_stuart_landau_flow():
    # c = 0: r' = mu r - r^3, theta' = omega; u = r^-2 solves u' = -2 mu u + 2 (Bernoulli)
    m = bifurc.load_model("stuart_landau")
    for mu, omega, r0, T in ((-0.5, 1.0, 0.8, 4.0), (1.0, 2.0, 0.1, 3.0)):
        x = settle(m, [r0, 0.0], T, m.param_vector({"mu": mu, "omega": omega, "c": 0.0}), rtol=1e-12, atol=1e-14)
        u = 1 / mu + (r0 ** -2 - 1 / mu) * math.exp(-2 * mu * T)
        r = u ** -0.5
        assert np.max(np.abs(x - [r * math.cos(omega * T), r * math.sin(omega * T)])) < 1e-10


def test_guess_is_the_taylor_integrations_end_state():
    m = bifurc.load_model("vesicle")
    for gamma in (0.5, 1.0):
        p = {"gamma": gamma, "eta_in": 1.0}
        light = guess_from_integration(m, p, 200.0)
        taylor = guess_from_integration(m, p, 200.0, method="taylor")
        assert np.max(np.abs(light - taylor)) < 1e-11
        assert np.max(np.abs(m.numeric.f(light, m.param_vector(p)))) < 1e-11


def test_settle_refuses_a_start_outside_the_domain_and_gives_up_on_a_stiff_system():
    m = bifurc.load_model("vesicle")
    p = m.param_vector({"gamma": 0.5})
    with pytest.raises(IntegrationError, match="domain"):
        settle(m, [0.5, 0.0], 1.0, p)  # |alpha| >= alpha_max = 0.356
    assert settle(m, m.x0, 200.0, p, max_steps=10) is None  # the caller falls back to heyoka


def _counting(monkeypatch, model):
    """Count the calls of the model's generated f (what settle's stages and checks evaluate)."""
    raw, calls = model.numeric.raw, {"f": 0}

    def counted(name):
        fn = raw(name)
        if name != "f":
            return fn

        def f(x, p):
            calls["f"] += 1
            return fn(x, p)
        return f
    monkeypatch.setattr(model.numeric, "raw", counted)
    return calls


def test_settling_on_the_vesicles_stable_equilibrium_stops_early_at_the_same_point(monkeypatch):
    m = bifurc.load_model("vesicle")
    calls = _counting(monkeypatch, m)
    for gamma in (0.5, 1.0):
        p = m.param_vector({"gamma": gamma, "eta_in": 1.0})
        calls["f"] = 0
        full = settle(m, m.x0, 200.0, p, rtol=1e-12, atol=1e-14)
        n_full = calls["f"]
        calls["f"] = 0
        early = settle(m, m.x0, 200.0, p, rtol=1e-12, atol=1e-14, equilibrium=True)
        # the Taylor integration's end state to 1e-11 (test above); here the full DP5 run's
        assert np.max(np.abs(early - full)) < 1e-11
        assert np.max(np.abs(m.numeric.f(early, p))) < 1e-14  # Newton-polished: a zero of f to rounding
        assert calls["f"] < n_full / 2.5  # ~3000 evaluations to T = 200, ~1000 with the certificate


def test_a_trajectory_that_lingers_at_a_saddle_is_not_stopped_there():
    # Lorenz at rho = 15: the origin is a saddle, C+- = (+-sqrt(beta (rho - 1)), .., rho - 1) stable foci.
    # From 1e-9 off the origin the flow creeps along the saddle's unstable direction with |f| ~ 1e-8
    # (Newton from there converges to the saddle) before it goes to C+ or C-.
    m = bifurc.load_model("lorenz")
    p = m.param_vector({"rho": 15.0})
    c = math.sqrt(8 / 3 * 14)
    for x0, sign in (([1e-9, 1e-9, 0.0], -1), ([-1e-9, 0.0, 0.0], 1), ([5.0, 5.0, 5.0], 1)):
        early = settle(m, x0, 100.0, p, rtol=1e-12, atol=1e-14, max_steps=50000, equilibrium=True)
        full = settle(m, x0, 100.0, p, rtol=1e-12, atol=1e-14, max_steps=50000)
        assert np.max(np.abs(full - [sign * c, sign * c, 14.0])) < 1e-10  # the flow's own end state
        assert np.max(np.abs(early - [sign * c, sign * c, 14.0])) < 1e-12
    # adler at nu = 0, K = 1: psi = pi is unstable; from pi - 1e-8 the flow stays there ~18 time units
    # (closed form: tan(psi/2) = tan(psi0/2) exp(-t)), then settles on psi = 0
    m = bifurc.load_model("adler")
    p = m.param_vector({"nu": 0.0, "K": 1.0})
    x = settle(m, [math.pi - 1e-8], 60.0, p, rtol=1e-12, atol=1e-14, equilibrium=True)
    assert abs(x[0] - 2 * math.atan(math.tan((math.pi - 1e-8) / 2) * math.exp(-60.0))) < 1e-12


def test_a_slow_passage_and_a_weakly_stable_point_are_integrated_to_the_end():
    # adler psi' = nu - sin psi: at nu = 1 + 1e-4 no equilibrium (a bottleneck where |f| ~ 1e-4);
    # at nu = 1 - 1e-4 a stable point with eigenvalue -sqrt(2e-4) that the run to 200 does not reach
    # (its attracting region is ~0.03 wide: too far for the certificate): both end as the plain run
    m = bifurc.load_model("adler")
    for nu in (1 + 1e-4, 1 - 1e-4):
        p = m.param_vector({"nu": nu, "K": 1.0})
        early = settle(m, [0.0], 200.0, p, rtol=1e-12, atol=1e-14, equilibrium=True)
        full = settle(m, [0.0], 200.0, p, rtol=1e-12, atol=1e-14)
        assert np.array_equal(early, full)
    # the same weakly stable point once the flow is near it: the certificate holds, and gives the closed form
    from bifurc.continuation.settle import settled_equilibrium
    p = m.param_vector({"nu": 1 - 1e-4, "K": 1.0}).tolist()
    star = math.asin(1 - 1e-4)
    assert settled_equilibrium(m, [star - 1e-2], p) is None  # a third of the way to the saddle pi - star
    x = settled_equilibrium(m, [star - 1e-4], p)
    assert x is not None and abs(x[0] - star) < 1e-14
    assert settled_equilibrium(m, [math.pi - star + 1e-6], p) is None  # beside the unstable point


def test_the_loose_first_pass_finds_the_same_equilibrium_for_fewer_evaluations(monkeypatch):
    m = bifurc.load_model("vesicle")
    calls = _counting(monkeypatch, m)
    for gamma in (0.5, 1.0):
        params = {"gamma": gamma, "eta_in": 1.0}
        p = m.param_vector(params)
        calls["f"] = 0
        tight = settle(m, m.x0, 200.0, p, rtol=1e-12, atol=1e-14, equilibrium=True)
        n_tight = calls["f"]
        calls["f"] = 0
        guess = guess_from_integration(m, params, 200.0)
        assert calls["f"] < 0.6 * n_tight  # the vesicle: ~970 -> ~400
        assert np.max(np.abs(guess - tight)) < 1e-15
        assert np.max(np.abs(m.numeric.f(guess, p))) < 1e-14  # a zero of f to rounding
        # too short to settle: the loose pass certifies nothing, the state at T is the accurate pass's
        assert settle(m, m.x0, 0.5, p, rtol=1e-10, atol=1e-14, equilibrium=True, certified_only=True) is None
        short = guess_from_integration(m, params, 0.5)
        from bifurc.angles import reduce_angles  # the guess's angles are reduced
        accurate = reduce_angles(m, settle(m, m.x0, 0.5, p, rtol=1e-12, atol=1e-14, equilibrium=True))
        assert np.array_equal(short, accurate)
        assert np.max(np.abs(m.numeric.f(short, p))) > 1e-6  # not settled yet: not an equilibrium
