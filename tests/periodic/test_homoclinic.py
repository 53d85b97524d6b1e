"""Cycle families that end on a homoclinic loop (issue 11, item 3).

Truth: for the Bogdanov-Takens normal form, the loop's parameter from an independent scipy
computation (the saddle's unstable and stable manifolds meet: bisection on their miss
distance) and the saddle's eigenvalues in closed form; for the Adler equation, the exact
period 2 pi / sqrt(nu^2 - K^2) (a saddle-node on the circle at nu = K).
"""
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from bifurc import load_model
from bifurc.continuation import BranchStatus
from bifurc.periodic import CycleGuess, CycleProblem, solve_cycle
from bifurc.periodic.continuation import continue_cycle, start_at_hopf
from bifurc.periodic.homoclinic import HomoclinicOptions, fit_period_law


def _saddle(b1, b2):
    """The saddle of the BT normal form and its eigenvalues (closed form)."""
    xs = (-b2 + np.sqrt(b2 * b2 - 4 * b1)) / 2
    tr, det = -xs, -(b2 + 2 * xs)  # Jacobian [[0, 1], [b2 + 2 x, -x]]
    d = np.sqrt(tr * tr - 4 * det)
    return xs, (tr + d) / 2, (tr - d) / 2


def _manifold_miss(b1, b2):
    """y where W^u (left branch) minus y where W^s meets the line through the focus, upper side."""
    f = lambda t, z: [z[1], b1 + b2 * z[0] + z[0] ** 2 - z[0] * z[1]]
    xs, lu, ls = _saddle(b1, b2)
    xf = (-b2 - np.sqrt(b2 * b2 - 4 * b1)) / 2

    def upper_crossing(v, sign):
        line = lambda t, z: z[0] - xf
        far = lambda t, z: abs(z[0]) + abs(z[1]) - 5.0
        far.terminal = True
        s = solve_ivp(lambda t, z: np.multiply(sign, f(t, z)), (0, 60), np.array([xs, 0.0]) - 1e-7 * v,
                      events=(line, far), rtol=1e-11, atol=1e-13, method="DOP853")
        return next(ye[1] for ye in s.y_events[0] if ye[1] > 0)
    return upper_crossing(np.array([1.0, lu]), 1) - upper_crossing(np.array([1.0, ls]), -1)


def test_bogdanov_takens_family_ends_on_the_saddle_loop(bt):
    b2 = -0.5
    pr, orb, ph, d = start_at_hopf(bt, {"b1": 0.0, "b2": b2}, "b1", np.zeros(2))
    br = continue_cycle(pr, orb, "b1", phase=ph, direction=d, max_points=150, ds_max=0.5)
    assert br.status is BranchStatus.HOMOCLINIC, br.message
    hom = br.special_points[-1]
    assert hom.kind == "HOM" and hom.data["kind"] == "saddle" and hom.data["law"] == "log"
    truth = brentq(_manifold_miss, -0.0566, -0.0565, args=(b2,), xtol=1e-12)
    assert abs(hom.data["lam_star"] - truth) < 1e-9
    assert abs(truth + 6 / 25 * b2 ** 2) < 0.1 * 6 / 25 * b2 ** 2  # the asymptote, roughly, at b2 = -0.5
    xs, lu, ls = _saddle(truth, b2)
    np.testing.assert_allclose(hom.data["equilibrium"], [xs, 0.0], atol=1e-6)
    np.testing.assert_allclose(np.sort(hom.data["eigenvalues"].real), [ls, lu], rtol=1e-5)
    assert hom.data["coefficient"] == pytest.approx(1 / lu, rel=1e-5)  # dissipative saddle: 1/lambda_u
    assert hom.data["coefficient_fitted"] == pytest.approx(1 / lu, rel=5e-3)  # the law, fitted freely
    assert "saddle" in br.message and "b1*" in br.message


