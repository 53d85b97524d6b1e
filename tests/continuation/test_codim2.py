"""Fold and Hopf curves against normal forms with known codim-2 points, and the vesicle."""
import numpy as np
import pytest
import sympy as sp

import bifurc
from bifurc import Model
from bifurc.continuation import ContinuationOptions, continuation
from bifurc.continuation.codim2 import FoldCurveProblem, HopfCurveProblem, bialternate, continue_codim2
from bifurc.continuation.equilibria import continue_equilibrium


def test_bialternate_eigenvalues_are_pair_sums():
    A = np.random.default_rng(1).normal(size=(4, 4))
    ev = np.linalg.eigvals(A)
    sums = np.array([ev[i] + ev[j] for i in range(4) for j in range(i + 1, 4)])
    got = np.linalg.eigvals(bialternate(A))
    key = lambda z: (round(z.real, 9), round(z.imag, 9))
    assert np.allclose(sorted(got, key=key), sorted(sums, key=key), atol=1e-10)


def _cusp():
    x, b1, b2 = sp.symbols("x b1 b2", real=True)
    return Model("cusp", {"x": 1.0}, {"b1": 0.0, "b2": 1.0}, {"x": b1 + b2 * x - x ** 3})


def test_cusp_normal_form():
    m = _cusp()
    b = continue_equilibrium(m, "b1", {"b1": 0.0, "b2": 1.0}, x0=[1.0], lam_range=(-1, 1))
    lps = b.points_of("LP")
    assert sorted(lp.lam for lp in lps) == pytest.approx([-2 / 3 ** 1.5, 2 / 3 ** 1.5], abs=1e-10)
    c = continue_codim2(m, lps[0], "b1", "b2", first_range=(-1, 1),
                        options=ContinuationOptions(direction=0, lam_min=-0.5, lam_max=1.0, ds=0.01, ds_max=0.05))
    b1, b2 = c.param("b1"), c.param("b2")
    assert np.allclose(27 * b1 ** 2, 4 * b2 ** 3, atol=1e-9)  # the fold curve of the cusp
    cps = c.points_of("CP")
    assert len(cps) == 1
    assert abs(cps[0].params[0]) < 1e-9 and abs(cps[0].params[1]) < 1e-6


def _bautin():
    x, y, b1, b2 = sp.symbols("x y b1 b2", real=True)
    r2 = x ** 2 + y ** 2
    return Model("bautin", {"x": 0.0, "y": 0.0}, {"b1": -0.5, "b2": -1.0},
                 {"x": b1 * x - y + b2 * x * r2 - x * r2 ** 2, "y": x + b1 * y + b2 * y * r2 - y * r2 ** 2})


def test_bautin_normal_form():
    """z' = (b1 + i) z + b2 z|z|^2 - z|z|^4: Hopf at b1 = 0, l1 = 2 b2, GH at b2 = 0.

    l1 = 2 b2 in Kuznetsov's scaling: x = q w + conj(q w) with |q| = 1 gives z = sqrt(2) w,
    so the cubic coefficient of w is 2 b2 and omega = 1.
    """
    m = _bautin()
    b = continue_equilibrium(m, "b1", {"b1": -0.5, "b2": -1.0}, x0=[0, 0], lam_range=(-0.5, 0.5))
    hb = b.points_of("HB")
    assert len(hb) == 1 and abs(hb[0].lam) < 1e-10
    assert hb[0].data["l1"] == pytest.approx(-2.0, rel=1e-9)
    c = continue_codim2(m, hb[0], "b1", "b2", first_range=(-1, 1),
                        options=ContinuationOptions(direction=0, lam_min=-1.0, lam_max=1.0, ds=0.01, ds_max=0.1))
    assert np.allclose(c.param("b1"), 0, atol=1e-10)
    assert c.param("b2").min() == pytest.approx(-1) and c.param("b2").max() == pytest.approx(1)
    gh = c.points_of("GH")
    assert len(gh) == 1 and abs(gh[0].params[1]) < 1e-9
    assert np.allclose(c.meta["l1"], 2 * c.param("b2"), atol=1e-8)


