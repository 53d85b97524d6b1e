"""locate_zero (Illinois regula falsi) at a bracket whose end is the zero itself."""
import math

from bifurc.continuation.tests import locate_zero


def _counted(fn):
    calls = []

    def g(x):
        calls.append(x)
        return fn(x), ("payload", x)
    return g, calls


def test_a_zero_end_is_returned_after_one_evaluation():
    # a branch starting on a parameter bound: value(P) - bound == 0 at sigma = 0
    g, calls = _counted(lambda x: -x)
    x, gx, payload, ok = locate_zero(g, 0.0, 0.035, 0.0, -0.035, xtol=1e-11)
    assert (x, gx, ok) == (0.0, 0.0, True) and payload == ("payload", 0.0) and calls == [0.0]
    g, calls = _counted(lambda x: x - 0.2)
    x, gx, payload, ok = locate_zero(g, 0.0, 0.2, -0.2, 0.0, xtol=1e-11)
    assert (x, ok) == (0.2, True) and len(calls) == 1


def test_interior_zero_to_the_tolerance():
    g, calls = _counted(lambda x: math.cos(x) - x)  # the Dottie number 0.7390851332151607
    x, gx, payload, ok = locate_zero(g, 0.0, 1.0, 1.0, math.cos(1.0) - 1.0, xtol=1e-12)
    assert ok and abs(x - 0.7390851332151607) < 1e-12 and len(calls) < 15
