"""A vertical family of cycles ends ``VERTICAL``, without folds, where the parameter stops moving.

Truth: van der Pol's x'' - mu (1 - x^2) x' + x = 0 is linear at mu = 0, a centre: every orbit of
x'' + x = 0 is a circle of period 2 pi, so the family born at its Hopf point mu = 0 is vertical
(mu = 0 for every amplitude). Before, the walk went on along it to its 2000-point budget with ~1300
LPC points at mu ~ 1e-17 (the LPC test is the tangent's mu component, rounding noise about 0).
"""
import subprocess
import sys

import numpy as np
import pytest

from bifurc import run
from bifurc.continuation import Branch, SpecialPoint
from bifurc.periodic.continuation import CycleContinuationProblem, _drop_vertical_folds
from bifurc.results import Status


def _check_vertical(br):
    assert not [sp for sp in br.special_points if sp.kind == "LPC"]
    assert np.all(np.abs(br.lam) <= 1e-10)                    # mu = 0 all along
    assert np.allclose(br.u[:, -1], 2 * np.pi, rtol=1e-9)     # the centre's period
    radius = np.hypot(br.state[:, 0], br.state[:, 1])
    assert np.ptp(radius) > 0.01                              # the orbits did move


def test_family_from_a_centre_ends_vertical_without_folds():
    res = run.continue_cycles("vanderpol", "mu", (-1.0, 3.0), params={"mu": -1.0},
                              start=run.CycleStart(from_hopf=True), orbit_profiles=False)
    br = res.branches[-1]
    assert br.status == Status.VERTICAL and br.status.ok
    assert "mu = " in br.message and "6.283185307" in br.message
    # it ends after VERTICAL_STEPS steps, not at the point budget
    assert len(br) <= CycleContinuationProblem.VERTICAL_STEPS + 2
    _check_vertical(br)


def test_both_ends_of_a_vertical_family_started_on_it():
    # the circle of radius 1 at mu = 0, continued both ways: the family is vertical on either side
    res = run.continue_cycles("vanderpol", "mu", (-1.0, 3.0), params={"mu": 0.0},
                              start=run.CycleStart(guess=[1.0, 0.0, 2 * np.pi]), orbit_profiles=False)
    br = res.branches[-1]
    assert br.status == Status.VERTICAL and br.status_backward == Status.VERTICAL
    _check_vertical(br)


def _branch(lam, status, status_backward, lpc_at):
    k = len(lam)
    u = np.column_stack([np.arange(k, dtype=float), np.full(k, 2 * np.pi)])
    sps = [SpecialPoint("LPC", u[i], float(lam[i]), u[i, :1], np.array([lam[i]]), i) for i in lpc_at]
    sps.append(SpecialPoint("PD", u[1], float(lam[1]), u[1, :1], np.array([lam[1]]), 1))
    return Branch(u, np.asarray(lam, float), np.arange(k, dtype=float), u[:, :1], np.asarray(lam, float)[:, None],
                  ("p",), "p", None, None, sps, status, "", status_backward, "")


@pytest.mark.parametrize("backward", [False, True])
def test_only_the_folds_inside_the_vertical_stretch_are_dropped(backward):
    # the parameter moves over the first four points, then stays at 0.3 to rounding (1e-14)
    lam = np.array([0.0, 0.1, 0.2, 0.3, 0.3 + 1e-14, 0.3 - 1e-14, 0.3, 0.3 + 2e-14])
    inside, outside = [3, 4, 5, 6], [1, 2]
    if backward:  # the same branch read from its other end
        lam = lam[::-1].copy()
        inside, outside = [len(lam) - 2 - i for i in inside], [len(lam) - 2 - i for i in outside]
        br = _branch(lam, Status.BOUNDARY, Status.VERTICAL, inside + outside)
    else:
        br = _branch(lam, Status.VERTICAL, Status.BOUNDARY, inside + outside)
    _drop_vertical_folds(br)
    assert sorted(sp.index for sp in br.special_points if sp.kind == "LPC") == sorted(outside)
    assert [sp.kind for sp in br.special_points].count("PD") == 1   # other kinds stay


def test_other_ends_keep_their_folds():
    lam = np.full(6, 0.3)
    br = _branch(lam, Status.BOUNDARY, Status.MAX_POINTS, [1, 2, 3])
    _drop_vertical_folds(br)
    assert len([sp for sp in br.special_points if sp.kind == "LPC"]) == 3


