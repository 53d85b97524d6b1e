"""locate_zero when the zero is an end of the bracket (a branch that starts on its parameter bound
and steps out of it): the end itself, in one evaluation, not ~30 bisections down to it."""
import numpy as np

from bifurc.continuation.tests import locate_zero


def test_zero_at_either_end_is_returned_in_one_evaluation():
    for a, b in ((0.0, 0.5), (0.5, 0.0)):
        calls = []

        def g(x):
            calls.append(x)
            return float(np.sin(x)), ("payload", x)  # zero at 0 (closed form)
        x, gx, payload, ok = locate_zero(g, a, b, np.sin(a), np.sin(b))
        assert ok and x == 0.0 and gx == 0.0 and payload == ("payload", 0.0)
        assert calls == [0.0]


def test_interior_zero_unchanged():
    x, gx, _, ok = locate_zero(lambda x: (x * x - 2.0, x), 1.0, 2.0, -1.0, 2.0)
    assert ok and abs(x - np.sqrt(2.0)) < 1e-11
