"""heyoka's full (non-compact) mode for small variational systems: the capsule's flow Jacobian
against the same system compiled in compact mode, and against central differences of the flow."""
import numpy as np
import pytest

import bifurc
from bifurc.backends import HAVE_HEYOKA

pytestmark = pytest.mark.skipif(not HAVE_HEYOKA, reason="heyoka not installed")


def test_small_variational_system_is_full_mode_and_agrees_with_compact():
    from bifurc.backends import heyoka_backend as hb
    model = bifurc.load_model("capsule")
    be = hb.HeyokaBackend(model)
    assert not hb._compact(model, "params")  # 3 * (1 + 3 + 6) = 30 equations
    assert hb._compact(model, ("order2", (0,)))
    p = model.param_vector({"eta_in": 5.5, "gamma": 1.2, "k_e": 1.0})
    x0 = np.asarray(model.x0, float)
    x1, Phi, dp = be.flow_jacobian(x0, 2.5, p, with_params=True)
    # the same variational system compiled independently in compact mode
    sys_, _ = be._system("params")
    ta = hb.hy.taylor_adaptive(sys_, [0.0] * len(sys_.sys), pars=[0.0] * model.n_params, tol=1e-15,
                               compact_mode=True)
    n, k = model.n_states, model.n_states + model.n_params
    ta.state[:n] = x0
    ta.state[n:n + n * k].reshape(n, k)[:, :n] = np.eye(n)
    ta.pars[:] = p
    ta.propagate_until(2.5)
    S = ta.state[n:n + n * k].reshape(n, k)
    np.testing.assert_allclose(x1, ta.state[:n], rtol=0, atol=1e-12)
    np.testing.assert_allclose(Phi, S[:, :n], rtol=0, atol=1e-10)
    np.testing.assert_allclose(dp, S[:, n:], rtol=0, atol=1e-10)
    # and central differences of the plain flow (O(h^2) = 1e-8 with h = 1e-4)
    h = 1e-4
    fd = np.column_stack([(be.flow(x0 + h * e, 2.5, p) - be.flow(x0 - h * e, 2.5, p)) / (2 * h)
                          for e in np.eye(n)])
    np.testing.assert_allclose(Phi, fd, rtol=0, atol=1e-6 * max(1.0, np.max(np.abs(Phi))))
