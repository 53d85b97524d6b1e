"""The last ``residual_jacobian`` of a zero problem of cycles, given again for the same arguments.

Every evaluation of a cycle problem integrates its shooting segments (with
variational equations); the continuation engine evaluates some points twice
in a row (a walk's start: corrected at fixed ``lam``, then evaluated for its
tangent; twice per curve, once each way), which repeats identical
integrations; each walk of a branch starts at the same point, after the other
walk's evaluations. :class:`LastEvaluation` keeps the last result (and one
pinned: the start) under a key of everything it depended on (the arguments and the problem's moving state:
phase section, borders) and hands back copies (callers modify Jacobians in
place).
"""
from __future__ import annotations

import numpy as np

__all__ = ["LastEvaluation"]


class LastEvaluation:
    """One remembered ``(F, J, Jl)`` under a key of bytes, and one pinned (:meth:`pin`)."""

    def __init__(self):
        self._key = None
        self._value = None
        self._pinned = (None, None)

    @staticmethod
    def key(*arrays) -> bytes:
        """The key of the arguments: the bytes of each array (as float64), separated by their lengths."""
        parts = []
        for a in arrays:
            b = np.ascontiguousarray(np.asarray(a, float)).tobytes()
            parts += [len(b).to_bytes(8, "little"), b]
        return b"".join(parts)

    def get(self, key: bytes):
        """Copies of the result stored (or pinned) under ``key``, or None."""
        if self._key is not None and key == self._key:
            return tuple(np.array(x, copy=True) for x in self._value)
        if self._pinned[0] is not None and key == self._pinned[0]:
            return tuple(np.array(x, copy=True) for x in self._pinned[1])
        return None

    def pin(self, key: bytes, value) -> None:
        """Keep ``value`` under ``key`` besides the last one (a branch's start: every walk begins
        there, after the other walk's evaluations)."""
        self._pinned = (key, tuple(np.array(x, copy=True) for x in value))

    def put(self, key: bytes, value) -> None:
        """Store ``value`` (a tuple of arrays, copied) under ``key``."""
        self._key = key
        self._value = tuple(np.array(x, copy=True) for x in value)
