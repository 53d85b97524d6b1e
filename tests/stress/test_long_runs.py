"""Long runs (s = 1e6): the frequencies of the two halves agree with each other and with the
period and winding of the orbit from shooting (an independent computation)."""
import math

import numpy as np
import pytest

import bifurc
from bifurc.periodic import CycleProblem, guess_from_integration, solve_cycle

pytestmark = pytest.mark.stress

# The capsule's 0:1 tank-treading orbit (analyses/bench/periodic.py): phi turns once per period.
PARAMS = {"eta_in": 5.5, "gamma": 1.2, "k_e": 1.0}


@pytest.fixture(scope="module")
def orbit():
    model = bifurc.load_model("capsule")
    probe = CycleProblem(model, PARAMS)
    g = guess_from_integration(probe, transient=1000)
    orb = solve_cycle(CycleProblem(model, PARAMS, g.winding), g)
    assert orb.converged and orb.winding.get("phi") == -1
    return model, orb


@pytest.mark.parametrize("S", [2e4, pytest.param(1e6, marks=pytest.mark.slow)])
def test_frequency_consistent_between_halves(orbit, S):
    model, orb = orbit
    be = bifurc.get_backend(model, "heyoka")
    x0 = orb.x0
    xh = be.flow(x0, S / 2, orb.p)
    x1 = be.flow(xh, S / 2, orb.p)
    assert np.all(np.isfinite(x1))
    i = model.state_names.index("phi")
    w1, w2 = (xh[i] - x0[i]) / (S / 2), (x1[i] - xh[i]) / (S / 2)
    w_orbit = -math.pi / orb.period  # phi advances by -pi per period
    # Started on the orbit: phi(s) = w s + a bounded periodic part (< pi), so each half's mean
    # rate is within pi / (S/2) of the orbit's; the difference is the integrator's phase drift.
    bound = 2 * math.pi / (S / 2)
    assert abs(w1 - w_orbit) < bound and abs(w2 - w_orbit) < bound
    assert abs(w1 - w2) < bound
    # and the state returns onto the orbit: after the whole run, alpha is on the periodic
    # orbit's range of alpha (the orbit is attracting, drift cannot pull it away)
    tr = bifurc.integrate(model, x0, orb.period, orb.params, t_eval=np.linspace(0, orb.period, 400))
    a = tr.x[:, 0]
    assert a.min() - 1e-6 <= x1[0] <= a.max() + 1e-6
