"""The contract between bifurc and its integrators.

A backend compiles one :class:`~bifurc.model.Model` and integrates it. Every
backend implements the methods of :class:`Backend` with the same meaning, so
that everything above (trajectories, shooting, Poincaré maps) is written once.

Rules every implementation follows
----------------------------------
- States are integrated as lifts: angle variables are never wrapped.
- Parameters are a full vector ``p`` (``Model.param_vector``), never a dict.
- A run whose state turns non-finite or leaves the model's domain raises
  :class:`~bifurc.errors.IntegrationError` naming time, state and
  parameters; no number computed there is returned.
- Events are :class:`Event` objects: zero crossings of a sympy expression of
  the states and parameters, located to near machine precision in time on
  the integrator's dense output.
"""
from __future__ import annotations

import math
from collections.abc import Mapping
from contextlib import contextmanager
from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import IntegrationError
from ..results import Status
from .._checks import is_integer

__all__ = ["Backend", "Event", "Trajectory", "EventRecord", "FlowSecond", "time_span",
           "SECOND_ORDER_BACKENDS"]

#: Backends that implement :meth:`Backend.flow_second`.
SECOND_ORDER_BACKENDS = ("heyoka", "scipy")


@dataclass(frozen=True)
class Event:
    """Zero crossings of ``expr(x, p)``.

    Parameters
    ----------
    expr : sympy.Expr
        Function of the model's state and parameter symbols.
    direction : {-1, 0, 1}
        Record only decreasing (-1), only increasing (+1) or all (0) crossings.
    terminal : bool
        Stop the integration at the first recorded crossing.
    name : str
        Label.
    """

    expr: "sympy.Expr"
    direction: int = 0
    terminal: bool = False
    name: str = "event"

    def __post_init__(self):
        if self.direction not in (-1, 0, 1):
            raise ValueError(f"Event direction = {self.direction!r}; expected -1, 0 or 1")


def resolve_event(model, event: Event) -> Event:
    """``event`` with its expression on ``model``'s symbols.

    The expression may be a string in the model-file grammar (``"y - 1"``)
    or a sympy expression whose symbols are named like the model's states,
    parameters and constants (``sympy.Symbol("y")``, which is not the
    model's own real symbol ``y``); another name is an error naming the
    valid ones.
    """
    import sympy as sp
    names = {s.name: s for s in model.state_symbols + model.param_symbols + model.constant_symbols}
    e = event.expr
    if isinstance(e, str):
        from ..model.expr import parse_expression
        return replace(event, expr=parse_expression(e, names))
    try:
        e = sp.sympify(e)
    except (sp.SympifyError, TypeError) as exc:
        raise ValueError(f"Event expr = {event.expr!r}; expected a string or a sympy expression "
                         "of the model's states and parameters") from exc
    known = set(names.values())
    free = e.free_symbols
    if free <= known:
        return event if e is event.expr else replace(event, expr=e)
    bad = sorted(s.name for s in free if s.name not in names)
    if bad:
        raise ValueError(f"Event expr {e}: unknown name(s) {', '.join(bad)}; expected states, parameters or "
                         f"constants of model {model.name!r}: {', '.join(names)}")
    return replace(event, expr=e.xreplace({s: names[s.name] for s in free if s not in known}))


@dataclass
class EventRecord:
    """Crossings of one event: times ``t`` (k,), states ``x`` (k, n)."""

    t: np.ndarray
    x: np.ndarray


@dataclass
class Trajectory:
    """A computed trajectory (plain data).

    Attributes
    ----------
    t : numpy.ndarray, shape (n,)
        Output times (step ends, or the requested ``t_eval``).
    x : numpy.ndarray, shape (n, n_states)
        States at ``t``, angles as lifts; the last row is the final state.
    params : dict
        Parameter values used.
    method : str
        Integration method.
    status : str
        ``"success"`` or ``"terminated"`` (a terminal event was reached).
    message : str
    nfev : int
        Right-hand side evaluations (scipy) or Taylor steps (heyoka).
    nsteps : int
        Accepted steps.
    events : list of EventRecord
        One per requested event.
    state_names : tuple of str
    """

    t: np.ndarray
    x: np.ndarray
    params: dict
    method: str
    status: Status = Status.SUCCESS
    message: str = ""
    nfev: int = 0
    nsteps: int = 0
    events: list = field(default_factory=list)
    state_names: tuple = ()

    def __post_init__(self):
        self.status = Status(self.status)  # a code or an old message string reads as the one enum

    def __getitem__(self, name):
        """Time series of one state by name, e.g. ``traj["phi"]``."""
        return self.x[:, list(self.state_names).index(name)]

    @property
    def x_final(self):
        return self.x[-1]


