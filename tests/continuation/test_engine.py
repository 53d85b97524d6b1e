"""Engine tests on closed-form zero problems (fold, circle, pitchfork)."""
import numpy as np
import pytest

from bifurc.continuation import (ContinuationOptions, PALC, BranchStatus, ZeroProblem, continuation,
                                 switch_branch)
from bifurc.continuation.tests import counts_explained, locate_zero


class Fold(ZeroProblem):
    """u^2 + lam = 0: fold at (0, 0); eigenvalue 2u."""
    n = 1
    u0 = [1.0]
    lam0 = -1.0
    crossings = {"LP": 1, "BP": 1}

    def residual(self, u, lam):
        return np.array([u[0] ** 2 + lam])

    def jacobian(self, u, lam):
        return np.array([[2 * u[0]]]), np.array([1.0])

    def eigenvalues(self, pt):
        return np.array([2 * pt.u[0] + 0j])

    def stable(self, pt):
        return bool(pt.u[0] < 0)

    def stability_counts(self, pt, exclude=0):
        e = np.real(pt.eigenvalues)
        e = e[np.argsort(np.abs(e))][exclude:]
        return int((e > 0).sum()), int((e < 0).sum())


class Circle(ZeroProblem):
    """u^2 + lam^2 = 1: two folds, closed."""
    n = 1
    u0 = [1.0]
    lam0 = 0.0

    def residual(self, u, lam):
        return np.array([u[0] ** 2 + lam ** 2 - 1])

    def jacobian(self, u, lam):
        return np.array([[2 * u[0]]]), np.array([2 * lam])


class Pitchfork(ZeroProblem):
    """u (lam - u^2) = 0: branch point at (0, 0)."""
    n = 1
    u0 = [0.0]
    lam0 = -1.0

    def residual(self, u, lam):
        return np.array([u[0] * (lam - u[0] ** 2)])

    def jacobian(self, u, lam):
        return np.array([[lam - 3 * u[0] ** 2]]), np.array([u[0]])


def test_fold_located_and_branch_kept_on_solution():
    b = continuation(Fold(), options=ContinuationOptions(ds=0.05, ds_max=0.2, lam_min=-2, lam_max=2))
    assert np.allclose(b.u[:, 0] ** 2 + b.lam, 0, atol=1e-9)
    lps = b.points_of("LP")
    assert len(lps) == 1
    assert abs(lps[0].lam) < 1e-10 and abs(lps[0].u[0]) < 1e-5
    # turned at the fold and ended at the lower bound on the other side
    assert b.status is BranchStatus.BOUNDARY
    assert b.lam[-1] == pytest.approx(-2, abs=1e-10) and b.u[-1, 0] == pytest.approx(-np.sqrt(2), abs=1e-9)
    # stability from the eigenvalue: stable exactly where u < 0
    assert np.all(b.stable == (b.u[:, 0] < 0))


def test_two_way_merge_is_ordered_by_arclength():
    b = continuation(Fold(), options=ContinuationOptions(ds=0.05, direction=0, lam_min=-1.5, lam_max=2))
    assert np.all(np.diff(b.s) > 0)
    assert b.status is BranchStatus.BOUNDARY and b.status_backward is BranchStatus.BOUNDARY
    # backward: lam decreases from -1 to the bound with u > 0
    assert b.lam[0] == pytest.approx(-1.5) and b.u[0, 0] > 0
    assert len(b.points_of("LP")) == 1
    sp = b.points_of("LP")[0]
    # lam = -u^2: the fold is at (u, lam) = (0, 0), and the merged branch crosses u = 0 there
    assert sp.lam == pytest.approx(0, abs=1e-10) and sp.state[0] == pytest.approx(0, abs=1e-5)
    assert b.u[sp.index, 0] * b.u[sp.index + 1, 0] <= 0
    # the merged points are ordered along the curve: u is monotone (one sign change only)
    assert np.all(np.diff(b.u[:, 0]) < 0) or np.all(np.diff(b.u[:, 0]) > 0)


