"""A test function exactly 0 at an accepted point (a point that landed on the special point to rounding):
the crossing is there where the test's sign changes between the points beside it, and nothing where it
only touches 0.

Truth: ``lam`` and ``lam^2`` on a line of solutions whose steps land on lam = 0 exactly; van der Pol's
Hopf point at mu = 0 (the trace of its Jacobian is mu).
"""
import numpy as np
import pytest

import bifurc
from bifurc.continuation import ContinuationOptions, ZeroProblem, continuation
from bifurc.continuation.equilibria import EquilibriumProblem


class Line(ZeroProblem):
    """u = 0 for every lam (tangent (0, 1): steps land on lam = -1 + k ds exactly); tests ``lam`` (a sign
    change at lam = 0) and ``lam^2`` (a zero that touches 0 without changing sign)."""
    n = 1
    u0 = [0.0]
    lam0 = -1.0
    test_names = ("ZC", "ZT")
    engine_tests = ()

    def residual(self, u, lam):
        return np.array([u[0]])

    def jacobian(self, u, lam):
        return np.array([[1.0]]), np.array([0.0])

    def test_functions(self, pt):
        return np.array([pt.lam, pt.lam ** 2])


def test_a_test_exactly_zero_at_a_point_is_the_crossing_there_where_its_sign_changes():
    b = continuation(Line(), options=ContinuationOptions(ds=0.25, ds_min=0.25, ds_max=0.25, lam_min=-1, lam_max=1,
                                                         check_counts=False))
    assert 0.0 in b.lam.tolist()  # a point on the zero itself
    assert [(sp.kind, sp.lam) for sp in b.special_points if sp.kind != "EP"] == [("ZC", 0.0)]


def test_van_der_pols_hopf_point_is_found_where_a_point_lands_on_it():
    """From mu = -1 by steps of 0.2 a point lands on mu = -6e-17, where the computed eigenvalues are +-i
    exactly (Hopf test 0.0): the Hopf point is there (mu = 0: the trace), not lost with a warning
    about unexplained eigenvalue counts."""
    m = bifurc.load_model("vanderpol")
    b = continuation(EquilibriumProblem(m, "mu", {"mu": -1.0}, [0.0, 0.0]),
                     options=ContinuationOptions(ds=0.2, ds_max=0.2, lam_min=-1, lam_max=1, direction=1))
    assert np.min(np.abs(b.lam)) < 1e-15
    hb, = b.points_of("HB")
    assert abs(hb.lam) < 1e-15 and hb.data["omega"] == pytest.approx(1.0, rel=1e-12)
    assert not b.warnings