def test_adler_winding_orbits_end_on_a_saddle_node():
    K = 1.0
    m = load_model("adler")
    pr = CycleProblem(m, {"nu": 1.5, "K": K}, {"psi": 1})
    o = solve_cycle(pr, CycleGuess(np.array([0.0]), 5.6))
    br = continue_cycle(pr, o, "nu", direction=-1, max_points=120, ds_max=0.5, lam_range=(0.5, 2.0))
    assert br.status is BranchStatus.HOMOCLINIC, br.message
    # the computed periods follow the closed form on the way
    np.testing.assert_allclose(br.u[:, -1], 2 * np.pi / np.sqrt(br.lam ** 2 - K ** 2), rtol=1e-9)
    hom = br.special_points[-1]
    assert hom.data["kind"] == "saddle-node" and hom.data["law"] == "inverse square root"
    assert hom.data["lam_star"] == pytest.approx(K, abs=1e-9)
    np.testing.assert_allclose(np.mod(hom.data["equilibrium"], 2 * np.pi), [np.pi / 2], atol=1e-6)
    # T = 2 pi / sqrt((nu - K)(nu + K)) ~ pi sqrt(2 / K) (nu - K)^(-1/2)
    assert hom.data["coefficient"] == pytest.approx(np.pi * np.sqrt(2 / K), rel=1e-6)
    assert hom.data["coefficient_fitted"] == pytest.approx(np.pi * np.sqrt(2 / K), rel=0.05)


def _pendulum_loop(tau, g=0.5):
    """Where the saddle's unstable manifold (upper branch) meets th = th_s + 2 pi: v there (> 0: it
    passes over the next saddle), or minus the angle it falls short by."""
    ths = np.pi - np.arcsin(tau)
    lu = (-g + np.sqrt(g * g - 4 * np.cos(ths))) / 2
    v = np.array([1.0, lu]) / np.hypot(1.0, lu)
    turn = lambda t, z: z[1]
    turn.terminal, turn.direction = True, -1
    over = lambda t, z: z[0] - ths - 2 * np.pi
    over.terminal = True
    s = solve_ivp(lambda t, z: [z[1], tau - np.sin(z[0]) - g * z[1]], (0, 200), np.array([ths, 0.0]) + 1e-9 * v,
                  events=(turn, over), rtol=1e-13, atol=1e-14, method="DOP853")
    return s.y_events[1][0][1] if s.t_events[1].size else s.y[0, -1] - ths - 2 * np.pi


def test_rotating_orbits_end_where_the_parameter_stops_resolving(pendulum):
    # Near a saddle loop tau - tau* ~ exp(-lambda_u T): past T ~ 50 no double tells the orbits' tau
    # apart. The walk went on there until its point budget (599 points, 507 of them at tau* to 1e-12,
    # the period up to 163, 97 PD points from the multipliers of orbits that pass the saddle within
    # exp(-lambda T): the nontrivial multiplier is exp(-g T) > 0, no PD is possible), 40 s; it ends
    # once the parameter has stopped changing while the period grew by 40 %, then HOMOCLINIC.
    pr = CycleProblem(pendulum, {"tau": 2.0, "g": 0.5}, {"th": 1})
    o = solve_cycle(pr, CycleGuess(np.array([0.0, 4.0]), 1.57))
    br = continue_cycle(pr, o, "tau", direction=-1, max_points=600, ds_max=0.5, lam_range=(0.5, 3.0))
    assert br.status is BranchStatus.HOMOCLINIC, br.message
    truth = brentq(_pendulum_loop, 0.59, 0.6, xtol=1e-14)
    hom = br.special_points[-1]
    assert hom.kind == "HOM" and hom.data["kind"] == "saddle"
    assert abs(hom.data["lam_star"] - truth) < 1e-10
    assert np.sum(np.abs(br.lam - truth) < 1e-12) <= 60
    assert len(br) < 150 and not [s for s in br.special_points if s.kind == "PD"]


def test_bounded_period_is_not_homoclinic():
    m = load_model("vanderpol")
    pr = CycleProblem(m, {"mu": 1.0})
    o = solve_cycle(pr, CycleGuess(np.array([2.0, 0.0]), 6.66))
    br = continue_cycle(pr, o, "mu", direction=1, max_points=20, ds_max=0.2)
    assert br.status is BranchStatus.MAX_POINTS


def test_period_law_fits_recover_closed_forms_and_options_validate():
    lam = -1e-3 * np.exp(-np.linspace(0, 6, 12)) + 0.25  # approaches 0.25 from below
    T = -2.0 * np.log(0.25 - lam) + 3.0
    ls, A, c, res = fit_period_law(lam, T, "log", coefficient=2.0)
    assert ls == pytest.approx(0.25, abs=1e-14) and c == pytest.approx(3.0) and res < 1e-9
    ls, A, c, res = fit_period_law(lam, T, "log")
    assert ls == pytest.approx(0.25, abs=1e-9) and A == pytest.approx(2.0, rel=1e-5)
    T2 = 5.0 / np.sqrt(0.25 - lam) + 1.0
    ls, A, c, res = fit_period_law(lam, T2, "inverse square root")
    assert ls == pytest.approx(0.25, abs=1e-9) and A == pytest.approx(5.0, rel=1e-5)
    with pytest.raises(ValueError, match="law"):
        fit_period_law(lam, T, "cubic")
    with pytest.raises(ValueError, match="tail"):
        HomoclinicOptions(tail=2)
    with pytest.raises(ValueError, match="growth"):
        HomoclinicOptions(growth=1.0)


