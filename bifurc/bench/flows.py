"""Counts of heyoka's integrations, the cost of cycle points, for benchmarks.

:func:`count_flows` wraps :class:`~bifurc.backends.heyoka_backend.HeyokaBackend`'s ``flow``,
``flow_jacobian`` and ``flow_second`` once per process, each call adding one to its name in
:data:`FLOWS`; a benchmark sets the counts to zero (:func:`reset`) before what it measures and reads
them after (:func:`weighted` for a total in plain-integration units).
"""
from __future__ import annotations

__all__ = ["FLOWS", "count_flows", "reset", "weighted", "ORDER2_WEIGHT"]

#: Calls of each counted method since the last :func:`reset` (once :func:`count_flows` ran).
FLOWS = {"flow": 0, "flow_jacobian": 0, "flow_second": 0}
#: What an order-2 variational integration (``flow_second``) costs in first-order ones on the
#: capsule (analyses/bench/cycle_curves.py counts it so).
ORDER2_WEIGHT = 12


def count_flows() -> dict:
    """Wrap the counted methods (once per process) and return :data:`FLOWS`."""
    from ..backends.heyoka_backend import HeyokaBackend
    for name in FLOWS:
        real = getattr(HeyokaBackend, name)
        if getattr(real, "_counted", False):
            continue

        def counted(self, *a, _real=real, _name=name, **k):
            FLOWS[_name] += 1
            return _real(self, *a, **k)
        counted._counted = True
        setattr(HeyokaBackend, name, counted)
    return FLOWS


def reset() -> None:
    """Every count to zero."""
    for k in FLOWS:
        FLOWS[k] = 0


def weighted(plain: float = 0.0, first: float = 1.0, second: float = ORDER2_WEIGHT) -> float:
    """``plain * flow + first * flow_jacobian + second * flow_second`` since the last reset."""
    return plain * FLOWS["flow"] + first * FLOWS["flow_jacobian"] + second * FLOWS["flow_second"]
