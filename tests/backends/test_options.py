"""The one integrator-options object: validation, merging, and where it is used."""
import dataclasses

import numpy as np
import pytest

import bifurc
from bifurc.backends import HAVE_HEYOKA, IntegratorOptions, get_backend
from bifurc.maps import PoincareOptions, ReturnMapOptions
from bifurc.periodic import CycleGuess, CycleProblem, ShootingOptions, solve_cycle

P_SL = {"mu": 0.5, "omega": 2.0, "c": 1.0}


@pytest.fixture(scope="module")
def sl():
    return bifurc.load_model("stuart_landau")


def test_unknown_key_is_refused_naming_the_valid_ones():
    with pytest.raises(ValueError, match=r"unknown option 'bogus'; valid: method, tol, rtol, atol, h, max_steps"):
        ShootingOptions(integrator={"tol": 1e-3, "bogus": 1})
    with pytest.raises(ValueError, match="'bogus'"):
        ReturnMapOptions(integrator={"bogus": 1})
    with pytest.raises(ValueError, match="CycleProblem.backend: unknown option 'rtl'"):
        CycleProblem(bifurc.load_model("stuart_landau"), P_SL, backend={"rtl": 1e-9})
    with pytest.raises(ValueError, match="integrate.*unknown option 'tols'"):
        bifurc.integrate("stuart_landau", [0.3, 0.0], 1.0, options={"tols": 1e-9})


def test_bad_values_and_frozen():
    for kw, name in [({"tol": -1.0}, "tol"), ({"rtol": float("nan")}, "rtol"), ({"max_steps": 0}, "max_steps"),
                     ({"method": "euler"}, "method"), ({"backend": "cuda"}, "backend"),
                     ({"method": "dop853", "backend": "heyoka"}, "heyoka")]:
        with pytest.raises(ValueError, match=name):
            IntegratorOptions(**kw)
    with pytest.raises(dataclasses.FrozenInstanceError):
        IntegratorOptions().tol = 1e-3
    with pytest.raises(ValueError, match="rk4"):  # sections need located crossings
        PoincareOptions(integrator=IntegratorOptions(method="rk4", h=0.1))


def test_merge_and_backend_options():
    base = IntegratorOptions(backend="scipy")
    assert base.backend_options() == ("scipy", {"method": "dop853"})  # the backend's own defaults
    m = base.merged({"rtol": 1e-11, "max_steps": 50})
    assert m.backend_options() == ("scipy", {"method": "dop853", "rtol": 1e-11, "max_steps": 50})
    assert IntegratorOptions(method="rk4", h=0.5).backend_options() == ("rk4", {"h": 0.5})
    if HAVE_HEYOKA:
        assert IntegratorOptions(tol=1e-12).backend_options() == ("heyoka", {"tol": 1e-12})


def test_backends_refuse_unknown_keywords(sl):
    p = sl.param_vector(P_SL)
    for name in (["heyoka"] if HAVE_HEYOKA else []) + ["scipy", "rk4"]:
        be = get_backend(sl, name)
        with pytest.raises(TypeError, match="bogus"):
            be.flow(np.array([0.3, 0.0]), 1.0, p, bogus=1)


def test_rk4_work_is_counted_exactly(sl):
    # RK4 with h = 0.01 over 1 time unit: exactly 100 steps of 4 evaluations each
    be = get_backend(sl, "rk4")
    before = dict(be.work)
    tr = bifurc.integrate(sl, [0.3, 0.0], 1.0, P_SL, method="rk4", h=0.01)
    assert (tr.nsteps, tr.nfev) == (100, 400)
    assert be.work_since(before) == {"calls": 1, "steps": 100, "evaluations": 400}
    with pytest.raises(bifurc.IntegrationError, match="max_steps = 99"):
        bifurc.integrate(sl, [0.3, 0.0], 1.0, P_SL, method="rk4", h=0.01, max_steps=99)


def test_scipy_work_matches_the_trajectory_and_shooting_reports_it(sl):
    be = get_backend(sl, "scipy")
    before = dict(be.work)
    tr = bifurc.integrate(sl, [0.3, 0.0], 5.0, P_SL, method="dop853", rtol=1e-10, atol=1e-12)
    assert be.work_since(before) == {"calls": 1, "steps": tr.nsteps, "evaluations": tr.nfev} and tr.nfev > 0
    # shooting through the problem's backend string, tolerances from the options
    pr = CycleProblem(sl, P_SL, backend="scipy")
    o = solve_cycle(pr, CycleGuess([0.6, 0.1], 4.0), options=ShootingOptions(integrator={"rtol": 1e-12, "atol": 1e-13}))
    T = 2 * np.pi / (2.0 - 0.5)
    assert o.converged and o.period == pytest.approx(T, rel=1e-10)
    assert o.work["calls"] >= o.iterations and o.work["steps"] > 0 and o.work["evaluations"] > o.work["steps"]
