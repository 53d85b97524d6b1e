"""Trajectories against closed forms, for every method; event times; variational equations
against finite differences; failures that must raise instead of returning numbers."""
import math

import numpy as np
import pytest
import sympy as sp

import bifurc
from bifurc.backends import HAVE_HEYOKA, get_backend
from bifurc.errors import IntegrationError

BACKENDS = ["heyoka", "scipy"] if HAVE_HEYOKA else ["scipy"]
MU, OMEGA, C = 0.5, 1.3, 0.4
R0 = 0.3


def sl_exact(t, r0=R0, th0=0.0, mu=MU, omega=OMEGA, c=C):
    """Stuart-Landau in closed form: r^2 = mu r0^2 e^{2 mu t}/(mu + r0^2 (e^{2 mu t} - 1)),
    theta = th0 + omega t - (c/2) log(1 + r0^2 (e^{2 mu t} - 1)/mu)."""
    E = np.exp(2 * mu * t)
    r = np.sqrt(mu * r0**2 * E / (mu + r0**2 * (E - 1)))
    th = th0 + omega * t - c / 2 * np.log1p(r0**2 * (E - 1) / mu)
    return np.stack([r * np.cos(th), r * np.sin(th)], axis=-1)


@pytest.fixture(scope="module")
def sl():
    return bifurc.load_model("stuart_landau")


P_SL = {"mu": MU, "omega": OMEGA, "c": C}


@pytest.mark.parametrize("method,kw,bound", [
    ("taylor", {"tol": 1e-15}, 1e-12),
    ("taylor", {"tol": 1e-9}, 1e-7),
    ("dop853", {"rtol": 1e-10, "atol": 1e-12}, 1e-8),
    ("dop853", {"rtol": 1e-6, "atol": 1e-8}, 1e-4),
    ("rk45", {"rtol": 1e-8, "atol": 1e-10}, 1e-6),
    ("radau", {"rtol": 1e-8, "atol": 1e-10}, 1e-6),
])
def test_error_against_closed_form_within_tolerance(sl, method, kw, bound):
    """Global error over 20 time units, in units of the requested tolerance (bound = 100 tol)."""
    tg = np.linspace(0, 20, 41)
    tr = bifurc.integrate(sl, sl_exact(0.0), (0, 20), P_SL, method=method, t_eval=tg, **kw)
    err = np.max(np.abs(tr.x - sl_exact(tg)))
    assert tr.t.shape == (41,) and tr.x.shape == (41, 2)
    assert err < bound, f"{method} {kw}: error {err:.2e} exceeds {bound:.0e}"
    np.testing.assert_allclose(tr.x[-1], sl_exact(20.0), atol=bound)


def test_rk4_convergence_order(sl):
    """Fitted order of the fixed-step RK4 error on the closed form: 4."""
    hs = np.array([0.2, 0.1, 0.05, 0.025])
    errs = [np.max(np.abs(bifurc.integrate(sl, sl_exact(0.0), 10.0, P_SL, method="rk4", h=h).x[-1]
                          - sl_exact(10.0))) for h in hs]
    order = np.polyfit(np.log(hs), np.log(errs), 1)[0]
    assert 3.8 < order < 4.2, (order, errs)


def test_rk4_output_grid_and_last_row(sl):
    tr = bifurc.integrate(sl, sl_exact(0.0), 2.0, P_SL, method="rk4", h=0.01, t_eval=[0.0, 0.505, 1.0, 2.0])
    np.testing.assert_allclose(tr.x, sl_exact(np.array([0, 0.505, 1.0, 2.0])), atol=1e-8)


@pytest.mark.parametrize("backend", BACKENDS)
def test_backward_integration(sl, backend):
    x1 = sl_exact(3.0)
    tr = bifurc.integrate(sl, x1, (3.0, 0.0), P_SL, method="taylor" if backend == "heyoka" else "dop853",
                          rtol=1e-11, atol=1e-13)
    np.testing.assert_allclose(tr.x[-1], sl_exact(0.0), atol=1e-9)
    assert tr.t[-1] == 3.0 - 3.0