def test_circle_closes_with_two_folds():
    b = continuation(Circle(), options=ContinuationOptions(ds=0.05, ds_max=0.1, max_points=400))
    assert b.status is BranchStatus.CLOSED
    lps = sorted(sp.lam for sp in b.points_of("LP"))
    assert lps == pytest.approx([-1, 1], abs=1e-10)
    assert np.allclose(b.u[:, 0] ** 2 + b.lam ** 2, 1, atol=1e-9)


def test_pitchfork_bp_and_branch_switching():
    opts = ContinuationOptions(ds=0.05, ds_max=0.2, lam_min=-1, lam_max=1)
    b = continuation(Pitchfork(), options=opts)
    bps = b.points_of("BP")
    assert len(bps) == 1 and abs(bps[0].lam) < 1e-10
    other = switch_branch(Pitchfork(), bps[0], options=opts)
    # the other branch is u^2 = lam, both signs of u, up to the bound
    assert np.allclose(other.u[:, 0] ** 2, other.lam, atol=1e-9)
    assert other.u[:, 0].min() < -0.9 and other.u[:, 0].max() > 0.9


def test_max_points_and_start_failure():
    b = continuation(Fold(), options=ContinuationOptions(max_points=5))
    assert len(b) == 5 and b.status is BranchStatus.MAX_POINTS
    b = continuation(Fold(), u0=[1.0], lam0=1.0)  # no real solution at lam = 1
    assert len(b) == 0 and b.status is BranchStatus.START_FAILED


def test_options_are_validated():
    with pytest.raises(ValueError, match="ds_min"):
        ContinuationOptions(ds=1e-9, ds_min=1e-6)
    with pytest.raises(ValueError, match="direction"):
        ContinuationOptions(direction=2)
    with pytest.raises(ValueError, match="lam_min"):
        ContinuationOptions(lam_min=1, lam_max=0)
    with pytest.raises(ValueError, match="lam_weight"):
        PALC(lam_weight=-1)


def test_locate_zero_and_count_walk():
    x, gx, _, ok = locate_zero(lambda x: (np.cos(x), None if False else 1), 0.0, 3.0, 1.0, np.cos(3.0))
    assert ok and x == pytest.approx(np.pi / 2, abs=1e-11)
    # fold (1 crossing) then Hopf (2): saddle (1,1) -> node (2,0) -> focus (0,2)
    assert counts_explained((1, 1), (0, 2), [(1, (1, 0)), (2, (0, 0))])
    # only the fold located: the count change is unexplained
    assert not counts_explained((1, 1), (0, 2), [(1, (1, 0))])
    assert not counts_explained((1, 1), (0, 2), [])


class FoldThenHopf(ZeroProblem):
    """u^2 + lam = 0 carrying a 2x2 'stability matrix' with trace u + c and det -u.

    Along the branch (u decreasing): saddle (u > 0), fold at u = 0, unstable
    node/focus, Hopf at u = -c, stable focus. Its Hopf test imitates
    AUTO-07p's: the real part of a complex pair, and a fixed negative value
    while both eigenvalues are real, so a step from the saddle straight to
    the stable focus shows no sign change. Only the eigenvalue count reveals
    the Hopf point.
    """
    n = 1
    u0 = [0.3]
    lam0 = -0.09
    c = 0.01
    test_names = ("HB",)
    crossings = {"LP": 1, "BP": 1, "HB": 2}

    def residual(self, u, lam):
        return np.array([u[0] ** 2 + lam])

    def jacobian(self, u, lam):
        return np.array([[2 * u[0]]]), np.array([1.0])

    def eigenvalues(self, pt):
        T, D = pt.u[0] + self.c, -pt.u[0]
        return np.roots([1.0, -T, D]).astype(complex)

    def stability_counts(self, pt, exclude=0):
        re = np.real(pt.eigenvalues)
        re = re[np.argsort(np.abs(re))][exclude:]
        return int((re > 0).sum()), int((re <= 0).sum())

    def test_functions(self, pt):
        ev = pt.eigenvalues
        return np.array([ev[0].real if abs(ev[0].imag) > 0 else -1.0])

    def accept_special(self, kind, pt):
        if kind == "HB":
            return bool(abs(pt.eigenvalues[0].imag) > 0), {}
        return True, {}


