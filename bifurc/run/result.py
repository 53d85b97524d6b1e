"""What a run returns: the diagram and what it was computed from (plain data)."""
from __future__ import annotations

from dataclasses import dataclass, field

from ..continuation.branch import BranchStatus

__all__ = ["ContinuationRun", "FAILED", "PROFILES_INTERRUPTED"]

#: How a branch ends by failure (exit status 1 of the CLI); bounds, CLOSED, the maximum number of points
#: and the edge of the model's domain are ordinary ends.
FAILED = (BranchStatus.MIN_STEP, BranchStatus.START_FAILED)

#: ``branch.meta`` key set (True) where Ctrl-C stopped :func:`~bifurc.run.cycles.add_orbit_profiles`: the
#: run was interrupted after its branch was complete (the CLI's exit status 130).
PROFILES_INTERRUPTED = "profiles_interrupted"


@dataclass
class ContinuationRun:
    """A continuation run: its branches joined in a diagram.

    Attributes
    ----------
    diagram : BifurcationDiagram
        The branches (equilibria, cycles, curves) in the order they were computed.
    model : Model
    params : dict
        The starting parameter values, by name.
    vary : str
        The first continuation parameter; ``lam_range`` its bounds.
    lam_range : (float, float)
    second : SecondParameter or None
    period_columns : list of (int or None)
        Per branch: the column of ``branch.u`` holding the period (cycle branches and their
        curves), else None.
    winding : dict
        ``{angle: int}`` of cycles (empty for equilibria).
    start_orbit : PeriodicOrbit or None
        The first orbit of a cycle branch.
    wall_s : float
        Wall-clock time of the computation.
    """

    diagram: object
    model: object
    params: dict
    vary: str
    lam_range: tuple
    second: object = None
    period_columns: list = field(default_factory=list)
    winding: dict = field(default_factory=dict)
    start_orbit: object = None
    wall_s: float = 0.0

    @property
    def branches(self):
        return self.diagram.branches

    def failures(self) -> list:
        """``[(branch index, message), ...]`` of the branches that ended by failure (either end)."""
        out = []
        for i, b in enumerate(self.diagram.branches):
            for st, msg in ((b.status, b.message), (b.status_backward, b.message_backward)):
                if st in FAILED:
                    out.append((i, msg or st.value))
        return out