@pytest.mark.parametrize("method", ["taylor", "dop853"])
def test_event_times_closed_form(method):
    """Adler psi' = nu - K sin psi with nu > K: psi passes 2 pi k at times k*T0 + t*, where
    the passage time is T0 = 2 pi / sqrt(nu^2 - K^2)."""
    m = bifurc.load_model("adler")
    nu, K = 1.5, 1.0
    psi = m.state_symbols[0]
    ev = bifurc.Event(sp.sin(psi / 2), direction=0)  # zeros at psi = 2 pi k
    tr = bifurc.integrate(m, [0.0], 40.0, {"nu": nu, "K": K}, method=method, events=[ev],
                          rtol=1e-12, atol=1e-14)
    T0 = 2 * math.pi / math.sqrt(nu**2 - K**2)
    te = tr.events[0].t
    k = np.arange(1, len(te) + 1)
    assert len(te) == int(40 // T0)
    tol = 1e-12 if method == "taylor" else 1e-9
    np.testing.assert_allclose(te, k * T0, atol=tol * 40)
    np.testing.assert_allclose(tr.events[0].x[:, 0], 2 * math.pi * k, atol=1e-8)


@pytest.mark.parametrize("method", ["taylor", "dop853"])
def test_event_direction_and_terminal(sl, method):
    x, y = sl.state_symbols
    # On the cycle (r = sqrt(mu)) the angle advances at omega - c mu: y = 0 upward at theta = 2 pi k
    x0 = [math.sqrt(MU), 0.0]
    Om = OMEGA - C * MU
    up = bifurc.Event(y, direction=1)
    down = bifurc.Event(y, direction=-1)
    tr = bifurc.integrate(sl, x0, 30.0, P_SL, method=method, events=[up, down], rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(tr.events[0].t, 2 * math.pi * np.arange(1, len(tr.events[0].t) + 1) / Om, atol=1e-8)
    np.testing.assert_allclose(tr.events[1].t, (2 * np.arange(len(tr.events[1].t)) + 1) * math.pi / Om, atol=1e-8)
    stop = bifurc.Event(y, direction=-1, terminal=True)
    tr = bifurc.integrate(sl, x0, 30.0, P_SL, method=method, events=[stop], rtol=1e-12, atol=1e-14)
    assert tr.status == "terminated"
    assert tr.t[-1] == pytest.approx(math.pi / Om, abs=1e-8)
    assert tr.x[-1][1] == pytest.approx(0.0, abs=1e-8)


@pytest.mark.parametrize("backend", BACKENDS)
def test_flow_jacobian_against_finite_differences(backend):
    m = bifurc.load_model("capsule")
    p = m.param_vector({"eta_in": 6.0, "gamma": 1.2, "k_e": 1.0})
    be = get_backend(m, backend)
    kw = {"tol": 1e-15} if backend == "heyoka" else {"rtol": 1e-12, "atol": 1e-14}
    x0 = np.array([0.3, 0.2, 0.1])
    xT, Phi, S = be.flow_jacobian(x0, 5.0, p, with_params=True, **kw)
    np.testing.assert_allclose(xT, be.flow(x0, 5.0, p, **kw), atol=1e-11)
    h = 1e-6
    for j in range(3):
        e = np.zeros(3)
        e[j] = h
        col = (be.flow(x0 + e, 5.0, p, **kw) - be.flow(x0 - e, 5.0, p, **kw)) / (2 * h)
        np.testing.assert_allclose(Phi[:, j], col, rtol=1e-5, atol=1e-7)
    for k in (0, 1):
        dp = np.zeros_like(p)
        dp[k] = h
        col = (be.flow(x0, 5.0, p + dp, **kw) - be.flow(x0, 5.0, p - dp, **kw)) / (2 * h)
        np.testing.assert_allclose(S[:, k], col, rtol=1e-5, atol=1e-7)


def test_backends_agree_on_the_capsule():
    m = bifurc.load_model("capsule")
    P = {"eta_in": 5.0, "gamma": 0.05, "k_e": 1.0}
    a = bifurc.integrate(m, [0.3, 0, 0], 200.0, P, method="dop853", rtol=1e-12, atol=1e-14)
    # a second, independent method: Taylor (heyoka) when available, else scipy's implicit Radau
    if HAVE_HEYOKA:
        b = bifurc.integrate(m, [0.3, 0, 0], 200.0, P, method="taylor")
    else:
        b = bifurc.integrate(m, [0.3, 0, 0], 200.0, P, method="radau", rtol=1e-12, atol=1e-14)
    assert b.method != a.method
    np.testing.assert_allclose(a.x[-1], b.x[-1], atol=1e-8)
    assert a.x.shape[1] == 3 and a.t[0] == 0 and a.t[-1] == 200.0


def test_symmetry_of_trajectories():
    """(alpha, theta, phi) -> (-alpha, theta + pi/2, phi + pi/2) maps trajectories to trajectories."""
    m = bifurc.load_model("capsule")
    P = {"eta_in": 6.0, "gamma": 0.95, "k_e": 1.0}
    x0 = np.array([0.3, 0.1, 0.2])
    a = bifurc.integrate(m, x0, 50.0, P, t_eval=np.linspace(0, 50, 11))
    b = bifurc.integrate(m, [-x0[0], x0[1] + math.pi / 2, x0[2] + math.pi / 2], 50.0, P,
                         t_eval=np.linspace(0, 50, 11))
    np.testing.assert_allclose(b.x, a.x * [-1, 1, 1] + [0, math.pi / 2, math.pi / 2], atol=1e-9)


def test_angles_are_lifts():
    m = bifurc.load_model("capsule")
    tr = bifurc.integrate(m, [0.3, 0, 0], 400.0, {"eta_in": 5.0, "gamma": 0.05, "k_e": 1.0})
    assert tr["phi"][-1] < -10 * math.pi  # many half-turns, never wrapped
    assert np.max(np.abs(np.diff(tr["phi"]))) < 1.0


# ---------------------------------------------------------------- failures that must raise
@pytest.mark.parametrize("method", ["taylor", "dop853", "lsoda"])
def test_blow_up_raises(tmp_path, method):
    p = tmp_path / "blow.toml"
    p.write_text('[states]\nx = 1.0\n[equations]\nx = "x**2"\n')
    m = bifurc.load_model(p)
    with pytest.raises(IntegrationError, match=r"model 'blow'.*t = ") as ei:
        bifurc.integrate(m, [1.0], 2.0, method=method)
    # x(t) = 1/(1 - t) blows up at t = 1: the failure is reported there, not earlier, not later (the
    # 1e-9 allows the last step's rounding: dop853 stops at t = 1 + 8e-12)
    assert 0.9 <= ei.value.t <= 1.0 + 1e-9


@pytest.mark.parametrize("method", ["taylor", "dop853", "rk4"])
def test_leaving_domain_raises(tmp_path, method):
    p = tmp_path / "dom.toml"
    p.write_text('[states]\nx = 0.0\n[equations]\nx = "1"\n[domain]\n"x < 1" = "1 - x > 0"\n')
    m = bifurc.load_model(p)
    with pytest.raises(IntegrationError, match="left the domain x < 1") as ei:
        bifurc.integrate(m, [0.0], 2.0, method=method, h=0.1)
    # x(t) = t leaves x < 1 at t = 1: reported within one step h = 0.1 after it, never before
    assert 1.0 - 1e-9 <= ei.value.t <= 1.0 + 0.1 + 1e-9
    assert bifurc.integrate(m, [0.0], 0.9, method=method, h=0.1).x[-1][0] == pytest.approx(0.9)


def test_capsule_lsoda_coarse_never_returns_nan():
    """scipy's own LSODA at rtol 1e-3 returns a NaN state with success on the capsule; ours must
    either return a finite, in-domain trajectory or raise."""
    m = bifurc.load_model("capsule")
    P = {"eta_in": 5.0, "gamma": 0.05, "k_e": 1.0}
    try:
        tr = bifurc.integrate(m, [0.3, 0, 0], 4000.0, P, method="lsoda", rtol=1e-3, atol=1e-6)
    except IntegrationError as exc:
        assert "t = " in str(exc) and "params" in str(exc)
    else:
        assert np.all(np.isfinite(tr.x)) and np.all(np.abs(tr.x[:, 0]) < 0.356)


def test_bad_inputs():
    m = bifurc.load_model("capsule")
    with pytest.raises(IntegrationError, match="alpha_max"):
        bifurc.integrate(m, [0.4, 0, 0], 1.0)
    with pytest.raises(IntegrationError, match="not finite"):
        bifurc.integrate(m, [float("nan"), 0, 0], 1.0)
    with pytest.raises(bifurc.ModelError, match=r"shape \(2,\); expected \(3,\)"):
        bifurc.integrate(m, [0.3, 0], 1.0)
    with pytest.raises(bifurc.ParameterError, match="gamma"):
        bifurc.integrate(m, [0.3, 0, 0], 1.0, {"gamma": 0.0})
    with pytest.raises(ValueError, match="method = 'euler'"):
        bifurc.integrate(m, [0.3, 0, 0], 1.0, method="euler")
    with pytest.raises(ValueError, match="needs a step"):
        bifurc.integrate(m, [0.3, 0, 0], 1.0, method="rk4")
    with pytest.raises(ValueError, match="t_eval"):
        bifurc.integrate(m, [0.3, 0, 0], 1.0, t_eval=[0.0, 2.0])
    with pytest.raises(ValueError, match="t_eval"):
        bifurc.integrate(m, [0.3, 0, 0], 1.0, t_eval=[0.0, float("nan")])
    for kw, name in [({"method": "dop853", "rtol": float("nan")}, "rtol"), ({"method": "dop853", "rtol": -1}, "rtol"),
                     ({"method": "dop853", "atol": 0.0}, "atol"), ({"tol": -1e-9}, "tol"),
                     ({"method": "rk4", "h": float("inf")}, "h")]:
        with pytest.raises(ValueError, match=f"{name} = .*expected a positive finite number"):
            bifurc.integrate(m, [0.3, 0, 0], 1.0, **kw)
    with pytest.raises(ValueError, match="method = None"):
        bifurc.integrate(m, [0.3, 0, 0], 1.0, method=None)
    with pytest.raises(ValueError, match="backend = 'cuda'"):
        bifurc.integrate(m, [0.3, 0, 0], 1.0, backend="cuda")
    for span in [(0, 1, 2), "10", (0, float("nan"))]:
        with pytest.raises(ValueError, match="t_span"):
            bifurc.integrate(m, [0.3, 0, 0], span)
    be = get_backend(m)
    with pytest.raises(ValueError, match="t_span"):
        be.flow_jacobian([0.3, 0, 0], float("nan"), m.param_vector())
    with pytest.raises(bifurc.ParameterError, match=r"shape \(3,\); expected \(6,\)"):
        be.flow([0.3, 0, 0], 1.0, np.array([5.0, 1.0, 1.0]))


@pytest.mark.parametrize("backend", BACKENDS)
def test_flow_many_matches_single_runs_and_reports_failures(backend):
    m = bifurc.load_model("capsule")
    be = get_backend(m, backend)
    kw = {"tol": 1e-15} if backend == "heyoka" else {"rtol": 1e-12, "atol": 1e-14}
    gammas = [0.05, 0.3, 0.9, 1.2, 2.0, 0.5]
    P = np.array([m.param_vector({"eta_in": 5.0, "gamma": g, "k_e": 1.0}) for g in gammas])
    X0 = np.tile([0.3, 0.1, 0.0], (len(gammas), 1))
    X0[4, 0] = 0.4  # outside |alpha| < alpha_max: must fail, not return numbers
    X1, failures = be.flow_many(X0, 20.0, P, **kw)
    assert set(failures) == {4} and "alpha_max" in failures[4]
    assert np.all(np.isnan(X1[4]))
    for i in (0, 1, 2, 3, 5):
        np.testing.assert_allclose(X1[i], be.flow(X0[i], 20.0, P[i], **kw), atol=1e-10)


def test_taylor_falls_back_to_scipy_without_heyoka(sl, monkeypatch):
    """Where heyoka is missing, method='taylor' runs DOP853 (with a warning) and stays accurate."""
    import sys
    integ = sys.modules["bifurc.backends.options"]  # where the method is resolved
    monkeypatch.setattr(integ, "HAVE_HEYOKA", False)
    monkeypatch.setattr(integ, "_warned", [])
    with pytest.warns(RuntimeWarning, match="falls back to scipy DOP853"):
        tr = bifurc.integrate(sl, sl_exact(0.0), 10.0, P_SL)
    assert tr.method == "dop853"
    np.testing.assert_allclose(tr.x[-1], sl_exact(10.0), atol=1e-10)
    with pytest.raises(ImportError, match="heyoka is not installed"):
        bifurc.integrate(sl, sl_exact(0.0), 10.0, P_SL, backend="heyoka")


def test_two_zeros_in_one_step_are_both_found(tmp_path):
    """x' = 1 is integrated exactly in one long DOP853 step; sin(4 x) has several zeros in it."""
    p = tmp_path / "clock.toml"
    p.write_text('[states]\nx = 0.1\n[equations]\nx = "1"\n')
    m = bifurc.load_model(p)
    ev = bifurc.Event(sp.sin(4 * m.state_symbols[0]))
    for method in (["taylor"] if HAVE_HEYOKA else []) + ["dop853"]:
        tr = bifurc.integrate(m, [0.1], 3.0, method=method, events=[ev], rtol=1e-10, atol=1e-12)
        want = np.arange(1, 4) * math.pi / 4 - 0.1  # zeros at x = k pi/4 inside (0.1, 3.1)
        np.testing.assert_allclose(tr.events[0].t, want, atol=1e-9)


def test_taylor_steps_recorded_by_callback_equal_the_continuous_output():
    """Short runs record their steps with a step callback, long runs with heyoka's continuous
    output (cheaper per step): both give the same times and states (and the first call of an
    integrator, with no step rate known yet, takes the continuous output)."""
    import numpy as np
    import bifurc
    from bifurc.backends import get_backend
    m = bifurc.load_model("stuart_landau")
    get_backend(m, "heyoka")._step_rate.clear()
    first = bifurc.integrate(m, [0.5, 0.1], 30.0)      # no rate yet: continuous output
    second = bifurc.integrate(m, [0.5, 0.1], 30.0)     # a few hundred steps: the callback
    assert len(first.t) == len(second.t) > 10
    assert np.array_equal(first.t, second.t)
    # the continuous output evaluated at a step time rounds differently from the step state: ulps
    assert np.max(np.abs(first.x - second.x)) <= 1e-14 * np.max(np.abs(first.x))
