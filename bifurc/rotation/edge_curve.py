"""One traced tongue edge as plain data (:class:`FoldCurve`): a fold (LPC, LP) or a graze (GR) curve."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["FoldCurve"]


@dataclass
class FoldCurve:
    """One traced edge (plain data).

    Attributes
    ----------
    points : ndarray, shape (k, 2)
        ``(x, y)`` along the curve (arclength order, ``x`` increasing from first to last).
    ends : list of dict
        How each end ended (:func:`bifurc.rotation.edge_ends.end_doc`).
    method : str
    beyond : list of ndarray (m, 2)
        The traced curve past a cut (a cusp's other branch, past a codimension-two point).
    seconds, cpu_seconds : float
        Wall and CPU time of the tracing.
    computed : int
        Points the continuation computed (``points`` and ``beyond`` together).
    kind : str
        What the edge is: ``"LPC"`` (a fold of the locked cycle), ``"LP"`` (of a map's periodic
        point or an equilibrium), ``"GR"`` (the locked orbit's graze of its chart boundary,
        :mod:`bifurc.rotation.graze_edges`).
    """

    points: np.ndarray
    ends: list
    method: str
    beyond: list = field(default_factory=list)
    seconds: float = 0.0
    cpu_seconds: float = 0.0
    computed: int = 0
    kind: str = "LPC"

    def to_dict(self) -> dict:
        return {"type": self.kind, "points": np.asarray(self.points).tolist(), "ends": list(self.ends),
                "method": self.method, "points_computed": int(self.computed or len(self.points)),
                "seconds": self.seconds, "cpu_seconds": self.cpu_seconds}
