"""A Hopf test's sign change between two points whose eigenvalues are all real with the same stability
counts is a neutral saddle (``EquilibriumProblem.may_cross``): not located only to be rejected.

Truth: the eigenvalues given at the two ends (a saddle's +-mu, a node turning from stable to unstable,
a complex pair); the vesicle's T1 branch, whose saddle branch between its folds crosses trace = 0 with
real eigenvalues (its special points with and without the shortcut, and no HB among them).
"""
import numpy as np

import bifurc
from bifurc.continuation import PALC, ContinuationOptions, continuation
from bifurc.continuation.equilibria import EquilibriumProblem
from bifurc.continuation.problem import PointData


def _point(eigenvalues):
    pt = PointData(np.zeros(2), 0.0, np.zeros(2), np.zeros((2, 2)), np.zeros(2), np.array([0.0, 0.0, 1.0]))
    pt.eigenvalues = np.asarray(eigenvalues, complex)
    return pt


def test_a_hopf_test_crossing_between_real_saddles_cannot_be_a_hopf_point():
    p = EquilibriumProblem(bifurc.load_model("vanderpol"), "mu", {"mu": 0.0}, [0.0, 0.0])
    saddle_a, saddle_b = _point([-2.0, 1.0]), _point([-1.0, 2.0])  # trace -1 -> +1, one unstable at both
    assert not p.may_cross("HB", saddle_a, saddle_b)
    # a node from stable to unstable (counts 0 -> 2): a Hopf point may lie between (through a complex pair)
    assert p.may_cross("HB", _point([-1.0, -2.0]), _point([1.0, 2.0]))
    # a complex pair at either end: located as before
    assert p.may_cross("HB", _point([-0.1 + 1j, -0.1 - 1j]), saddle_b)
    assert p.may_cross("HB", saddle_a, _point([0.1 + 1j, 0.1 - 1j]))
    assert p.may_cross("LP", saddle_a, saddle_b)  # only the Hopf test


def test_the_vesicles_neutral_saddle_is_not_located():
    m = bifurc.load_model("vesicle")
    params = {"gamma": 0.5, "eta_in": 1.0}
    x0 = [0.3434623351133241, 0.4545593748076232]
    runs = {}
    for shortcut in (True, False):
        prob = EquilibriumProblem(m, "eta_in", params, x0)
        count = {"n": 0}
        rj = prob.residual_jacobian

        def counted(u, lam, rj=rj, count=count):
            count["n"] += 1
            return rj(u, lam)
        prob.residual_jacobian = counted
        if not shortcut:
            prob.may_cross = lambda kind, a, b: True
        o = ContinuationOptions(ds=0.7, ds_max=0.7, ds_min=1e-8, lam_min=1.0, lam_max=8.0, direction=0, grow=2.0,
                                hold_after_retry=True, corrector_halvings=0, interpolate_inside=True)
        runs[shortcut] = continuation(prob, PALC(), o), count["n"]
    (fast, n_fast), (slow, n_slow) = runs[True], runs[False]
    assert [sp.kind for sp in fast.special_points] == [sp.kind for sp in slow.special_points] == ["EP", "LP", "LP", "EP"]
    for a, b in zip(fast.special_points, slow.special_points):
        assert a.lam == b.lam and np.array_equal(a.u, b.u)
    assert len(fast) == len(slow) and n_fast < n_slow
