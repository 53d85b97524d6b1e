"""locate_zero_secant (the root finder of cycle branches' special points) against closed-form zeros, in fewer
evaluations than the engine's Illinois regula falsi; ends that are the zero; points it cannot evaluate."""
import numpy as np
import pytest

from bifurc.continuation.tests import locate_zero
from bifurc.periodic.locate import locate_zero_secant

CASES = [  # (g, bracket, zero)
    (np.cos, (0.0, 3.0), np.pi / 2),
    (lambda x: np.exp(x) - 2.0, (0.0, 3.0), np.log(2.0)),
    (lambda x: x ** 9 - 1e-9, (-1.0, 2.0), 0.1),                   # flat: the safeguard bisects
    (lambda x: np.tanh(50 * (x - 0.7)), (0.0, 1.0), 0.7),
    (lambda x: 1.0 if x > 0.3 else -1.0, (0.0, 1.0), 0.3),         # a jump: bisection only
]


def _count(g):
    n = [0]

    def counted(x):
        n[0] += 1
        return float(g(x)), x
    return counted, n


@pytest.mark.parametrize("case", range(len(CASES)))
def test_closed_form_zeros_in_fewer_evaluations(case):
    g, (a, b), zero = CASES[case]
    xtol = 1e-11
    gs, ns = _count(g)
    x, gx, payload, ok = locate_zero_secant(gs, a, b, g(a), g(b), xtol=xtol)
    assert ok and payload == x and gx == float(g(x))
    assert abs(x - zero) <= xtol
    gi, ni = _count(g)
    xi, *_ = locate_zero(gi, a, b, g(a), g(b), xtol=xtol)
    assert abs(xi - zero) <= xtol
    assert ns[0] <= ni[0]
    if case < 2:  # smooth: superlinear, far fewer than bisection's ~38
        assert ns[0] <= 8 < ni[0]


def test_an_end_that_is_the_zero_is_returned_at_once():
    gs, n = _count(lambda x: x - 1.0)
    x, gx, payload, ok = locate_zero_secant(gs, 1.0, 2.0, 0.0, 1.0, xtol=1e-11)
    assert (x, gx, ok, n[0]) == (1.0, 0.0, True, 1)


def test_a_point_it_cannot_evaluate_is_stepped_around():
    zero, failed = 0.45, []

    def g(x):
        if abs(x - 0.5) < 1e-3:  # e.g. a singular corrector there, where the first estimate lands
            failed.append(x)
            return None, None
        return float(np.tanh(10 * (x - zero))), x
    x, gx, payload, ok = locate_zero_secant(g, 0.0, 1.0, g(0.0)[0], g(1.0)[0], xtol=1e-11)
    assert failed and ok and abs(x - zero) <= 1e-11
    # nowhere evaluable: not converged, no payload
    x, gx, payload, ok = locate_zero_secant(lambda x: (None, None), 0.0, 1.0, -1.0, 1.0)
    assert not ok and payload is None


@pytest.mark.parametrize("g, bracket, zero", [
    (lambda x: np.sin(3 * x) - 0.5, (0.0, 0.6), np.pi / 18),
    (lambda x: np.sqrt(x) - 0.3, (0.0, 1.0), 0.09),
    (lambda x: (x - 0.25) * (1 + x * x), (0.0, 5.0), 0.25),
])
def test_inverse_quadratic_steps_on_smooth_zeros(g, bracket, zero):
    """Through three points the estimate is the inverse quadratic (order 1.84): these closed-form zeros
    to 1e-11 in at most 6 evaluations (the secant through two took 7 to 8: a corrected orbit each)."""
    gs, n = _count(g)
    a, b = bracket
    x, gx, payload, ok = locate_zero_secant(gs, a, b, g(a), g(b), xtol=1e-11)
    assert ok and abs(x - zero) <= 1e-11 and n[0] <= 6
