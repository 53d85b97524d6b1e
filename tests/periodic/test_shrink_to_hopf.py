"""Issue 10 item 1: a cycle family continued towards its Hopf point ends there, named.

Truth: the Brusselator x' = A - (B + 1) x + x^2 y, y' = B x - x^2 y has its Hopf point at
B = 1 + A^2, equilibrium (A, B/A), frequency omega = A.
"""
import numpy as np
import pytest

from bifurc import run
from bifurc.results import Status


@pytest.mark.parametrize("A", [1.0, 1.5])
def test_family_shrinking_onto_equilibrium_ends_at_the_hopf_point(A):
    BH = 1.0 + A * A
    res = run.continue_cycles("brusselator", "B", (BH - 1.0, BH + 0.6), params={"A": A, "B": BH + 0.4},
                              start=run.CycleStart(from_integration=300.0))
    br = res.branches[-1]
    ends = {br.status, br.status_backward}
    assert Status.HOPF in ends and Status.BOUNDARY in ends
    assert not [sp for sp in br.special_points if sp.kind == "LPC"]   # no false fold at the Hopf point
    hb, = [sp for sp in br.special_points if sp.kind == "HB"]
    assert abs(hb.lam - BH) < 1e-8
    assert np.allclose(hb.state, [A, BH / A], atol=1e-7)
    assert abs(hb.data["omega"] - A) < 1e-7
    msg = br.message if br.status == Status.HOPF else br.message_backward
    assert f"B = {BH:.6g}" in msg
    assert res.failures() == []
    # no orbit of the branch lies below the Hopf point (the family is not walked a second time)
    assert np.all(br.lam >= BH - 1e-9)


def test_growing_family_from_a_hopf_point_is_not_ended_there():
    """``bifurc continue vesicle --cycle --set eta_in=5.3,gamma=0.85 --vary eta_in --range 4:7 --from-hopf
    --start-from-integration 200`` gave a cycle branch of 2 points ending 'the cycles shrank onto an
    equilibrium at a Hopf point eta_in = 5.429023399' (its own start; l1 = -157): the moving phase section
    took x_0 to another point of the third, larger orbit, where the flow is reversed, and that alone counted
    as a pass through zero amplitude. Through zero amplitude lam turns; here it grew at every step.
    Truth: a long DOP853 integration of the vesicle's equations (scipy, the model's raw field) at an
    eta_in between the Hopf point and the graze settles on a swinging orbit of the same theta range."""
    from scipy.integrate import solve_ivp

    import bifurc
    res = run.continue_cycles("vesicle", "eta_in", (4.0, 7.0), params={"eta_in": 5.3, "gamma": 0.85},
                              start=run.CycleStart(from_hopf=True,
                                                   equilibrium=run.EquilibriumStart(from_integration=200.0)))
    hb, = res.branches[0].points_of("HB")
    br = res.branches[1]
    assert Status.HOPF not in (br.status, br.status_backward), br.message
    assert br.status == Status.GRAZING and len(br) > 20
    assert np.all(br.lam >= hb.lam - 1e-9) and np.all(np.diff(br.lam) > 0)
    # an orbit half-way to the graze, against a simulation
    i = int(np.argmin(np.abs(br.lam - 0.5 * (hb.lam + br.lam[-1]))))
    eta = float(br.lam[i])
    m = bifurc.load_model("vesicle")
    f, pl = m.numeric.raw("f"), m.param_vector({"eta_in": eta, "gamma": 0.85}).tolist()
    sim = solve_ivp(lambda t, x: f(x.tolist(), pl), (0, 3000.0), [float(v) for v in hb.state + 1e-3],
                    method="DOP853", rtol=1e-10, atol=1e-12, t_eval=np.linspace(2000.0, 3000.0, 20001))
    assert sim.success
    theta = br.meta["profile_x"][i, :, 1]
    assert np.ptp(sim.y[1]) == pytest.approx(np.ptp(theta), rel=0.02)
    assert np.ptp(sim.y[1]) < np.pi / 2  # swinging, not tumbling