def _bt(s=-1.0):
    x, y, b1, b2 = sp.symbols("x y b1 b2", real=True)
    return Model("bt", {"x": 0.5, "y": 0.0}, {"b1": -0.25, "b2": -1.0},
                 {"x": y, "y": b1 + b2 * x + x ** 2 + s * x * y})


def test_bogdanov_takens_normal_form():
    """x' = y, y' = b1 + b2 x + x^2 - x y: fold b1 = b2^2/4, Hopf b1 = 0 (b2 < 0), BT at the origin."""
    m = _bt()
    b = continue_equilibrium(m, "b1", {"b1": -0.25, "b2": -1.0}, x0=[0.5 + np.sqrt(0.5), 0], lam_range=(-1, 1))
    lp = b.points_of("LP")[0]
    assert lp.lam == pytest.approx(0.25, abs=1e-10)
    hb = b.points_of("HB")[0]
    assert hb.lam == pytest.approx(0.0, abs=1e-10)
    opts = ContinuationOptions(direction=0, lam_min=-1.0, lam_max=1.0, ds=0.01, ds_max=0.1)
    fold = continue_codim2(m, lp, "b1", "b2", options=opts, first_range=(-1, 1))
    assert np.allclose(fold.param("b1"), fold.param("b2") ** 2 / 4, atol=1e-9)
    hopf = continue_codim2(m, hb, "b1", "b2", options=opts, first_range=(-1, 1))
    assert np.allclose(hopf.param("b1"), 0, atol=1e-9)
    for curve in (fold, hopf):
        bts = curve.points_of("BT")
        assert len(bts) == 1
        assert np.max(np.abs(bts[0].params)) < 1e-8
    # the Hopf curve goes on as a neutral-saddle curve for b2 > 0 (kappa < 0)
    assert np.all((hopf.meta["kappa"] > 0) == (hopf.param("b2") < 0))


def _end_at(problem, g_end):
    """Continue a curve problem up to lam = g_end; the EP there is located on the bound."""
    br = continuation(problem, options=ContinuationOptions(
        direction=1 if g_end > problem.lam0 else -1, lam_min=min(problem.lam0, g_end) - 1e-12,
        lam_max=max(problem.lam0, g_end), ds=0.01, ds_max=0.1))
    ep = br.special_points[-1]
    assert ep.kind == "EP" and ep.lam == pytest.approx(g_end, abs=1e-10)
    return ep


def test_vesicle_fold_and_hopf_curves():
    m = bifurc.load_model("vesicle")
    opts = ContinuationOptions(direction=0, lam_min=0.05, lam_max=3.0, ds=0.01, ds_max=0.1)
    b = continue_equilibrium(m, "eta_in", {"eta_in": 1.0, "gamma": 0.05}, x0=[0.33, 0.5],
                             lam_range=(0.5, 12), ds_max=0.5)
    lp = b.points_of("LP")[0]
    fold = continue_codim2(m, lp, "eta_in", "gamma", options=opts, first_range=(0.5, 12))
    b = continue_equilibrium(m, "eta_in", {"eta_in": 1.0, "gamma": 1.0}, x0=[0.33, 0.5],
                             lam_range=(0.5, 12), ds_max=0.5)
    hb = b.points_of("HB")[0]
    hopf = continue_codim2(m, hb, "eta_in", "gamma", options=opts, first_range=(0.5, 12))
    # every point: an equilibrium with det J = 0 (fold) / trace J = 0 (Hopf)
    for curve, test in ((fold, np.linalg.det), (hopf, np.trace)):
        for x, p in zip(curve.state, curve.params):
            J = m.jacobian(x, p)
            assert np.max(np.abs(m.rhs(x, p))) < 1e-9
            assert abs(test(J)) < 1e-8
    assert hopf.param("gamma").max() == pytest.approx(3.0)
    # BT found independently on both curves
    bt_f, bt_h = fold.points_of("BT"), hopf.points_of("BT")
    assert len(bt_f) == 1 and len(bt_h) == 1
    assert np.allclose(bt_f[0].params, bt_h[0].params, atol=1e-8)
    assert len(fold.points_of("CP")) == 1
    # second method: one-parameter continuations at fixed gamma locate the same fold and Hopf points
    for g, kind, start in ((0.5, "LP", lp), (2.0, "HB", hb)):
        cls = FoldCurveProblem if kind == "LP" else HopfCurveProblem
        ep = _end_at(cls(m, "eta_in", "gamma", start.params, start.state, (0.5, 12)), g)
        one = continue_equilibrium(m, "eta_in", {"eta_in": 1.0, "gamma": g}, x0=[0.33, 0.5],
                                   lam_range=(0.5, 12), ds_max=0.5)
        pts = one.points_of(kind)
        assert min(abs(p.lam - ep.params[0]) for p in pts) < 1e-8


