"""Starting guesses: return detection on integrations, Hopf data against closed forms."""
import numpy as np
import pytest

from bifurc import load_model
from bifurc.periodic import (CycleProblem, guess_from_hopf, guess_from_integration, hopf_data, solve_cycle,
                             solve_from_hopf)


def test_return_detection_van_der_pol():
    m = load_model("vanderpol")
    g = guess_from_integration(CycleProblem(m, {"mu": 1.0}), transient=60)
    assert g.period == pytest.approx(6.663286859323130, abs=5e-3)  # sampled + interpolated, before Newton
    assert g.winding == {} and g.source == "integration"


def test_winding_of_coupled_phases():
    # th1' = omega1 + K sin(th2 - th1) ...: locked 1:1 with both angles turning once per period
    m = load_model("coupled_phases")
    pr = CycleProblem(m, {"omega1": 1.0, "omega2": 1.2, "K": 0.5})
    g = guess_from_integration(pr, transient=100)
    assert set(g.winding.values()) == {1}
    o = solve_cycle(CycleProblem(m, pr.p, g.winding), g)
    assert o.converged
    # Locked state: both phases advance at the common frequency (omega1 + omega2)/2 (closed form).
    assert o.period == pytest.approx(m.angles["th1"] / 1.1, rel=1e-12)


def test_no_return_is_an_error_with_the_closest_return():
    m = load_model("brusselator")
    with pytest.raises(ValueError, match="does not move|no return"):
        guess_from_integration(CycleProblem(m, {"A": 1.0, "B": 1.5}), transient=200)


@pytest.mark.parametrize("A", [1.0, 2.0])
def test_hopf_data_brusselator(A):
    m = load_model("brusselator")
    B = 1 + A * A  # Hopf point, frequency A (models/brusselator.toml)
    omega, q, lam = hopf_data(m, [A, B / A], {"A": A, "B": B})
    assert omega == pytest.approx(A, rel=1e-12)
    assert abs(lam.real) < 1e-12
    J = m.jacobian(np.array([A, B / A]), {"A": A, "B": B})
    assert np.allclose(J @ q, lam * q, atol=1e-12)


def test_brusselator_cycle_born_at_hopf():
    """Near a supercritical Hopf the cycle has period ~2 pi/omega, radius ~ sqrt(delta), multiplier
    ~exp(-2 Re(lambda) T) with Re(lambda) = delta/2 (trace of the Jacobian = B - 1 - A^2)."""
    m = load_model("brusselator")
    radii = []
    for d in (0.005, 0.02):
        B = 2.0 + d
        o = solve_from_hopf(CycleProblem(m, {"A": 1.0, "B": B}), [1.0, B])
        assert o.converged, o.message
        assert o.period == pytest.approx(2 * np.pi, rel=2e-3)
        assert o.multipliers[0].real == pytest.approx(np.exp(-d * o.period), abs=2e-3)
        be = CycleProblem(m, {"A": 1.0, "B": B}).get_backend()
        xs = be.trajectory(o.x0, o.period, o.p, t_eval=np.linspace(0, o.period, 200)).x
        radii.append(np.max(np.linalg.norm(xs - [1.0, B], axis=1)))
    assert radii[1] / radii[0] == pytest.approx(2.0, rel=0.1)


def test_hopf_guess_shape_and_errors():
    m = load_model("brusselator")
    g = guess_from_hopf(m, [1.0, 2.0], {"A": 1.0, "B": 2.0}, amplitude=0.1, samples=8)
    assert g.mesh.shape == (8, 2) and g.period == pytest.approx(2 * np.pi)
    # J = [[1, 1], [-2, -1]] at the Hopf point, eigenvector (1, -1 + i) for +i: the linear orbit
    # Re(v e^{it}) / |v| has |.|^2 = (3 + sqrt5 cos(2t + c)) / 6, so with the mesh starting on a
    # semi-axis (Re q . Im q = 0) and 8 samples per turn, the largest and smallest distances to the
    # equilibrium are the semi-axes 0.1 sqrt((3 +- sqrt5) / 6)
    r = np.linalg.norm(g.mesh - [1.0, 2.0], axis=1)
    assert r.max() == pytest.approx(0.1 * np.sqrt((3 + np.sqrt(5)) / 6), rel=1e-12)
    assert r.min() == pytest.approx(0.1 * np.sqrt((3 - np.sqrt(5)) / 6), rel=1e-12)
    # the mesh is sampled along the linear flow: mesh_k - x_eq = expm(J t_k) (mesh_0 - x_eq)
    from scipy.linalg import expm
    J = np.array([[1.0, 1.0], [-2.0, -1.0]])
    for k in range(8):
        d = expm(J * 2 * np.pi * k / 8) @ (g.mesh[0] - [1.0, 2.0])
        assert np.abs(g.mesh[k] - [1.0, 2.0] - d).max() < 1e-12
    with pytest.raises(ValueError, match="amplitude"):
        guess_from_hopf(m, [1.0, 2.0], {"A": 1.0, "B": 2.0}, amplitude=0.0)
    with pytest.raises(ValueError, match="no complex eigenvalue"):
        hopf_data(load_model("lorenz"), [0.0, 0.0, 0.0], {"rho": 0.5})