def test_eigenvalue_count_finds_hopf_point_without_sign_change():
    kw = dict(ds=0.2, ds_max=0.2, max_angle=3.0, lam_min=-1, lam_max=0.5, direction=1)
    # lam increases from -0.09: u runs from 0.3 through the fold to negative values
    found = continuation(FoldThenHopf(), options=ContinuationOptions(**kw))
    hb = found.points_of("HB")
    assert len(hb) == 1 and hb[0].u[0] == pytest.approx(-FoldThenHopf.c, abs=1e-9)
    assert len(found.points_of("LP")) == 1
    missed = continuation(FoldThenHopf(), options=ContinuationOptions(check_counts=False, **kw))
    assert missed.points_of("HB") == []  # the same steps without the count check step over it


def test_interrupted_run_keeps_its_points():
    class Stops(Fold):
        calls = 0

        def residual_jacobian(self, u, lam):
            Stops.calls += 1
            if Stops.calls > 40:
                raise KeyboardInterrupt
            return super().residual_jacobian(u, lam)

    b = continuation(Stops(), options=ContinuationOptions(ds=0.01, ds_max=0.01, direction=0))
    assert b.status is BranchStatus.INTERRUPTED and len(b) > 3
    assert np.allclose(b.u[:, 0] ** 2 + b.lam, 0, atol=1e-9)


def test_leaving_the_domain_ends_the_branch_with_its_reason():
    class Bounded(Fold):
        def domain_violation(self, u, lam):
            return "u <= -0.5" if u[0] <= -0.5 else None

    b = continuation(Bounded(), options=ContinuationOptions(ds=0.05, ds_max=0.1, lam_min=-2, lam_max=2))
    assert b.status is BranchStatus.DOMAIN and "u <= -0.5" in b.message
    assert b.u[:, 0].min() > -0.5 and b.u[:, 0].min() < -0.5 + 1e-5  # went on down to the minimum step
    assert len(b.points_of("LP")) == 1  # what was found before is kept


def test_two_way_closed_curve_is_traversed_once():
    b = continuation(Circle(), options=ContinuationOptions(ds=0.05, ds_max=0.1, direction=0))
    assert b.status is BranchStatus.CLOSED
    assert len(b.points_of("LP")) == 2


class SineHelix(ZeroProblem):
    """lam = sin(u) with u an angle: on the lift an endless wave, modulo 2 pi a closed curve of
    arclength 4 sqrt(2) E(1/2) = 7.640395578 (E: complete elliptic integral of the second kind)."""
    n = 1
    u0 = [0.0]
    lam0 = 0.0
    engine_tests = ()

    def __init__(self, modulo=True):
        self.modulo = modulo
        self.resets = 0

    def residual(self, u, lam):
        return np.array([lam - np.sin(u[0])])

    def jacobian(self, u, lam):
        return np.array([[-np.cos(u[0])]]), np.array([1.0])

    def reset(self):
        self.resets += 1

    def closes(self, previous, point, start, step):
        if not self.modulo:
            return False
        du = (point.u[0] - start.u[0] + np.pi) % (2 * np.pi) - np.pi
        return bool(np.hypot(du, point.lam - start.lam) < 0.5 * step and point.tangent @ start.tangent > 0.9)


