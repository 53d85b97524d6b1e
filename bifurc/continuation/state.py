"""The continuation engine's state: plain data that :func:`~bifurc.continuation.engine.step` advances.

A continuation is a sequence of *walks* (one per direction of a two-way run,
one per half of a branch switch). :class:`Walk` holds one walk's recorded
points, special points, step size and end; :class:`ContinuationState` holds
the walks so far, the plan of the remaining ones, the counters and the
problem's adaptive data (:meth:`~bifurc.continuation.problem.ZeroProblem.get_state`).
Nothing else carries over from one step to the next, so a state written to
disk (:mod:`bifurc.continuation.checkpoint`) and read back in another process
continues exactly where it stopped.

:func:`state_to_data` / :func:`state_from_data` convert a state to and from
nested plain data (dicts, lists, tuples, str, int, float, complex, bool,
None and numpy arrays of numbers), the on-disk form of a checkpoint.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .branch import BranchStatus, SpecialPoint
from .problem import PointData

__all__ = ["Walk", "ContinuationState", "state_to_data", "state_from_data", "plain"]


@dataclass
class Walk:
    """One walk of a continuation (one direction from one start).

    Attributes
    ----------
    direction : int
        Sign (+1/-1) the walk started with in ``lam``.
    points : list of PointData
        Accepted points so far; the last is where the next step starts.
    s : list of float
        Arclength of each point from the walk's start.
    recovered : list of bool
        Per point: it was reached only after the corrector had failed on a
        longer step (a walk that ends at the minimum step drops the run of
        such points before its last one: they crowd towards where it failed).
    specials : list of SpecialPoint
        Special points located so far (``index``: the point just before).
    warnings : list of str
    h : float
        Length of the next step.
    TP : ndarray or None
        Test-function values at the last point (on the problem's current footing).
    counts_ok : bool
        The eigenvalue counts need not explain the next step (the first step
        of a walk that leaves a branch point).
    status : BranchStatus or None
        How the walk ended (None while it goes on).
    message : str
    """

    direction: int
    points: list = field(default_factory=list)
    s: list = field(default_factory=list)
    specials: list = field(default_factory=list)
    warnings: list = field(default_factory=list)
    recovered: list = field(default_factory=list)
    h: float = 0.0
    TP: np.ndarray | None = None
    counts_ok: bool = False
    status: BranchStatus | None = None
    message: str = ""

    @property
    def ended(self) -> bool:
        return self.status is not None

    def end(self, status: BranchStatus, message: str) -> None:
        self.status, self.message = status, message


@dataclass
class ContinuationState:
    """Everything a continuation carries from one step to the next.

    Attributes
    ----------
    method : PALC
    options : ContinuationOptions
    u0 : ndarray, shape (n,)
        Starting guess (or point) of the run.
    lam0 : float
    plan : {"one", "both", "switch"}
        One walk; two walks from one start, merged (``direction == 0``); two
        walks from a branch point along opposite tangents (branch switching).
    starts : list of dict
        How each walk of the plan starts: ``direction`` (+1/-1), ``u0``,
        ``lam0``, ``corrected`` (bool: the start is a solution already),
        ``t_start`` (ndarray or None: the initial tangent).
    walks : list of Walk
        The walks started so far; the last one is the current walk.
    problem_state : dict
        The problem's adaptive data after the last step
        (:meth:`~bifurc.continuation.problem.ZeroProblem.get_state`); restored
        before each step.
    accepted : int
        Points accepted so far, all walks together (the starts included).
    corrections : int
        Corrector runs of the steps (not of the location of special points).
    rejected : int
        Steps retried shorter (corrector failed, too sharp a turn,
        unexplained eigenvalue counts).
    interrupted : bool
        A KeyboardInterrupt stopped the current walk (the result then ends it
        as ``INTERRUPTED``); never written to a checkpoint.
    done : bool
        No step is left.
    """

    method: object
    options: object
    u0: np.ndarray
    lam0: float
    plan: str
    starts: list
    walks: list = field(default_factory=list)
    problem_state: dict = field(default_factory=dict)
    accepted: int = 0
    corrections: int = 0
    rejected: int = 0
    interrupted: bool = False
    done: bool = False

    @property
    def walk(self) -> int:
        """Index of the current walk in :attr:`starts` (-1 before the first)."""
        return len(self.walks) - 1

    @property
    def current(self) -> Walk | None:
        return self.walks[-1] if self.walks else None


# -- plain data ---------------------------------------------------------------
def plain(obj, where="state"):
    """``obj`` as plain data (numpy scalars made Python numbers); TypeError naming what is not.

    Plain data: None, bool, int, float, complex, str, numpy arrays of a
    numeric or bool dtype, and lists, tuples and str-keyed dicts of these.
    """
    if obj is None or isinstance(obj, (bool, int, float, complex, str)):
        return obj
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        if obj.dtype.kind not in "biufc":
            raise TypeError(f"{where}: numpy array of dtype {obj.dtype}; expected numbers or bools")
        return np.array(obj)
    if isinstance(obj, (list, tuple)):
        out = [plain(v, f"{where}[{i}]") for i, v in enumerate(obj)]
        return out if isinstance(obj, list) else tuple(out)
    if isinstance(obj, dict):
        for k in obj:
            if not isinstance(k, str):
                raise TypeError(f"{where}: dict key {k!r}; expected str keys")
        return {k: plain(v, f"{where}[{k!r}]") for k, v in obj.items()}
    raise TypeError(f"{where}: {type(obj).__name__} is not plain data (numbers, strings, arrays, "
                    "lists, tuples, dicts)")


def _point_to_data(pt: PointData) -> dict:
    return {"u": pt.u, "lam": pt.lam, "F": pt.F, "Ju": pt.Ju, "Jlam": pt.Jlam, "tangent": pt.tangent,
            "eigenvalues": pt.eigenvalues, "extra": pt.extra}


def _point_from_data(d: dict) -> PointData:
    return PointData(d["u"], d["lam"], d["F"], d["Ju"], d["Jlam"], d["tangent"], d["eigenvalues"],
                     dict(d["extra"]))


def _special_to_data(sp: SpecialPoint) -> dict:
    return {"kind": sp.kind, "u": sp.u, "lam": sp.lam, "state": sp.state, "params": sp.params,
            "index": sp.index, "data": sp.data}


def _special_from_data(d: dict) -> SpecialPoint:
    return SpecialPoint(d["kind"], d["u"], d["lam"], d["state"], d["params"], d["index"], dict(d["data"]))


def _walk_to_data(w: Walk) -> dict:
    return {"direction": w.direction, "points": [_point_to_data(p) for p in w.points], "s": list(w.s),
            "specials": [_special_to_data(sp) for sp in w.specials], "warnings": list(w.warnings),
            "recovered": list(w.recovered), "h": w.h, "TP": w.TP, "counts_ok": w.counts_ok,
            "status": None if w.status is None else w.status.name, "message": w.message}


def _walk_from_data(d: dict) -> Walk:
    return Walk(d["direction"], [_point_from_data(p) for p in d["points"]], list(d["s"]),
                [_special_from_data(sp) for sp in d["specials"]], list(d["warnings"]), list(d["recovered"]),
                d["h"], d["TP"],
                d["counts_ok"], None if d["status"] is None else BranchStatus[d["status"]], d["message"])


def state_to_data(state: ContinuationState) -> dict:
    """The state as nested plain data (method and options left out: the fingerprint holds them)."""
    return plain({"u0": state.u0, "lam0": state.lam0, "plan": state.plan, "starts": state.starts,
                  "walks": [_walk_to_data(w) for w in state.walks], "problem_state": state.problem_state,
                  "accepted": state.accepted, "corrections": state.corrections, "rejected": state.rejected,
                  "done": state.done})


def state_from_data(data: dict, method, options) -> ContinuationState:
    """Inverse of :func:`state_to_data`, with the run's ``method`` and ``options``."""
    return ContinuationState(method, options, data["u0"], data["lam0"], data["plan"],
                             [dict(s) for s in data["starts"]], [_walk_from_data(w) for w in data["walks"]],
                             dict(data["problem_state"]), data["accepted"], data["corrections"],
                             data["rejected"], False, data["done"])
