"""Two-parameter curves of map points (continue_curve on a MapFixedPointProblem).

Truth:
- the sine circle map x -> x + Omega - K/(2 pi) sin(2 pi x): the 0/1 tongue's edges are
  Omega = +-K/(2 pi) in closed form; the p/q tongues' edges solve F^q(x) = x + p,
  (F^q)'(x) = 1, solved here a second way with mpmath at 30 digits;
- the Henon map (x, y) -> (1 - a x^2 + y, b x): fixed points a x^2 + (1 - b) x - 1 = 0, fold
  a = -(1 - b)^2/4, flip a = 3 (1 - b)^2/4; the multipliers' product is -b, so the fold curve
  has a double multiplier 1 (R1) at b = -1 and the flip curve a double -1 (R2) at b = -1;
- normal forms whose codimension-two points are known in closed form (one per point type,
  MatContM's names): CP, R1, LPPD, LPNS on fold curves; GPD, R2, LPPD, PDNS on flip curves;
  R2, R3, R4, CH, LPNS, PDNS on Neimark-Sacker curves.
"""
import math

import mpmath
import numpy as np
import pytest

import bifurc
from bifurc.continuation import ContinuationOptions, PointData, continuation
from bifurc.continuation.curves import continue_curve, curve_problem
from bifurc.continuation.defining import compound2, compound2_derivative
from bifurc.maps import MapFixedPointProblem, map_fixed_point


def _start(model, params, x0, lo, hi, kind, period=1, winding=None):
    prob = MapFixedPointProblem(model, "a" if "a" in params else "Omega", params, x0, period=period,
                                winding=winding)
    br = continuation(prob, options=ContinuationOptions(direction=0, lam_min=lo, lam_max=hi, ds=0.01,
                                                        ds_max=0.05))
    return prob, [s for s in br.special_points if s.kind == kind]


# -- the circle map's tongues -------------------------------------------------------------
def _tongue_edges(p, q, Omega, x0=0.0):
    m = bifurc.load_model("circle_map")
    fp = map_fixed_point(m, [x0], {"Omega": Omega, "K": 1.0}, period=q, winding=[p])
    assert fp.converged
    prob, lps = _start(m, {"Omega": Omega, "K": 1.0}, fp.x, Omega - 0.2, Omega + 0.2, "LP", q, [p])
    edges = sorted({round(s.lam, 9): s for s in lps}.values(), key=lambda s: s.lam)
    assert len(edges) == 2
    return prob, edges


def _mp_edge(p, q, K, Omega0, x0):
    """An edge of the p/q tongue at K: F^q(x) = x + p and (F^q)'(x) = 1, by mpmath at 30 digits."""
    mpmath.mp.dps = 30
    K = mpmath.mpf(K)

    def eqs(x, Om):
        d = mpmath.mpf(1)
        for _ in range(q):
            d *= 1 - K * mpmath.cos(2 * mpmath.pi * x)
            x = x + Om - K / (2 * mpmath.pi) * mpmath.sin(2 * mpmath.pi * x)
        return [x, d]

    x, Om = mpmath.findroot(lambda x, Om: [eqs(x, Om)[0] - x - p, eqs(x, Om)[1] - 1],
                            (mpmath.mpf(x0), mpmath.mpf(Omega0)))
    return float(Om)


def test_circle_map_zero_tongue_edges_closed_form():
    prob, edges = _tongue_edges(0, 1, 0.0)
    for sp, sign in zip(edges, (-1, 1)):
        c = continue_curve(prob, sp, "K", second_range=(0.2, 1.0))
        K = c.param("K")
        assert K.min() == pytest.approx(0.2, abs=1e-10) and K.max() == pytest.approx(1.0, abs=1e-10)
        assert np.max(np.abs(c.param("Omega") - sign * K / (2 * np.pi))) < 1e-12


