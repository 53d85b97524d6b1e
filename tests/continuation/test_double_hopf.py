"""Double-Hopf (HH) points on Hopf curves of equilibria (bifurc.continuation.curves).

Truth: the double-Hopf normal form (Kuznetsov, *Elements of Applied Bifurcation Theory*, 3rd ed.,
2004, sec. 8.6) in polar coordinates ``r1' = r1 (mu1 - r1^2 - r2^2)``, ``r2' = r2 (mu2 - 2 r1^2 -
r2^2)``, frequencies 1 and sqrt(2): the origin's Hopf curves are ``mu1 = 0`` and ``mu2 = 0``, which
cross at the HH point (0, 0). Written in coordinates ``x = M xi + s(mu)`` (a fixed invertible ``M``,
a shift ``s`` linear in the parameters) the equilibrium moves, ``xi* = -M^-1 s(mu)``, and the
Jacobian is no longer normal, but its eigenvalues, hence the Hopf curves and the HH point, stay.
"""
import numpy as np
import sympy as sp

from bifurc import Model, run

M = np.array([[1.0, 0.3, 0.0, 0.2], [0.0, 1.0, 0.5, 0.0], [0.1, 0.0, 1.0, 0.4], [0.0, -0.2, 0.0, 1.0]])


def shift(mu1, mu2):
    return [0.5 * mu1 + 0.2 * mu2, -0.3 * mu2, 0.1 + 0 * mu1, 0.4 * mu1]


def double_hopf(name, transformed=True, coupling=-2):
    """The normal form (``coupling``: r2's coefficient of r1^2), in ``xi`` where ``transformed``."""
    xi = sp.symbols("a b c d", real=True)
    mu1, mu2 = sp.symbols("mu1 mu2", real=True)
    x = (sp.Matrix(M.tolist()) * sp.Matrix(xi) + sp.Matrix(shift(mu1, mu2))) if transformed else sp.Matrix(xi)
    x1, y1, x2, y2 = x
    r1, r2, w2 = x1 ** 2 + y1 ** 2, x2 ** 2 + y2 ** 2, sp.sqrt(2)
    F = sp.Matrix([mu1 * x1 - y1 - x1 * (r1 + r2), x1 + mu1 * y1 - y1 * (r1 + r2),
                   mu2 * x2 - w2 * y2 + x2 * (coupling * r1 - r2), w2 * x2 + mu2 * y2 + y2 * (coupling * r1 - r2)])
    rhs = (sp.Matrix(np.linalg.inv(M).tolist()) * F) if transformed else F
    return Model(name, {"a": 0.0, "b": 0.0, "c": 0.0, "d": 0.0}, {"mu1": -0.1, "mu2": -0.45},
                 dict(zip(["a", "b", "c", "d"], [sp.expand(e) for e in rhs])))


def equilibrium(mu1, mu2):
    return -np.linalg.solve(M, shift(mu1, mu2))


def test_hh_on_the_hopf_curve_of_a_moving_equilibrium():
    m = double_hopf("double_hopf_moved")
    r = run.continue_equilibria(m, "mu1", (-0.5, 0.5), params={"mu1": -0.1, "mu2": -0.45},
                                start=run.EquilibriumStart(list(equilibrium(-0.1, -0.45))),
                                second=run.SecondParameter("mu2", (-0.45, 0.55), "HB"))
    hc = r.branches[-1]
    assert np.abs(hc.u[:, -1]).max() < 1e-10                   # the whole curve on mu1 = 0
    hh, = hc.points_of("HH")
    assert abs(hh.u[-1]) < 1e-10 and abs(hh.lam) < 1e-8, (hh.u[-1], hh.lam)
    assert np.allclose(hh.state, equilibrium(hh.u[-1], hh.lam), atol=1e-10)
    assert abs(hh.data["omega"] - 1.0) < 1e-8 and abs(hh.data["omega2"] - np.sqrt(2)) < 1e-8
    assert not hc.warnings                                    # the rest's change of stability is explained


def test_a_step_landing_exactly_on_the_hh_point_is_retried():
    """From mu2 = -0.5 over (-0.5, 0.5) the steps land exactly on mu2 = 0, where the bialternate
    product has a two-dimensional kernel and the curve's bordered system is singular: the curve
    ended there ('stopped by error: Singular matrix', 3 points). A singular residual is now a
    failed correction (a shorter step)."""
    m = double_hopf("double_hopf_plain", transformed=False)
    r = run.continue_equilibria(m, "mu1", (-0.5, 0.5), params={"mu1": -0.1, "mu2": -0.5},
                                start=run.EquilibriumStart([0, 0, 0, 0]),
                                second=run.SecondParameter("mu2", (-0.5, 0.5), "HB"))
    hc = r.branches[-1]
    assert {hc.status.name, hc.status_backward.name} == {"BOUNDARY"}, (hc.message, hc.message_backward)
    assert hc.lam.min() == -0.5 and hc.lam.max() == 0.5
    hh, = hc.points_of("HH")
    assert abs(hh.lam) < 1e-8 and abs(hh.u[-1]) < 1e-12


def test_a_neutral_saddle_of_the_rest_is_not_hh():
    """The second pair replaced by a real one, eigenvalues mu2 +- 1: its sum 2 mu2 vanishes at
    mu2 = 0 (the Hopf test of the rest with it), a neutral saddle, not a double-Hopf point."""
    a, b, c, d, mu1, mu2 = sp.symbols("a b c d mu1 mu2", real=True)
    r1 = a ** 2 + b ** 2
    m = Model("hopf_and_saddle", {"a": 0.0, "b": 0.0, "c": 0.0, "d": 0.0}, {"mu1": -0.1, "mu2": -0.45},
              {"a": mu1 * a - b - a * r1, "b": a + mu1 * b - b * r1, "c": mu2 * c + d - c ** 3, "d": c + mu2 * d})
    r = run.continue_equilibria(m, "mu1", (-0.5, 0.5), params={"mu1": -0.1, "mu2": -0.45},
                                start=run.EquilibriumStart([0, 0, 0, 0]),
                                second=run.SecondParameter("mu2", (-0.45, 0.55), "HB"))
    hc = r.branches[-1]
    assert hc.lam.max() == 0.55 and not hc.points_of("HH")