def test_cycle_from_integration_near_the_torus_bifurcation():
    """At eta = 5.745 the 0:1 orbit attracts slowly (|mu| ~ 0.99): the first close return is loose,
    and trying returns in order still gives the one-turn orbit (period ~11.2, not a double turn)."""
    from bifurc.periodic import cycle_from_integration
    m = load_model("capsule")
    pr = CycleProblem(m, {"eta_in": 5.745, "gamma": 1.2, "k_e": 1.0})
    orbit, g = cycle_from_integration(pr, transient=300)
    assert orbit.converged and orbit.winding == {"theta": 0, "phi": -1}
    assert 0.98 < np.max(np.abs(orbit.multipliers)) < 1
    with pytest.raises(ValueError, match="no close return with winding"):
        cycle_from_integration(pr, transient=300, winding={"theta": 1, "phi": 0})


@pytest.mark.parametrize("transient, window, limit", [(60.0, 2000.0, 3), (60.0, 2000.0, 400), (5.0, None, 2)])
def test_first_returns_from_a_leading_part_of_the_window_are_those_of_the_whole(transient, window, limit):
    # The first `limit` returns are looked for on a leading part of the sample grid first; they
    # must be exactly the first `limit` returns of the whole window (the search without a limit),
    # also where the leading part holds too few (limit 400: the whole window is searched again).
    from bifurc.periodic.start import _returns
    m = load_model("vanderpol")
    pr = CycleProblem(m, {"mu": 1.0})
    first = {}
    some, _ = _returns(pr, None, transient, window, 20.0, 0.1, None, {}, limit=limit, first=first)
    every, _ = _returns(pr, None, transient, window, 20.0, 0.1, None, {})
    assert len(every) > 3 and len(some) == min(limit, len(every))
    for a, b in zip(some, every):
        assert a.period == b.period and a.winding == b.winding
        np.testing.assert_array_equal(a.mesh, b.mesh)
        np.testing.assert_array_equal(a.times, b.times)
    assert first == every[0].winding


def test_return_time_on_the_section_through_the_start(circle):
    """On the drifting circle (period 2 pi, closed form) the return time of an integration that has
    settled on the cycle is the section crossing, to O(dt^4): within 5e-8 of 2 pi at 20 samples a
    unit (the polyline's closest point, O(dt^2), was 7.6e-7 off), from any phase."""
    pr = CycleProblem(circle, {"a": 0.0})
    for x0 in ([1.0, 0.0], [0.3, 0.2], [2.0, -1.0]):
        g = guess_from_integration(pr, np.array(x0), transient=20.0)
        assert abs(g.period - 2 * np.pi) < 5e-8


def test_capsule_start_converges_in_one_newton_iteration():
    """T2's start (issue 14): the orbit the integration settled on, from its section return, in one
    Newton iteration (two variational flows; the polyline's return needed two iterations)."""
    from bifurc.run.cycles import find_cycle
    from bifurc.run.options import CycleStart
    m = load_model("capsule")
    run = find_cycle(m, {"eta_in": 5.5, "gamma": 1.2, "k_e": 1.0}, CycleStart(from_integration=500),
                     floquet_segments=1)
    assert run.orbit.converged and run.orbit.iterations == 1
    assert run.orbit.residual < 1e-12


def test_an_integration_at_a_period_doubling_converges_onto_the_orbit_itself():
    """Rossler at its period doubling (c = 2.832445028, located from c = 2.5 below): the attractor's
    close returns come at twice the orbit's period, where the orbit traversed twice has its multiplier
    -1 squared (a second 1) and shooting stalls (30 iterations, residual 1.9e-12 above the 1e-12 asked),
    so every return failed and the start was called aperiodic. Each failed return is now tried at half
    its period: the orbit once round, with the multiplier -1 (to 1e-6) and the period half the return's.
    Truth: the PD point of a branch started away from it, at c = 2.5."""
    from bifurc import run
    away = run.continue_cycles("rossler", "c", (2.5, 3.0), params={"c": 2.5}, orbit_profiles=False,
                               start=run.CycleStart(from_integration=300)).branches[-1]
    pd, = away.points_of("PD")
    at = run.find_cycle("rossler", {"c": pd.lam}, run.CycleStart(from_integration=300))
    assert at.orbit.converged, at.orbit.message
    assert abs(at.orbit.period - pd.data["period"]) < 1e-6
    assert np.min(np.abs(np.asarray(at.orbit.multipliers) + 1.0)) < 1e-6
    res = run.continue_cycles("rossler", "c", (2.5, 3.0), params={"c": pd.lam}, orbit_profiles=False,
                              start=run.CycleStart(from_integration=300))
    pd2, = res.branches[-1].points_of("PD")
    assert abs(pd2.lam - pd.lam) < 1e-9
