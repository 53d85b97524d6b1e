"""Periodic orbits that may wind around angle variables: the problem and the result.

A periodic orbit of ``x' = f(x, p)`` with *winding vector* ``m`` (one integer
per angle state) satisfies

    x(T) = x(0) + sum_i m_i P_i e_i,

where ``P_i`` is the period of angle ``i`` (``Model.angles``) and ``e_i`` the
unit vector of that state. Ordinary closed orbits have ``m = 0``. Angles are
integrated as lifts, so the shift is what one period adds to the lift; since
``f`` is ``P_i``-periodic in each angle, the monodromy matrix and its Floquet
multipliers are those of the orbit on the torus.

:class:`CycleProblem` is the problem (model, parameter values, winding);
:class:`CycleGuess` a starting point (:mod:`bifurc.periodic.start` builds
them); :class:`PeriodicOrbit` the result of a solve (plain data).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..angles import winding_dict, winding_shift  # the one winding type: bifurc.angles.Winding
from ..backends.options import IntegratorOptions
from ..results import Status

__all__ = ["CycleProblem", "CycleGuess", "PeriodicOrbit", "winding_shift", "winding_dict"]


@dataclass(frozen=True)
class CycleProblem:
    """A periodic orbit to find: model, parameter values and winding vector.

    Parameters
    ----------
    model : Model
        A flow (``model.kind == "flow"``).
    params : mapping, array or None
        Parameter values (validated by ``model.param_vector``).
    winding : mapping angle name -> int, sequence, or None
        Rotations of each angle per period (see module docstring).
    backend : str, IntegratorOptions, dict or None
        How the orbit is integrated: a backend name ("heyoka", the default,
        or "scipy"), or a full :class:`~bifurc.backends.options.IntegratorOptions`
        (or a dict of its fields); see :attr:`integrator`.

    Attributes
    ----------
    p : ndarray (n_params,)
        Full parameter vector.
    shift : ndarray (n,)
        ``x(T) - x(0)`` on the lift.
    winding_map : dict
        ``{angle: int}`` for every angle of the model.
    """

    model: object
    params: object = None
    winding: object = None
    backend: object = None
    p: np.ndarray = field(init=False, repr=False, compare=False)
    shift: np.ndarray = field(init=False, repr=False, compare=False)
    winding_map: dict = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        if getattr(self.model, "kind", None) != "flow":
            raise ValueError(f"CycleProblem needs a flow; model {getattr(self.model, 'name', self.model)!r} "
                             f"is a {getattr(self.model, 'kind', type(self.model).__name__)}")
        integ = IntegratorOptions.coerce(self.backend, "CycleProblem.backend")  # refuse a bad one now
        if isinstance(self.backend, dict):  # held as the one options object
            object.__setattr__(self, "backend", integ)
        object.__setattr__(self, "p", np.array(self.model.param_vector(self.params), float))
        object.__setattr__(self, "winding_map", winding_dict(self.model, self.winding))
        object.__setattr__(self, "shift", winding_shift(self.model, self.winding_map))

    @property
    def n(self) -> int:
        return self.model.n_states

    def with_params(self, p) -> "CycleProblem":
        """The same problem at another parameter vector or dict."""
        return CycleProblem(self.model, self.model.param_vector(p), self.winding_map, self.backend)

    @property
    def integrator(self) -> IntegratorOptions:
        """:attr:`backend` as IntegratorOptions (a backend name sets only its ``backend``)."""
        return IntegratorOptions.coerce(self.backend, "CycleProblem.backend")

    def resolve(self, integrator=None):
        """``(backend object, keyword options)`` of :attr:`integrator` with the fields ``integrator`` sets."""
        return self.integrator.merged(integrator).resolve(self.model)

    def get_backend(self):
        return self.resolve()[0]


@dataclass
class CycleGuess:
    """A starting point for a shooting solve.

    Attributes
    ----------
    x0 : ndarray (n,)
        A point on (or near) the orbit, angles as lifts.
    period : float
        Estimate of the period T (> 0).
    mesh : ndarray (k, n) or None
        States at ``times`` along the guessed orbit (used by multiple
        shooting; interpolated when the segment count differs).
    times : ndarray (k,) or None
        Times of ``mesh`` rows, from 0 (first row = ``x0``) to below ``period``.
    winding : dict or None
        Winding detected with the guess (e.g. from a long integration).
    source : str
        How the guess was made.
    """

    x0: np.ndarray
    period: float
    mesh: np.ndarray | None = None
    times: np.ndarray | None = None
    winding: dict | None = None
    source: str = "user"

    def __post_init__(self):
        self.x0 = np.array(self.x0, float).ravel()
        if not (np.isfinite(self.period) and self.period > 0):
            raise ValueError(f"CycleGuess.period = {self.period!r}; expected a positive finite number")
        if not np.all(np.isfinite(self.x0)):
            raise ValueError(f"CycleGuess.x0 = {self.x0!r}; expected finite numbers")


@dataclass
class PeriodicOrbit:
    """A computed periodic orbit (plain data).

    Attributes
    ----------
    x0 : ndarray (n,)
        Point on the orbit where the phase condition holds (angles as lifts).
    period : float
        Period T (model time units; shear units for the capsule).
    winding : dict
        ``{angle: int}`` rotations per period.
    params : dict
        Parameter values.
    p : ndarray (n_params,)
    mesh : ndarray (N, n)
        Shooting points (``mesh[0] == x0``; one row for single shooting).
    residual : float
        ``max |F|`` of the matching conditions and phase condition at the end.
    iterations : int
    status : str
        ``"converged"``, or why not (Newton's status message, "equilibrium"
        when the field vanishes at the guess or the solve collapsed onto an
        equilibrium, "domain" when the guess is outside the model's domain or
        the field is not finite there; the message names the constraint).
    message : str
    method : str
        ``"single shooting"`` or ``"multiple shooting (N)"``.
    multipliers : ndarray (n-1,) complex
        Nontrivial Floquet multipliers, by decreasing modulus (empty when not
        converged).
    trivial_multiplier : complex
        The multiplier along the flow (1 for an exact orbit); NaN when not converged.
    stable : bool or None
        All nontrivial multipliers inside the unit circle (None when not converged).
    work : dict
        ``calls``, ``steps`` and ``evaluations`` of the integrations of the
        solve (see :attr:`bifurc.backends.Backend.work`).
    """

    x0: np.ndarray
    period: float
    winding: dict
    params: dict
    p: np.ndarray
    mesh: np.ndarray
    residual: float
    iterations: int
    status: Status
    message: str
    method: str
    multipliers: np.ndarray = field(default_factory=lambda: np.zeros(0, complex))
    trivial_multiplier: complex = complex("nan")
    stable: bool | None = None
    work: dict = field(default_factory=dict)

    def __post_init__(self):
        self.status = Status(self.status)  # a code or an old message string reads as the one enum

    @property
    def converged(self) -> bool:
        return self.status is Status.CONVERGED

    def to_dict(self, model=None) -> dict:
        """The JSON document of ``bifurc cycle --json`` (lists and numbers only)."""
        names = model.state_names if model is not None else None
        return {"period": float(self.period), "winding": dict(self.winding),
                "state": [float(v) for v in self.x0],
                **({"state_names": list(names)} if names else {}),
                "residual": float(self.residual),
                "multipliers": [[float(m.real), float(m.imag)] for m in self.multipliers],
                "trivial_multiplier": [float(np.real(self.trivial_multiplier)),
                                       float(np.imag(self.trivial_multiplier))],
                # the status's text: a Status is a str enum, which json.dumps writes as "converged" and the
                # files' encoder (bifurc.io.to_jsonable) as its name, "CONVERGED"
                "stable": self.stable, "status": str.__str__(self.status), "message": self.message,
                "method": self.method,
                "iterations": int(self.iterations), "params": dict(self.params)}
