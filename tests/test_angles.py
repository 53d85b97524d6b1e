"""bifurc.angles: windings and reduction modulo the periods, against hand-computed values."""
import math

import numpy as np
import pytest

from bifurc import Model
from bifurc.angles import (Winding, lift_difference, modulo, reduce_angles, same_point, torus_distance,
                           winding_dict, winding_shift)


@pytest.fixture(scope="module")
def m():
    # r (not an angle), theta (period 2 pi), phi (period pi)
    return Model("torus", {"r": 1.0, "theta": 0.0, "phi": 0.0}, {"a": 1.0},
                 {"r": "-r", "theta": "a", "phi": "2*a"}, angles={"theta": 2 * math.pi, "phi": math.pi})


def test_winding_forms_round_trip(m):
    w = Winding.of(m, {"phi": -2})
    assert w.as_dict() == {"theta": 0, "phi": -2}
    assert w.vector().tolist() == [0, 0, -2]
    np.testing.assert_array_equal(w.shift, [0.0, 0.0, -2 * math.pi])
    assert Winding.of(m, [0, 0, -2]) == w == Winding.of(m, w)
    assert winding_dict(m, None) == {"theta": 0, "phi": 0} and not Winding.of(m)
    np.testing.assert_array_equal(winding_shift(m, {"theta": 3}), [0.0, 6 * math.pi, 0.0])


def test_winding_errors_name_the_bad_value(m):
    with pytest.raises(ValueError, match="winding names 'r'"):
        Winding.of(m, {"r": 1})
    with pytest.raises(ValueError, match="winding 1 on state 'r', which is not an angle"):
        Winding.of(m, [1, 0, 0])
    with pytest.raises(ValueError, match=r"winding of 'theta' = 0.5; expected an integer"):
        Winding.of(m, {"theta": 0.5})
    with pytest.raises(ValueError, match="expected 3 integers"):
        Winding.of(m, [0, 1])
    with pytest.raises(ValueError, match=r"expected one of the angle states \['phi', 'theta'\] of model 'torus'"):
        Winding.of(m, {"x": 1})
    flat = Model("flat", {"x": 0.0, "y": 0.0}, {"a": 1.0}, {"x": "y", "y": "-a*x"})
    # a model without angles says so, not "expected one of the angle states []"
    with pytest.raises(ValueError, match=r"winding names 'x'; expected an angle state, and model 'flat' has none$"):
        Winding.of(flat, {"x": 1})


def test_winding_from_lift(m):
    dx = [5.0, 2 * 2 * math.pi + 0.1, -math.pi - 0.2]   # r moves (ignored), theta +2 turns, phi -1 turn
    assert Winding.from_lift(m, dx).as_dict() == {"theta": 2, "phi": -1}


def test_modulo_and_reduction(m):
    assert modulo(7.0, 2.0) == pytest.approx(-1.0)              # [-1, 1)
    assert modulo(7.0, 2.0, lo=0.0) == pytest.approx(1.0)       # [0, 2)
    assert modulo(1.0, 2.0) == pytest.approx(-1.0)              # the upper end maps to the lower
    assert modulo([3.0], None).tolist() == [3.0]
    x = np.array([10.0, 3 * math.pi, 1.25 * math.pi])
    np.testing.assert_allclose(reduce_angles(m, x), [10.0, -math.pi, 0.25 * math.pi], atol=1e-15)


def test_differences_distances_and_same_point(m):
    x = np.array([1.0, 0.1, 0.05])
    y = x + np.array([0.0, 4 * math.pi - 0.2, -math.pi + 0.1])   # same point up to (0, -0.2, 0.1)
    np.testing.assert_allclose(lift_difference(m, y, x)[0], [0.0, -0.2, 0.1], atol=1e-14)
    assert torus_distance(m, y, x)[0] == pytest.approx(math.hypot(0.2, 0.1), rel=1e-12)
    assert same_point(m, x, x + [0.0, 2 * math.pi, -3 * math.pi])
    assert not same_point(m, x, x + [1e-3, 2 * math.pi, 0.0])