def test_zero_hopf_on_fold_and_hopf_curves():
    """x' = b1 - x^2, (y, z) a focus with real part b2 + x: fold b1 = 0, Hopf b1 = b2^2; ZH at the origin."""
    x, y, z, b1, b2 = sp.symbols("x y z b1 b2", real=True)
    m = Model("zh", {"x": 0.5, "y": 0.0, "z": 0.0}, {"b1": 0.25, "b2": -0.2},
              {"x": b1 - x ** 2, "y": (b2 + x) * y - z, "z": y + (b2 + x) * z})
    opts = ContinuationOptions(direction=0, lam_min=-0.5, lam_max=0.5, ds=0.01, ds_max=0.05)
    b = continue_equilibrium(m, "b1", {"b1": 0.25, "b2": -0.2}, x0=[0.5, 0, 0], lam_range=(-0.5, 0.5))
    hb = b.points_of("HB")[0]
    assert hb.lam == pytest.approx(0.04, abs=1e-10)
    lp = b.points_of("LP")[0]
    assert lp.lam == pytest.approx(0.0, abs=1e-10)
    fold = continue_codim2(m, lp, "b1", "b2", options=opts, first_range=(-1, 1))
    assert np.allclose(fold.param("b1"), 0, atol=1e-10)
    zh = fold.points_of("ZH")
    assert len(zh) == 1 and abs(zh[0].params[1]) < 1e-9
    hopf = continue_codim2(m, hb, "b1", "b2", options=opts, first_range=(-1, 1))
    # Hopf: b2 + x = 0 on x = +-sqrt(b1), so b1 = b2^2
    assert np.allclose(hopf.param("b1"), hopf.param("b2") ** 2, atol=1e-9)
    zh = hopf.points_of("ZH")
    assert len(zh) == 1 and np.max(np.abs(zh[0].params)) < 1e-6


def test_the_bialternate_form_contracts_to_the_bialternate_product():
    # sum_ij K_ij D_ij = w^T (2 D (.) I) v for every D: checked against the product itself, and for
    # n = 2 against its closed form 2 D (.) I = [[tr D]]
    from bifurc.continuation.defining import bialternate, bialternate_form
    rng = np.random.default_rng(5)
    for n in (2, 3, 4, 5):
        m = n * (n - 1) // 2
        for _ in range(10):
            D = rng.standard_normal((n, n))
            w, v = rng.standard_normal(m), rng.standard_normal(m) + 1j * rng.standard_normal(m)
            K = bialternate_form(w, v, n)
            assert abs(np.sum(K * D) - w @ bialternate(D) @ v) < 1e-12 * (1 + abs(w @ bialternate(D) @ v))
    D = rng.standard_normal((2, 2))
    assert abs(np.sum(bialternate_form([2.0], [3.0], 2) * D) - 6.0 * np.trace(D)) < 1e-14


