"""The time budget and the chunk policy of a long event search.

A search for ``want`` event crossings (section crossings of one trajectory or
of a SIMD batch) integrates in chunks: long enough that the integrator's
per-call cost is paid rarely, short enough that one call's memory stays
bounded and a stop condition is checked often. :class:`ChunkPolicy` is that
policy, written once for the scalar and the batch drivers; :func:`budget_stop`
says when the search must stop.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from ..results import Status

__all__ = ["ChunkPolicy", "budget_stop"]


def budget_stop(t, t_last, t_stop, max_gap, max_time):
    """``(status, message)`` when a crossing search must stop at time ``t``, else None.

    It stops when no counted crossing came for ``max_gap`` time units (since
    ``t_last``) or when ``t`` reached ``t_stop`` (the start plus ``max_time``).
    The status is a :class:`bifurc.results.Status`.
    """
    if t - t_last > max_gap:
        return Status.NO_CROSSING, f"no counted crossing for {t - t_last:g} time units (max_gap = {max_gap:g})"
    if t >= t_stop:
        return Status.MAX_TIME, f"max_time = {max_time:g} reached"
    return None


@dataclass(frozen=True)
class ChunkPolicy:
    """Length of the integration windows of a crossing search.

    Parameters
    ----------
    chunk : float or None
        Fixed window length; None: adapted to the crossing rate so that the
        rest of the wanted crossings come in about one call.
    max_chunk : float
        Upper bound of every window (bounds the memory of one call).
    max_gap : float
        Windows never exceed the longest allowed time without a crossing.
    """

    chunk: float | None = None
    max_chunk: float = 1e6
    max_gap: float = math.inf

    def first(self) -> float:
        """The first window: ``chunk``, or 100 time units; at most ``max_chunk``."""
        return float(min(self.chunk or 100.0, self.max_chunk))

    def next(self, chunk, found, want, t, t_start) -> float:
        """The window after one that ended at ``t`` with ``found`` of ``want`` crossings since ``t_start``."""
        if self.chunk is not None:
            return self.first()
        rate = found / max(t - t_start, 1e-300)
        left = want - found
        # 10 % margin on the expected time, plus a little in proportion to the time already spent
        chunk = 2 * chunk if rate == 0 else 1.1 * left / rate + 1e-3 * (t - t_start)
        return float(min(max(chunk, 1e-6 * max(abs(t), 1.0)), self.max_chunk, self.max_gap))
