"""Poincaré maps: closed forms (Stuart-Landau), finite differences, Floquet multipliers of cycles."""
import math

import numpy as np
import pytest

import bifurc
from bifurc.maps import (PoincareMap, ReturnMapOptions, poincare_fixed_point, return_map,
                         return_map_fixed_points, section_crossings)
from bifurc.maps.poincare import IntegratorOptions, PoincareOptions
from bifurc.periodic import CycleGuess, CycleProblem, solve_cycle

SL = {"mu": 0.5, "omega": 1.0, "c": 0.3}


def sl_period(mu, omega, c):
    return 2 * math.pi / (omega - c * mu)


def test_stuart_landau_fixed_point_and_multiplier_closed_form():
    P = PoincareMap("stuart_landau", "y=0,x>0,up", SL)
    fp = poincare_fixed_point(P, [0.3, 0.05])
    T = sl_period(**SL)
    assert fp.converged and fp.period == 1
    assert fp.x == pytest.approx([math.sqrt(SL["mu"]), 0.0], abs=1e-10)
    assert fp.return_time == pytest.approx(T, rel=1e-11)
    (mult,) = fp.multipliers
    assert mult == pytest.approx(math.exp(-2 * SL["mu"] * T), rel=1e-7)
    assert fp.stable and fp.winding.tolist() == [0, 0]


def test_stuart_landau_return_map_closed_form():
    # c = 0: the angle turns uniformly (T = 2 pi / omega) and r' = mu r - r^3, so
    # r_{n+1}^2 = mu / (1 + (mu / r_n^2 - 1) exp(-2 mu T))
    mu, om = 0.4, 1.3
    T = 2 * math.pi / om
    rm = return_map("stuart_landau", "y=0,x>0,up", "x", [0.05, 0.0], {"mu": mu, "omega": om, "c": 0.0},
                    ReturnMapOptions(n=6))
    assert rm.period is None and rm.pairs.shape == (5, 2)
    r = rm.pairs[:, 0]
    expect = np.sqrt(mu / (1 + (mu / r**2 - 1) * math.exp(-2 * mu * T)))
    assert np.max(np.abs(rm.pairs[:, 1] - expect)) < 1e-11
    assert np.allclose(np.diff(rm.crossings.t), T, atol=1e-11, rtol=0)


def test_jacobian_against_finite_differences_capsule():
    m = bifurc.load_model("capsule")
    P = PoincareMap(m, "phi=0,down", {"k_e": 1, "eta_in": 5, "gamma": 0.1})
    x = np.array([0.31, 0.15, 0.0])
    img = P.evaluate(x, jacobian=True)
    # tangent directions of the section phi = 0: alpha and theta
    for j in (0, 1):
        e = np.zeros(3)
        e[j] = 1e-6
        fd = (P(x + e) - P(x - e)) / 2e-6
        assert np.max(np.abs(fd - img.jacobian[:, j])) < 1e-6 * (1 + np.max(np.abs(fd)))
    # DP maps into the section's tangent space and kills the flow direction
    assert np.max(np.abs(img.jacobian[2])) < 1e-12
    f = m.rhs(x, {"k_e": 1, "eta_in": 5, "gamma": 0.1})
    assert np.max(np.abs(img.jacobian @ f)) < 1e-8


@pytest.fixture(scope="module")
def capsule_cycle():
    """The capsule's 1:2 cycle at k_e = 1, eta_in = 5, gamma = 0.05 (MODEL.md: 1:2 locking)."""
    m = bifurc.load_model("capsule")
    par = {"k_e": 1, "eta_in": 5, "gamma": 0.05}
    rm = return_map(m, "theta=0,down", "phi", [0.3, 0, 0], par, ReturnMapOptions(n=4, transient=1500))
    P = PoincareMap(m, "theta=0,down", par)
    return m, par, rm, P


def test_capsule_cycle_multipliers_equal_floquet(capsule_cycle):
    m, par, rm, P = capsule_cycle
    # the phi return map alternates: a point of period 2 of P
    assert abs(rm.values[-1] - rm.values[-3]) < 1e-6 and abs(rm.values[-1] - rm.values[-2]) > 0.1
    fp = poincare_fixed_point(P, rm.crossings.x[-1] + [1e-3, 0, 1e-2], period=2)
    assert fp.converged, fp.message
    assert fp.winding.tolist() == [0, -1, -2]   # 1:2, both angles decreasing
    # second method: the periodic-orbit solver (shooting + periodic QR) from a rough guess
    prob = CycleProblem(m, par, {"theta": -1, "phi": -2})
    orb = solve_cycle(prob, CycleGuess(fp.x + [2e-3, 0, 2e-2], 1.01 * fp.return_time))
    assert orb.converged, orb.message
    assert orb.period == pytest.approx(fp.return_time, rel=1e-9)
    nontrivial = np.sort(np.abs(orb.multipliers))[::-1]
    assert np.abs(fp.multipliers) == pytest.approx(nontrivial, abs=1e-8)
    assert fp.stable == orb.stable


