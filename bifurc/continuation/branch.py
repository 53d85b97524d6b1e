"""Results of a continuation: :class:`Branch` and :class:`SpecialPoint` (plain data)."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..results import Status

__all__ = ["Branch", "SpecialPoint", "BranchStatus", "not_interrupted"]


BranchStatus = Status  # why a branch ended: the one status enum of bifurc.results


def not_interrupted(branch):
    """``branch``, unless the engine stopped one of its walks on a KeyboardInterrupt: then raise it again.

    The engine keeps a walk's points when Ctrl-C lands inside it and ends the walk ``INTERRUPTED``
    instead of letting the exception through; a caller that goes on to other work after a branch
    (the next boundary, plateau or edge) would otherwise carry on as if nothing had been asked.

    Parameters
    ----------
    branch : Branch or branch-like
        Anything with ``status`` (and optionally ``status_backward``).

    Returns
    -------
    branch
        The same object, when neither end is ``INTERRUPTED``.

    Raises
    ------
    KeyboardInterrupt
        When either end is ``INTERRUPTED``.
    """
    if Status.INTERRUPTED in (getattr(branch, "status", None), getattr(branch, "status_backward", None)):
        raise KeyboardInterrupt("the continuation was interrupted")
    return branch


@dataclass
class SpecialPoint:
    """A located special point (plain data).

    Attributes
    ----------
    kind : str
        ``"LP"`` (fold), ``"HB"`` (Hopf), ``"BP"`` (branch point), ``"EP"``
        (end point), codim-2 labels (``"CP"``, ``"BT"``, ``"GH"``, ``"ZH"``, ``"HH"``),
        or whatever a problem names its test functions.
    u : ndarray, shape (n,)
        Unknowns of the problem at the point.
    lam : float
        Continuation parameter.
    state : ndarray
        Model state at the point.
    params : ndarray
        Full parameter vector at the point (names in the branch's ``param_names``).
    index : int
        Index of the branch point just before it (the special point lies
        between ``index`` and ``index + 1``).
    data : dict
        Kind-specific numbers (Hopf frequency, first Lyapunov coefficient,
        tangent, eigenvalues, test-function value ...).
    """

    kind: str
    u: np.ndarray
    lam: float
    state: np.ndarray
    params: np.ndarray
    index: int = 0
    data: dict = field(default_factory=dict)


@dataclass
class Branch:
    """A computed branch of solutions (plain data).

    Attributes
    ----------
    u : ndarray, shape (k, n)
        Unknowns at each point, in the order of the arclength ``s``.
    lam : ndarray, shape (k,)
        Continuation parameter.
    s : ndarray, shape (k,)
        Pseudo-arclength (0 at the starting point, negative backwards).
    state : ndarray, shape (k, n_states)
        Model state of each point.
    params : ndarray, shape (k, n_params)
        Full parameter vector of each point.
    param_names : tuple of str
    param_name : str
        Name of the continuation parameter.
    eigenvalues : ndarray, shape (k, ne) complex, or None
    stable : ndarray, shape (k,) of bool/None (object) or None
    special_points : list of SpecialPoint
    status : BranchStatus
        How the branch ended (for a two-way branch: the forward end).
    message : str
    status_backward, message_backward : BranchStatus or None, str
        How the backward half ended (two-way continuation only).
    warnings : list of str
        Anomalies that did not end the branch (e.g. an eigenvalue count that
        stayed unexplained at the minimum step).
    kind : str
        What the unknowns are (``"equilibrium"``, ``"fold curve"`` ...).
    """

    u: np.ndarray
    lam: np.ndarray
    s: np.ndarray
    state: np.ndarray
    params: np.ndarray
    param_names: tuple
    param_name: str
    eigenvalues: np.ndarray | None
    stable: np.ndarray | None
    special_points: list
    status: BranchStatus
    message: str
    status_backward: BranchStatus | None = None
    message_backward: str = ""
    warnings: list = field(default_factory=list)
    kind: str = ""
    meta: dict = field(default_factory=dict)

    def __len__(self):
        return len(self.lam)

    def param(self, name: str) -> np.ndarray:
        """Values of one parameter along the branch, shape (k,)."""
        try:
            return self.params[:, list(self.param_names).index(name)]
        except ValueError:
            raise KeyError(f"parameter {name!r} not in {list(self.param_names)}") from None

    def ends(self) -> list:
        """``(end, status, message)`` of each walked end: ``+1`` the forward end, ``-1`` the backward one."""
        out = [(1, self.status, self.message)]
        if self.status_backward is not None:
            out.append((-1, self.status_backward, self.message_backward))
        return out

    def end_index(self, end: int) -> int:
        """Row of the forward (``end = 1``) or backward (``end = -1``) end."""
        return len(self) - 1 if end == 1 else 0

    def mark_end(self, end: int, kind: str, data: dict, status, message: str) -> SpecialPoint:
        """Re-end the branch at one of its ends: a special point ``kind`` there, and the new status.

        For ends that a check after the run explains better than the engine could
        (a family whose period diverges, an orbit grazing its chart's boundary):
        the point goes first (backward end) or last (forward end) of
        :attr:`special_points`; ``data`` gets the end's previous status and message.
        """
        i = self.end_index(end)
        st, msg = ("status", "message") if end == 1 else ("status_backward", "message_backward")
        data = {**data, "previous_status": getattr(self, st).name, "previous_message": getattr(self, msg)}
        sp = SpecialPoint(kind, np.asarray(self.u[i], float).copy(), float(self.lam[i]),
                          np.asarray(self.state[i], float).copy(), np.asarray(self.params[i], float).copy(),
                          i, data)
        if end == 1:
            self.special_points.append(sp)
        else:
            self.special_points.insert(0, sp)
        setattr(self, st, status)
        setattr(self, msg, message)
        return sp

    def drop_doubling_points(self, kinds, lam: float) -> int:
        """Remove the points of ``kinds`` at ``lam`` (to 1e-6 relative) from the doubled family born at a
        period doubling there, with a warning; return how many.

        Seen from the doubled family (a cycle traversed twice, the fixed points of ``f^2k``), the flip
        at ``lam`` is a pitchfork: the old solution doubled, a multiplier +1, where the family's two
        halves join and turn (LPC/LP, BP). It is the doubling itself, not a new point.
        """
        tol = 1e-6 * (1.0 + abs(lam))
        dup = [q for q in self.special_points if q.kind in kinds and abs(q.lam - lam) < tol]
        if dup:
            self.special_points = [q for q in self.special_points if not any(q is d for d in dup)]
            self.warnings.append(f"{len(dup)} {'/'.join(kinds)} point(s) at the period doubling itself "
                                 f"({self.param_name} = {lam:.10g}) removed: the pitchfork of the doubled family")
        return len(dup)

    def points_of(self, kind: str) -> list:
        """Special points of one kind, in branch order."""
        return [sp for sp in self.special_points if sp.kind == kind]

    def summary(self) -> str:
        """One line: length, range, special points, end."""
        if len(self) == 0:
            return f"{self.kind or 'branch'} in {self.param_name}: no points; {self.message}"
        kinds = ", ".join(f"{sp.kind}@{sp.lam:.6g}" for sp in self.special_points if sp.kind != "EP")
        return (f"{self.kind or 'branch'} in {self.param_name}: {len(self)} points, "
                f"[{self.lam.min():.6g}, {self.lam.max():.6g}]; {kinds or 'no special points'}; "
                f"end: {self.message}")
