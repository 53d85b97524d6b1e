"""Integrations at the edges of the capsule's domain and parameter range.

Truth: the final state by heyoka in quadruple precision (real128, tol 1e-24),
an independent precision of the same system (:func:`bifurc.bench.reference.quad_reference`);
a double-precision run must match it to near double rounding, or raise
:class:`bifurc.IntegrationError` — never return NaN or a state outside the domain.
"""
import math

import numpy as np
import pytest

import bifurc
from bifurc.bench.reference import quad_reference

pytestmark = pytest.mark.stress

ALPHA_MAX = 0.356


@pytest.fixture(scope="module")
def capsule():
    return bifurc.load_model("capsule")


@pytest.fixture(scope="module")
def vesicle():
    return bifurc.load_model("vesicle")


def _check(model, x0, T, params, tr, tol):
    x = tr.x
    assert np.all(np.isfinite(x)), "a trajectory returned non-finite numbers"
    assert np.all(np.abs(x[:, 0]) < ALPHA_MAX), "a trajectory left |alpha| < alpha_max"
    ref = quad_reference(model, x0, model.param_vector(params), T)
    # tol scales with the size of the angles (lifts grow along the run)
    assert np.max(np.abs(x[-1] - ref) / np.maximum(1.0, np.abs(ref))) < tol
    return ref


@pytest.mark.parametrize("name, x0, params", [
    ("vesicle", [1e-6, 0.0], {"eta_in": 6.0, "gamma": 1.0}),
    ("vesicle", [-1e-6, 0.7], {"eta_in": 5.3, "gamma": 0.05}),
    ("capsule", [1e-6, 0.0, 0.0], {"eta_in": 5.0, "gamma": 1.0, "k_e": 1.0}),
    ("capsule", [1e-6, 1.0, 0.3], {"eta_in": 5.75, "gamma": 1.2, "k_e": 1.0}),
])
@pytest.mark.parametrize("method, kw, tol", [("taylor", {}, 1e-12), ("dop853", {"rtol": 1e-12, "atol": 1e-14}, 1e-9)])
def test_start_within_1e6_of_alpha_zero(name, x0, params, method, kw, tol, capsule, vesicle):
    """Near the polar singularity alpha = 0 theta (and phi) turn at a rate ~ 1/alpha."""
    model = {"capsule": capsule, "vesicle": vesicle}[name]
    tr = bifurc.integrate(model, x0, 2.0, params, method=method, **kw)
    assert np.min(np.abs(tr.x[:, 0])) <= 1e-6  # the run really started that close
    _check(model, x0, 2.0, params, tr, tol)


@pytest.mark.parametrize("method", ["taylor", "dop853", "rk4"])
def test_alpha_exactly_zero_is_refused(vesicle, capsule, method):
    """At alpha = 0 the field is infinite (1/f1): a clear error, not a NaN trajectory."""
    kw = {"h": 0.01} if method == "rk4" else {}
    for m, x0 in ((vesicle, [0.0, 0.0]), (capsule, [0.0, 0.0, 0.0])):
        with pytest.raises(bifurc.IntegrationError, match="not finite at the initial state"):
            bifurc.integrate(m, x0, 1.0, method=method, **kw)


@pytest.mark.parametrize("gap", [1e-6, 1e-10])
@pytest.mark.parametrize("params", [{"eta_in": 1000.0, "gamma": 100.0, "k_e": 1.0},
                                    {"eta_in": 5.0, "gamma": 100.0, "k_e": 0.0}])
@pytest.mark.parametrize("method, kw, tol", [("taylor", {}, 1e-12), ("dop853", {"rtol": 1e-12, "atol": 1e-14}, 1e-10),
                                             ("rk4", {"h": 0.01}, 1e-8)])
def test_pressed_against_alpha_max(capsule, gap, params, method, kw, tol):
    """Start ``gap`` below alpha_max at theta = pi/4 (the shear pushes alpha up hardest there)."""
    x0 = [ALPHA_MAX - gap, math.pi / 4, 0.0]
    tr = bifurc.integrate(capsule, x0, 20.0, params, method=method, **kw)
    _check(capsule, x0, 20.0, params, tr, tol)


@pytest.mark.parametrize("method", ["taylor", "dop853", "rk4"])
def test_alpha_max_itself_is_refused(capsule, method):
    with pytest.raises(bifurc.IntegrationError, match="alpha_max"):
        bifurc.integrate(capsule, [ALPHA_MAX, 0.0, 0.0], 1.0, method=method, **({"h": 0.01} if method == "rk4" else {}))


@pytest.mark.parametrize("params", [
    {"eta_in": 5.0, "gamma": 0.002, "k_e": 1.0},    # stiff shape relaxation
    {"eta_in": 5.0, "gamma": 0.05, "k_e": 100.0},   # stiff membrane
    {"eta_in": 1000.0, "gamma": 1.0, "k_e": 1.0},   # very viscous interior
    {"eta_in": 1000.0, "gamma": 0.002, "k_e": 100.0},
])
@pytest.mark.parametrize("T", [5.0, pytest.param(200.0, marks=pytest.mark.slow)])
def test_extreme_parameters_taylor(capsule, params, T):
    x0 = [0.3, 0.0, 0.0]
    tr = bifurc.integrate(capsule, x0, T, params)
    _check(capsule, x0, T, params, tr, 1e-12)


def test_extreme_parameters_scipy_backend(capsule):
    """The stiff case with an implicit scipy method through bifurc."""
    params = {"eta_in": 5.0, "gamma": 0.002, "k_e": 1.0}
    tr = bifurc.integrate(capsule, [0.3, 0.0, 0.0], 2.0, params, method="radau", rtol=1e-10, atol=1e-12)
    _check(capsule, [0.3, 0.0, 0.0], 2.0, params, tr, 1e-7)


@pytest.mark.parametrize("h", [0.01, 0.2])
def test_rk4_unstable_on_stiff_raises(capsule, h):
    """Explicit RK4 at gamma = 0.002 is unstable at these steps: refuse, do not return NaN."""
    with pytest.raises(bifurc.IntegrationError, match="not finite"):
        bifurc.integrate(capsule, [0.3, 0.0, 0.0], 20.0, {"gamma": 0.002}, method="rk4", h=h)


@pytest.mark.slow
def test_long_stiff_run_taylor(capsule):
    params = {"eta_in": 1000.0, "gamma": 0.002, "k_e": 100.0}
    tr = bifurc.integrate(capsule, [0.3, 0.0, 0.0], 2000.0, params)
    _check(capsule, [0.3, 0.0, 0.0], 2000.0, params, tr, 1e-11)