def test_homoclinic_curve_of_the_bogdanov_takens_normal_form(bt):
    """The fixed-period curve from the HOM end follows the loop to the BT point: b1 ~ -(6/25) b2^2."""
    from bifurc.continuation import ContinuationOptions
    from bifurc.periodic.continuation import CycleContinuationProblem
    from bifurc.periodic.homoclinic_curve import continue_homoclinic_curve
    from bifurc.periodic.segments import continue_cycle_adaptive
    pr, orb, ph, d = start_at_hopf(bt, {"b1": 0.0, "b2": -0.5}, "b1", np.zeros(2))
    prob = CycleContinuationProblem(pr, "b1", orb, ph)
    br, final = continue_cycle_adaptive(prob, options=ContinuationOptions(direction=d, max_points=150, ds_max=0.5))
    hom = br.special_points[-1]
    assert hom.kind == "HOM"
    cur = continue_homoclinic_curve(final, hom, "b2", second_range=(-0.6, -0.05), direction=1, max_points=60,
                                    ds_max=0.1)
    assert cur.status is BranchStatus.BOUNDARY and cur.kind == "homoclinic curve"
    b1, b2 = cur.param("b1"), cur.lam
    for target, rel in ((-0.3, 1e-9), (-0.1, 1e-5)):  # exp(-lambda T) grows as the saddle slows down
        j = int(np.argmin(np.abs(b2 - target)))
        truth = brentq(_manifold_miss, 1.02 * b1[j], 0.98 * b1[j], args=(b2[j],), xtol=1e-15)
        assert abs(b1[j] - truth) <= rel * abs(truth)
    ratio = b1 / b2 ** 2
    assert np.all(np.diff(ratio[b2 < -0.1]) < 0)  # tends to -6/25 as b2 -> 0 (o(b2^2) correction)
    j = int(np.argmin(np.abs(b2 + 0.1)))
    assert abs(ratio[j] + 6 / 25) < 0.005
    assert abs(ratio[0] + 6 / 25) > 0.01  # far from the BT point the correction is visible


# -- the homoclinic curve from a BT point found on a fold curve: continue --from DIR --label N --curve HOM


