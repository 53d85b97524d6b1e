"""The trajectory driver: :func:`integrate`.

One function for every method; the method picks the backend (the table and
the validation are :class:`bifurc.backends.options.IntegratorOptions`).
"""
from __future__ import annotations

from .errors import ModelError

# numpy, the model package and the backends (~0.1 s together) load on the first integration:
# ``import bifurc`` binds ``integrate`` without them (the CLI sets up its process before numpy
# loads; see bifurc.cli.main), and a run that integrates nothing never loads the backends.

__all__ = ["integrate", "resolve_method"]


def __getattr__(name):
    if name == "resolve_method":
        from .backends.options import resolve_method
        return resolve_method
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def integrate(model, x0=None, t_span=100.0, params=None, method="taylor", tol=None, *,
              rtol=None, atol=None, h=None, t_eval=None, events=(), backend=None,
              max_steps=10**7, options=None) -> "Trajectory":
    """Integrate a flow from ``x0`` over ``t_span``.

    Parameters
    ----------
    model : Model or str
        A model or the name/path of one (:func:`bifurc.load_model`).
    x0 : array_like, shape (n_states,), optional
        Initial state (default: the model's default state). Angles as lifts.
    t_span : float or (float, float)
        Final time (starting at 0) or ``(t0, t1)``; ``t1 < t0`` integrates
        backwards (not with "rk4").
    params : dict, optional
        Parameter values by name; missing ones take their defaults.
    method : str
        "taylor" (default), a scipy method ("dop853", ...), or "rk4".
    tol : float, optional
        Taylor tolerance (default 1e-15).
    rtol, atol : float, optional
        scipy tolerances (defaults 1e-10, 1e-12).
    h : float
        RK4 step.
    t_eval : array_like, optional
        Output times, increasing in the direction of integration, inside
        ``t_span``; else every step is returned.
    events : sequence of Event
        Zero crossings to record (see :class:`bifurc.backends.Event`).
    backend : {"heyoka", "scipy"}, optional
        Force a backend (``backend="scipy"`` with "taylor" runs DOP853).
    max_steps : int
        Step budget; exceeding it raises.
    options : IntegratorOptions or dict, optional
        The same settings as one object; the fields it sets win over the
        keyword arguments above (a dict with an unknown key is refused).

    Returns
    -------
    Trajectory
        ``.t`` (n,), ``.x`` (n, n_states); the last row is the state at the
        end of ``t_span`` (or at a terminal event).

    Raises
    ------
    IntegrationError
        If the state turns non-finite or leaves the model's domain.
    ParameterError, ModelError, ValueError
        For bad parameters, states or options.
    """
    import numpy as np
    from .backends import Event
    from .backends.base import time_span
    from .backends.options import IntegratorOptions, resolve_method
    from .model import load_model
    model = load_model(model)
    if model.kind != "flow":
        raise ModelError(f"model {model.name!r} is a map; iterate it with bifurc.maps.iterate")
    x0 = model.x0 if x0 is None else np.asarray(x0, dtype=float)
    if x0.shape != (model.n_states,):
        raise ModelError(f"x0 has shape {x0.shape}; expected ({model.n_states},) for states "
                         f"{', '.join(model.state_names)}")
    p = model.param_vector(params)
    t0, t1 = time_span(t_span)
    if t_eval is not None:
        t_eval = np.asarray(t_eval, float)
        lo, hi = min(t0, t1), max(t0, t1)
        if t_eval.ndim != 1 or not np.all(np.isfinite(t_eval)) or np.any(t_eval < lo) or np.any(t_eval > hi):
            raise ValueError(f"t_eval must be a 1-D grid inside t_span = ({t0}, {t1})")
        d = np.diff(t_eval) * np.sign(t1 - t0)
        if np.any(d <= 0):
            raise ValueError("t_eval must be strictly monotone in the direction of integration")
    for ev in events:
        if not isinstance(ev, Event):
            raise TypeError(f"events must be bifurc.Event objects, got {type(ev).__name__}")
    if not isinstance(method, str):  # None is "the backend's default" in IntegratorOptions, not here
        resolve_method(method, backend, tol, rtol, atol, h)  # raises, naming the bad method
    integ = IntegratorOptions(method, tol, rtol, atol, h, max_steps, backend).merged(
        IntegratorOptions.coerce(options, "integrate(options=...)"))
    be, opts = integ.resolve(model)
    return be.trajectory(x0, (t0, t1), p, t_eval=t_eval, events=tuple(events), **opts)
