"""flow_jacobian with a parameter subset (``params=``): the subset's columns against the closed form
of a linear flow, against the all-parameter integrator and against central differences of the flow
in that parameter; the order and names of ``params``; bad subsets; variational_set."""
import numpy as np
import pytest

import bifurc
from backends.test_flow_second import BACKENDS, TOL  # the backends and their tolerances (tests/conftest.py)
from bifurc.backends import HAVE_HEYOKA, get_backend

# x' = a x - w y, y' = w x + a y: x(t) = e^{a t} R(w t) x0.
LINEAR = """
name = "linear_rot_subset_test"
kind = "flow"
[states]
x = 1.0
y = 0.0
[parameters]
a = -0.3
w = 1.7
c = 0.5
[equations]
x = "a*x - w*y + c"
y = "w*x + a*y"
"""

CAPSULE_P = {"eta_in": 5.5, "gamma": 1.2, "k_e": 1.0}
X0 = np.array([0.3, 0.2, 0.1])


@pytest.fixture(scope="module")
def linear(tmp_path_factory):
    path = tmp_path_factory.mktemp("fjp") / "linear_rot_subset_test.toml"
    path.write_text(LINEAR)
    return bifurc.load_model(str(path))


@pytest.fixture(scope="module")
def capsule():
    return bifurc.load_model("capsule")


@pytest.mark.parametrize("name", BACKENDS)
def test_one_parameter_against_the_closed_form(linear, name):
    """With c = 0 the flow is e^{a t} R(w t) x0: d/da = t x(t), d/dw = e^{a t} R'(w t) t x0."""
    a, w, t = -0.3, 1.7, 2.2
    x0 = np.array([0.8, -0.4])
    be = get_backend(linear, name)
    R = np.array([[np.cos(w * t), -np.sin(w * t)], [np.sin(w * t), np.cos(w * t)]])
    dR = t * np.array([[-np.sin(w * t), -np.cos(w * t)], [np.cos(w * t), -np.sin(w * t)]])
    xt = np.exp(a * t) * R @ x0
    for params, want in (((1,), np.exp(a * t) * dR @ x0), (("a",), t * xt)):
        x, Phi, dxdp = be.flow_jacobian(x0, t, [a, w, 0.0], with_params=True, params=params, **TOL[name])
        assert dxdp.shape == (2, 1)
        np.testing.assert_allclose(x, xt, atol=1e-12)
        np.testing.assert_allclose(Phi, np.exp(a * t) * R, atol=1e-12)
        np.testing.assert_allclose(dxdp[:, 0], want, atol=1e-11)


@pytest.mark.parametrize("name", BACKENDS)
@pytest.mark.parametrize("params", [(0,), (1,), (4,), (2, 0), ("gamma", "eta_in"), (5, 1, 3)])
def test_subset_columns_equal_the_full_integrators(capsule, name, params):
    be = get_backend(capsule, name)
    p = capsule.param_vector(CAPSULE_P)
    x, Phi, D = be.flow_jacobian(X0, 2.0, p, with_params=True, **TOL[name])
    assert D.shape == (3, 6)
    x1, Phi1, D1 = be.flow_jacobian(X0, 2.0, p, with_params=True, params=params, **TOL[name])
    idx = [capsule.param_names.index(i) if isinstance(i, str) else i for i in params]
    assert D1.shape == (3, len(params))
    np.testing.assert_allclose(x1, x, rtol=0, atol=1e-12)
    np.testing.assert_allclose(Phi1, Phi, rtol=0, atol=1e-12 * max(1, np.abs(Phi).max()))
    np.testing.assert_allclose(D1, D[:, idx], rtol=0, atol=1e-12 * max(1, np.abs(D).max()))
    # only the state-transition matrix, from the variational system of that set
    x2, Phi2 = be.flow_jacobian(X0, 2.0, p, params=params, **TOL[name])
    np.testing.assert_allclose(Phi2, Phi, rtol=0, atol=1e-12 * max(1, np.abs(Phi).max()))


