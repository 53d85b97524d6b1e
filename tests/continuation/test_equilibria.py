"""Equilibrium continuation against closed forms and an independent normal-form computation."""
import numpy as np
import pytest
import sympy as sp
from scipy.optimize import brentq

import bifurc
from bifurc import Model
from bifurc.continuation import ContinuationOptions, switch_branch
from bifurc.continuation.equilibria import EquilibriumProblem, continue_equilibrium


def gh_lyapunov(model, x0, p):
    """l1 from the Guckenheimer-Holmes planar formula (GH 1983, eq. 3.4.11), by sympy.

    Coordinates x = x0 + q z + conj(q z) (Kuznetsov's scaling, |q| = 1), so
    that l1 = a / omega with a the GH coefficient (Kuznetsov 2004, sec. 3.5).
    Independent of bifurc.continuation.normal_forms.
    """
    xs = model.state_symbols
    subs = dict(zip(model.param_symbols, p))
    F = sp.Matrix(model.equations).subs(subs)
    J = np.array(F.jacobian(xs).subs(dict(zip(xs, x0))), dtype=float)
    ev, V = np.linalg.eig(J)
    k = int(np.argmax(ev.imag))
    w, q = ev[k].imag, V[:, k] / np.linalg.norm(V[:, k])
    P = 2 * np.column_stack([q.real, -q.imag])
    X, Y = sp.symbols("X Y", real=True)
    f, g = sp.Matrix(np.linalg.inv(P)) * F.subs(dict(zip(xs, sp.Matrix(x0) + sp.Matrix(P) * sp.Matrix([X, Y]))))
    d = lambda e, *v: float(sp.diff(e, *v).subs({X: 0, Y: 0}))
    a = (d(f, X, X, X) + d(f, X, Y, Y) + d(g, X, X, Y) + d(g, Y, Y, Y)) / 16 + (
        d(f, X, Y) * (d(f, X, X) + d(f, Y, Y)) - d(g, X, Y) * (d(g, X, X) + d(g, Y, Y))
        - d(f, X, X) * d(g, X, X) + d(f, Y, Y) * d(g, Y, Y)) / (16 * w)
    return a / w, w


@pytest.mark.parametrize("A", [1.0, 2.0])
def test_brusselator_hopf_at_1_plus_A2_supercritical(A):
    m = bifurc.load_model("brusselator")
    b = continue_equilibrium(m, "B", {"A": A, "B": 1.0}, x0=[A, 1 / A], lam_range=(0.5, 2 + A * A))
    # the equilibrium is (A, B/A) all along
    assert np.allclose(b.state[:, 0], A, atol=1e-9) and np.allclose(b.state[:, 1], b.lam / A, atol=1e-9)
    hb = b.points_of("HB")
    assert len(hb) == 1
    assert hb[0].lam == pytest.approx(1 + A * A, abs=1e-9)
    assert hb[0].data["omega"] == pytest.approx(A, rel=1e-8)
    l1_gh, _ = gh_lyapunov(m, [A, (1 + A * A) / A], [A, 1 + A * A])
    assert hb[0].data["l1"] == pytest.approx(l1_gh, rel=1e-7)
    assert hb[0].data["l1"] < 0 and hb[0].data["criticality"] == "supercritical"
    # stable below the Hopf point, unstable above
    assert np.all(b.stable == (b.lam < 1 + A * A))
    assert b.points_of("LP") == [] and b.points_of("BP") == []