@pytest.mark.parametrize("p, q, Omega", [(1, 2, 0.5), (1, 3, 0.35), (2, 5, 0.407)])
def test_circle_map_tongues_against_mpmath(p, q, Omega):
    prob, edges = _tongue_edges(p, q, Omega)
    ends = []
    for sp in edges:
        c = continue_curve(prob, sp, "K", second_range=(0.2, 1.0))
        K = c.param("K")
        assert K.min() == pytest.approx(0.2, abs=1e-10) and K.max() == pytest.approx(1.0, abs=1e-10)
        for i in (int(np.argmin(np.abs(K - 1.0))), int(np.argmin(K)), len(K) // 2):  # K = 1, 0.2, between
            ref = _mp_edge(p, q, K[i], c.param("Omega")[i], c.state[i][0])
            assert c.param("Omega")[i] == pytest.approx(ref, abs=1e-12)
        # every point: a period-q point with winding p and a multiplier 1 (plain float iteration)
        for x0, (Om, Kv) in zip(c.state[:, 0], c.params):
            x, d = x0, 1.0
            for _ in range(q):
                d *= 1 - Kv * math.cos(2 * math.pi * x)
                x = x + Om - Kv / (2 * math.pi) * math.sin(2 * math.pi * x)
            assert abs(x - x0 - p) < 1e-11 and abs(d - 1) < 1e-9
        ends.append(c.param("Omega")[int(np.argmin(K))])
    # the tongue narrows towards small K
    assert 0 < ends[1] - ends[0] < edges[1].lam - edges[0].lam


# -- the Henon map --------------------------------------------------------------------------
@pytest.mark.parametrize("kind", ["LP", "PD"])
def test_henon_fold_and_flip_curves_closed_form(kind):
    m = bifurc.load_model("henon")
    a, b = 0.2, 0.3
    x = (-(1 - b) + math.sqrt((1 - b) ** 2 + 4 * a)) / (2 * a)
    prob, sps = _start(m, {"a": a, "b": b}, [x, b * x], -0.5, 1.0, kind)
    assert len(sps) == 1
    c = continue_curve(prob, sps[0], "b", first_range=(-2, 4), second_range=(-1.3, 0.9))
    A, B = c.param("a"), c.param("b")
    ref = -(1 - B) ** 2 / 4 if kind == "LP" else 3 * (1 - B) ** 2 / 4
    assert np.max(np.abs(A - ref)) < 1e-12
    assert B.min() == pytest.approx(-1.3) and B.max() == pytest.approx(0.9)
    # the point itself: a x^2 + (1 - b) x - 1 = 0, y = b x
    X = c.state
    assert np.max(np.abs(A * X[:, 0] ** 2 + (1 - B) * X[:, 0] - 1)) < 1e-11
    r = [s for s in c.special_points if s.kind != "EP"]
    assert [s.kind for s in r] == (["R1"] if kind == "LP" else ["R2"])
    assert r[0].params == pytest.approx([-1.0 if kind == "LP" else 3.0, -1.0], abs=1e-9)


def test_curve_ends_at_the_first_parameters_bound():
    """Issue 10 item 4: a curve that reaches the first parameter's bound ends BOUNDARY (not DOMAIN),
    with an end point on the bound: the Henon flip curve a = 3 (1 - b)^2 / 4 meets a = 1 at
    b = 1 - 2/sqrt(3)."""
    m = bifurc.load_model("henon")
    a, b = 0.1, 0.3
    x = (-(1 - b) + math.sqrt((1 - b) ** 2 + 4 * a)) / (2 * a)
    prob, sps = _start(m, {"a": a, "b": b}, [x, b * x], -1.0, 1.0, "PD")
    c = continue_curve(prob, sps[0], "b", first_range=(-1.0, 1.0), second_range=(-0.5, 0.5))
    assert c.status.name == "BOUNDARY" and c.status_backward.name == "BOUNDARY"
    ends = [s for s in c.special_points if s.kind == "EP"]
    on_a = [s for s in ends if abs(s.params[0] - 1.0) < 1e-9]
    assert len(on_a) == 1 and on_a[0].params[1] == pytest.approx(1 - 2 / math.sqrt(3), abs=1e-9)
    assert np.all(c.param("a") <= 1.0 + 1e-12)


def test_no_special_point_past_the_bound():
    """The 1/3 tongue's edges run to K = 0, where the circle map is a rotation and the fold
    degenerates: a point located there must not lie past the bound K >= 0 (one did, at -2.5e-5)."""
    m = bifurc.load_model("circle_map")
    fp = map_fixed_point(m, [0.1], {"Omega": 0.34, "K": 0.8}, period=3, winding=[1])
    prob = MapFixedPointProblem(m, "Omega", {"Omega": 0.34, "K": 0.8}, fp.x, period=3, winding=[1])
    br = continuation(prob, options=ContinuationOptions(direction=0, lam_min=0.3, lam_max=0.4))
    lps = [s for s in br.special_points if s.kind == "LP"]
    assert len(lps) == 2
    for sp in lps:
        c = continue_curve(prob, sp, "K", kind="LP", first_range=(-0.2, 0.6), second_range=(0.0, 1.0))
        assert all(-1e-9 <= s.lam <= 1 + 1e-9 for s in c.special_points)
        assert np.all(c.lam >= -1e-9) and np.all(c.lam <= 1 + 1e-9)


# -- normal forms of the codimension-two points -----------------------------------------------
def _model(tmp_path, name, states, eqs, a, b):
    f = tmp_path / f"{name}.toml"
    st = "".join(f"{s} = {v}\n" for s, v in states.items())
    eq = "".join(f'{s} = "{e}"\n' for s, e in zip(states, eqs))
    f.write_text(f'name = "{name}"\nkind = "map"\n[states]\n{st}[parameters]\na = {a}\nb = {b}\n'
                 f"[equations]\n{eq}")
    return bifurc.load_model(str(f))


ROT = "(1 + a)*((1 - x**2 - y**2)*({c}*x - {s}*y))".format(c=math.cos(1), s=math.sin(1))
ROT_Y = "(1 + a)*((1 - x**2 - y**2)*({s}*x + {c}*y))".format(c=math.cos(1), s=math.sin(1))
ROT_B = "(1 + b)*({c}*y - {s}*z) + y*y*z".format(c=math.cos(1), s=math.sin(1))
ROT_BZ = "(1 + b)*({s}*y + {c}*z) - y*z*z".format(c=math.cos(1), s=math.sin(1))

# name: states (start), equations, a0, b0, kind of the starting point, a range, b range,
#       expected codim-2 points {kind: (a, b)} (None: that coordinate is not checked)
CASES = {
    "CP": ({"x": 0.6}, ["x + a + b*x - x**3"], -0.3, 1.0, "LP", (-1, 1), (-0.5, 1.5), {"CP": (0, 0)}),
    "R1": ({"x": 0.5, "y": 0.0}, ["x + y", "y + a + b*y + x**2 - x*y"], -0.25, -0.5, "LP", (-1, 1), (-1, 1),
           {"R1": (0, 0)}),
    "LPPD": ({"x": 0.5, "y": 0.0}, ["x + a + x**2", "-(1 + b)*y + x*y + y**3"], -0.25, -0.5, "LP", (-1, 1),
             (-1, 1), {"LPPD": (0, 0)}),
    "LPNS": ({"x": 0.5, "y": 0.0, "z": 0.0}, ["x + a + x**2", ROT_B, ROT_BZ], -0.25, -0.5, "LP", (-1, 1),
             (-1, 1), {"LPNS": (0, 0)}),
    "GPD": ({"x": 0.0}, ["-(1 + a)*x + x**2 + b*x**3"], -0.5, 0.0, "PD", (-1, 1), (-2, 1), {"GPD": (0, -1)}),
    "R2": ({"x": 0.0, "y": 0.0}, ["-x + y", "a*x + (b - 1)*y + x**3 + x*y"], -0.3, 0.5, "PD", (-1, 1), (-1, 1),
           {"R2": (0, 0)}),
    "LPPD-on-PD": ({"x": 0.0, "y": 0.5}, ["-(1 + a)*x + x**2 + x**3", "y + b + y**2"], -0.5, -0.25, "PD",
                   (-1, 1), (-0.5, 0.5), {"LPPD": (0, 0)}),
    "PDNS": ({"x": 0.0, "y": 0.0, "z": 0.0}, ["-(1 + a)*x + x**2 + x**3", ROT_B, ROT_BZ], -0.5, -0.5, "PD",
             (-1, 1), (-1, 1), {"PDNS": (0, 0)}),
    "R234": ({"x": 0.0, "y": 0.0}, ["-(1 + a)*y - 4*x**3", "x + b*y"], -0.3, 0.5, "NS", (-1, 1), (-2.5, 1.5),
             {"R2": (0, -2), "R3": (0, -1), "R4": (0, 0), "CH": (0, 0)}),  # d = -3 b (see below)
    "CH": ({"x": 0.0, "y": 0.0}, [
        "(1 + a + b*(x**2 + y**2))*({c}*x - {s}*y)".format(c=math.cos(1), s=math.sin(1)),
        "(1 + a + b*(x**2 + y**2))*({s}*x + {c}*y)".format(c=math.cos(1), s=math.sin(1))],
        -0.3, -1.0, "NS", (-1, 1), (-1, 1), {"CH": (0, 0)}),
    "LPNS-on-NS": ({"x": 0.0, "y": 0.0, "z": 0.5}, [ROT, ROT_Y, "z + b + z**2"], -0.3, -0.25, "NS", (-1, 1),
                   (-0.5, 0.5), {"LPNS": (0, 0)}),
    "PDNS-on-NS": ({"x": 0.0, "y": 0.0, "z": 0.0}, [ROT, ROT_Y, "-(1 + b)*z + z**2 + z**3"], -0.3, -0.5, "NS",
                   (-1, 1), (-1, 1), {"PDNS": (0, 0)}),
}


@pytest.mark.parametrize("case", list(CASES))
def test_codim2_points_on_map_curves(tmp_path, case):
    states, eqs, a0, b0, kind, ra, rb, expected = CASES[case]
    m = _model(tmp_path, case.replace("-", "_").lower(), states, eqs, a0, b0)
    prob, sps = _start(m, {"a": a0, "b": b0}, list(states.values()), -0.6, 0.6, kind)
    assert sps, f"no {kind} on the one-parameter branch"
    c = continue_curve(prob, sps[0], "b", first_range=ra, second_range=rb,
                       options=ContinuationOptions(direction=0, lam_min=rb[0], lam_max=rb[1], ds=0.01,
                                                   ds_max=0.05))
    found = {s.kind: s for s in c.special_points if s.kind != "EP"}
    assert sorted(found) == sorted(expected) and len(found) == len(c.special_points) - 2, \
        [(s.kind, s.params) for s in c.special_points]
    for k, ab in expected.items():
        assert found[k].params == pytest.approx(list(ab), abs=1e-8), k
    # both ends on a bound: the curve turns in b (b = 3 x^2 at the cusp, b = -y^2 at LPPD, -z^2 at LPNS)
    ends = {"CP": (1.5, 1.5), "LPPD-on-PD": (-0.5, -0.5), "LPNS-on-NS": (-0.5, -0.5)}.get(case, rb)
    eps = [s for s in c.special_points if s.kind == "EP"]
    assert sorted(s.lam for s in eps) == pytest.approx(sorted(ends), abs=1e-10)


def _test_value(prob, name, u, lam):
    F, Ju, Jl = prob.residual_jacobian(u, lam)
    pt = PointData(np.asarray(u, float), float(lam), F, Ju, Jl, np.zeros(len(u) + 1))
    pt.eigenvalues = prob.eigenvalues(pt)
    return prob.test_functions(pt)[prob.test_names.index(name)]


def _coefficient(prob, u, lam):
    F, Ju, Jl = prob.residual_jacobian(u, lam)
    pt = PointData(np.asarray(u, float), float(lam), F, Ju, Jl, np.zeros(len(u) + 1))
    pt.eigenvalues = prob.eigenvalues(pt)
    return prob.coefficient(pt)


def test_flip_and_ns_coefficients_closed_form(tmp_path):
    """GPD: x -> -(1 + a) x + x^2 + b x^3 has c = 1 + b; CH: z -> e^i z (1 + b |z|^2) has d = 2 b.

    (c: f^2(x) = x - 2 (b + 1) x^3 + ... at a = 0; d: with |q| = 1, z = sqrt(2) w, so the normal
    form w -> e^i w (1 + 2 b |w|^2).) The map (x, y) -> (-y - 4 x^3, x + b y) on its NS curve
    (det 1, trace b = 2 cos theta): q = (1, -mu)/sqrt(2), conj(p) = (1, mu)/(sqrt(2) (1 - mu^2)), so
    <p, C(q, q, qb)> = -12/(1 - mu^2) and d = -6 Re(1/(mu (1 - mu^2))) = -6 cos theta = -3 b.
    """
    for case, value in (("GPD", lambda b: 1 + b), ("CH", lambda b: 2 * b), ("R234", lambda b: -3 * b)):
        states, eqs, a0, b0, kind, *_ = CASES[case]
        m = _model(tmp_path, case.lower(), states, eqs, a0, b0)
        prob, sps = _start(m, {"a": a0, "b": b0}, list(states.values()), -0.6, 0.6, kind)
        cp = curve_problem(prob, sps[0], "b")
        for b in (-0.7, 0.3):
            u = np.append(np.zeros(len(states)), 0.0)
            assert _coefficient(cp, u, b) == pytest.approx(value(b), rel=1e-10, abs=1e-12)
            # the test function has the coefficient's sign
            name = "CH" if case == "R234" else case
            assert np.sign(_test_value(cp, name, u, b)) == np.sign(value(b))


def test_borders_state_round_trip():
    m = bifurc.load_model("henon")
    a, b = 0.2, 0.3
    x = (-(1 - b) + math.sqrt((1 - b) ** 2 + 4 * a)) / (2 * a)
    prob, sps = _start(m, {"a": a, "b": b}, [x, b * x], -0.5, 1.0, "LP")
    cp = curve_problem(prob, sps[0], "b")
    s0 = cp.get_state()
    # Off the fold, where the bordered test function depends on the borders (at the located
    # fold itself it is zero for every border, up to round-off).
    u = cp.u0 + np.array([0.05, -0.02, 0.0])
    before = cp.residual_jacobian(u, cp.lam0)[0][-1]
    cp.borders.b = cp.borders.b + 0.1
    changed = cp.residual_jacobian(u, cp.lam0)[0][-1]
    assert changed != pytest.approx(before, rel=1e-6)
    cp.set_state(s0)
    assert cp.residual_jacobian(u, cp.lam0)[0][-1] == before
    assert np.array_equal(cp.get_state()["borders"]["b"], s0["borders"]["b"])


def test_compound_matrix_and_its_derivative():
    rng = np.random.default_rng(3)
    A, dA = rng.normal(size=(4, 4)), rng.normal(size=(4, 4))
    ev = np.linalg.eigvals(A)
    prods = np.array([ev[i] * ev[j] for i in range(4) for j in range(i + 1, 4)])
    key = lambda z: (round(z.real, 8), round(z.imag, 8))
    assert np.allclose(sorted(np.linalg.eigvals(compound2(A)), key=key), sorted(prods, key=key), atol=1e-10)
    h = 1e-6
    fd = (compound2(A + h * dA) - compound2(A - h * dA)) / (2 * h)
    assert np.allclose(compound2_derivative(A, dA), fd, atol=1e-8)


def _fd_check(cp, u, lam):
    F, Ju, Jl = cp.residual_jacobian(u, lam)
    h = 1e-6
    for j in range(len(u) + 1):
        e = np.zeros(len(u) + 1)
        e[j] = h
        Fp = cp.residual_jacobian(u + e[:-1], lam + e[-1])[0]
        Fm = cp.residual_jacobian(u - e[:-1], lam - e[-1])[0]
        col = Ju[:, j] if j < len(u) else Jl
        assert np.allclose(col, (Fp - Fm) / (2 * h), atol=1e-6, rtol=1e-6), j


def test_map_curve_jacobians_against_finite_differences(tmp_path):
    """The curves' Jacobians (chain rule through f^k, the bordered g) vs central differences."""
    prob, edges = _tongue_edges(1, 3, 0.35)
    cp = curve_problem(prob, edges[0], "K")
    _fd_check(cp, cp.u0 + 1e-3, cp.lam0 - 0.01)
    for case in ("R2", "R234", "PDNS-on-NS"):
        states, eqs, a0, b0, kind, *_ = CASES[case]
        m = _model(tmp_path, case.replace("-", "_").lower(), states, eqs, a0, b0)
        prob, sps = _start(m, {"a": a0, "b": b0}, list(states.values()), -0.6, 0.6, kind)
        cp = curve_problem(prob, sps[0], "b")
        _fd_check(cp, cp.u0 + np.linspace(0.01, 0.03, len(cp.u0)), cp.lam0 + 0.02)


def test_cli_map_curves(capsys, tmp_path):
    """``bifurc continue`` on maps: --period/--winding, --second, --curve LP/PD (the issue's command line)."""
    import json
    from bifurc.cli.main import main
    argv = ["continue", "circle_map", "--set", "Omega=0.5,K=1", "--vary", "Omega", "--range", "0.4:0.6",
            "--period", "2", "--winding", "x=1", "--second", "K", "--range", "0.2:1", "--curve", "LP",
            "--out", str(tmp_path / "a"), "--json"]
    assert main(argv) == 0
    doc = json.loads(capsys.readouterr().out)
    lps = [s for s in doc["special_points"] if s["type"] == "LP"]
    assert lps[0]["params"]["Omega"] == pytest.approx(_mp_edge(1, 2, 1.0, lps[0]["params"]["Omega"],
                                                               lps[0]["state"][0]), abs=1e-10)
    assert doc["branches"][1]["label"].startswith("fold curve")
    argv = ["continue", "henon", "--set", "a=0.2,b=0.3", "--vary", "a", "--range=-0.5:1", "--second", "b",
            "--range=-0.9:0.9", "--curve", "PD", "--max-points", "300", "--out", str(tmp_path / "b"), "--json"]
    assert main(argv) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["branches"][1]["label"].startswith("flip curve")
    assert main(["continue", "henon", "--vary", "a", "--range=-0.5:1", "--second", "b", "--range=-0.9:0.9",
                 "--curve", "HB"]) == 2
    assert "expected LP, PD or NS for maps" in capsys.readouterr().err


def test_count_check_on_curves_finds_two_crossings_in_one_step(tmp_path):
    """Two multipliers pass -1 within one step of a fold curve (at b = 0.003 and 0.013): LPPD's
    test, prod (mu + 1) over the rest, does not change sign over the step, the multiplier counts
    do; the engine refines the step until both points are located. (Their product passes 1 in
    between: a neutral saddle, not an LPNS point.)"""
    m = _model(tmp_path, "two_flips", {"x": 0.5, "y": 0.0, "z": 0.0},
               ["x + a + x**2", "-(1 + b - 0.003)*y", "-(1 + b - 0.013)*z"], -0.25, -0.5)
    prob, sps = _start(m, {"a": -0.25, "b": -0.5}, [0.5, 0.0, 0.0], -0.6, 0.6, "LP")
    kw = dict(direction=1, lam_min=-0.5, lam_max=0.5, ds=0.05, ds_max=0.05, ds_min=1e-6)
    c = continue_curve(prob, sps[0], "b", options=ContinuationOptions(**kw))
    assert [s.kind for s in c.special_points] == ["LPPD", "LPPD", "EP"]
    assert [s.lam for s in c.special_points[:2]] == pytest.approx([0.003, 0.013], abs=1e-9)
    # without the check the same steps see no sign change
    c = continue_curve(prob, sps[0], "b", options=ContinuationOptions(check_counts=False, **kw))
    assert not [s for s in c.special_points if s.kind == "LPPD"]


def test_henon_ns_curve_strong_resonances_closed_form():
    """b = -1 (det D = -b = 1) is the Henon map's NS curve; there the trace at the fixed point
    x = (sqrt(1 + a) - 1)/a is t = -2 a x = 2 - 2 sqrt(1 + a): R1 (t = 2) at a = -1, where the
    curve meets the fold curve and goes on as a neutral-saddle curve on the other fixed point,
    R4 (t = 0) at a = 0, R3 (t = -1) at a = 5/4, R2 (t = -2) at a = 3, where it meets the flip
    curve. (The map is area-preserving there, so the NS coefficient d vanishes identically and
    the CH test is rounding noise on this curve: not checked.)"""
    m = bifurc.load_model("henon")
    a, b = 0.5, -0.5
    x = (-(1 - b) + math.sqrt((1 - b) ** 2 + 4 * a)) / (2 * a)
    prob = MapFixedPointProblem(m, "b", {"a": a, "b": b}, [x, b * x])
    br = continuation(prob, options=ContinuationOptions(direction=0, lam_min=-1.5, lam_max=0.0))
    ns, = [s for s in br.special_points if s.kind == "NS"]
    assert ns.lam == pytest.approx(-1, abs=1e-12)
    assert ns.data["angle"] == pytest.approx(math.acos(1 - math.sqrt(1.5)), abs=1e-10)
    c = continue_curve(prob, ns, "a", first_range=(-2, 0), second_range=(-1.5, 3.5))
    assert np.max(np.abs(c.param("b") + 1)) < 1e-12
    r = [(s.kind, s.params[0]) for s in c.special_points if s.kind in ("R1", "R2", "R3", "R4")]
    assert [k for k, _ in r] == ["R1", "R4", "R3", "R2"]
    assert [v for _, v in r] == pytest.approx([-1.0, 0.0, 1.25, 3.0], abs=1e-9)


def test_continue_curve_bad_input():
    m = bifurc.load_model("henon")
    a, b = 0.2, 0.3
    x = (-(1 - b) + math.sqrt((1 - b) ** 2 + 4 * a)) / (2 * a)
    prob, sps = _start(m, {"a": a, "b": b}, [x, b * x], -0.5, 1.0, "LP")
    with pytest.raises(ValueError, match=r"curve kind = 'HB'; expected one of \('LP', 'PD', 'NS'\)"):
        continue_curve(prob, sps[0], "b", kind="HB")
    with pytest.raises(ValueError, match="must differ"):
        continue_curve(prob, sps[0], "a")
    with pytest.raises(TypeError, match="expected an EquilibriumProblem, MapFixedPointProblem"):
        continue_curve(object(), sps[0], "b")