def test_problem_closes_hook_ends_a_loop_modulo_the_period():
    from scipy.special import ellipe
    length = 4 * np.sqrt(2) * ellipe(0.5)
    assert length == pytest.approx(7.640395578, abs=1e-9)
    opts = ContinuationOptions(ds=0.05, ds_max=0.1, max_points=400)
    prob = SineHelix()
    br = continuation(prob, options=opts)
    assert br.status is BranchStatus.CLOSED
    assert br.s[-1] == pytest.approx(length, abs=0.5 * opts.ds_max)
    assert br.u[-1, 0] == pytest.approx(2 * np.pi, abs=0.1)  # on the lift, one period further
    assert prob.resets == 1
    lifted = continuation(SineHelix(modulo=False), options=opts)  # the engine's own test alone
    assert lifted.status is BranchStatus.MAX_POINTS and lifted.u[-1, 0] > 4 * np.pi


def test_reset_before_every_walk():
    prob = SineHelix(modulo=False)
    br = continuation(prob, options=ContinuationOptions(ds=0.05, ds_max=0.1, max_points=20, direction=0))
    assert br.status_backward is BranchStatus.MAX_POINTS and br.status is BranchStatus.MAX_POINTS
    assert prob.resets == 2


def test_residual_and_jacobian_default_to_residual_jacobian():
    class OneCall(ZeroProblem):
        n = 1

        def residual_jacobian(self, u, lam):
            return np.array([u[0] ** 2 + lam]), np.array([[2 * u[0]]]), np.array([1.0])

    prob = OneCall()
    assert prob.residual([3.0], 1.0) == pytest.approx([10.0])
    Ju, Jl = prob.jacobian([3.0], 1.0)
    assert Ju == pytest.approx(np.array([[6.0]])) and Jl == pytest.approx([1.0])
    with pytest.raises(NotImplementedError):
        ZeroProblem().residual([0.0], 0.0)
    with pytest.raises(NotImplementedError):
        ZeroProblem().residual_jacobian([0.0], 0.0)


class Line(ZeroProblem):
    """u = lam, defined for lam < 1 only; own test function lam - 0.995 (a special point "X")."""
    n = 1
    u0 = [0.0]
    lam0 = 0.0
    engine_tests = ()
    test_names = ("X",)

    def residual(self, u, lam):
        return np.array([u[0] - lam])

    def jacobian(self, u, lam):
        return np.array([[1.0]]), np.array([-1.0])

    def test_functions(self, pt):
        return np.array([pt.lam - 0.995])

    def domain_violation(self, u, lam):
        return "lam >= 1" if lam >= 1 else None


def test_branch_ending_at_the_minimum_step_keeps_one_last_point():
    """The steps that crowd towards the end of the domain (each shorter than the last) leave one point."""
    opts = ContinuationOptions(ds=0.05, ds_max=0.1)
    b = continuation(Line(), options=opts)
    assert b.status is BranchStatus.DOMAIN and "lam >= 1" in b.message
    assert 0 < 1 - b.lam[-1] < 1e-6  # the end is where the domain ends, to about the minimum step
    assert np.sum(b.lam > 1 - opts.ds) == 1  # not several points piled up at lam = 1
    assert np.all(np.diff(b.lam) > 0) and np.allclose(b.u[:, 0], b.lam, atol=1e-12)
    assert np.all(np.diff(b.s) > 0) and len(b.s) == len(b.meta["tangent"]) == len(b)
    x, = b.points_of("X")  # located in a dropped step: its index points to the point kept before it
    assert x.lam == pytest.approx(0.995, abs=1e-10)
    assert b.lam[x.index] < 0.995 < b.lam[x.index + 1]


class MirrorFold(Fold):
    """u^2 + lam = 0 with a closes() that sees u and -u as one solution (position only).

    After the fold the branch comes back to lam = -1 at u = -1: the start modulo the
    symmetry, but moving the other way (tangent reversed): a retraced branch, not a loop.
    """

    def closes(self, previous, point, start, step):
        return bool(np.hypot(abs(point.u[0]) - abs(start.u[0]), point.lam - start.lam) < step)


