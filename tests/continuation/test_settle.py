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
