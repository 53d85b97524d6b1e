"""The first-order variational integrators are plain systems of heyoka's variational equations
(issue 14: loading one from the cache then skips the ``var_ode_sys`` and its Taylor map).

Truth: heyoka's own variational integrator (``taylor_adaptive(var_ode_sys(...))``) of the same
equations with the same domain event, stepped independently here: the backend's flows (state,
``Phi`` and the parameter sensitivities, with one parameter and with all six, also after a
pickle round trip) agree with it bit for bit; and ``Phi`` against central differences of the plain
flow, so that the layout read back (``d x_i / d arg_j`` at ``n + i k + j``) is the right one.
"""
import pickle

import numpy as np
import pytest

import bifurc
from bifurc.backends import HAVE_HEYOKA

pytestmark = pytest.mark.skipif(not HAVE_HEYOKA, reason="heyoka not installed")

P = {"eta_in": 5.5, "gamma": 1.2, "k_e": 1.0}
T = 3.7


def _heyokas_own(be, var, x0, p, t):
    """heyoka's variational integrator of ``var``'s equations and the model's domain events: the
    state, Phi and d/dp after ``t`` from ``x0`` with Phi(0) = I."""
    from bifurc.backends import heyoka_backend as hb
    from bifurc.backends.heyoka_expr import to_heyoka
    hy = hb.hy
    sys_, sm = be._system(var)
    events = [hy.t_event(to_heyoka(d.expr, sm, hy), direction=hy.event_direction.negative)
              for d in be.model.domain]
    ta = hy.taylor_adaptive(sys_, [0.0] * len(sys_.sys), pars=list(p), tol=1e-15, t_events=events,
                            compact_mode=False)
    assert ta.is_variational  # the reference is heyoka's variational integrator
    n = be.model.n_states
    k = len(sys_.vargs)
    ta.state[:n] = x0
    ta.state[n:n + n * k].reshape(n, k)[:, :n] = np.eye(n)
    res = ta.propagate_until(t)
    assert res[0] == hy.taylor_outcome.time_limit
    S = ta.state[n:n + n * k].reshape(n, k)
    return ta.state[:n].copy(), S[:, :n].copy(), S[:, n:].copy()


@pytest.mark.parametrize("params, var", [(("eta_in",), ("params", (0,))), (None, "params")])
def test_flow_jacobian_steps_as_heyokas_variational_integrator(params, var):
    from bifurc.backends import heyoka_backend as hb
    model = bifurc.load_model("capsule")
    be = hb.HeyokaBackend(model)
    p = model.param_vector(P)
    x0 = be.flow(np.asarray(model.x0, float), 20.0, p)  # on the swinging orbit's way
    x1, Phi, dp = be.flow_jacobian(x0, T, p, with_params=True, params=params)
    ta = be._plain[(1e-15, var)]
    assert not ta.is_variational  # no var_ode_sys nor Taylor map kept (see _as_plain_system)
    want = _heyokas_own(be, var, x0, p, T)
    for got, ref in zip((x1, Phi, dp), want):
        np.testing.assert_array_equal(got, ref)
    # the integrator as a fresh process gets it from the disk cache
    be._plain[(1e-15, var)] = pickle.loads(pickle.dumps(ta))
    for got, ref in zip(be.flow_jacobian(x0, T, p, with_params=True, params=params), want):
        np.testing.assert_array_equal(got, ref)
    # and Phi against central differences of the flow (O(h^2) ~ 1e-8 with h = 1e-4)
    h = 1e-4
    fd = np.column_stack([(be.flow(x0 + h * e, T, p) - be.flow(x0 - h * e, T, p)) / (2 * h)
                          for e in np.eye(model.n_states)])
    np.testing.assert_allclose(Phi, fd, rtol=0, atol=1e-6 * max(1.0, np.abs(Phi).max()))

