"""AUTO-07p's demo ``tor`` (models/tor.toml) through bifurc, against independent truth.

- the origin's Hopf point (where the cycles end) against Routh-Hurwitz on the linear part;
- the located PD, NS and LPC points of the asymmetric cycles by scipy's DOP853: the return
  ``|phi_T(x0) - x0|`` and the monodromy from the variational equations with the Jacobian by
  central differences of the right-hand side, which must show
  the multiplier -1, a pair with ``mu_1 mu_2 = 1`` on the unit circle, a second multiplier 1;
- the PD and LPC curves in ``(rn, be)`` end at the bounds of the ranges (the LPC curve one way; the
  other at the origin's Bautin point) within a point budget, their end rows PD / LPC points by the
  same scipy check; the NS curve ends at the origin's zero-Hopf point (closed form).
"""
import numpy as np
import pytest

import bifurc
from bifurc import run
from bifurc.periodic.cycle_curves import continue_cycle_curve

from analyses.bench.auto_demos import hopf_routh_hurwitz, multiplier_error, scipy_monodromy


def test_tor_cubic_starts_at_zero():
    """heyoka's pow(b, 3.0) was NaN where b = 0 exactly: (y - x)**3 at x = y (the demo's start)."""
    m = bifurc.load_model("tor")
    from scipy.integrate import solve_ivp
    p = {"rn": -0.6}
    tr = bifurc.integrate(m, [0.1, 0.1, 0.1], 50.0, p)
    ref = solve_ivp(lambda t, y: m.rhs(y, p), (0, 50), [0.1, 0.1, 0.1], method="DOP853", rtol=1e-13, atol=1e-14)
    assert np.max(np.abs(tr.x[-1] - ref.y[:, -1])) < 1e-8
    assert np.all(bifurc.integrate(m, [0.0, 0.0, 0.0], 10.0, p).x[-1] == 0.0)  # the origin stays


def test_tor_branch_points(tor):
    m, prob, branch = tor
    kinds = [s.kind for s in branch.special_points]
    for k in ("PD", "NS", "LPC"):
        assert k in kinds
    assert branch.status.name == "HOPF"  # the cycles shrink onto the origin's Hopf point
    hb = branch.points_of("HB")[0]
    assert abs(hb.lam - hopf_routh_hurwitz(m.param_dict(hb.params))) < 1e-7
    for k, tol in (("PD", 1e-6), ("NS", 1e-6), ("LPC", 1e-3)):  # LPC: a double multiplier 1
        sp = branch.points_of(k)[0]
        ret, mu = scipy_monodromy(m, sp.u[:3], sp.u[3], sp.params)
        assert ret < 1e-9
        assert multiplier_error(k, mu) < tol, (k, mu)
    ns = branch.points_of("NS")[0]
    _, mu = scipy_monodromy(m, ns.u[:3], ns.u[3], ns.params)
    pair = mu[np.argsort(np.abs(mu - 1.0))[1:]]
    assert np.all(np.abs(pair.imag) > 0.1) and np.allclose(np.abs(pair), 1.0, atol=1e-6)  # a torus pair


@pytest.mark.parametrize("kind, budget, ends", [("PD", 400, ("bound be =", "bound rn =")),
                                                ("LPC", 80, ("bound be =", "GH point"))])
def test_tor_curves_reach_their_ends(tor, kind, budget, ends):
    """The LPC curve ends at the origin's Bautin point (tests/periodic/test_collapse.py: there its
    cycles shrink onto the origin; before, it walked back over itself to be = 0 in 131 points)."""
    m, prob, branch = tor
    sp = branch.points_of(kind)[0]
    cb = continue_cycle_curve(prob, sp, "be", first_range=(-0.9, -0.4), second_range=(0.0, 2.0))
    assert len(cb) <= budget
    msgs = (cb.message_backward, cb.message)
    for what, msg in zip(ends, msgs):
        assert what in msg, msgs
    for i, st in ((0, cb.status_backward), (-1, cb.status)):
        if st.name != "BOUNDARY":
            continue
        ret, mu = scipy_monodromy(m, cb.u[i, :3], cb.u[i, 3], cb.params[i])
        assert ret < 1e-8
        assert multiplier_error(kind, mu) < (1e-6 if kind == "PD" else 1e-3), (kind, i, mu)


def test_curve_from_a_finer_mesh_uses_the_segments_its_point_needs(tor):
    """A PD point handed over on 4 shooting segments (as an adaptive branch does) is followed on the
    segments its orbit needs (fewer), to the same end as from single shooting."""
    from bifurc.periodic.segments import _problem_with
    m, prob, branch = tor
    sp = branch.points_of("PD")[0]
    fine = _problem_with(prob, sp.u, sp.lam, 4, None)
    sp4 = type(sp)(sp.kind, np.asarray(fine.u0, float), sp.lam, np.asarray(fine.u0[:3], float), sp.params, 0, {})
    one = continue_cycle_curve(prob, sp, "be", first_range=(-0.9, -0.4), second_range=(0.0, 2.0), direction=-1)
    four = continue_cycle_curve(fine, sp4, "be", first_range=(-0.9, -0.4), second_range=(0.0, 2.0), direction=-1)
    assert four.u.shape[1] < 4 * 3 + 2  # (x_0 .. x_{k-1}, T, rn) with k < 4 (the policy's count: 2)
    assert one.status.name == four.status.name == "BOUNDARY"
    assert abs(one.u[-1, -1] - four.u[-1, -1]) < 1e-8 and abs(one.lam[-1] - four.lam[-1]) < 1e-8