def test_a_retraced_branch_is_not_a_closed_loop():
    b = continuation(MirrorFold(), options=ContinuationOptions(ds=0.05, ds_max=0.1, lam_min=-2, lam_max=2))
    assert b.status is BranchStatus.BOUNDARY  # went on past the mirror image of its start
    assert b.lam[-1] == pytest.approx(-2) and b.u[-1, 0] == pytest.approx(-np.sqrt(2), abs=1e-9)
    assert len(b.points_of("LP")) == 1


def test_the_undamped_corrector_fails_a_non_descending_step_at_once():
    from bifurc.continuation import correct
    from bifurc.continuation.engine import _Walker
    from bifurc.newton import NewtonOptions

    calls = {"n": 0}

    class Counted(Fold):
        def residual_jacobian(self, u, lam):
            calls["n"] += 1
            return super().residual_jacobian(u, lam)

    # u^2 + lam = 0 from (u, lam) = (0.01, 1) with the border fixing lam: no real solution; the
    # Newton step overshoots (u -> -50) and the residual grows, which the undamped corrector refuses
    p, t = Counted(), np.array([0.0, 1.0])
    for halvings, most in ((0, 2), (None, 25)):
        calls["n"] = 0
        o = ContinuationOptions(corrector_halvings=halvings)
        z, res = _Walker(p, PALC(), o).correct(np.array([0.01, 1.0]), t)
        assert res.status.name == "NO_DESCENT" and calls["n"] <= most
        if halvings == 0:
            assert calls["n"] == 2  # the prediction and the one full step
    # converging corrections are the damped corrector's, to the last bit (no line search ran)
    for halvings in (0, None):
        z, res = _Walker(Fold(), PALC(), ContinuationOptions(corrector_halvings=halvings)).correct(
            np.array([1.1, -1.0]), np.array([0.0, 1.0]))
        assert res.converged and abs(z[0] - 1.0) < 1e-14
    assert correct(Fold(), [1.1, -1.0], [0.0, 1.0], NewtonOptions()).converged
    with pytest.raises(ValueError, match="corrector_halvings"):
        ContinuationOptions(corrector_halvings=-1)


def _t1_vesicle():
    """The vesicle and its parameters at the start of issue 14's T1."""
    import bifurc
    return bifurc.load_model("vesicle"), {"gamma": 0.5, "eta_in": 1.0}


def _counted_vesicle_branch(ds, **options):
    """T1's eta_in branch of the vesicle over [1, 8] from its settled state, with ``ds_max`` 0.28 and
    the engine ``options``: (branch, residual evaluations)."""
    from bifurc.continuation.equilibria import EquilibriumProblem
    m, params = _t1_vesicle()
    x0 = [0.3434623351133241, 0.4545593748076232]  # the start of T1 of issue 14 (the settled state)
    prob = EquilibriumProblem(m, "eta_in", params, x0)
    count = {"n": 0}
    rj = prob.residual_jacobian

    def counted(u, lam):
        count["n"] += 1
        return rj(u, lam)
    prob.residual_jacobian = counted
    o = ContinuationOptions(ds=ds, ds_max=0.28, ds_min=1e-8, lam_min=1.0, lam_max=8.0, direction=0, **options)
    return continuation(prob, PALC(), o), count["n"]


def test_the_undamped_corrector_gives_the_vesicles_branch_with_fewer_residuals():
    m, params = _t1_vesicle()
    runs = {h: _counted_vesicle_branch(ds=0.035, corrector_halvings=h) for h in (None, 0)}
    (damped, n_damped), (undamped, n_undamped) = runs[None], runs[0]
    # the same points (the damped corrector's converging solves never halved a step here) ...
    assert len(damped) == len(undamped)
    assert np.max(np.abs(damped.u - undamped.u)) < 1e-12 and np.max(np.abs(damped.lam - undamped.lam)) < 1e-12
    assert [sp.kind for sp in damped.special_points] == [sp.kind for sp in undamped.special_points]
    # ... on the branch (f = 0 at every point) ...
    for u, lam in zip(undamped.u, undamped.lam):
        assert np.max(np.abs(m.numeric.f(u, m.param_vector(dict(params, eta_in=lam))))) < 1e-9
    # ... for fewer residuals: the failed corrections near the fold stop at their first step
    assert n_undamped < 0.8 * n_damped