def test_fixed_points_from_return_map(capsule_cycle):
    m, par, rm, P = capsule_cycle
    assert return_map_fixed_points(rm, P, period=1) == []   # P itself has no fixed point nearby
    fps = return_map_fixed_points(rm, P, period=2, max_candidates=2)
    assert len(fps) == 1 and fps[0].period == 2 and fps[0].stable
    fp = fps[0]
    # on the section theta = 0 (mod pi), and a point of the 1:2 orbit: after its return time the
    # hand-written equations (scipy) bring it back with theta - pi, phi - 2 pi
    from scipy.integrate import solve_ivp

    from model.test_capsule_equations import capsule_by_hand
    assert abs(fp.x[1] - math.pi * round(fp.x[1] / math.pi)) < 1e-10
    sol = solve_ivp(lambda t, y: capsule_by_hand(y, **par), (0, fp.return_time), fp.x, method="DOP853",
                    rtol=1e-12, atol=1e-12)
    assert sol.y[:, -1] - fp.x == pytest.approx([0.0, -math.pi, -2 * math.pi], abs=1e-8)
    # second method: the periodic-orbit solver's period and nontrivial Floquet multipliers
    orb = solve_cycle(CycleProblem(m, par, {"theta": -1, "phi": -2}),
                      CycleGuess(fp.x + [2e-3, 0, 2e-2], 1.01 * fp.return_time))
    assert orb.converged, orb.message
    assert orb.period == pytest.approx(fp.return_time, rel=1e-9)
    assert np.abs(fp.multipliers) == pytest.approx(np.sort(np.abs(orb.multipliers))[::-1], abs=1e-8)


def test_failures_are_statuses_and_keep_what_was_found():
    opts = ReturnMapOptions(n=1000, max_time=20.0)
    cr = section_crossings("stuart_landau", "y=0,x>0,up", [1.0, 0.0], {"mu": 1.0, "omega": 1.0},
                           opts)
    assert cr.status == "max_time" and len(cr.t) == 3   # 2 pi, 4 pi, 6 pi before t = 20
    cr = section_crossings("stuart_landau", "x=10", [1.0, 0.0], {"mu": 1.0}, ReturnMapOptions(n=2, max_gap=30.0))
    assert cr.status == "no_crossing" and len(cr.t) == 0
    P = PoincareMap("stuart_landau", "x=10", {"mu": 1.0}, PoincareOptions(max_return_time=20.0))
    fp = poincare_fixed_point(P, [10.0, 0.0])
    assert not fp.converged and "does not return" in fp.message and np.all(np.isnan(fp.multipliers))


def test_integration_error_keeps_crossings_before_it(tmp_path):
    # a clock x' = 1 (angle of period 1) while y' = -1 runs out of the domain y > 0 at t = 4.5
    f = tmp_path / "runout.toml"
    f.write_text('name = "runout"\n[states]\nx = 0.25\ny = 4.5\n[parameters]\n[angles]\nx = 1.0\n'
                 '[equations]\nx = "1"\ny = "-1"\n[domain]\n"y > 0" = "y > 0"\n')
    cr = section_crossings(str(f), "x=0", None, None, ReturnMapOptions(n=100))
    assert cr.status == "integration_error" and "domain" in cr.message
    assert np.allclose(cr.t, [0.75, 1.75, 2.75, 3.75], atol=1e-12, rtol=0)
    assert 0 < cr.x_end[1] < 1e-6   # the last valid state, just before the boundary
    with pytest.raises(ValueError, match="shape"):
        section_crossings("capsule", "theta=0", [0.3, 0.0], None, ReturnMapOptions(n=2))


def test_options_validation():
    with pytest.raises(ValueError, match="n = 0"):
        ReturnMapOptions(n=0)
    with pytest.raises(ValueError, match="transient"):
        ReturnMapOptions(transient=-1.0)
    with pytest.raises(ValueError, match="rk4"):
        IntegratorOptions(method="rk4")
    with pytest.raises(ValueError, match="max_return_time"):
        PoincareOptions(min_return_time=1.0, max_return_time=0.5)


