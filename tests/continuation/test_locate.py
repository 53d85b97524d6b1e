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


def test_the_secant_stop_keeps_the_zero_within_the_tolerance_for_fewer_evaluations():
    from bifurc.continuation import tests as T

    cases = [  # (g, a, b, zero): smooth zeros of closed form, one steep, one flat, one curved
        (lambda x: math.cos(x) - x, 0.0, 1.0, 0.7390851332151607),
        (lambda x: math.exp(x) - 2.0, 0.0, 3.0, math.log(2.0)),
        (lambda x: 1e-3 * (x - 0.3) * (1 + 50 * x * x), 0.0, 1.0, 0.3),
        (lambda x: math.tanh(40 * (x - 0.61)), 0.0, 1.0, 0.61),
        (lambda x: (x - 0.25) ** 3 + 1e-4 * (x - 0.25), 0.0, 1.0, 0.25),
    ]
    saved = 0
    for xtol in (1e-8, 1e-11):
        for fn, a, b, zero in cases:
            counts = {}
            for stop in (0.0, T._SECANT_STOP):  # 0: only the bracket ends the search (as before)
                old, T._SECANT_STOP = T._SECANT_STOP, stop
                try:
                    g, calls = _counted(fn)
                    x, gx, payload, ok = locate_zero(g, a, b, fn(a), fn(b), xtol=xtol)
                finally:
                    T._SECANT_STOP = old
                assert ok and abs(x - zero) <= xtol and payload == ("payload", x) and gx == fn(x)
                counts[stop] = len(calls)
            assert counts[T._SECANT_STOP] <= counts[0.0]
            saved += counts[0.0] - counts[T._SECANT_STOP]
    assert saved >= 5  # the bracket's last halvings at round-off level are skipped