def test_holding_the_step_after_a_retry_finds_the_vesicles_folds_with_fewer_residuals():
    m, params = _t1_vesicle()
    runs = {hold: _counted_vesicle_branch(ds=0.28, corrector_halvings=0, grow=2.0, hold_after_retry=hold)
            for hold in (False, True)}
    (grown, n_grown), (held, n_held) = runs[False], runs[True]
    assert [sp.kind for sp in held.special_points] == [sp.kind for sp in grown.special_points] \
        == ["EP", "LP", "LP", "EP"]
    for a, b in zip(grown.special_points, held.special_points):
        assert abs(a.lam - b.lam) < 1e-10 and np.max(np.abs(a.u - b.u)) < 1e-9
    # the folds themselves, from the model and not from the engine: f = 0 and det f_x = 0 there
    for sp in held.points_of("LP"):
        p = m.param_vector(dict(params, eta_in=sp.lam))
        assert np.max(np.abs(m.numeric.f(sp.u, p))) < 1e-10
        assert abs(np.linalg.det(m.numeric.J(sp.u, p))) < 1e-8
    for u, lam in zip(held.u, held.lam):
        assert np.max(np.abs(m.numeric.f(u, m.param_vector(dict(params, eta_in=lam))))) < 1e-9
    # near the folds the step no longer grows straight back to the length that just failed
    assert n_held < 0.95 * n_grown
    with pytest.raises(ValueError, match="hold_after_retry"):
        ContinuationOptions(hold_after_retry=1)


def test_one_test_value_is_that_entry_of_all_the_tests():
    import bifurc
    from bifurc.continuation import UserPoint
    from bifurc.continuation.engine import _Walker
    from bifurc.continuation.equilibria import EquilibriumProblem

    m = bifurc.load_model("vesicle")
    prob = EquilibriumProblem(m, "eta_in", {"gamma": 1.0, "eta_in": 3.0}, [0.3, 0.2])
    o = ContinuationOptions(user_points=(UserPoint("eta_in", 3.5), UserPoint("gamma", 0.25)))
    w = _Walker(prob, PALC(), o)
    assert w.test_names == ("LP", "BP", "HB", "UZ", "UZ")
    z0 = np.array([0.33, 0.05, 3.0])
    F, Ju, Jl = w.fj(z0)
    pt = w.make_point(z0, np.array([0.0, 0.0, 1.0]))
    allv = w.tests(pt)
    assert [w.test_value(pt, i) for i in range(len(allv))] == allv.tolist()
    # the values themselves: the tangent's lam component, the bordered determinant, the Hopf product,
    # the user points' distances
    A = np.vstack([np.column_stack([Ju, Jl]), pt.tangent])
    ev = np.linalg.eigvals(Ju)
    assert allv[0] == pt.tangent[-1]
    assert allv[1] == pytest.approx(np.linalg.det(A), rel=1e-12)
    assert allv[2] == pytest.approx(np.real(ev[0] + ev[1]), rel=1e-12)
    assert allv[3] == pytest.approx(3.0 - 3.5) and allv[4] == pytest.approx(1.0 - 0.25)