@pytest.mark.parametrize("name", BACKENDS)
@pytest.mark.parametrize("i", [0, 1, 2])
def test_subset_column_against_central_differences(capsule, name, i):
    """d x(T)/d p_i of a one-parameter system against (x(p + h e_i) - x(p - h e_i)) / 2h of plain flows
    (error O(h^2) ~ 1e-10 at h = 1e-5, plus rounding of the flows ~1e-15/h)."""
    be = get_backend(capsule, name)
    p = capsule.param_vector(CAPSULE_P)
    _, _, d = be.flow_jacobian(X0, 2.0, p, with_params=True, params=(i,), **TOL[name])
    h = 1e-5 * max(1.0, abs(p[i]))
    e = np.zeros_like(p)
    e[i] = h
    fd = (be.flow(X0, 2.0, p + e, **TOL[name]) - be.flow(X0, 2.0, p - e, **TOL[name])) / (2 * h)
    assert np.max(np.abs(d[:, 0] - fd)) < 1e-8 * max(1.0, np.max(np.abs(fd)))


@pytest.mark.parametrize("name", BACKENDS)
@pytest.mark.parametrize("params, what", [((6,), "6"), ((-1,), "-1"), (("foo",), "foo"), ((0, 0), "distinct"),
                                          ("gamma", "sequence"), ((True,), "True"), ((1.0,), "1.0"),
                                          (("gamma", 1), "distinct")])
def test_bad_subsets_are_named(capsule, name, params, what):
    be = get_backend(capsule, name)
    p = capsule.param_vector(CAPSULE_P)
    with pytest.raises(ValueError, match=what):
        be.flow_jacobian(X0, 1.0, p, with_params=True, params=params, **TOL[name])
    with pytest.raises(ValueError, match=what):
        be.flow_jacobian(X0, 1.0, p, params=params, **TOL[name])
    with pytest.raises(ValueError, match=what):
        be.variational_set(params).__enter__()


@pytest.mark.skipif(not HAVE_HEYOKA, reason="heyoka not installed")
def test_one_integrator_per_sorted_set_and_variational_set(capsule):
    """A set and its permutation share one integrator, another set has its own; inside
    variational_set a flow without params uses the set's integrator, and the default is back after."""
    be = get_backend(capsule, "heyoka")
    p = capsule.param_vector(CAPSULE_P)
    tol = 1e-15
    be.flow_jacobian(X0, 1.0, p, with_params=True, params=(2, 0))
    ta = be._plain[(tol, ("params", (0, 2)))]
    be.flow_jacobian(X0, 1.0, p, with_params=True, params=[0, 2])
    assert be._plain[(tol, ("params", (0, 2)))] is ta
    be.flow_jacobian(X0, 1.0, p, with_params=True, params=(1,))
    assert be._plain[(tol, ("params", (1,)))] is not ta
    _, Phi_all = be.flow_jacobian(X0, 1.0, p)
    with be.variational_set(("f3", "k3")):  # a set no other test asks for
        assert (tol, ("params", (3, 5))) not in be._plain
        _, Phi = be.flow_jacobian(X0, 1.0, p)
        assert (tol, ("params", (3, 5))) in be._plain
        # a call that asks for sensitivities gets the ones it asks for (default: all)
        assert be.flow_jacobian(X0, 1.0, p, with_params=True)[2].shape == (3, 6)
    np.testing.assert_allclose(Phi, Phi_all, rtol=0, atol=1e-12 * np.abs(Phi_all).max())
    assert be._default_set is None


@pytest.mark.skipif(not HAVE_HEYOKA, reason="heyoka not installed")
def test_a_parameter_subset_is_compiled_in_full_mode_where_small(capsule):
    from bifurc.backends.heyoka_backend import FULL_MODE_MAX_EQUATIONS, _compact
    assert 3 * (1 + 3 + 1) <= FULL_MODE_MAX_EQUATIONS
    assert _compact(capsule, ("params", (0,))) is False and _compact(capsule, "params") is False
    assert _compact(capsule, ("order2", (0,))) is True
