"""The shooting system's parameter sensitivities of a subset (segments_eval(params=(i, ...))) against
those of every parameter and against central differences of the segment ends; a cycle continuation
integrates only its parameter's sensitivities, with one variational integrator for the whole run."""
import numpy as np
import pytest

import bifurc
from bifurc.backends import HAVE_HEYOKA
from bifurc.periodic import CycleProblem
from bifurc.periodic.shooting import ShootingSystem

P = {"eta_in": 5.5, "gamma": 1.2, "k_e": 1.0}


@pytest.fixture(scope="module")
def system():
    model = bifurc.load_model("capsule")
    return ShootingSystem(CycleProblem(model, P), segments=3)


def test_subset_columns_equal_all_and_central_differences(system):
    u = np.array([0.3, 0.2, 0.1, 0.25, 0.15, 0.05, 0.2, 0.1, 0.0, 4.5])
    p = system.problem.p
    ends, Phis, dp = system.segments_eval(u, p, params=True)
    assert dp.shape == (3, 3, 6)
    for params in ((0,), (1, 0), (5,)):
        e1, P1, d1 = system.segments_eval(u, p, params=params)
        assert d1.shape == (3, 3, len(params))
        np.testing.assert_allclose(e1, ends, rtol=0, atol=1e-13)
        np.testing.assert_allclose(P1, Phis, rtol=0, atol=1e-12 * np.abs(Phis).max())
        np.testing.assert_allclose(d1, dp[:, :, list(params)], rtol=0, atol=1e-12 * np.abs(dp).max())
    i, h = 1, 1e-5
    q = p.copy()
    q[i] += h
    up = system.segments_eval(u, q, jacobians=False)[0]
    q[i] -= 2 * h
    dn = system.segments_eval(u, q, jacobians=False)[0]
    d1 = system.segments_eval(u, p, params=(i,))[2][:, :, 0]
    assert np.max(np.abs(d1 - (up - dn) / (2 * h))) < 1e-8 * max(1.0, np.abs(d1).max())


@pytest.mark.skipif(not HAVE_HEYOKA, reason="heyoka not installed")
def test_a_cycle_continuation_asks_one_variational_system(monkeypatch):
    """Every variational flow of the run (the start's Newton, the branch, its multipliers and special
    points: its NS point at eta_in = 5.748) is asked of the integrator with d/d eta_in only (index 0 of
    the capsule)."""
    from bifurc.backends.heyoka_backend import HeyokaBackend
    from bifurc.run.cycles import continue_cycles
    from bifurc.run.options import CycleStart
    asked = []
    real = HeyokaBackend._integrator

    def spy(self, tol, events=(), variational=None):
        asked.append(variational)
        return real(self, tol, events, variational)
    monkeypatch.setattr(HeyokaBackend, "_integrator", spy)
    run = continue_cycles("capsule", "eta_in", (5.5, 5.8), params=P, start=CycleStart(from_integration=500))
    assert len(run.diagram.branches[0]) > 2
    variational = {v for v in asked if v is not None}
    assert variational == {("params", (0,))}, variational
    assert asked.count(("params", (0,))) > 10
    from bifurc.backends import get_backend
    assert get_backend(run.model, "heyoka")._default_set is None  # the run's set is not left behind