def test_tor_ns_curve_ends_and_work(tor, monkeypatch):
    """The torus curve reaches rn = -0.9 one way, past its R1 point (where the pair turns real, checked
    by scipy: both nontrivial multipliers near 1), and ends the other way where its cycles shrink onto
    the origin at its zero-Hopf point, within 60 points and 12 Jacobians a point (it turned there at an
    amplitude of 4e-3 and walked 31 points back to rn = -0.9 over itself).

    Truth: at the origin J = [[-(be + rn)/r, be/r, 0], [be, -(be + ga), -1], [0, 1, 0]], whose
    determinant is -(be + rn)/r and, where it is 0, whose other two eigenvalues solve
    l^2 + (be + ga) l + 1 - be^2/r = 0: the zero-Hopf point is be = -ga = 0.6, rn = -0.6, with
    omega = sqrt(1 - 0.36/0.6) = sqrt(0.4)."""
    from bifurc.periodic.cycle_curves import CycleCurveProblem
    m, prob, branch = tor
    calls = [0]
    orig = CycleCurveProblem._residual_jacobian

    def counted(self, u, lam):
        calls[0] += 1
        return orig(self, u, lam)
    monkeypatch.setattr(CycleCurveProblem, "_residual_jacobian", counted)
    cb = continue_cycle_curve(prob, branch.points_of("NS")[0], "be", first_range=(-0.9, -0.4), second_range=(0.0, 2.0))
    assert len(cb) <= 60 and calls[0] <= 12 * len(cb)
    assert {cb.status.name, cb.status_backward.name} == {"HOPF", "BOUNDARY"}
    bound = cb.message if cb.status.name == "BOUNDARY" else cb.message_backward
    assert "bound rn = -0.9" in bound
    zh, = [s for s in cb.special_points if s.kind == "ZH"]
    assert abs(zh.lam - 0.6) < 1e-8 and abs(zh.u[-1] + 0.6) < 1e-8 and zh.data["located"]
    assert np.max(np.abs(zh.state)) < 1e-8
    assert abs(zh.data["omega"] - np.sqrt(0.4)) < 1e-8
    r1 = [s for s in cb.special_points if s.kind == "R1"]
    assert len(r1) == 1  # the 'second R1' at the curve's turn was its collapse onto the origin
    for s in r1:
        _, mu = scipy_monodromy(m, s.u[:3], s.u[3], s.params)
        rest = np.delete(mu, np.argmin(np.abs(mu - 1.0)))
        assert np.all(np.abs(rest - 1.0) < 2e-2), mu


def test_plp_lpc_curve_from_the_run_layer():
    """AUTO's demo plp the way the CLI runs it: the cycles from the first Hopf point, their first fold
    (scipy: a second multiplier 1), its curve in (rho, s0) reaching s0 = 100 one way and, the other,
    the Bautin point at rho ~ 5.679 where its cycles shrink onto the equilibrium (at first it stalled
    there to the 2000-point limit; then it turned there and walked back over itself to s0 = 100;
    the Bautin point against an independent computation: tests/periodic/test_collapse.py)."""
    r = run.continue_cycles("plp", "rho", (0.5, 6.0), params={"rho": 2.021628},
                            start=run.CycleStart(from_hopf=True, equilibrium=run.EquilibriumStart([45.55974, 177.7987])),
                            second=run.SecondParameter("s0", (100.0, 120.0), "LPC"))
    m = bifurc.load_model("plp")
    lpc = r.branches[1].points_of("LPC")[0]
    ret, mu = scipy_monodromy(m, lpc.u[:2], lpc.u[2], lpc.params)
    assert ret < 1e-8 and multiplier_error("LPC", mu) < 1e-3
    cb = r.branches[-1]
    assert len(cb) <= 200
    msgs = sorted((cb.message, cb.message_backward))
    assert "bound s0 = 100" in msgs[0] and "GH point (rho, s0) = (5.679" in msgs[1], msgs
    assert cb.u[:, -1].max() > 5.6  # the curve's side towards the Bautin point


def test_tor_pd_curve_from_the_run_layer_within_a_point_budget():
    """The tor demo's PD curve the way the CLI runs it (run.continue_cycles with a second parameter,
    rn in [-0.7, -0.4], be in [0, 2]): it leaves the range through rn = -0.7 both ways within 60
    points (the run layer's old default ds_max, a 25th of the be range, took 100 to the same ends).
    Its end rows are flips by scipy's DOP853 monodromy (a multiplier -1)."""
    r = run.continue_cycles("tor", "rn", (-0.7, -0.4), params={"rn": -0.6},
                            start=run.CycleStart(from_integration=1000, x0=[0.1, 0.1, 0.1]),
                            second=run.SecondParameter("be", (0.0, 2.0), "PD"))
    m = bifurc.load_model("tor")
    cb = r.branches[-1]
    assert len(cb) <= 60
    for msg in (cb.message, cb.message_backward):
        assert "bound rn = -0.7" in msg
    for k in (0, -1):
        _, mu = scipy_monodromy(m, cb.u[k, :3], cb.u[k, 3], dict(zip(m.param_names, cb.params[k])))
        assert multiplier_error("PD", mu) < 1e-6