def test_lorenz_pitchfork_and_subcritical_hopf():
    m = bifurc.load_model("lorenz")
    opts = ContinuationOptions(direction=0, lam_min=0.0, lam_max=30.0, ds=0.05, ds_max=0.5)
    prob = EquilibriumProblem(m, "rho", {"rho": 0.5}, x0=[0, 0, 0])
    from bifurc.continuation import continuation
    origin = continuation(prob, options=opts)
    assert np.allclose(origin.state, 0, atol=1e-12)
    bps = origin.points_of("BP")
    assert len(bps) == 1 and bps[0].lam == pytest.approx(1.0, abs=1e-10)
    assert np.all(origin.stable == (origin.lam < 1))
    c = switch_branch(prob, bps[0], options=opts)
    beta = 8 / 3
    # C+- : x = y = +-sqrt(beta (rho - 1)), z = rho - 1
    assert np.allclose(c.state[:, 0] ** 2, beta * (c.lam - 1), atol=1e-8)
    assert np.allclose(c.state[:, 2], c.lam - 1, atol=1e-8)
    hbs = c.points_of("HB")
    assert len(hbs) == 2  # one on C+, one on C-
    for hb in hbs:
        assert hb.lam == pytest.approx(470 / 19, abs=1e-9)
        assert hb.data["l1"] > 0 and hb.data["criticality"] == "subcritical"
    # characteristic polynomial s^3 + (sigma+beta+1) s^2 + beta (sigma+rho) s + 2 beta sigma (rho-1)
    # at s = i omega: omega^2 = beta (sigma + rho_H)
    assert hbs[0].data["omega"] == pytest.approx(np.sqrt(beta * (10 + 470 / 19)), rel=1e-8)


def test_neutral_saddle_is_not_a_hopf_point():
    x, y, lam = sp.symbols("x y lam", real=True)
    m = Model("neutral_saddle", {"x": 0.0, "y": 0.0}, {"lam": -0.5},
              {"x": (lam + 1) * x + y ** 2, "y": (lam - 1) * y + x ** 2})
    b = continue_equilibrium(m, "lam", lam_range=(-0.5, 0.5))
    # lam1 + lam2 = 2 lam changes sign at lam = 0 with real eigenvalues +-1
    assert b.points_of("HB") == []
    assert np.allclose(b.state, 0, atol=1e-12)


def test_vesicle_hopf_just_beyond_fold_is_found():
    """The AUTO-07p example: at gamma = 0.75 a Hopf point lies 0.0015 beyond a fold."""
    m = bifurc.load_model("vesicle")
    b = continue_equilibrium(m, "eta_in", {"eta_in": 1.0, "gamma": 0.75}, x0=[0.33, 0.5],
                             lam_range=(0.5, 12), ds_max=0.5)
    hb = b.points_of("HB")
    lps = b.points_of("LP")
    assert len(hb) == 1 and len(lps) == 2
    p = hb[0].params
    J = m.jacobian(hb[0].state, p)
    assert np.max(np.abs(m.rhs(hb[0].state, p))) < 1e-9
    assert abs(np.trace(J)) < 1e-8 and np.linalg.det(J) > 0  # a Hopf point of a planar flow
    dist = min(abs(hb[0].lam - lp.lam) for lp in lps)
    assert 0.001 < dist < 0.002
    for lp in lps:
        J = m.jacobian(lp.state, lp.params)
        assert abs(np.linalg.det(J)) < 1e-7 * np.linalg.norm(J) ** 2


def test_vesicle_tank_treading_fold_tends_to_eta_c():
    """As gamma -> 0 the shape sits at the bending minimum and the TT fold is B(alpha_min, eta_c) = 1."""
    force = lambda a: 30 * a - 820 * a ** 5 - 1.7 / np.sqrt(0.356 - a) + 1.7 / np.sqrt(0.356)
    a = brentq(force, 0.2, 0.35)
    f0, f1 = (1 - a * a) / (1 + a * a), 2 * a / (1 - a * a)
    f2 = 0.3185 + 0.6 * a ** 2 + 14 * a ** 6 + np.exp(124 * (a - 0.39))
    eta_c = brentq(lambda e: f0 * (f1 + 1 / (f1 * (1 + f2 * (e - 1)))) - 1, 1, 20)
    assert eta_c == pytest.approx(5.27, abs=0.005)  # the paper's value
    m = bifurc.load_model("vesicle")
    errs = []
    for g in (0.01, 0.001):
        b = continue_equilibrium(m, "eta_in", {"eta_in": 1.0, "gamma": g}, x0=[0.33, 0.5],
                                 lam_range=(0.5, 12), ds_max=0.5)
        lps = b.points_of("LP")
        assert len(lps) == 1
        errs.append(abs(lps[0].lam - eta_c))
    assert errs[1] < 1e-6 and errs[1] < errs[0] / 10


