"""Options of the crossing search, return maps and the Poincaré map.

How trajectories are integrated is :class:`bifurc.backends.IntegratorOptions`
(re-exported here); how long and in what windows a crossing search runs is
:class:`ReturnMapOptions`; how a Poincaré map looks for its return is
:class:`PoincareOptions`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field


from ..backends.options import IntegratorOptions
from ..backends.search import ChunkPolicy
from .._checks import is_integer

__all__ = ["IntegratorOptions", "ReturnMapOptions", "PoincareOptions", "MAX_TRAJECTORIES", "MAX_COUNT"]


def _locating(integrator, what) -> IntegratorOptions:
    """``integrator`` as IntegratorOptions (or a dict of its fields) that can locate section crossings."""
    integ = IntegratorOptions.coerce(integrator, what)
    if integ.backend_options()[0] == "rk4":
        raise ValueError(f"{what}: method 'rk4' (fixed-step RK4) does not locate section crossings; expected "
                         "method 'taylor' or a scipy method such as 'dop853'")
    return integ


#: The most trajectories of one ensemble (``ReturnMapOptions.trajectories``, ``--trajectories``).
MAX_TRAJECTORIES = 64

#: The most iterates of a map (``iterate_map``'s ``n + transient``: a map's ``--T`` + ``--transient``,
#: ``--n`` + ``--transient``) or crossings of a return map (``ReturnMapOptions.n``, ``--n``) one run
#: computes. Every iterate or crossing is kept in memory and each costs ~2.5 us and ~200 bytes (the
#: circle map) or ~12 us (a section crossing): 10**7 are ~25 s to minutes and ~2 GB, while a weighted
#: Birkhoff average converges faster than any power of its window and the runs of this package use
#: 10**3 to 10**6. Beyond it a run would exhaust the memory (``--T 1e12``) or never end.
MAX_COUNT = 10**7


@dataclass(frozen=True)
class ReturnMapOptions:
    """Options of :func:`section_crossings` and :func:`return_map`.

    Parameters
    ----------
    n : int
        Number of counted crossings wanted (>= 1; a return map of ``n``
        crossings has ``n - 1`` pairs).
    transient : float
        Time integrated, and discarded, before counting.
    chunk : float or None
        Time per integration call; None: adapted to the crossing rate so
        that the rest of the ``n`` crossings come in about one call.
    max_chunk : float
        Upper bound of adapted chunks (bounds the memory of one call).
    max_gap : float
        Stop (status ``"no_crossing"``) after this long without a counted crossing.
    max_time : float
        Stop (status ``"max_time"``) after this much time in all.
    trajectories : int
        Number of trajectories the ``n`` crossings are collected from. 1 (the
        default): one long trajectory, as in the paper. ``B > 1``: after the
        transient, ``B`` states ``spread`` time units apart along the
        trajectory start ``B`` trajectories that are integrated together
        (heyoka's SIMD batch integrator, about 4x the crossings per second
        for B = 4 or 8); pairs are only formed within each trajectory.
    spread : float
        Time between the ensemble's starting states.
    workers : int
        Processes the ensemble is split over (heyoka only; each process
        integrates its share of the trajectories as one batch). Worth it from
        about 1e5 crossings: a process takes about a second to start.
    integrator : IntegratorOptions or dict
        How trajectories are integrated (not RK4, which cannot locate crossings).
    """

    n: int = 1000
    transient: float = 0.0
    chunk: float | None = None
    max_chunk: float = 1e6
    max_gap: float = 1e4
    max_time: float = math.inf
    trajectories: int = 1
    spread: float = 100.0
    workers: int = 1
    integrator: IntegratorOptions = field(default_factory=IntegratorOptions)

    def __post_init__(self):
        if not (is_integer(self.trajectories) and 1 <= self.trajectories <= MAX_TRAJECTORIES):
            raise ValueError(f"ReturnMapOptions.trajectories = {self.trajectories!r}; expected an integer "
                             f"from 1 to {MAX_TRAJECTORIES}")
        if not (is_integer(self.workers) and 1 <= self.workers <= self.trajectories):
            raise ValueError(f"ReturnMapOptions.workers = {self.workers!r}; expected an integer from 1 to "
                             f"trajectories = {self.trajectories}")
        if not (self.spread > 0 and math.isfinite(self.spread)):
            raise ValueError(f"ReturnMapOptions.spread = {self.spread!r}; expected a positive finite number")
        if not (is_integer(self.n) and 1 <= self.n <= MAX_COUNT):
            raise ValueError(f"ReturnMapOptions.n = {self.n!r}; expected an integer from 1 to {MAX_COUNT} "
                             "(maps.options.MAX_COUNT)")
        if not (self.transient >= 0 and math.isfinite(self.transient)):
            raise ValueError(f"ReturnMapOptions.transient = {self.transient!r}; expected a finite number >= 0")
        if self.chunk is not None and not (self.chunk > 0 and math.isfinite(self.chunk)):
            raise ValueError(f"ReturnMapOptions.chunk = {self.chunk!r}; expected a positive number or None")
        for name in ("max_chunk", "max_gap"):
            v = getattr(self, name)
            if not (v > 0 and math.isfinite(v)):
                raise ValueError(f"ReturnMapOptions.{name} = {v!r}; expected a positive finite number")
        if not self.max_time > 0:
            raise ValueError(f"ReturnMapOptions.max_time = {self.max_time!r}; expected a positive number")
        object.__setattr__(self, "integrator", _locating(self.integrator, "ReturnMapOptions.integrator"))

    @property
    def chunks(self) -> ChunkPolicy:
        """The window policy of the search (:class:`~bifurc.backends.search.ChunkPolicy`)."""
        return ChunkPolicy(self.chunk, self.max_chunk, self.max_gap)


@dataclass(frozen=True)
class PoincareOptions:
    """Options of :class:`PoincareMap`.

    Parameters
    ----------
    min_return_time : float
        Crossings sooner than this after the start are not returns (the start
        itself lies on the section).
    max_return_time : float
        Give up (:class:`NoReturnError`) when no counted crossing comes sooner.
    first_chunk : float
        Length of the first integration window searched for the return;
        afterwards the last return time found sets it.
    integrator : IntegratorOptions
    """

    min_return_time: float = 1e-8
    max_return_time: float = 1e4
    first_chunk: float = 10.0
    integrator: IntegratorOptions = field(default_factory=IntegratorOptions)

    def __post_init__(self):
        if not (self.min_return_time >= 0 and math.isfinite(self.min_return_time)):
            raise ValueError(f"PoincareOptions.min_return_time = {self.min_return_time!r}; expected >= 0")
        for name in ("max_return_time", "first_chunk"):
            v = getattr(self, name)
            if not (v > 0 and math.isfinite(v)):
                raise ValueError(f"PoincareOptions.{name} = {v!r}; expected a positive finite number")
        if not self.max_return_time > self.min_return_time:
            raise ValueError(f"PoincareOptions.max_return_time = {self.max_return_time!r}; expected > "
                             f"min_return_time = {self.min_return_time!r}")
        object.__setattr__(self, "integrator", _locating(self.integrator, "PoincareOptions.integrator"))