def test_cli_reports_the_vertical_end():
    out = subprocess.run([sys.executable, "-m", "bifurc", "continue", "vanderpol", "--cycle", "--from-hopf",
                          "--vary", "mu", "--set", "mu=-1", "--range=-1:3", "--no-progress"],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert "the family is vertical" in out.stdout
    assert "LPC" not in out.stdout


def test_a_family_stalled_in_its_period_is_not_vertical():
    """Adler's psi' = nu - sin psi: the rotations' period 2 pi / sqrt(nu^2 - 1) diverges at the saddle-node
    nu = 1. Under the cycles' default steps (up to 0.4) the walk reached T = 404 in 1160 points, where its
    steps fell to 1.5e-6 of arclength, all of it the period's; nu and T (to 4e-9) did not move over 5 steps
    and the family ended VERTICAL ('such as a centre'). The orbits did not move, the period did: the end is
    the saddle-node's (HOMOCLINIC at nu* = 1, T ~ pi sqrt(2) (nu - 1)^(-1/2))."""
    res = run.continue_cycles("adler", "nu", (0.5, 2.0), params={"nu": 1.5}, steps=run.Steps(max_points=1300),
                              start=run.CycleStart(guess=[0.0, 5.6], winding={"psi": 1}), orbit_profiles=False)
    br = res.branches[-1]
    assert br.status_backward == Status.HOMOCLINIC, br.message_backward
    np.testing.assert_allclose(br.u[:, -1], 2 * np.pi / np.sqrt(br.lam ** 2 - 1), rtol=1e-8)
    assert br.u[:, -1].max() > 400
    hom, = br.points_of("HOM")
    assert abs(hom.data["lam_star"] - 1.0) < 1e-9 and hom.data["kind"] == "saddle-node"
    assert hom.data["coefficient"] == pytest.approx(np.pi * np.sqrt(2), rel=1e-6)


@pytest.mark.parametrize("ds_max", [None, 0.8])
def test_the_crossing_of_the_centres_family_is_a_branch_point_to_rounding(ds_max):
    """Van der Pol's family through mu = 0 meets the centre's vertical family of circles there, at the
    circle of radius 2 (the limit of x'' + x = mu (1 - x^2) x' as mu -> 0: amplitude 2, period 2 pi): a
    branch point. Located on the step alone it came out at x = 2 + 3.3e-6, mu = 6.3e-9 under the default
    steps (ds_max 0.4), 'not located: approximate' at 0.8; refined on the extended system it is there to
    rounding whatever the step."""
    res = run.continue_cycles("vanderpol", "mu", (-0.5, 2.0), params={"mu": 1.0}, orbit_profiles=False,
                              start=run.CycleStart(guess=[2.0, 0.0, 6.66]), steps=run.Steps(ds_max=ds_max))
    bp, = res.branches[-1].points_of("BP")
    assert abs(bp.lam) < 1e-12 and bp.data["located"]
    assert abs(np.hypot(*bp.state) - 2.0) < 1e-10 and abs(bp.data["period"] - 2 * np.pi) < 1e-10


def test_small_orbits_next_to_a_hopf_point_in_short_steps_are_not_vertical():
    """Stuart-Landau's cycles r = sqrt(mu), T = 2 pi / (1 - c mu), started at r = 1e-6 with a first step of
    1e-7: each step moved mu by ~ r h = 1e-13, below the parameter's resolution (2e-11), at one period, and
    both ends were VERTICAL ('a degenerate point, such as a centre') after 8 points: at the Hopf point mu = 0,
    which is not degenerate (l1 = -1), and at mu = 7e-12 on the way to the range's end. The tangent moves mu
    (1.2e-6 of it), a vertical family's does not (van der Pol's centre: 5e-13)."""
    c = 0.5
    res = run.continue_cycles("stuart_landau", "mu", (-0.5, 1.5), params={"mu": 1e-12, "c": c}, orbit_profiles=False,
                              start=run.CycleStart(guess=[1e-6, 0.0, 2 * np.pi]), steps=run.Steps(ds=1e-7))
    br = res.branches[-1]
    assert br.status == Status.BOUNDARY and br.status_backward == Status.HOPF, (br.message, br.message_backward)
    hb, = br.points_of("HB")
    assert abs(hb.lam) < 1e-12
    np.testing.assert_allclose(br.u[:, -1], 2 * np.pi / (1 - c * br.lam), rtol=1e-9)
    r2 = br.state[:, 0] ** 2 + br.state[:, 1] ** 2
    big = r2 > 1e-6  # (a smaller orbit determines mu only to ~ 1e-12 / r)
    assert big.sum() > 50
    np.testing.assert_allclose(br.lam[big], r2[big], rtol=1e-8, atol=1e-10)


def test_a_branch_point_whose_refinement_fails_stays_located_on_the_step(monkeypatch):
    """Newton on the branch point's extended system integrates orbits of its iterates; one that leaves
    the model's domain raised IntegrationError out of the walk (the capsule's SW orbits from eta_in =
    6.1, tests/scan/test_capsule_boundaries.py: a BP candidate's iterate at eta_in = 3.6 with |alpha| >
    alpha_max ended the branch 'grazing' at 6.127 instead of the range's end). Now the point located on
    the step stands and the walk goes on: van der Pol's BP with every refinement failing is where the
    step puts it (mu = 0, x = 2 to the step's accuracy) and the branch still reaches its range's end."""
    from bifurc.continuation import tests as CT
    from bifurc.errors import IntegrationError

    def fails(problem, z0):
        raise IntegrationError("model 'vanderpol': left the domain (a test's stand-in)")
    monkeypatch.setattr(CT, "refine_branch_point", fails)
    res = run.continue_cycles("vanderpol", "mu", (-0.5, 2.0), params={"mu": 1.0}, orbit_profiles=False,
                              start=run.CycleStart(guess=[2.0, 0.0, 6.66]))
    br = res.branches[-1]
    bp, = br.points_of("BP")
    assert abs(bp.lam) < 1e-6 and abs(np.hypot(*bp.state) - 2.0) < 1e-4
    assert "refined" not in bp.data
    assert br.status == Status.BOUNDARY and abs(br.lam.max() - 2.0) < 1e-12, br.message