@pytest.mark.parametrize("integ", [IntegratorOptions(), IntegratorOptions(method="dop853", rtol=1e-12, atol=1e-14)])
def test_ensemble_crossings_closed_form(integ):
    # c = 0, on the cycle |z| = sqrt(mu): the angle turns at omega; trajectory j starts spread*j later
    mu, om, spread = 1.0, 2.0, 0.3
    T = 2 * math.pi / om
    opts = ReturnMapOptions(n=8, trajectories=4, spread=spread, integrator=integ)
    cr = section_crossings("stuart_landau", "y=0,x>0,up", [1.0, 0.0], {"mu": mu, "omega": om, "c": 0.0}, opts)
    assert cr.ok and np.bincount(cr.trajectory).tolist() == [2, 2, 2, 2]
    for j in range(4):
        t = cr.t[cr.trajectory == j]
        first = T - (spread * j) % T if j else T
        assert np.allclose(t, first + T * np.arange(2), atol=1e-10, rtol=0)
    rm = return_map("stuart_landau", "y=0,x>0,up", "x", [1.0, 0.0], {"mu": mu, "omega": om, "c": 0.0}, opts)
    assert rm.pairs.shape == (4, 2) and np.allclose(rm.pairs, 1.0, atol=1e-9)


def test_ensemble_failure_keeps_crossings(tmp_path):
    # (taylor only: scipy's event search sees sign changes at step ends, and DOP853 steps over
    # several zeros at once on this linear clock)
    method = "taylor"
    f = tmp_path / "runout2.toml"
    f.write_text('name = "runout2"\n[states]\nx = 0.25\ny = 4.5\n[parameters]\n[angles]\nx = 1.0\n'
                 '[equations]\nx = "1"\ny = "-1"\n[domain]\n"y > 0" = "y > 0"\n')
    # chunk = 2: trajectory 1 fails in the second call; trajectory 0 must go on after it
    opts = ReturnMapOptions(n=100, trajectories=2, spread=1.0, chunk=2.0, integrator=IntegratorOptions(method=method))
    cr = section_crossings(str(f), "x=0", None, None, opts)
    assert cr.status == "integration_error" and "domain" in cr.message
    assert cr.t_ends == pytest.approx([4.5, 3.5], abs=1e-9)
    # trajectory 0 from (0.25, 4.5) fails at t = 4.5, trajectory 1 from (1.25, 3.5) at t = 3.5
    assert np.allclose(cr.t[cr.trajectory == 0], [0.75, 1.75, 2.75, 3.75], atol=1e-9, rtol=0)
    assert np.allclose(cr.t[cr.trajectory == 1], [0.75, 1.75, 2.75], atol=1e-9, rtol=0)


def test_unstable_cycle_found_by_newton(tmp_path):
    # Stuart-Landau with time reversed: the cycle |z| = sqrt(mu) repels, multiplier exp(+2 mu T),
    # T = 2 pi / omega (c = 0); the angle turns clockwise, so y = 0 is crossed downward at x > 0
    f = tmp_path / "sl_reversed.toml"
    f.write_text('name = "sl_reversed"\n[states]\nx = 1.0\ny = 0.0\n[parameters]\nmu = 0.1\nomega = 1.0\n'
                 '[equations]\nx = "-(mu*x - omega*y - (x**2 + y**2)*x)"\n'
                 'y = "-(omega*x + mu*y - (x**2 + y**2)*y)"\n')
    mu, om = 0.1, 1.0
    T = 2 * math.pi / om
    P = PoincareMap(str(f), "y=0,x>0,down", {"mu": mu, "omega": om})
    fp = poincare_fixed_point(P, [0.33, 0.0])
    assert fp.converged and not fp.stable
    assert fp.x[0] == pytest.approx(math.sqrt(mu), abs=1e-10)
    assert fp.multipliers[0] == pytest.approx(math.exp(2 * mu * T), rel=1e-7)


def test_ensemble_over_two_processes_matches_closed_form():
    mu, om, spread = 1.0, 2.0, 0.3
    T = 2 * math.pi / om
    opts = ReturnMapOptions(n=8, trajectories=4, spread=spread, workers=2)
    cr = section_crossings("stuart_landau", "y=0,x>0,up", [1.0, 0.0], {"mu": mu, "omega": om, "c": 0.0}, opts)
    assert cr.ok and np.bincount(cr.trajectory).tolist() == [2, 2, 2, 2]
    for j in range(4):
        first = T - (spread * j) % T if j else T
        assert np.allclose(cr.t[cr.trajectory == j], first + T * np.arange(2), atol=1e-10, rtol=0)
    assert cr.t_ends.shape == (4,) and np.all(np.isfinite(cr.x_ends))
    with pytest.raises(ValueError, match="workers"):
        ReturnMapOptions(trajectories=2, workers=3)