@pytest.mark.parametrize("gamma,curve", [(0.5, "LP"), (1.0, "HB")])
def test_the_rows_corrector_gives_the_numpy_correctors_branches_and_curves(gamma, curve, monkeypatch):
    import bifurc
    from bifurc.continuation import engine
    from bifurc.continuation.codim2 import continue_codim2
    from bifurc.continuation.equilibria import EquilibriumProblem

    m = bifurc.load_model("vesicle")
    params = {"gamma": gamma, "eta_in": 1.0}
    x0 = [0.3434623351133241, 0.4545593748076232] if gamma == 0.5 else [0.33, 0.6]
    o = ContinuationOptions(ds=0.28, ds_max=0.28, ds_min=1e-8, lam_min=1.0, lam_max=8.0, direction=0,
                            corrector_halvings=0, grow=2.0)
    runs = {}
    for rows in (True, False):
        monkeypatch.setattr(engine, "_ROWS_MAX", 6 if rows else 0)
        prob = EquilibriumProblem(m, "eta_in", params, x0)
        assert engine._Walker(prob, PALC(), o).rows is rows
        b = continuation(prob, PALC(), o)
        sp = b.points_of(curve)[0]
        lo, hi = (0.05, 0.79) if curve == "LP" else (0.75, 3.0)
        oc = ContinuationOptions(ds=0.03, ds_max=0.03, lam_min=lo, lam_max=hi, direction=0, corrector_halvings=0)
        runs[rows] = (b, continue_codim2(m, sp, "eta_in", "gamma", options=oc, first_range=(1.0, 8.0)))
    for fast, slow in zip(runs[True], runs[False]):
        assert len(fast) == len(slow) and fast.status is slow.status
        assert np.max(np.abs(fast.u - slow.u)) < 1e-11 and np.max(np.abs(fast.lam - slow.lam)) < 1e-11
        assert [sp.kind for sp in fast.special_points] == [sp.kind for sp in slow.special_points]
        for a, b in zip(fast.special_points, slow.special_points):
            assert abs(a.lam - b.lam) < 1e-10 and np.max(np.abs(a.u - b.u)) < 1e-10
    # and the fast branch is on the model's equilibria (independent of either corrector)
    for u, lam in zip(runs[True][0].u, runs[True][0].lam):
        assert np.max(np.abs(m.numeric.f(u, m.param_vector(dict(params, eta_in=lam))))) < 1e-9


def test_the_last_step_locates_only_the_special_points_before_the_bound():
    """A step that leaves lam's range: its end on the bound is located first, then the special points
    between the last point and that end; a test function that changes sign past the bound costs nothing."""
    class Curved(ZeroProblem):
        """u = lam^2 / 2 (a curved branch: the corrector iterates), own test lam - c."""
        n, u0, lam0, engine_tests, test_names = 1, [0.0], 0.0, (), ("X",)
        c = 0.0
        calls = 0

        def residual(self, u, lam):
            type(self).calls += 1
            return np.array([u[0] - 0.5 * lam ** 2])

        def jacobian(self, u, lam):
            return np.array([[1.0]]), np.array([-lam])

        def test_functions(self, pt):
            return np.array([pt.lam - self.c])

    o = ContinuationOptions(ds=0.1, ds_max=0.1, lam_max=0.95)  # the last step: lam 0.893 -> 0.968
    counts = {}
    for c in (0.96, 2.0, 0.93):  # past the bound within the last step; nowhere; before the bound in it
        p = Curved()
        p.c = c
        Curved.calls = 0
        b = continuation(p, options=o)
        counts[c] = Curved.calls
        assert b.status is BranchStatus.BOUNDARY and abs(b.lam[-1] - 0.95) < 1e-10
        xs = b.points_of("X")
        if c == 0.93:
            assert len(xs) == 1 and abs(xs[0].lam - 0.93) < 1e-10 and abs(xs[0].u[0] - 0.5 * 0.93 ** 2) < 1e-10
        else:
            assert xs == []
    assert counts[0.96] == counts[2.0] < counts[0.93]  # nothing located past the bound


