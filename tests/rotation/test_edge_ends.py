"""Where tongue edges end: cusps of plane curves against the closed-form cusp of x' = a + b x - x^3,
no cusp on smooth turns; the singularity check on an orbit through a polar singularity; the
intermittency evidence of the staircase's undecided samples next to a fold."""
import numpy as np
import pytest

from bifurc.rotation.edge_ends import cusps, end_doc, is_singular


def _rot(P, th):
    R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    return P @ R.T


@pytest.mark.parametrize("theta", [0.0, 0.7, 2.0])
def test_cusp_of_the_cubic_fold_curve(theta):
    # the folds of a + b x - x^3 = 0: (b, a) = (3 x^2, -2 x^3), a cusp at the origin (x = 0),
    # whose tangent lies along the b axis (theta = 0: a only stalls there) or is turned by theta
    x = np.linspace(-1.0, 1.0, 41) + 0.013
    P = _rot(np.column_stack([3 * x ** 2, -2 * x ** 3]), theta)
    (k, at), = cusps(x, P)
    assert x[k] <= 0.0 < x[k + 1] or x[k - 1] <= 0.0 < x[k] or x[k] <= 0.0 < x[k + 2]
    assert np.hypot(*at) < 3 * (x[1] - x[0]) ** 2  # located to the order of the step squared


def test_smooth_turns_are_not_cusps():
    t = np.linspace(-1.0, 1.0, 21)
    assert cusps(t, np.column_stack([1 - t ** 2, t])) == []  # a fold of the curve in x only
    assert cusps(t, np.column_stack([np.cos(3 * t), np.sin(3 * t)])) == []  # an arc of a circle
    s = np.linspace(0.0, 1.0, 30)
    assert cusps(s, np.column_stack([s, s ** 2])) == []


def test_singularity_criterion_and_end_doc():
    far = {"rate_ratio": {"theta": 5.0}, "min_abs": {"alpha": 0.3}, "max_abs": {"alpha": 0.33}}
    near = {"rate_ratio": {"theta": 5.0}, "min_abs": {"alpha": 1e-5}, "max_abs": {"alpha": 0.33}}
    fast = {"rate_ratio": {"theta": 1e4}, "min_abs": {}, "max_abs": {}}
    assert not is_singular(far) and is_singular(near) and is_singular(fast) and not is_singular({})
    assert end_doc("lo", "forward", "cusp", (1, 2), "m")["at"] == [1.0, 2.0]
    with pytest.raises(ValueError, match="end type"):
        end_doc("lo", "forward", "wobble", None, "")


def test_orbit_singularity_on_the_capsule_near_alpha_zero():
    """The capsule's 1:1 orbit at k_e = 1 keeps alpha ~ 0.32; orbit_singularity integrates it and
    finds no singularity (an independent check: the rate ratio of a smooth orbit is O(1))."""
    from bifurc import load_model
    from bifurc.periodic import CycleGuess, CycleProblem, solve_cycle
    from bifurc.rotation.edge_ends import orbit_singularity
    m = load_model("capsule")
    p = m.param_vector({"eta_in": 5.0, "k_e": 1.0, "gamma": 0.04})
    from bifurc.rotation import AverageOptions, frequencies
    fr = frequencies(m, p, [0.3, 0.3, 0.0], angles=("theta", "phi"),
                     options=AverageOptions(T=400.0, transient=1000.0, estimator="plain"))
    T = 1.0 / abs(fr.frequencies["theta"])
    orb = solve_cycle(CycleProblem(m, p, {"theta": -1, "phi": -1}), CycleGuess(fr.x_end, T))
    assert orb.converged
    u = np.concatenate([orb.x0, [orb.period]])
    sing = orbit_singularity(m, u, p)
    assert 0.25 < sing["min_abs"]["alpha"] < sing["max_abs"]["alpha"] < 0.356
    assert max(sing["rate_ratio"].values()) < 30 and not is_singular(sing)


def test_intermittency_evidence_next_to_a_fold():
    from types import SimpleNamespace as NS
    from bifurc.rotation.staircase import _intermittent
    a = NS(p=1, q=2, hi=1.0, hi_end="fold")
    b = NS(p=0, q=1, lo=2.0, lo_end="bracket only (no fold located)")
    samples = [NS(value=v, main=NS(status=st), evidence="") for v, st in
               ((1.1, "chaotic or undecided"), (1.5, "chaotic or undecided"), (1.2, "quasi-periodic"),
                (1.9, "chaotic or undecided"))]
    sm = NS(sorted=lambda: samples, name="gamma", opt=NS(rotation=NS(average=NS(T=4000.0))))
    notes = _intermittent(sm, a, b)
    assert [n["value"] for n in notes] == [1.1]  # near the 1:2 fold; 1.5 is mid-gap, 1.9 has no fold near
    assert "intermittent near the 1:2 fold at gamma = 1" in samples[0].evidence
    assert samples[1].evidence == "" and samples[3].evidence == ""
