"""Shooting segments chosen from the orbit and adapted along the branch (issue 11, item 4).

The time-reversed Bogdanov-Takens normal form: its cycles are the BT cycles run backwards, so
their multipliers grow like exp(+lambda T) towards the homoclinic loop (beyond 1e9), where single
shooting stops at the minimum step. Truth: the loop's parameter from the independent scipy
manifold computation of test_homoclinic.py (time reversal leaves the loop where it is), the
closed-form saddle eigenvalues, and each branch row re-solved as an orbit.
"""
import numpy as np
import pytest

from bifurc.continuation import BranchStatus, ContinuationOptions
from bifurc.periodic.continuation import CycleContinuationProblem, continue_cycle, start_at_hopf
from bifurc.periodic.segments import SegmentPolicy, continue_cycle_adaptive, remesh, segments_for

B1_STAR = -0.05655517074994553  # b2 = -0.5: W^u meets W^s (scipy DOP853 at rtol 1e-12, brentq)


def test_unstable_family_goes_on_to_its_homoclinic_end(btr):
    pr, orb, ph, d = start_at_hopf(btr, {"b1": 0.0, "b2": -0.5}, "b1", np.zeros(2))
    prob = CycleContinuationProblem(pr, "b1", orb, ph)
    br, final = continue_cycle_adaptive(prob, options=ContinuationOptions(direction=d, max_points=120, ds_max=0.5))
    assert br.status is BranchStatus.HOMOCLINIC, br.message
    segs = br.meta["segments"]
    assert segs[0] == 1 and segs[-1] > 4 and final.N == max(segs) == br.u.shape[1] // 2
    assert br.u[-1, -1] > 40 and np.max(np.abs(br.eigenvalues[-1])) > 1e8  # single shooting stops near 28, 1e5
    hom = br.special_points[-1]
    assert abs(hom.data["lam_star"] - B1_STAR) < 1e-9
    # reversed: the saddle's eigenvalues change sign; the law's rate is the smaller one, 0.58486
    xs = (0.5 + np.sqrt(0.25 - 4 * B1_STAR)) / 2
    lam_small = (-xs + np.sqrt(xs * xs + 4 * (2 * xs - 0.5))) / 2
    assert hom.data["coefficient"] == pytest.approx(1 / lam_small, rel=1e-5)
    # every row, re-meshed, solves the shooting equations of the final problem
    for j in np.linspace(0, len(br) - 1, 6).astype(int):
        final.phase = (final.sys.f(br.u[j, :2], final._p(br.lam[j])), br.u[j, :2])
        F, _, _ = final.residual_jacobian(br.u[j], br.lam[j])
        assert np.max(np.abs(F)) < 1e-7 * (1 + np.max(np.abs(br.u[j])))


def test_continue_cycle_default_adapts_and_none_keeps_the_count(btr):
    pr, orb, ph, d = start_at_hopf(btr, {"b1": 0.0, "b2": -0.5}, "b1", np.zeros(2))
    fixed = continue_cycle(pr, orb, "b1", phase=ph, direction=d, max_points=15, ds_max=0.5, segments=None)
    auto = continue_cycle(pr, orb, "b1", phase=ph, direction=d, max_points=15, ds_max=0.5)
    assert fixed.u.shape[1] == 3 and auto.u.shape[1] == 3  # small orbits: one segment
    np.testing.assert_allclose(auto.u, fixed.u, rtol=0, atol=1e-9)


def test_segment_count_from_growth_and_policy_validated(btr):
    pol = SegmentPolicy(max_growth=1e3, target_growth=10.0, max_segments=16)
    assert segments_for([np.diag([1e4, 1e-4])], pol) == 4
    assert segments_for([np.diag([1e2, 1.0])] * 3, pol) == 6
    assert segments_for([np.diag([1e40, 1.0])], pol) == 16
    assert segments_for([np.eye(2)], pol) == 1
    for kw, name in (({"max_growth": 1.0}, "max_growth"), ({"target_growth": 1e4}, "target_growth"),
                     ({"max_segments": 0}, "max_segments"), ({"retries": -1}, "retries")):
        with pytest.raises(ValueError, match=name):
            SegmentPolicy(**kw)
    # re-meshing: the points of the orbit at k T / N (a second integration, by scipy, agrees)
    pr, orb, ph, d = start_at_hopf(btr, {"b1": 0.0, "b2": -0.5}, "b1", np.zeros(2), amplitude=0.05)
    prob = CycleContinuationProblem(pr, "b1", orb, ph)
    v = remesh(prob, prob.u0, prob.lam0, 4)
    from scipy.integrate import solve_ivp
    b1 = prob.lam0
    f = lambda t, z: [-z[1], -(b1 - 0.5 * z[0] + z[0] ** 2 - z[0] * z[1])]
    T = v[-1]
    ref = solve_ivp(f, (0, T), v[:2], t_eval=np.arange(4) * T / 4, rtol=1e-12, atol=1e-14).y.T
    np.testing.assert_allclose(v[:-1].reshape(4, 2), ref, atol=1e-9)