def test_tilted_section_and_expression_coordinates():
    # a section not along a coordinate axis: y = 0.3 x at x > 0; the cycle's point there and its
    # multiplier exp(-2 mu T) do not depend on the section
    mu, om = 0.5, 1.0
    T = 2 * math.pi / om
    par = {"mu": mu, "omega": om, "c": 0.0}
    P = PoincareMap("stuart_landau", "y - 0.3*x = 0, x > 0, up", par)
    fp = poincare_fixed_point(P, [0.5, 0.2])
    assert fp.converged
    assert fp.x == pytest.approx(math.sqrt(mu) * np.array([1, 0.3]) / math.hypot(1, 0.3), abs=1e-10)
    assert fp.multipliers[0] == pytest.approx(math.exp(-2 * mu * T), rel=1e-7)
    # coordinates may be outputs or expressions; r^2 obeys the closed-form radial map
    rm = return_map("stuart_landau", "y=0,x>0,up", "x**2 + y**2", [0.2, 0.0], par, ReturnMapOptions(n=4))
    r2 = rm.pairs[:, 0]
    assert np.allclose(rm.pairs[:, 1], mu / (1 + (mu / r2 - 1) * math.exp(-2 * mu * T)), atol=1e-11)
    rm = return_map("stuart_landau", "y=0,x>0,up", "radius", [0.2, 0.0], par, ReturnMapOptions(n=3))
    assert rm.period is None and np.allclose(rm.values, rm.crossings.x[:, 0], atol=1e-12)  # y = 0, x > 0
    cap = bifurc.load_model("capsule")
    rm = return_map(cap, "theta=0,alpha>0.2", "psi", [0.3, 0, 0], {"k_e": 1, "eta_in": 5, "gamma": 0.1},
                    ReturnMapOptions(n=3, transient=100))
    psi = rm.crossings.x[:, 1] + rm.crossings.x[:, 2]
    assert rm.period == pytest.approx(math.pi)
    assert np.allclose(rm.values, (psi + math.pi / 2) % math.pi - math.pi / 2, atol=1e-12)
    assert np.all((-math.pi / 2 <= rm.values) & (rm.values < math.pi / 2))


def test_batch_trajectory_matches_scalar_capsule():
    # trajectory 0 of an ensemble starts where the single trajectory starts: same crossings
    m = bifurc.load_model("capsule")
    par = {"k_e": 1, "eta_in": 6, "gamma": 0.95}
    one = section_crossings(m, "theta=0,alpha>0.2", [0.3, 0, 0], par, ReturnMapOptions(n=20, transient=100))
    two = section_crossings(m, "theta=0,alpha>0.2", [0.3, 0, 0], par,
                            ReturnMapOptions(n=40, transient=100, trajectories=2))
    first = two.trajectory == 0
    assert first.sum() == 20
    assert np.max(np.abs(two.t[first] - one.t)) < 1e-10
    assert np.max(np.abs(two.x[first] - one.x)) < 1e-10
    assert np.all(two.x[:, 0] > 0.2)   # the guard


@pytest.mark.parametrize("lo", [float("nan"), float("inf"), "x"])
def test_non_finite_lo_is_refused_before_any_work(lo):
    from bifurc.maps import map_return_map, return_map
    with pytest.raises(ValueError, match=r"lo = .*expected a finite number"):
        return_map("adler", "psi=1", "psi", [0.3], {"nu": 1.5, "K": 1.0}, lo=lo)
    with pytest.raises(ValueError, match=r"lo = .*expected a finite number"):
        map_return_map("circle_map", "x", [0.1], 5, None, lo=lo)


def test_chunk_policy_bounds_every_window():
    from bifurc.backends.search import ChunkPolicy
    pol = ChunkPolicy(None, max_chunk=5.0, max_gap=50.0)
    assert pol.first() == 5.0
    # no crossing yet: the window doubles, but never beyond max_chunk
    assert pol.next(4.0, 0, 10, 4.0, 0.0) == 5.0
    # 1 crossing per time unit, 1000 wanted: the rate asks for ~1100, max_chunk gives 5
    assert pol.next(5.0, 10, 1000, 10.0, 0.0) == 5.0
    assert ChunkPolicy(2.0, max_chunk=5.0).next(2.0, 3, 10, 4.0, 0.0) == 2.0  # a fixed chunk stays fixed


@pytest.mark.skipif(not bifurc.backends.HAVE_HEYOKA, reason="the SIMD batch path needs heyoka")
def test_batch_path_honours_max_chunk():
    # c = 0 on the cycle: one crossing per T = pi; 40 crossings of 2 trajectories take ~20 pi = 63 time units
    opts = ReturnMapOptions(n=40, trajectories=2, spread=0.3, max_chunk=4.0)
    cr = section_crossings("stuart_landau", "y=0,x>0,up", [1.0, 0.0], {"mu": 1.0, "omega": 2.0, "c": 0.0}, opts)
    assert cr.ok and len(cr.t) == 40
    elapsed = float(np.max(cr.t_ends))
    # every window is at most 4 time units long, so at least elapsed / 4 batch calls (+1 for the spread)
    assert cr.n_calls >= math.ceil(elapsed / 4.0)
    assert cr.work["steps"] > 0
