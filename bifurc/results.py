"""One status vocabulary for every result: :class:`Status`.

Every result object of bifurc (Newton solves, trajectories, crossings, map
orbits, fixed points, periodic orbits, branches) says how it ended with a
member of :class:`Status` and a message with the details.

Design
------
``Status`` is a ``str``-valued :class:`enum.Enum`: each member *is* its
short code (``Status.CONVERGED == "converged"``), so comparisons with
strings, ``json.dump`` and ``f"{status}"`` all give the code, while
``status.message`` gives a sentence for people. ``Status(text)`` also
accepts a member's name (any case) or its message, so codes and messages
written by older versions still read back.

Two members mean "it worked": :attr:`Status.CONVERGED` for an iteration that
converged (Newton, shooting, fixed points) and :attr:`Status.SUCCESS` for a
run that reached its target (a trajectory, a crossing search, a map
orbit); :attr:`Status.ok` is true for both (and for a branch that ended
normally at its bound, its point budget or closed on itself).
"""
from __future__ import annotations

import enum

__all__ = ["Status"]


class Status(str, enum.Enum):
    """How a computation ended (see the module docstring). ``.message`` is the long form."""

    def __new__(cls, code, message):
        obj = str.__new__(cls, code)
        obj._value_ = code
        obj.message = message
        return obj

    # it worked
    SUCCESS = "success", "the run reached its target"
    CONVERGED = "converged", "converged"
    # iterations (Newton, shooting, fixed points)
    MAX_ITERATIONS = "max_iterations", "maximum number of iterations reached"
    SINGULAR = "singular", "singular Jacobian"
    NOT_FINITE = "not_finite", "residual, Jacobian or state not finite"
    NO_DESCENT = "no_descent", "line search found no decrease of the residual"
    DOMAIN = "domain", "left the domain of the model or problem"
    EQUILIBRIUM = "equilibrium", "an equilibrium, not a periodic orbit"
    FAILED = "failed", "failed"
    APERIODIC = "aperiodic", ("no close return of the integration converged to a periodic orbit: "
                              "the motion looks aperiodic")
    # runs (trajectories, crossing searches, map orbits)
    TERMINATED = "terminated", "a terminal event was reached"
    NO_CROSSING = "no_crossing", "no counted crossing within max_gap"
    MAX_TIME = "max_time", "max_time reached"
    INTEGRATION_ERROR = "integration_error", "the integration failed"
    INTERRUPTED = "interrupted", "interrupted"
    # branches
    MAX_POINTS = "max_points", "maximum number of points reached"
    BOUNDARY = "boundary", "reached the parameter bound"
    MIN_STEP = "min_step", "corrector failed at the minimum step"
    START_FAILED = "start_failed", "the starting point did not converge"
    CLOSED = "closed", "the branch closed on itself"
    HOMOCLINIC = "homoclinic", "the period diverges: the family ends on a homoclinic loop"
    UNRESOLVED = "unresolved", ("the period kept growing while the parameter no longer changed in double "
                                "precision")
    VERTICAL = "vertical", ("the family is vertical: the parameter no longer changed in double precision "
                            "while the orbits did, at an unchanged period")
    GRAZING = "grazing", "the orbit grazes the boundary of its coordinate chart (the winding switches)"
    HOPF = "hopf", "the cycles shrank onto an equilibrium at a Hopf point"
    USER_STOP = "user_stop", "reached the requested stop value"

    __str__ = str.__str__
    __format__ = str.__format__

    @property
    def ok(self) -> bool:
        """Whether the computation did what was asked (a branch: ended normally)."""
        return self in _OK

    @classmethod
    def _missing_(cls, value):
        if isinstance(value, str):
            text = value.strip()
            for m in cls:
                if text.lower() == m.name.lower() or text == m.message:
                    return m
            # messages of earlier versions
            old = {"left the domain": cls.DOMAIN, "left the domain of the problem": cls.DOMAIN,
                   "residual or Jacobian not finite": cls.NOT_FINITE}
            if text in old:
                return old[text]
        return None


_OK = frozenset({Status.SUCCESS, Status.CONVERGED, Status.MAX_POINTS, Status.BOUNDARY, Status.CLOSED,
                 Status.HOPF, Status.USER_STOP, Status.HOMOCLINIC, Status.GRAZING, Status.VERTICAL})
