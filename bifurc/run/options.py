"""The choices of a run, as frozen validated dataclasses (the same choices the CLI offers).

Each class checks its values when built and raises ``ValueError`` naming the
bad value and what was expected; :func:`options_from` builds one from a
mapping and names the valid keys when it meets an unknown one.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from .._checks import is_integer

__all__ = ["Steps", "SecondParameter", "EquilibriumStart", "CycleStart", "options_from", "check_range",
           "EQUILIBRIUM_CURVES", "CYCLE_CURVES", "MAP_CURVES"]

#: The special points a two-parameter curve can follow, by what the branch is made of.
EQUILIBRIUM_CURVES = ("LP", "HB")
MAP_CURVES = ("LP", "PD", "NS")
CYCLE_CURVES = ("LPC", "PD", "NS", "GR")


def options_from(cls, mapping):
    """``cls(**mapping)``, with an unknown key named beside the valid ones (a ``ValueError``)."""
    names = [f.name for f in dataclasses.fields(cls)]
    bad = sorted(set(mapping) - set(names))
    if bad:
        raise ValueError(f"{cls.__name__}: unknown option(s) {', '.join(bad)}; valid: {', '.join(names)}")
    return cls(**mapping)


def _positive(name, v, allow_none=True):
    if v is None and allow_none:
        return
    if not (isinstance(v, (int, float, np.floating, np.integer)) and math.isfinite(v) and v > 0):
        raise ValueError(f"{name} = {v!r}: expected a finite number > 0")


def check_range(name, r):
    if r is None:
        return None
    try:
        a, b = (float(v) for v in r)
    except (TypeError, ValueError):
        raise ValueError(f"{name} = {r!r}: expected a pair (A, B) of numbers") from None
    if not (math.isfinite(a) and math.isfinite(b) and a < b):
        raise ValueError(f"{name} = {r!r}: expected finite numbers A < B")
    return a, b


def _vector(name, v):
    """``v`` as a tuple of finite floats (so that the options compare and hash as values); None stays."""
    if v is None:
        return None
    try:
        g = np.asarray(v, float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} = {v!r}: expected a vector of finite numbers") from None
    if g.ndim != 1 or not len(g) or not np.all(np.isfinite(g)):
        raise ValueError(f"{name} = {v!r}: expected a vector of finite numbers")
    return tuple(float(x) for x in g)


#: The least default ``ds_max`` of a branch of cycles (:meth:`Steps.engine_options`): their arclength
#: is mostly the period's and the orbit's change, not the parameter's, so a part of the parameter
#: range is no scale for it. Measured over ten branches of seven models (capsule: issue 14's T2, T3,
#: k_e, the 1:1 locked orbit; Brusselator, Rossler, AUTO's demos tor and plp, FitzHugh-Nagumo;
#: ``analyses/bench/cycle_steps.py``): at 0.2 instead of 0.05 the same special points (to 1e-10 in
#: the parameter) in 17 instead of 31 points (T2), 22 / 34, 61 / 152, 25 / 42, 42 / 75, and
#: FitzHugh-Nagumo's canard branch reaches its second Hopf point in 858 points (at 0.05 it stopped
#: at 2000, short of it); plp and Rossler (their range / 25 is 0.22 and 0.14) unchanged or fewer.
#: Under the turning control of cycle branches (:data:`bifurc.run.cycles.CYCLE_TARGET_TURN`, which
#: shortens the steps where a branch bends) 0.4 instead of 0.2: the same special points in 6 instead
#: of 9 points (T2), 19 / 19 (T3), 7 / 11, 40 / 52, 17 / 26, 19 / 34 (Rossler), 18 / 24 (tor), 127 /
#: 218 (plp), 469 / 865 (FitzHugh-Nagumo, 23336 / 32510 flows); at 0.5 T2's and tor's variational
#: flows grow (22 -> 29, 182 -> 295), and at 0.6 van der Pol's centre reports a BP it did not.
CYCLE_DS_MAX_MIN = 0.4


@dataclass(frozen=True)
class Steps:
    """Step control of a branch over its parameter range ``[lo, hi]``.

    Attributes
    ----------
    ds : float, optional
        Initial step (default ``(hi - lo) / 200``; equilibria, fixed points and their curves start
        at ``ds_max``, shortened where its correction fails,
        :func:`bifurc.run.equilibria.engine_options`; branches of cycles at half of it,
        :func:`bifurc.run.cycles.cycle_engine_options`).
    ds_max : float, optional
        Largest step (default ``(hi - lo) / 25``; for branches of cycles at least
        :data:`CYCLE_DS_MAX_MIN`, since their arclength is dominated by the period and the states
        (their curves: at least 0.05); branches of equilibria
        of a flow default to a tenth of their range, :data:`bifurc.run.equilibria.BRANCH_DS_MAX`,
        and their fold and Hopf curves to a quarter of theirs,
        :data:`bifurc.run.equilibria.CURVE_DS_MAX`; curves of cycles to at least a quarter of
        theirs, up to 0.5, see :meth:`engine_options`).
    max_points : int
        Points per direction.
    at : tuple of (name, value)
        Points located on the branch where a parameter (or ``"period"``)
        takes each value, labelled ``UZ`` (AUTO's UZR).
    stop_at : tuple of (name, value)
        The branch ends where the quantity reaches the value (AUTO's UZSTOP).
    """

    ds: float | None = None
    ds_max: float | None = None
    max_points: int = 2000
    at: tuple = ()
    stop_at: tuple = ()

    def __post_init__(self):
        _positive("ds", self.ds)
        _positive("ds_max", self.ds_max)
        if self.ds is not None and self.ds_max is not None and self.ds > self.ds_max:
            raise ValueError(f"ds = {self.ds!r} (--ds) exceeds ds_max = {self.ds_max!r} (--ds-max); expected "
                             "ds <= ds_max")
        if not (is_integer(self.max_points) and self.max_points >= 1):
            raise ValueError(f"max_points = {self.max_points!r}: expected an integer >= 1")
        from ..continuation import UserPoint
        for field_name in ("at", "stop_at"):
            pairs = getattr(self, field_name)
            try:
                pts = tuple(UserPoint(str(n), float(v), field_name == "stop_at") for n, v in pairs)
            except (TypeError, ValueError) as exc:
                raise ValueError(f"{field_name} = {pairs!r}: expected (name, finite value) pairs ({exc})") from None
            for u in pts:  # a period is positive: a value at or below 0 is never reached
                if u.name == "period" and not u.value > 0:
                    flag = "--at" if field_name == "at" else "--stop-at"
                    raise ValueError(f"{field_name} period = {u.value!r} ({flag} period={u.value:g}): expected a "
                                     "period > 0")
            object.__setattr__(self, field_name, tuple((u.name, u.value) for u in pts))

    def user_points(self):
        """The :class:`~bifurc.continuation.UserPoint` list of ``at`` and ``stop_at``."""
        from ..continuation import UserPoint
        return (tuple(UserPoint(n, v) for n, v in self.at) + tuple(UserPoint(n, v, True) for n, v in self.stop_at))

    def engine_options(self, lo, hi, *, cycle=False, user=True, curve=False, **kw):
        """:class:`~bifurc.continuation.ContinuationOptions` over ``[lo, hi]`` (``kw`` passed on;
        ``user``: with the ``at`` / ``stop_at`` points, not on two-parameter curves; ``curve``
        with ``cycle``: a curve of cycles (LPC, PD, NS, GR) in ``(vary, second)``, whose default
        ``ds_max`` is also at least a quarter of the second range up to 0.5, the curves' own default
        (:data:`bifurc.periodic.cycle_curves.CYCLE_STEPS`): AUTO's tor demo's PD curve took 1269
        points at a 25th of its range (0.08), 295 at 0.5, to the same ends; a quarter of plp's
        range (5) would cut the corner of its cusp of cycles, so wide ranges keep the 25th)."""
        from ..continuation import ContinuationOptions
        if user:
            kw.setdefault("user_points", self.user_points())
        width = hi - lo
        ds_max = self.ds_max
        if ds_max is None:
            if cycle:
                ds_max = max(width / 25, min(width / 4, 0.5) if curve else CYCLE_DS_MAX_MIN, 0.05)
            else:
                ds_max = max(width / 25, 1e-6)
        ds = self.ds if self.ds is not None else min(width / 200, ds_max)
        # a step shorter than the spacing of doubles at the range's bounds need not move any number:
        # the engine took such a walk, its points all equal, for a branch closed on itself (--ds 1e-18
        # on a range 0.1:1.2: 'closed on itself after arclength 3.1e-17', exit 0)
        spacing = float(np.spacing(max(abs(lo), abs(hi))))
        if ds < spacing:
            raise ValueError(f"ds = {ds!r} (--ds) is below the spacing of doubles at the range's bounds "
                             f"[{lo!r}, {hi!r}] ({spacing:.3g}): a step that short moves nothing; expected "
                             f"ds >= {spacing:.3g}")
        return ContinuationOptions(ds=ds, ds_max=max(ds_max, ds), ds_min=min(1e-8, ds), lam_min=lo, lam_max=hi,
                                   max_points=int(self.max_points), **kw)


@dataclass(frozen=True)
class SecondParameter:
    """Follow a special point of the first branch in a second parameter.

    Attributes
    ----------
    name : str
        The second parameter (the curve's continuation parameter).
    range : (float, float)
        Its bounds.
    curve : str, optional
        The kind of point followed (LP, HB for equilibria; LP, PD, NS for
        maps; LPC, PD, NS for cycles); default the first one found.
    """

    name: str
    range: tuple
    curve: str | None = None

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"second parameter name = {self.name!r}: expected a parameter name")
        object.__setattr__(self, "range", check_range(f"range of {self.name}", self.range))
        if self.range is None:
            raise ValueError(f"second parameter {self.name!r} needs a range (A, B)")


@dataclass(frozen=True)
class EquilibriumStart:
    """How an equilibrium (map: fixed point) branch starts.

    Attributes
    ----------
    guess : array (n,), optional
        A guess of the state at the starting parameters (kept as a tuple of floats).
    from_integration : float, optional
        Integrate for this time from the model's ``x0`` and start from the
        final state (a stable equilibrium). Default: the model's ``x0``.
    """

    guess: object = None
    from_integration: float | None = None

    def __post_init__(self):
        if self.guess is not None and self.from_integration is not None:
            raise ValueError("give a guess or from_integration, not both")
        _positive("from_integration", self.from_integration)
        object.__setattr__(self, "guess", _vector("guess", self.guess))


@dataclass(frozen=True)
class CycleStart:
    """How a cycle (periodic orbit) starts: from a guess, an integration or a Hopf point.

    Attributes
    ----------
    guess : array (n + 1,), optional
        A point near the orbit followed by its period.
    from_integration : float, optional
        Transient time before the close return is detected (default 1000
        when neither a guess nor a Hopf start is given).
    from_hopf : bool
        Continue the equilibrium first and start at its first Hopf point.
    x0 : array (n,), optional
        Initial state of the integration (default the model's).
    winding : dict, optional
        Rotations of each angle per period (default: 0, or as detected).
    segments : int
        Shooting segments (1 = single shooting).
    equilibrium : EquilibriumStart
        The start of the equilibrium branch of ``from_hopf``.
    """

    guess: object = None
    from_integration: float | None = None
    from_hopf: bool = False
    x0: object = None
    winding: dict | None = None
    segments: int = 1
    equilibrium: EquilibriumStart = EquilibriumStart()

    def __post_init__(self):
        given = [n for n, v in (("guess", self.guess), ("from_integration", self.from_integration)) if v is not None]
        if self.from_hopf and given:
            raise ValueError(f"from_hopf excludes {' and '.join(given)} (--from-hopf excludes --guess and "
                             "--from-integration)")
        if len(given) == 2:
            raise ValueError("give a guess or from_integration, not both")
        if self.x0 is not None and (self.guess is not None or self.from_hopf):
            raise ValueError("x0 (--x0) starts the integration of from_integration; with "
                             f"{'a guess' if self.guess is not None else 'from_hopf'} it would be ignored")
        if self.winding and self.from_hopf:
            raise ValueError("winding (--winding) with from_hopf: the cycles born at a Hopf point do not wind")
        if self.equilibrium != EquilibriumStart() and not self.from_hopf:
            raise ValueError("equilibrium (--start, --start-from-integration) starts the equilibrium branch "
                             "of from_hopf (--from-hopf); a cycle starts from a guess or an integration")
        _positive("from_integration", self.from_integration)
        # at most what the adaptive segments ever use: the shooting Jacobian is dense in N n + 1 unknowns,
        # and --segments 1000000 ended in a 29 TiB allocation's traceback
        from ..periodic.segments import SegmentPolicy
        most = SegmentPolicy().max_segments
        if not (is_integer(self.segments) and 1 <= self.segments <= most):
            raise ValueError(f"segments = {self.segments!r} (--segments): expected an integer from 1 to {most} "
                             "(SegmentPolicy.max_segments)")
        object.__setattr__(self, "guess", _vector("guess", self.guess))
        object.__setattr__(self, "x0", _vector("x0", self.x0))
        if self.winding is not None:
            for k, v in dict(self.winding).items():
                if v != round(v):
                    raise ValueError(f"winding {k}={v:g}: expected an integer number of rotations")