def test_the_bialternate_forms_python_sums_are_np_add_at_bit_for_bit():
    """Real borders of a few states take the sums on Python floats: the same K as np.add.at's,
    bit for bit (signs of zeros too), for every n where they are taken, and against the product
    itself for real w and v (the other test's v is complex: np.add.at's path)."""
    import math
    from bifurc.continuation.defining import _SMALL_TERMS, _bialternate_form_at, _bialternate_terms, \
        bialternate, bialternate_form
    rng = np.random.default_rng(17)
    sizes = [n for n in range(2, 8) if len(_bialternate_terms(n)) <= _SMALL_TERMS]
    assert sizes == [2, 3, 4]
    for n in sizes:
        m = n * (n - 1) // 2
        for k in range(200):
            w, v = rng.standard_normal(m), rng.standard_normal(m)
            if k % 4 == 1:
                w[rng.integers(m)] = -0.0
            elif k % 4 == 2:
                v = np.where(rng.random(m) < 0.5, -0.0, v)
            elif k % 4 == 3:
                w, v = np.round(w * 4) / 4, np.round(v * 4) / 4  # exact cancellations in the sums
            K, K_at = bialternate_form(w, v, n), _bialternate_form_at(w, v, n)
            assert K.dtype == K_at.dtype == float and K.shape == K_at.shape == (n, n)
            assert [math.copysign(1.0, x) for x in K.ravel()] == [math.copysign(1.0, x) for x in K_at.ravel()]
            assert K.tolist() == K_at.tolist()
            D = rng.standard_normal((n, n))
            ref = w @ bialternate(D) @ v
            assert abs(np.sum(K * D) - ref) < 1e-12 * (1 + abs(ref))


def test_the_runs_longer_default_curve_steps_still_find_the_codimension_two_points():
    """continue_equilibria's fold and Hopf curves step up to a quarter of the second range by default
    (run.equilibria.CURVE_DS_MAX): the cusp, Bogdanov-Takens and Bautin points of the normal forms
    are still found, where the closed forms put them."""
    from bifurc import run

    x, y, b1, b2 = sp.symbols("x y b1 b2", real=True)
    cusp = _cusp()
    r = run.continue_equilibria(cusp, "b1", (-1, 1), params={"b1": 0.0, "b2": 1.0},
                                start=run.EquilibriumStart(guess=[1.0]),
                                second=run.SecondParameter("b2", (-0.5, 1.0), "LP"))
    c = r.diagram.branches[1]
    assert np.allclose(27 * c.param("b1") ** 2, 4 * c.param("b2") ** 3, atol=1e-9)
    cp, = c.points_of("CP")
    assert abs(cp.params[0]) < 1e-9 and abs(cp.params[1]) < 1e-6
    bt = Model("bt", {"x": 0.0, "y": 0.0}, {"b1": -0.1, "b2": -0.2}, {"x": y, "y": b1 + b2 * x + x ** 2 - x * y})
    r = run.continue_equilibria(bt, "b1", (-0.5, 0.5), params={"b1": -0.1, "b2": -0.2},
                                start=run.EquilibriumStart(guess=[0.4, 0.0]),
                                second=run.SecondParameter("b2", (-0.5, 0.5), "LP"))
    c = r.diagram.branches[1]
    assert np.allclose(c.param("b1"), c.param("b2") ** 2 / 4, atol=1e-9)  # the fold curve b2^2 = 4 b1
    bts = c.points_of("BT")
    assert len(bts) == 1 and np.max(np.abs(bts[0].params[:2])) < 1e-7
    # Bautin: r' = r (b1 + b2 r^2 - r^4) in Cartesian form; Hopf curve b1 = 0, GH at b2 = 0 (l1 ~ b2)
    b1_, b2_ = sp.symbols("b1 b2", real=True)
    rr = x ** 2 + y ** 2
    bautin = Model("bautin", {"x": 0.0, "y": 0.0}, {"b1": -0.5, "b2": -1.0},
                   {"x": b1_ * x - y + x * (b2_ * rr - rr ** 2), "y": x + b1_ * y + y * (b2_ * rr - rr ** 2)})
    r = run.continue_equilibria(bautin, "b1", (-1, 1), params={"b1": -0.5, "b2": -1.0},
                                start=run.EquilibriumStart(guess=[0.0, 0.0]),
                                second=run.SecondParameter("b2", (-1.0, 2.0), "HB"))
    c = r.diagram.branches[1]
    assert np.max(np.abs(c.param("b1"))) < 1e-9  # the Hopf curve b1 = 0
    gh, = c.points_of("GH")
    assert abs(gh.params[1]) < 1e-8
    assert len(c) < 20  # the longer steps: 7 points over the range at a quarter of it (a 10th: 12; a 25th: 27)


