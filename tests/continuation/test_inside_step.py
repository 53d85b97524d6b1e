"""Points inside an accepted step (issue 14): Newton's start from the step's cubic Hermite interpolant
(``ContinuationOptions.interpolate_inside``), located points polished (``polish_located``), the end on
a bound corrected there (``correct_on_bound``).

Truth: the unit circle's points in closed form; the fold of u^2 + lam = 0 at lam = 0; the vesicle's
folds re-solved by scipy's ``fsolve`` on ``f = 0, det f_x = 0``.
"""
import math

import numpy as np
import pytest

import bifurc
from bifurc.continuation import PALC, ContinuationOptions, continuation
from bifurc.continuation.engine import _Walker
from bifurc.continuation.equilibria import EquilibriumProblem
from bifurc.continuation.problem import PointData
# the closed-form zero problems of the engine's tests and its fsolve fold (tests/ is importable:
# tests/conftest.py)
from continuation.test_engine import Circle, Fold
from run.test_equilibrium_steps import _fsolve_fold as _vesicle_fold_truth


def _on_circle(theta):
    """The circle's point at angle theta, (u, lam) = (cos, sin), and its unit tangent."""
    return np.array([math.cos(theta), math.sin(theta)]), np.array([-math.sin(theta), math.cos(theta)])


@pytest.mark.parametrize("theta0", [0.3, 2.0])
def test_the_hermite_start_inside_a_step_is_fourth_order_on_a_circle(theta0):
    errors = {}
    for h in (0.2, 0.1):
        zP, tP = _on_circle(theta0)
        zQ, tQ = _on_circle(theta0 + h)
        w = _Walker(Circle(), PALC(), ContinuationOptions(interpolate_inside=True))
        Q = PointData(zQ[:-1], float(zQ[-1]), np.zeros(1), np.zeros((1, 1)), np.zeros(1), tQ)
        w.step_end = (Q, h)
        # the border tP . (z - zP) = sigma cuts the unit circle at the angle asin(sigma) from P
        for frac in (0.25, 0.5, 0.8):
            sigma = frac * math.sin(h)
            truth, _ = _on_circle(theta0 + math.asin(sigma))
            start = w.inside_start(zP, tP, sigma)
            line = zP + sigma * tP
            errors.setdefault(h, []).append((np.linalg.norm(start - truth), np.linalg.norm(line - truth)))
    for h, rows in errors.items():
        for e_start, e_line in rows:
            assert e_start < 1e-3 * h ** 2 and e_start < 0.01 * e_line  # the line is O(h^2) off
    # fourth order: halving the step divides the error by ~16
    ratios = [a[0] / b[0] for a, b in zip(errors[0.2], errors[0.1])]
    assert min(ratios) > 10
    with pytest.raises(ValueError, match="interpolate_inside"):
        ContinuationOptions(interpolate_inside=1)
    with pytest.raises(ValueError, match="polish_located"):
        ContinuationOptions(polish_located="yes")
    with pytest.raises(ValueError, match="correct_on_bound"):
        ContinuationOptions(correct_on_bound=0)


def test_the_vesicles_folds_located_from_hermite_starts_do_not_depend_on_the_step_control():
    """The vesicle's two folds (T1 of issue 14) at three largest steps, located from Hermite starts and
    polished: within 1e-12 of fsolve's at each."""
    m = bifurc.load_model("vesicle")
    params = {"gamma": 0.5, "eta_in": 1.0}
    x0 = [0.3434623351133241, 0.4545593748076232]
    folds = []
    for ds_max in (0.28, 0.5, 0.7):
        o = ContinuationOptions(ds=ds_max, ds_max=ds_max, ds_min=1e-8, lam_min=1.0, lam_max=8.0, direction=0,
                                grow=2.0, hold_after_retry=True, corrector_halvings=0,
                                interpolate_inside=True, polish_located=True)
        b = continuation(EquilibriumProblem(m, "eta_in", params, x0), PALC(), o)
        lps = sorted(b.points_of("LP"), key=lambda sp: sp.lam)
        assert len(lps) == 2
        folds.append(lps)
    for lps in folds:
        for sp in lps:
            z = _vesicle_fold_truth(m, sp, {"gamma": 0.5})
            assert abs(sp.lam - z[-1]) < 1e-12 and np.max(np.abs(sp.u - z[:-1])) < 1e-11


def test_a_point_located_next_to_the_steps_start_is_polished():
    """u^2 + lam = 0 (fold at lam = 0) from P = (8e-6, -6.4e-11) along its tangent: the fold is
    sigma = 8e-6 into the step, where the line's prediction already has the residual sigma^2 = 6.4e-11
    below the corrector's tolerance (1e-10) and is taken as it is, 6.4e-11 off in lam; polished, the
    located fold is at lam = 0 to rounding."""
    uP = 8e-6
    zP = np.array([uP, -uP ** 2])
    tP = np.array([-1.0, 2 * uP]) / math.hypot(1.0, 2 * uP)  # towards the fold (u decreasing)
    tQ = np.array([-1.0, -2 * uP]) / math.hypot(1.0, 2 * uP)  # at Q = (-uP, -uP^2)
    lams = {}
    for polish in (False, True):
        w = _Walker(Fold(), PALC(), ContinuationOptions(polish_located=polish))
        sig, pt, ok = w.locate(zP, tP, 2 * uP, lambda p: float(p.tangent[-1]), float(tP[-1]), float(tQ[-1]))
        assert ok and abs(pt.u[0] ** 2 + pt.lam) <= 1e-10
        lams[polish] = pt.lam
    assert abs(lams[False]) > 1e-11  # the corrector's tolerance alone
    assert abs(lams[True]) < 1e-15


def test_a_step_over_the_bound_ends_on_it_in_one_correction():
    """The unit circle from (u, lam) = (1, 0) up to lam_max = 0.5: the end is (sqrt(3)/2, 1/2). Corrected
    with lam held on the bound it is there exactly, at one correction; the root finder on the step's
    arclength takes several and stops within its tolerance of it."""
    calls = {"n": 0}

    class Counted(Circle):
        def residual_jacobian(self, u, lam):
            calls["n"] += 1
            return super().residual_jacobian(u, lam)

    ends, evaluations = {}, {}
    for on_bound in (False, True):
        calls["n"] = 0
        b = continuation(Counted(), options=ContinuationOptions(ds=0.2, ds_max=0.2, lam_max=0.5, direction=1,
                                                                interpolate_inside=True, correct_on_bound=on_bound))
        assert b.status.name == "BOUNDARY"
        ends[on_bound], evaluations[on_bound] = (b.u[-1, 0], b.lam[-1]), calls["n"]
        assert abs(b.lam[-1] - 0.5) < 1e-9 and abs(b.u[-1, 0] - math.sqrt(0.75)) < 1e-9
    assert ends[True][1] == 0.5 and abs(ends[True][0] - math.sqrt(0.75)) < 1e-15
    assert evaluations[True] < evaluations[False]