@dataclass(frozen=True)
class FlowSecond:
    """The flow and its first and second derivatives at one time (plain data).

    For the flow ``x(t1) = phi(x0, p)`` of ``x' = f(x, p)`` from ``x(t0) = x0``:

    Attributes
    ----------
    x : ndarray, shape (n,)
        ``x(t1)``.
    Phi : ndarray, shape (n, n)
        ``d x_i(t1) / d x0_j`` (the state-transition matrix).
    Phi_p : ndarray, shape (n, k)
        ``d x_i(t1) / d p_a`` for the ``k`` parameters ``params``.
    Phi_xx : ndarray, shape (n, n, n)
        ``d^2 x_i(t1) / d x0_j d x0_l`` (symmetric in ``j, l``).
    Phi_xp : ndarray, shape (n, n, k)
        ``d^2 x_i(t1) / d x0_j d p_a`` (``dPhi / dp_a`` is ``Phi_xp[:, :, a]``).
    params : tuple of int
        Indices (into ``Model.param_vector``) of the parameters of ``Phi_p`` and ``Phi_xp``.
    nsteps : int
        Accepted steps.
    nfev : int
        Right-hand-side evaluations (scipy) or Taylor steps (heyoka).
    method : str
    """

    x: np.ndarray
    Phi: np.ndarray
    Phi_p: np.ndarray
    Phi_xx: np.ndarray
    Phi_xp: np.ndarray
    params: tuple
    nsteps: int = 0
    nfev: int = 0
    method: str = ""


def time_span(t_span):
    """``T`` or ``(t0, t1)`` as two finite floats; anything else is a ValueError naming it."""
    if isinstance(t_span, (int, float, np.integer, np.floating)) and not isinstance(t_span, bool):
        t0, t1 = 0.0, float(t_span)
    elif isinstance(t_span, (tuple, list, np.ndarray)) and len(t_span) == 2:
        try:
            t0, t1 = (float(v) for v in t_span)
        except (TypeError, ValueError):
            t0 = t1 = float("nan")
    else:
        raise ValueError(f"t_span = {t_span!r}; expected a final time T or a pair (t0, t1)")
    if not (math.isfinite(t0) and math.isfinite(t1)):  # floats here: math, a tenth of numpy's cost
        raise ValueError(f"t_span = {t_span!r}; expected finite times")
    return t0, t1