def _run(argv, capsys):
    import json

    from bifurc.cli.main import main
    assert main(argv + ["--no-progress", "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_homoclinic_curve_from_the_bt_point_of_a_fold_curve(tmp_path, capsys, bt_toml):
    model = bt_toml
    out = tmp_path / "run"
    d = _run(["continue", str(model), "--set", "b1=-0.3,b2=-0.5", "--start=-1.2,0", "--vary", "b1", "--range=-1:1",
              "--second", "b2", "--range=-1:0.5", "--curve", "LP", "--out", str(out)], capsys)
    bt = next(s for s in d["special_points"] if s["type"] == "BT")
    assert abs(bt["params"]["b1"]) < 1e-9 and abs(bt["params"]["b2"]) < 1e-9  # the BT point is (0, 0)
    d = _run(["continue", str(model), "--from", str(out), "--label", str(bt["label"]), "--vary", "b1",
              "--range=-1:1", "--second", "b2", "--range=-0.6:0.2", "--curve", "HOM", "--out", str(out)], capsys)
    kinds = [b["kind"] for b in d["branches"]]
    assert kinds[-3:] == ["Hopf curve", "periodic orbit", "homoclinic curve"]
    assert d["branches"][-2]["status"] == "HOMOCLINIC"
    pts = d["branches"][-1]["points"]
    b1 = np.array([p["params"]["b1"] for p in pts])
    b2 = np.array([p["params"]["b2"] for p in pts])
    assert b2.min() <= -0.6 + 1e-9 and np.all(b2 < 0)  # the homoclinic side: b2 < 0
    ratio = b1 / b2 ** 2
    sel = b2 < -0.1
    o = np.argsort(b2[sel])
    # the curve reaches its bound b2 = -0.6 from both sides: that point twice (the same b1, b2 to 1e-15), whose
    # order is rounding's; b1 / b2^2 falls towards -6/25 as b2 -> 0 over distinct values of b2
    distinct = np.diff(b2[sel][o]) > 1e-12
    assert np.all(np.diff(ratio[sel][o])[distinct] < 0) and np.count_nonzero(~distinct) <= 1
    j = int(np.argmin(np.abs(b2 + 0.12)))
    assert abs(ratio[j] + 6 / 25) < 0.006
    j = int(np.argmin(np.abs(b2 + 0.4)))
    truth = brentq(_manifold_miss, 1.02 * b1[j], 0.98 * b1[j], args=(b2[j],), xtol=1e-15)
    assert abs(b1[j] - truth) <= 1e-7 * abs(truth)  # exp(-lambda T) at the held period (measured 1.0e-8)


def test_restart_from_a_hopf_label_ends_on_the_loop(tmp_path, capsys, bt_toml):
    """``--from DIR --label N`` from an HB point continued the cycles on one shooting segment and left its
    ends unread: at b2 = -1 the family stopped with 'corrector failed at the minimum step' at
    b1 = -0.2136020749 (464 points, exit 1), 1.2e-7 short of the loop, where ``--cycle --from-hopf``
    ends HOMOCLINIC at b1* = -0.2136021984. The restart continues the cycles as --from-hopf does."""
    out = tmp_path / "eq"
    d = _run(["continue", str(bt_toml), "--set", "b1=-0.2,b2=-1", "--start=-0.183772234,0", "--vary", "b1",
              "--range=-0.5:0.5", "--out", str(out)], capsys)
    hb, = [s for s in d["special_points"] if s["type"] == "HB"]
    d = _run(["continue", str(bt_toml), "--from", str(out), "--label", str(hb["label"]), "--vary", "b1",
              "--range=-0.5:0.5"], capsys)
    assert d["branches"][-1]["status"] == "HOMOCLINIC", d["failures"]
    hom, = [s for s in d["special_points"] if s["type"] == "HOM"]
    truth = brentq(_manifold_miss, -0.22, -0.21, args=(-1.0,), xtol=1e-14)
    assert abs(hom["data"]["lam_star"] - truth) < 1e-9


def test_restart_from_a_hopf_label_in_a_parameter_it_does_not_cross_is_a_failed_start(tmp_path, capsys, bt_toml):
    """At b1 = 0 the BT normal form's trace -x vanishes at x = 0 for every b2: varying b2 does not cross the
    Hopf point and no cycle starts there. '--vary b2' from its HB label answered 'no cycle near the Hopf
    point' as bad input (exit 2); it is a failed start (exit 1), as the README's exit statuses say."""
    from bifurc.cli.main import main
    out = tmp_path / "eq"
    d = _run(["continue", str(bt_toml), "--set", "b1=-0.2,b2=-1", "--start=-0.183772234,0", "--vary", "b1",
              "--range=-0.5:0.5", "--out", str(out)], capsys)
    hb, = [s for s in d["special_points"] if s["type"] == "HB"]
    assert main(["continue", str(bt_toml), "--from", str(out), "--label", str(hb["label"]), "--vary", "b2",
                 "--range=-2:0", "--no-progress"]) == 1
    assert "no cycle near the Hopf point" in capsys.readouterr().err


def test_a_circle_of_equilibria_is_no_saddle_node_on_the_cycle():
    """Stuart-Landau with c = 0.5: the cycles r = sqrt(mu) turn at 1 - c mu, so T = 2 pi / (1 - mu / 2)
    diverges like |mu - 2|^(-1) where the whole circle r = sqrt(2) turns into equilibria (eigenvalues 0
    and -4 at each: a degenerate fold, kappa = 0). The end was reported as a saddle-node loop with
    'T ~ 3.0183e+07 |mu - mu*|^(-1/2)' (1.2e8 at the last orbit, whose period is 408): the law's
    coefficient from the normal form and the one fitted on the tail (143) disagreed. No HOM point's law
    contradicts the closed form now."""
    from bifurc import run
    res = run.continue_cycles("stuart_landau", "mu", (0.1, 2.5), params={"mu": 0.5, "c": 0.5}, orbit_profiles=False,
                              start=run.CycleStart(guess=[np.sqrt(0.5), 0.0, 2 * np.pi / 0.75]),
                              steps=run.Steps(max_points=1000))
    br = res.branches[-1]
    np.testing.assert_allclose(br.u[:, -1], 2 * np.pi / (1 - br.lam / 2), rtol=1e-8)
    assert br.u[:, -1].max() > 400
    for hom in br.points_of("HOM"):
        law = hom.data["coefficient"] * abs(hom.lam - hom.data["lam_star"]) ** -0.5
        assert 0.5 < law / hom.data["period"] < 2, (law, hom.data["period"])