def test_linear_centre_hopf_is_degenerate_not_supercritical():
    """van der Pol at mu = 0 is a linear centre: l1 = -mu/8 vanishes with mu, so the l1 computed at the
    located Hopf point is rounding (~1e-17) and its sign means nothing. It used to be printed
    'supercritical'; the point is reported degenerate instead."""
    m = bifurc.load_model("vanderpol")
    br = continue_equilibrium(m, "mu", {"mu": -1.0}, np.zeros(2), lam_range=(-1.0, 1.0))
    hb = [s for s in br.special_points if s.kind == "HB"]
    assert len(hb) == 1 and abs(hb[0].lam) < 1e-10
    assert abs(hb[0].data["l1"]) < 1e-12
    assert hb[0].data["criticality"].startswith("degenerate")


@pytest.mark.parametrize("name, param, x", [("vesicle", "eta_in", [0.34, 0.45]), ("vesicle", "gamma", [0.3, 0.2]),
                                            ("lorenz", "rho", [1.5, -0.7, 20.0]), ("lorenz", "beta", [0.1, 2.0, 3.0])])
def test_residual_jacobian_rows_are_the_arrays_bit_for_bit(name, param, x):
    """The rows corrector's lists (f and [f_x, f_lam] picked out of the generated function's list)
    are residual_jacobian's arrays entry for entry, for every continuation parameter's column."""
    m = bifurc.load_model(name)
    prob = EquilibriumProblem(m, param, None, x)
    lam = 0.7 * float(prob.lam0) + 0.1
    F, rows = prob.residual_jacobian_rows(list(x), lam)
    F_a, Ju, Jl = prob.residual_jacobian(np.array(x), lam)
    assert F == F_a.tolist() and all(type(r) is list for r in rows)
    assert rows == np.column_stack([Ju, Jl]).tolist()
    # and against the model's separate J and Jp, which know nothing of the fused function's layout
    # (their own subexpressions: equal to rounding)
    J, Jp = prob.jacobian(np.array(x), lam)
    assert np.allclose(np.column_stack([J, Jp]), np.array(rows), rtol=1e-13, atol=1e-15)


def test_domain_violation_of_lists_is_that_of_arrays():
    """Model.domain_violation(checked=True) on the floats themselves (lists, what the equilibrium
    problem passes now) says what it says on arrays: inside, outside the domain, not finite."""
    m = bifurc.load_model("vesicle")
    p = m.param_vector({"gamma": 0.5, "eta_in": 1.0})
    states = [[0.3, 0.4], [0.36, 0.4], [-0.36, 0.1], [0.2, float("nan")], [float("inf"), 0.0], [0.0, 0.0]]
    seen = set()
    for x in states:
        why = m.domain_violation(np.array(x), p, checked=True)
        assert m.domain_violation(x, p.tolist(), checked=True) == why
        assert m.domain_violation(x, p, checked=True) == why == m.domain_violation(np.array(x), p)
        seen.add(why if why is None else why.split()[0])
    assert seen == {None, "left", "state"}  # every kind of answer was checked
    prob = EquilibriumProblem(m, "eta_in", {"gamma": 0.5, "eta_in": 1.0}, [0.3, 0.4])
    assert prob.domain_violation(np.array([0.3, 0.4]), 1.5) is None
    assert prob.domain_violation(np.array([0.36, 0.4]), 1.5).startswith("left the domain")