class _Killed(Exception):
    """Stands for the process being killed (the engine does not catch it)."""


def test_adaptive_segments_checkpoint_resume_gives_the_same_points(btr, tmp_path, monkeypatch):
    from bifurc.continuation import CheckpointOptions
    pr, orb, ph, d = start_at_hopf(btr, {"b1": 0.0, "b2": -0.5}, "b1", np.zeros(2))
    base = dict(direction=d, max_points=60, ds_max=0.5)
    calls = {"n": 0, "kill": None}
    rj = CycleContinuationProblem.residual_jacobian

    def counted(self, u, lam):  # every piece's problem; killed part-way where asked
        calls["n"] += 1
        if calls["kill"] is not None and calls["n"] > calls["kill"]:
            raise _Killed()
        return rj(self, u, lam)

    monkeypatch.setattr(CycleContinuationProblem, "residual_jacobian", counted)
    whole, _ = continue_cycle_adaptive(CycleContinuationProblem(pr, "b1", orb, ph),
                                       options=ContinuationOptions(**base))
    assert len(set(whole.meta["segments"])) > 1  # the run re-meshes: several pieces
    ck = CheckpointOptions(str(tmp_path / "run.ck"), every=3, resume=True)
    n_whole = calls["n"]
    calls.update(kill=int(0.7 * n_whole), n=0)
    with pytest.raises(_Killed):
        continue_cycle_adaptive(CycleContinuationProblem(pr, "b1", orb, ph),
                                options=ContinuationOptions(**base, checkpoint=ck))
    assert len(list(tmp_path.glob("run.ck.*"))) >= 2  # finished pieces and the killed one
    calls.update(kill=None, n=0)
    again, _ = continue_cycle_adaptive(CycleContinuationProblem(pr, "b1", orb, ph),
                                       options=ContinuationOptions(**base, checkpoint=ck))
    assert calls["n"] < 0.6 * n_whole  # resumed from the files, not recomputed
    assert again.meta["segments"] == whole.meta["segments"] and again.status is whole.status
    np.testing.assert_array_equal(again.lam, whole.lam)
    np.testing.assert_array_equal(again.u, whole.u)
    assert [sp.kind for sp in again.special_points] == [sp.kind for sp in whole.special_points]


def test_a_start_that_does_not_converge_says_so(btr):
    """A starting orbit with a wrong period (no cycle there): the adaptive driver got no point in
    either direction and crashed joining them ("need at least one array to concatenate"); it raises
    StartFailed (a numerical failure: the CLI exits 1) with the start's own message."""
    from bifurc.errors import StartFailed
    pr, orb, ph, d = start_at_hopf(btr, {"b1": 0.0, "b2": -0.5}, "b1", np.zeros(2))
    prob = CycleContinuationProblem(pr, "b1", orb, ph)
    u = prob.u0.copy()
    u[-1] *= 1.37
    prob.u0 = u
    with pytest.raises(StartFailed, match="could not start"):
        continue_cycle_adaptive(prob, options=ContinuationOptions(direction=d, max_points=20))


def test_remesh_decision_by_norm_bounds_is_the_exact_one():
    """_remesh_to settles most points by Frobenius bounds on the 2-norms: its answer is the one from the
    exact 2-norms (numpy's SVD) for segment matrices around both thresholds."""
    from types import SimpleNamespace

    from bifurc.periodic.segments import _remesh_to
    pol = SegmentPolicy()
    rng = np.random.default_rng(5)

    def exact(fac, N, n_min):
        g = max(np.linalg.norm(P, 2) for P in fac)
        if g > pol.max_growth and N < pol.max_segments:
            return max(segments_for(fac, pol), N + 1)
        if N > 1 and g ** 4 < pol.target_growth:
            k = max(segments_for(fac, pol), n_min)
            return k if k < N // 2 else None
        return None
    seen = set()
    for scale in (0.5, 1.5, 2.3, 2.5, 3.0, 50.0, 300.0, 900.0, 1100.0, 5e3):
        for N in (1, 2, 6, 12):
            for _ in range(5):
                fac = [scale * rng.normal(size=(3, 3)) / 3 for _ in range(N)]
                prob = SimpleNamespace(N=N, n_states=3, factors=lambda pt, fac=fac: fac)
                walk = SimpleNamespace(points=[None])
                got = _remesh_to(prob, walk, pol, 1)
                assert got == exact(fac, N, 1)
                seen.add(got is None)
    assert seen == {True, False}  # both outcomes exercised
