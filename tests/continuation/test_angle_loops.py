"""Issue 10 item 2: loops of equilibria and of map fixed points on angles close after one turn.

Truth: the circle map x -> x + Omega - K/(2 pi) sin(2 pi x) has fixed points where
Omega = K/(2 pi) sin(2 pi x): folds at Omega = +-K/(2 pi); Adler's psi' = nu - K sin psi
has equilibria where nu = K sin psi: folds at nu = +-K; the period-3 folds of the circle
map are solved here independently (scipy fsolve on f^3(x) = x + 1, (f^3)'(x) = 1).
"""
import numpy as np
import pytest
from scipy.optimize import fsolve

import bifurc
from bifurc.continuation import PALC, ContinuationOptions, continuation
from bifurc.continuation.equilibria import EquilibriumProblem
from bifurc.maps.fixed_points import MapFixedPointProblem, map_fixed_point
from bifurc.results import Status


def _folds(branch):
    return sorted(sp.lam for sp in branch.special_points if sp.kind == "LP")


def test_adler_equilibria_close_with_each_fold_once():
    m = bifurc.load_model("adler")
    prob = EquilibriumProblem(m, "nu", {"nu": 0.0, "K": 1.0}, [0.0])
    br = continuation(prob, PALC(), ContinuationOptions(direction=0, lam_min=-2.0, lam_max=2.0, max_points=2000))
    assert br.status == Status.CLOSED
    assert np.allclose(_folds(br), [-1.0, 1.0], atol=1e-9)


def test_circle_map_fixed_points_close_with_each_fold_once():
    m = bifurc.load_model("circle_map")
    K = 0.5
    prob = MapFixedPointProblem(m, "Omega", {"Omega": 0.0, "K": K}, [0.0])
    br = continuation(prob, PALC(), ContinuationOptions(direction=0, lam_min=-0.2, lam_max=0.2, max_points=4000))
    assert br.status == Status.CLOSED
    assert len(br.lam) < 200
    assert np.allclose(_folds(br), [-K / (2 * np.pi), K / (2 * np.pi)], atol=1e-9)


def _period3_folds(K):
    def f(x, om):
        return x + om - K / (2 * np.pi) * np.sin(2 * np.pi * x)

    def eqs(z):
        x, om = z
        x1 = f(x, om)
        x2 = f(x1, om)
        d = np.prod([1 - K * np.cos(2 * np.pi * y) for y in (x, x1, x2)])
        return [f(x2, om) - x - 1, d - 1]
    out = set()
    for x0 in np.linspace(-0.5, 0.5, 13):
        for om0 in (0.338, 0.354):
            z, _, ok, _ = fsolve(eqs, [x0, om0], full_output=True, xtol=1e-14)
            if ok == 1 and 0.3 < z[1] < 0.4:
                out.add(round(z[1], 10))
    return sorted(out)


@pytest.mark.parametrize("x0", [-0.2, -0.45, 0.27, 0.5])
def test_circle_map_period3_loop_reports_each_fold_once(x0):
    m = bifurc.load_model("circle_map")
    p = {"Omega": 0.34, "K": 0.8}
    fp = map_fixed_point(m, [x0], p, period=3, winding=[1])
    assert fp.converged
    prob = MapFixedPointProblem(m, "Omega", p, fp.x, period=3, winding=[1])
    br = continuation(prob, PALC(), ContinuationOptions(direction=0, lam_min=0.3, lam_max=0.4))
    assert br.status == Status.CLOSED
    truth = _period3_folds(0.8)
    assert len(truth) == 2
    assert np.allclose(_folds(br), truth, atol=1e-9)
