"""Type tests of option values: numbers of the kind a field expects, and not bools.

``isinstance(True, int)`` holds, so a check ``isinstance(v, int) and v >= 1`` takes ``True`` as 1
(``ContinuationOptions(max_points=True)`` ran one point); numpy's integers and floats are numbers
of these kinds (``numbers.Integral``, ``numbers.Real``) where ``isinstance(v, int)`` refused them.
"""
from __future__ import annotations

import numbers

__all__ = ["is_integer", "is_real"]


def is_integer(v) -> bool:
    """Whether ``v`` is an integer (``int`` or a numpy integer), not a bool."""
    return isinstance(v, numbers.Integral) and not isinstance(v, bool)


def is_real(v) -> bool:
    """Whether ``v`` is a real number (int, float or their numpy kinds), not a bool; NaN and the
    infinities included (the caller checks finiteness)."""
    return isinstance(v, numbers.Real) and not isinstance(v, bool)
