"""Run: integrate a flow and measure its rotation frequencies."""
from __future__ import annotations

import time
from dataclasses import dataclass, field

from .common import model_of, params_of, state_vector

__all__ = ["IntegrationRun", "integrate_model"]


@dataclass
class IntegrationRun:
    """A trajectory and the mean rotation frequencies of its angles after ``transient``.

    Attributes
    ----------
    model : Model
    params : dict
    trajectory : Trajectory
    transient : float
    frequencies : dict
        ``{angle: rotations per unit time}`` (empty without angles).
    wall_s : float
    """

    model: object
    params: dict
    trajectory: object
    transient: float
    frequencies: dict = field(default_factory=dict)
    wall_s: float = 0.0


def integrate_model(model, T: float = 4000.0, *, params=None, x0=None, transient=None, method: str = "taylor",
                    tol=None, rtol=None, atol=None, h=None) -> IntegrationRun:
    """Integrate ``model`` over ``[0, T]`` (:func:`bifurc.integrate`) and measure the rotation frequencies of
    its angles after ``transient`` (default ``T / 4``)."""
    from ..integrate import integrate
    from ..rotation import mean_frequencies
    model = model_of(model)
    params = params_of(model, params)
    x0 = None if x0 is None else state_vector(model, x0, "--x0")
    if transient is not None and not transient < T:
        raise ValueError(f"--transient {transient:g}: expected a time < --T {T:g} (the frequencies are "
                         "measured after it)")
    if method == "rk4" and h is None:
        raise ValueError("--method rk4 needs a step: give --h H (e.g. --h 0.01)")
    t0 = time.perf_counter()
    tr = integrate(model, x0, T, params, method=method, tol=tol, rtol=rtol, atol=atol, h=h)
    wall = time.perf_counter() - t0
    transient = T / 4 if transient is None else transient
    freqs = mean_frequencies(model, tr, transient) if model.angles else {}
    return IntegrationRun(model, params, tr, transient, freqs, wall)