def test_a_curve_step_past_both_ranges_ends_on_the_bound_it_crosses_first():
    """The cusp's fold curve (b1, b2) = (-2 x^3, 3 x^2) leaves the box b1 in [-1, 1], b2 in
    [-0.5, 2] through b1 = +-1 (at b2 = 3 / 2^(2/3) = 1.88988 < 2), not through b2 = 2 (where
    b1 = 1.08866): a step that crosses both must end on b1 = 1, and no point may lie outside the
    first range."""
    from bifurc import run

    r = run.continue_equilibria(_cusp(), "b1", (-1, 1), params={"b1": 0.0, "b2": 1.0},
                                start=run.EquilibriumStart(guess=[1.0]),
                                second=run.SecondParameter("b2", (-0.5, 2.0), "LP"))
    c = r.diagram.branches[1]
    b1, b2 = c.param("b1"), c.param("b2")
    assert np.all(np.abs(b1) <= 1 + 1e-9) and np.all((b2 >= -0.5 - 1e-9) & (b2 <= 2 + 1e-9))
    ends = np.array(sorted(tuple(sp.params[:2]) for sp in c.points_of("EP")))
    b2_end = 3 / 2 ** (2 / 3)  # b1 = -+2 x^3 = -+1: x^2 = 2^(-2/3)
    assert np.allclose(ends, [(-1.0, b2_end), (1.0, b2_end)], atol=1e-9, rtol=0)
    assert sorted([c.message, c.message_backward]) == ["reached the parameter bound b1 = -1",
                                                       "reached the parameter bound b1 = 1"]


@pytest.mark.parametrize("name, kind, p1, p2, y", [("vesicle", "LP", "eta_in", "gamma", [0.33, 0.2]),
                                                   ("vesicle", "HB", "eta_in", "gamma", [0.3, 0.1]),
                                                   ("lorenz", "HB", "rho", "sigma", [7.0, 7.5, 23.0]),
                                                   ("lorenz", "LP", "beta", "rho", [0.5, 0.4, 1.1])])
def test_curve_residual_jacobian_rows_are_the_arrays_bit_for_bit(name, kind, p1, p2, y):
    """The rows corrector's lists of a curve (assembled from its pieces) are residual_jacobian's
    arrays entry for entry (ZeroProblem's default conversion of them), at several points."""
    import bifurc
    from bifurc.continuation.curves import CurveProblem, FlowPoints
    from bifurc.continuation.problem import ZeroProblem
    m = bifurc.load_model(name)
    prob = CurveProblem(FlowPoints(m, m.param_index(p1), m.param_index(p2)), kind, p1, p2, None, y)
    rng = np.random.default_rng(2)
    for _ in range(5):
        u = (prob.u0 * (1 + 0.01 * rng.standard_normal(prob.n))).tolist()
        lam = prob.lam0 * (1 + 0.01 * rng.standard_normal())
        G, rows = prob.residual_jacobian_rows(u, lam)
        G_ref, rows_ref = ZeroProblem.residual_jacobian_rows(prob, u, lam)
        assert G == G_ref and rows == rows_ref
        assert all(type(v) is float for v in G) and all(type(r) is list and len(r) == prob.n + 1 for r in rows)


def test_bordered_solve_is_the_two_bordered_systems():
    """v, w, g solve [[M, b], [c^T, 0]] [v; g] = e and its transpose: the two systems' own solutions
    bit for bit (solve on each), and their defining equations to rounding."""
    from bifurc import small_linalg
    from bifurc.continuation.defining import bordered_solve
    rng = np.random.default_rng(29)
    for m in (1, 2, 3, 6):
        for _ in range(20):
            M, b, c = rng.standard_normal((m, m)), rng.standard_normal(m), rng.standard_normal(m)
            v, w, g = bordered_solve(M, b, c)
            A = np.block([[M, b[:, None]], [c[None, :], np.zeros((1, 1))]])
            e = np.zeros(m + 1)
            e[m] = 1.0
            vg, wh = small_linalg.solve(A, e), small_linalg.solve(A.T, e)
            assert v.tolist() == vg[:m].tolist() and w.tolist() == wh[:m].tolist() and g == vg[m]
            scale = 1e-12 * np.linalg.cond(A)
            assert np.allclose(M @ v, -g * b, atol=scale) and abs(c @ v - 1) < scale
            assert np.allclose(M.T @ w, -g * c, atol=scale) and abs(b @ w - 1) < scale