class Backend:
    """Base class of integrators: the contract for implementers.

    Subclasses set :attr:`name` and implement :meth:`trajectory`,
    :meth:`flow` and :meth:`flow_jacobian`. The constructor receives the
    model; compiled code is built lazily and cached.

    Methods
    -------
    trajectory(x0, t_span, p, *, t_eval=None, events=(), **tolerances) -> Trajectory
    flow(x0, t_span, p, **tolerances) -> ndarray (n,)
        Final state only (the fast path of Newton loops).
    flow_jacobian(x0, t_span, p, *, with_params=False, params=None, **tolerances)
        -> (x_final (n,), Phi (n, n)[, dxdp (n, k)])
        The state-transition matrix d x(t1) / d x(t0) from the variational
        equations, and optionally the sensitivities to the parameters
        ``params`` (default: all); see :meth:`flow_jacobian`.
    flow_second(x0, t_span, p, *, params=None, **tolerances) -> FlowSecond
        Second-order variational equations: the second derivatives of the flow
        in the initial state and mixed in (state, parameter). Backends listed in
        :data:`SECOND_ORDER_BACKENDS` implement it.

    The keyword options of every method are those
    :meth:`bifurc.backends.options.IntegratorOptions.backend_options` gives
    for the backend; any other keyword is a TypeError (never ignored).

    Attributes
    ----------
    work : dict
        Work done by this backend object so far: ``calls`` (integrator
        calls), ``steps`` (accepted steps) and ``evaluations`` (right-hand
        side evaluations: scipy's ``nfev``, 4 per RK4 step, one Taylor
        coefficient evaluation per heyoka step). Results that integrate
        report the difference over their computation (:meth:`work_since`).
    """

    name = "base"

    def __init__(self, model):
        if model.kind != "flow":
            raise ValueError(f"model {model.name!r} is a {model.kind}; integrators need a flow "
                             "(iterate maps with bifurc.maps)")
        self.model = model
        self.work = {"calls": 0, "steps": 0, "evaluations": 0}

    def _count(self, steps, evaluations, calls=1):
        w = self.work
        w["calls"] += int(calls)
        w["steps"] += int(steps)
        w["evaluations"] += int(evaluations)

    def work_since(self, before: dict) -> dict:
        """The work done since ``before`` (a copy of :attr:`work`)."""
        return {k: self.work[k] - before.get(k, 0) for k in self.work}

    # -- helpers shared by implementations ---------------------------------
    @staticmethod
    def _span(t_span):
        """``T`` -> ``(0, T)``; ``(t0, t1)`` -> floats; a ValueError for anything not finite."""
        return time_span(t_span)

    def _fail(self, message, t, x, p):
        raise IntegrationError(f"model {self.model.name!r}: {message}", t=float(t),
                               state=np.asarray(x, float), params=self.model.param_dict(p))

    def _params(self, p):
        """``p`` as the parameter vector: a mapping of names (missing: defaults) is accepted, as everywhere."""
        if p is None or isinstance(p, Mapping):
            return self.model.param_vector(p)
        return p

    def _events(self, events) -> tuple:
        """``events`` with each expression on the model's own symbols (:func:`resolve_event`)."""
        return tuple(resolve_event(self.model, ev) for ev in events)

    def _check_start(self, t, x, p):
        """The initial state: in the domain, and the vector field finite there."""
        self._check_state(t, x, p)  # also x's shape and finiteness
        # every flow starts here (a cycle continuation: ~100 a run): plain lists and math.isfinite, not numpy
        f = self.model.numeric.raw("f")(np.asarray(x, float).tolist(), np.asarray(p, float).tolist())
        if not all(map(math.isfinite, np.asarray(f, float).ravel().tolist())):
            self._fail("the vector field is not finite at the initial state (a singularity of the model)",
                       t, x, p)

    def _check_state(self, t, x, p):
        why = self.model.domain_violation(x, p)
        if why:
            self._fail(why, t, x, p)

    def trajectory(self, x0, t_span, p, *, t_eval=None, events=(), **options):  # pragma: no cover
        raise NotImplementedError

    def flow(self, x0, t_span, p, **options):  # pragma: no cover
        raise NotImplementedError

    def flow_jacobian(self, x0, t_span, p, *, with_params=False, params=None, **options):  # pragma: no cover
        """The flow, its state-transition matrix and optionally its parameter sensitivities.

        Parameters
        ----------
        x0 : array_like, shape (n,)
        t_span : float or (float, float)
        p : array_like, shape (n_params,), or mapping
        with_params : bool
            Also return ``d x(t1) / d p_a`` for the parameters ``params``.
        params : sequence of int or str, optional
            The parameters (indices into ``Model.param_vector``, or names) whose sensitivities
            are returned, in this order (default: all). Without ``with_params`` it names the
            variational system that computes ``Phi`` (heyoka compiles one integrator per sorted
            set: the set of a run's other calls lets one integrator serve all of them); ``Phi``
            is the same to round-off whatever the set. A call without ``params`` and without
            ``with_params`` inside :meth:`variational_set` uses that set.
        **options
            The backend's tolerances.

        Returns
        -------
        x1 : ndarray, shape (n,)
        Phi : ndarray, shape (n, n)
            ``d x_i(t1) / d x0_j``.
        dxdp : ndarray, shape (n, k)
            ``d x_i(t1) / d p_params[a]`` (only with ``with_params``).

        Raises
        ------
        ValueError
            ``params`` with an index out of range, an unknown name or a repeat (naming it).
        """
        raise NotImplementedError

    @contextmanager
    def variational_set(self, params):
        """Within the block, :meth:`flow_jacobian` calls that give neither ``params`` nor
        ``with_params`` integrate the sensitivities of ``params`` (indices or names) alongside
        ``Phi``: a run that differentiates in those parameters elsewhere then loads one
        compiled variational integrator, not two (heyoka; a scipy run ignores the set). The
        previous set is restored on leaving.
        """
        before = self._default_set
        self._default_set = self._sensitivity_set(params)[1]
        try:
            yield self
        finally:
            self._default_set = before

    #: The parameter set (sorted indices) of Phi-only variational flows; None: all (see variational_set).
    _default_set = None

    def flow_second(self, x0, t_span, p, *, params=None, **tol) -> FlowSecond:
        """The flow with its first and second derivatives (see :class:`FlowSecond`).

        Parameters
        ----------
        x0 : array_like, shape (n,)
        t_span : float or (float, float)
        p : array_like, shape (n_params,)
        params : sequence of int, optional
            Indices of the parameters to differentiate in (default: all).
        **tol
            The backend's tolerances.
        """
        raise NotImplementedError(f"backend {self.name!r} has no second-order variational equations; "
                                  f"use one of {list(SECOND_ORDER_BACKENDS)}")

    def _param_indices(self, params):
        """``params`` (indices into ``Model.param_vector`` or parameter names) as a tuple of
        parameter indices (default: all); a ValueError names a bad or repeated item."""
        m = self.model.n_params
        if params is None:
            return tuple(range(m))
        if isinstance(params, (str, bytes)) or not isinstance(params, (tuple, list, np.ndarray)):
            raise ValueError(f"params = {params!r}; expected a sequence of parameter indices or names")
        names = self.model.param_names
        idx = []
        for i in params:
            if isinstance(i, str):
                if i not in names:
                    raise ValueError(f"params = {params!r}: {i!r} is not a parameter of model "
                                     f"{self.model.name!r}; expected one of {', '.join(names)}")
                i = names.index(i)
            elif not (is_integer(i) and 0 <= i < m):
                raise ValueError(f"params = {params!r}: {i!r} is no parameter index of model "
                                 f"{self.model.name!r}; expected indices in 0..{m - 1} or names")
            idx.append(int(i))
        if len(set(idx)) != len(idx):
            raise ValueError(f"params = {params!r}; expected distinct parameters")
        return tuple(idx)

    def _sensitivity_set(self, params):
        """``(indices as asked, sorted indices)`` of a ``params`` argument (None: all), memoised:
        every variational flow asks (~100 a cycle continuation)."""
        memo = self.__dict__.setdefault("_sets", {})
        # memoised by value only where equal means the same: True == 1 and 1.0 == 1 are not
        plain = params is None or (type(params) is tuple and all(type(i) in (int, str) for i in params))
        hit = memo.get(params) if plain else None
        if hit is None:
            idx = self._param_indices(params)
            hit = (idx, tuple(sorted(idx)))
            if plain:
                memo[params] = hit
        return hit

    def flow_many(self, X0, t_span, P, **tol):
        """Final states of many runs (ensembles, parameter scans).

        Parameters
        ----------
        X0 : array_like, shape (k, n)
            Initial states.
        t_span : float or (float, float)
            Common time span.
        P : array_like, shape (k, m) or (m,)
            Parameter vectors, one per run or one for all.

        Returns
        -------
        X1 : ndarray, shape (k, n)
            Final states; the rows of failed runs are NaN.
        failures : dict of int to str
            Index of each failed run and the reason (the IntegrationError message, or the
            ParameterError of a parameter set out of bounds).

        Backends may override this with a vectorised version (heyoka: batch mode);
        this default loops over :meth:`flow`.
        """
        from ..errors import IntegrationError, ParameterError
        X0 = np.atleast_2d(np.asarray(X0, float))
        P = np.asarray(P, float)
        P = np.broadcast_to(P, (len(X0), self.model.n_params)) if P.ndim == 1 else P
        out = np.full_like(X0, np.nan)
        failures = {}
        for i, (x0, p) in enumerate(zip(X0, P)):
            try:
                self.model.param_vector(p)  # the bounds and checks, as for a dict of parameters
                out[i] = self.flow(x0, t_span, p, **tol)
            except (IntegrationError, ParameterError) as exc:  # one bad set must not lose the others
                failures[i] = str(exc)
        return out, failures
