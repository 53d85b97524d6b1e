"""Newton at round-off: large, strongly contracting orbits converge (issue 11, item 4).

Truth: the closed form of the orbit (radius R, period 2 pi, z = 0) and of its multipliers
(exp(-2 a 2 pi) ~ 1e-6, exp(-b 2 pi) ~ 1e-12).
"""
import numpy as np
import pytest

from bifurc import load_model
from bifurc.newton import NewtonOptions, NewtonStatus, newton
from bifurc.periodic import CycleGuess, CycleProblem, solve_cycle
from bifurc.periodic.roundoff import flow_accuracy, residual_noise

# r' = a r (1 - r^2 / R^2), theta' = 1, z' = -b z: circle of radius R, period 2 pi,
# multipliers exp(-4 pi a) and exp(-2 pi b)
BIG = """
name = "contracting_big_test"
kind = "flow"
[states]
x = 1.0
y = 0.0
z = 0.0
[parameters]
R = 1000.0
a = 1.1
b = 4.4
[equations]
x = "-y + a*x*(1 - (x**2 + y**2)/R**2)"
y = "x + a*y*(1 - (x**2 + y**2)/R**2)"
z = "-b*z"
"""


@pytest.fixture(scope="module")
def big(tmp_path_factory):
    path = tmp_path_factory.mktemp("models") / "contracting_big_test.toml"
    path.write_text(BIG)
    return load_model(str(path))


@pytest.mark.parametrize("backend,R", [(None, 1e4), (None, 1e5), ("scipy", 1e3), ("scipy", 1e4)])
def test_strongly_contracting_large_orbit_converges_at_round_off(big, backend, R):
    a, b = 1.1, 4.4
    pr = CycleProblem(big, {"R": R, "a": a, "b": b}, None, backend)
    o = solve_cycle(pr, CycleGuess(np.array([1.001 * R, 0.0, 1e-3]), 2 * np.pi))
    assert o.converged, o.message
    rel = 1e-12 if backend is None else 1e-8
    assert abs(np.hypot(o.x0[0], o.x0[1]) - R) <= rel * R
    assert abs(o.period - 2 * np.pi) <= rel * 10
    mu = np.sort(np.abs(o.multipliers))
    np.testing.assert_allclose(mu[1], np.exp(-4 * np.pi * a), rtol=1e-4)
    assert mu[0] < 1e-10  # exp(-2 pi b) = 9.9e-13, below what the flow resolves next to 1


def test_noise_floor_only_where_the_step_is_negligible():
    # F carries deterministic pseudo-random noise of size 1e-12 (like round-off): no descent below it
    def F(x):
        noise = np.random.default_rng(int.from_bytes(np.float64(x[0]).tobytes(), "little")).uniform(-1, 1)
        return np.array([x[0] - 1.0 + 1e-12 * noise])
    J = lambda x: np.array([[1.0]])
    strict = newton(F, J, [1.5], NewtonOptions(tol=1e-14))
    assert not strict.converged
    r = newton(F, J, [1.5], NewtonOptions(tol=1e-14, noise=1e-11))
    assert r.status is NewtonStatus.CONVERGED and abs(r.x[0] - 1.0) < 1e-11
    # a residual above the noise level is never called converged
    G = lambda x: np.array([x[0] ** 2 + 1e-6])  # no root; minimum residual 1e-6
    r = newton(G, lambda x: np.array([[2 * x[0]]]), [0.3], NewtonOptions(noise=1e-9, max_iter=40))
    assert not r.converged
    with pytest.raises(ValueError, match="noise"):
        NewtonOptions(noise=-1.0)


def test_noise_level_scales_with_orbit_and_accuracy():
    class B:
        name = "scipy"
    assert flow_accuracy(B(), {"rtol": 1e-8}) == 1e-8
    assert flow_accuracy(B(), None) == 1e-10
    B.name = "heyoka"
    assert flow_accuracy(B(), None) == 1e-15
    assert flow_accuracy(B(), {"tol": 0.0}) == np.finfo(float).eps
    n1 = residual_noise(B(), None, [[1.0, 0.0]], 1.0)
    n2 = residual_noise(B(), None, [[1e4, 0.0]], 1.0)
    assert n2 / n1 == pytest.approx((1 + 1e4 + 1) / 3)