def test_the_rows_tangent_and_its_bp_test_are_the_bordered_solve_and_determinant():
    """make_point after a rows correction: the tangent from the rows' elimination and the BP test
    from its determinant (det A (t . t')), against numpy's bordered solve and det of [[F_u, F_lam], [t]]."""
    import bifurc
    from bifurc.continuation.engine import _BP_KEY, _Walker
    from bifurc.continuation.equilibria import EquilibriumProblem

    m = bifurc.load_model("vesicle")
    prob = EquilibriumProblem(m, "eta_in", {"gamma": 0.5, "eta_in": 3.0}, [0.3, 0.2])
    rng = np.random.default_rng(2)
    for lam_weight in (1.0, 0.3):
        w = _Walker(prob, PALC(lam_weight), ContinuationOptions())
        assert w.rows and w.has_bp
        z = np.append(prob.u0, 3.0)
        z, _ = w.correct(z, np.array([0.0, 0.0, 1.0]))  # on the branch
        for k in range(20):
            t_prev = rng.standard_normal(3)
            z_pred = z + 1e-3 * rng.standard_normal(3)
            zc, res = w.correct(z_pred, t_prev / np.linalg.norm(t_prev))
            assert res.converged
            pt = w.make_point(zc, t_prev, res)
            assert _BP_KEY in pt.extra
            slow = w.make_point(zc, t_prev)  # the general path: F and J evaluated, numpy's solve
            assert _BP_KEY not in slow.extra
            assert np.max(np.abs(pt.tangent - slow.tangent)) < 1e-12
            wt = w.w * pt.tangent
            assert abs(np.sqrt(wt @ wt) - 1) < 1e-15 and (w.w * pt.tangent) @ t_prev > 0
            A = np.vstack([np.column_stack([pt.Ju, pt.Jlam]), pt.tangent])
            assert w.tests(pt)[1] == pytest.approx(np.linalg.det(A), rel=1e-12, abs=1e-15)
            assert w.tests(pt)[1] == w.test_value(pt, 1)


class RowsPitchfork(Pitchfork):
    """The pitchfork with the corrector on Python floats (the BP test from the tangent's solve)."""
    rows_corrector = True


def test_a_branch_point_is_found_where_the_rows_tangents_determinant_changes_sign():
    o = ContinuationOptions(ds=0.05, ds_max=0.1, lam_max=1.0)
    fast, slow = continuation(RowsPitchfork(), PALC(), o), continuation(Pitchfork(), PALC(), o)
    bp = [sp for sp in fast.special_points if sp.kind == "BP"]
    assert len(bp) == 1 and abs(bp[0].lam) < 1e-8 and abs(bp[0].u[0]) < 1e-8  # at (0, 0), the closed form
    assert len(fast) == len(slow) and np.max(np.abs(fast.lam - slow.lam)) < 1e-12
    assert [sp.kind for sp in fast.special_points] == [sp.kind for sp in slow.special_points]


def test_corrector_options_follow_the_options_asked_for():
    """The corrector's options (``newton`` with ``corrector_halvings``), memoised by identity for a
    run's repeated calls, are those of the options passed each time, alternating or not."""
    from bifurc.continuation.engine import _corrector_options, _polish_options
    from bifurc.newton import NewtonOptions
    a = ContinuationOptions(newton=NewtonOptions(tol=1e-9, max_halvings=4), corrector_halvings=0)
    b = ContinuationOptions(newton=NewtonOptions(tol=1e-7, max_halvings=4), corrector_halvings=2)
    c = ContinuationOptions(newton=NewtonOptions(tol=1e-9, max_halvings=4), corrector_halvings=0)  # equal to a
    e = ContinuationOptions(newton=a.newton, corrector_halvings=1)  # a's NewtonOptions, other halvings
    for o in (a, a, b, a, b, b, c, a, e, a, e):
        no = _corrector_options(o)
        assert (no.tol, no.max_halvings) == (o.newton.tol, o.corrector_halvings)
        assert no == NewtonOptions(tol=o.newton.tol, max_halvings=o.corrector_halvings)
        po = _polish_options(o)
        assert po.tol == no.tol * 1e-3 and po.max_halvings == o.corrector_halvings
    assert _corrector_options(a) is _corrector_options(c)  # equal options: one entry
    d = ContinuationOptions(newton=NewtonOptions(max_halvings=3), corrector_halvings=3)
    assert _corrector_options(d) is d.newton  # nothing to change
