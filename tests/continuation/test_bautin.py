"""The second Lyapunov coefficient l2 at generalised Hopf (Bautin, GH) points.

Truth: z' = (b1 + i) z + b2 z|z|^2 + (-s + i r) z|z|^4 is the Bautin normal form. With
x = q w + conj(q w), |q| = 1, z = sqrt(2) w, so w' = ... + 2 b2 w|w|^2 + 4 (-s + i r) w|w|^4:
l1 = 2 b2 and, at b2 = 0, l2 = Re(c2)/omega = -4 s (omega = 1). l1 and l2 at a GH point do not
change under a near-identity change of coordinates x = y + Q(y) (the linear part, q and omega
stay), which brings every derivative order into the field.
"""
import pytest
import sympy as sp

from bifurc import Model
from bifurc.continuation import ContinuationOptions, continue_equilibrium
from bifurc.continuation.codim2 import continue_codim2
from bifurc.continuation.normal_forms import first_lyapunov, second_lyapunov


def _bautin(s=1.0, r=0.0, name="bautin_l2"):
    x, y, b1, b2 = sp.symbols("x y b1 b2", real=True)
    r2 = x ** 2 + y ** 2
    return Model(name, {"x": 0.0, "y": 0.0}, {"b1": -0.5, "b2": -1.0},
                 {"x": b1 * x - y + b2 * x * r2 - s * x * r2 ** 2 - r * y * r2 ** 2,
                  "y": x + b1 * y + b2 * y * r2 - s * y * r2 ** 2 + r * x * r2 ** 2})


@pytest.mark.parametrize("s, r", [(1.0, 0.0), (2.5, 0.7), (-0.3, -1.2)])
def test_l2_on_the_bautin_normal_form(s, r):
    m = _bautin(s, r, f"bautin_l2_{int(10 * s)}_{int(10 * r)}".replace("-", "m"))
    assert first_lyapunov(m, [0, 0], [0, 0])[0] == pytest.approx(0, abs=1e-14)
    assert second_lyapunov(m, [0, 0], [0, 0]) == pytest.approx(-4 * s, rel=1e-12)


def test_l2_invariant_under_a_change_of_coordinates():
    x1, x2, b1, b2 = sp.symbols("x1 x2 b1 b2", real=True)
    X = sp.Matrix([x1, x2])
    Q = sp.Matrix([sp.Rational(3, 10) * x1 ** 2 - sp.Rational(1, 5) * x1 * x2 + sp.Rational(1, 10) * x2 ** 3,
                   sp.Rational(1, 4) * x1 * x2 + sp.Rational(3, 20) * x1 ** 2])
    Y = X + Q
    r2 = Y[0] ** 2 + Y[1] ** 2
    g = sp.Matrix([b1 * Y[0] - Y[1] + b2 * Y[0] * r2 - Y[0] * r2 ** 2,
                   Y[0] + b1 * Y[1] + b2 * Y[1] * r2 - Y[1] * r2 ** 2])
    # x' = (I + DQ)^-1 g(x + Q(x)); to degree 5 (all l2 sees), (I + DQ)^-1 = sum_k (-DQ)^k, k <= 4
    DQ = Q.jacobian(X)
    inv, P = sp.eye(2), sp.eye(2)
    for _ in range(4):
        P = -P * DQ
        inv = inv + P
    f = inv * g

    def degree5(e):
        return sum(c * x1 ** i * x2 ** j for (i, j), c in sp.Poly(sp.expand(e), x1, x2).terms() if i + j <= 5)
    m = Model("bautin_l2_cc", {"x1": 0.0, "x2": 0.0}, {"b1": 0.0, "b2": 0.0},
              {"x1": degree5(f[0]), "x2": degree5(f[1])})
    assert first_lyapunov(m, [0, 0], [0, 0])[0] == pytest.approx(0, abs=1e-13)
    assert second_lyapunov(m, [0, 0], [0, 0]) == pytest.approx(-4.0, rel=1e-10)


def test_gh_point_on_a_hopf_curve_carries_l2():
    m = _bautin(1.5, 0.3, "bautin_l2_curve")
    b = continue_equilibrium(m, "b1", {"b1": -0.5, "b2": -1.0}, x0=[0, 0], lam_range=(-0.5, 0.5))
    hb, = b.points_of("HB")
    c = continue_codim2(m, hb, "b1", "b2", first_range=(-1, 1),
                        options=ContinuationOptions(direction=0, lam_min=-1.0, lam_max=1.0, ds=0.01, ds_max=0.1))
    gh, = c.points_of("GH")
    assert abs(gh.params[1]) < 1e-9
    assert gh.data["l2"] == pytest.approx(-6.0, rel=1e-8)
