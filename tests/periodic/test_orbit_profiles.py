"""The orbit profiles of a cycle branch (``run.add_orbit_profiles``), which branch.png draws as max and min.

Truth: the torqued pendulum's rotations wind once in th per period, so each orbit spans exactly one
turn of th (its profile from th_0 to th_0 + 2 pi) and the branch's orbits change continuously in tau.
"""
import numpy as np

from bifurc import run


def test_rotating_orbits_profiles_start_reduced_and_do_not_jump(pendulum):
    # The profiles were the lifts as the continuation carried them: th ~ 390-402 (the integration's
    # turns), with jumps of a whole turn in the plotted max and min where the mesh's lift moved
    # (tau ~ 1.03); the first orbit now starts reduced into [-pi, pi), as the printed state and
    # cycle.npz, and each next one within half a turn of the one before.
    r = run.continue_cycles(pendulum, "tau", (1.0, 3.0), params={"tau": 2.0, "g": 0.5},
                            start=run.CycleStart(from_integration=100.0))
    b = r.branches[0]
    th = np.asarray(b.meta["profile_x"], float)[:, :, 0]
    assert -np.pi <= th[0, 0] < np.pi and np.max(np.abs(np.diff(th[:, 0]))) < 1.0, th[:, 0]
    np.testing.assert_allclose(th[:, -1] - th[:, 0], 2 * np.pi, atol=1e-8)  # one turn per period
    hi = th.max(axis=1)
    assert np.max(np.abs(np.diff(hi))) < 1.0, np.diff(hi)
