"""Run: integrate a flow and measure its rotation frequencies."""
from __future__ import annotations

import time
from dataclasses import dataclass, field

from .common import model_of, params_of, state_vector

__all__ = ["IntegrationRun", "integrate_model", "check_integrator", "save_integration"]


def check_integrator(method, *, tol=None, rtol=None, atol=None, h=None, allow_rk4=True):
    """Refuse the integrator settings ``method`` would ignore (a ``ValueError`` naming the flag)."""
    if method == "rk4":
        if not allow_rk4:
            raise ValueError("--method rk4: fixed-step RK4 does not locate section crossings; expected taylor "
                             "or a scipy method such as dop853")
        if h is None:
            raise ValueError("--method rk4 needs a step: give --h H (e.g. --h 0.01)")
        unused = [f for f, v in (("--tol", tol), ("--rtol", rtol), ("--atol", atol)) if v is not None]
    elif method == "taylor":
        unused = [f for f, v in (("--rtol", rtol), ("--atol", atol), ("--h", h)) if v is not None]
    else:
        unused = [f for f, v in (("--tol", tol), ("--h", h)) if v is not None]
    if unused:
        what = {"rk4": "a step --h", "taylor": "a tolerance --tol"}.get(method, "--rtol and --atol")
        raise ValueError(f"{', '.join(unused)} with --method {method}: not used ({method} takes {what})")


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
    its angles after ``transient`` (default ``T / 4``).

    A Ctrl-C during the integration keeps the trajectory so far (its status ``interrupted``, its
    frequencies measured after ``transient`` where it got past it, else none). An integration out of
    its step budget raises :class:`~bifurc.errors.IntegrationError` as before, with the run of the
    steps it took as its ``run`` (status ``integration_error``, no frequencies)."""
    from ..errors import IntegrationError, TrajectoryInterrupted
    from ..integrate import integrate
    from ..results import Status
    from ..rotation import mean_frequencies
    model = model_of(model)
    params = params_of(model, params)
    x0 = None if x0 is None else state_vector(model, x0, "--x0")
    if transient is not None and not transient < T:
        raise ValueError(f"--transient {transient:g}: expected a time < --T {T:g} (the frequencies are "
                         "measured after it)")
    check_integrator(method, tol=tol, rtol=rtol, atol=atol, h=h)
    t0 = time.perf_counter()
    try:
        tr = integrate(model, x0, T, params, method=method, tol=tol, rtol=rtol, atol=atol, h=h)
    except TrajectoryInterrupted as exc:
        tr = exc.trajectory
    except IntegrationError as exc:
        if exc.trajectory is not None:  # out of its step budget: what it integrated, on the error
            exc.run = IntegrationRun(model, params, exc.trajectory, T / 4 if transient is None else transient,
                                     {}, time.perf_counter() - t0)
        raise
    wall = time.perf_counter() - t0
    transient = T / 4 if transient is None else transient
    freqs = {}
    if model.angles:
        try:
            freqs = mean_frequencies(model, tr, transient)
        except ValueError:  # an interrupted run that ended before the transient: no frequency measured
            if tr.status != Status.INTERRUPTED:
                raise
    return IntegrationRun(model, params, tr, transient, freqs, wall)


def integration_doc(res: IntegrationRun) -> dict:
    """The JSON document of ``res`` (``bifurc integrate --json``, ``integrate.json``): ``model``, ``params``,
    ``T``, ``method``, ``final_state`` (lifts; ``final_state_reduced`` with angles), ``frequencies`` after
    ``transient``, ``steps``, ``wall_s``."""
    from .common import reduced_state
    model, tr = res.model, res.trajectory
    doc = {"model": model.name, "params": res.params, "T": float(tr.t[-1]), "method": tr.method,
           "status": str(tr.status.value), "message": tr.message,
           "final_state": dict(zip(model.state_names, tr.x[-1].tolist())),
           "frequencies": res.frequencies, "transient": res.transient, "steps": tr.nsteps, "wall_s": res.wall_s}
    if model.angles:  # the angles reduced into [-P/2, P/2) (final_state keeps the lifts)
        doc["final_state_reduced"] = reduced_state(model, tr.x[-1]).tolist()
    return doc


def save_integration(res: IntegrationRun, folder, doc=None) -> list:
    """``integrate.json`` (``doc``, default :func:`integration_doc`), ``integrate.npz`` (``t``, ``x``,
    ``state_names``) and ``integrate.png`` (each state against t) in ``folder``, as one set; returns the
    paths written."""
    import json

    import numpy as np

    from ..io import to_jsonable
    from ..plot import plot_orbit_profile
    from .save import OutputFolder
    doc = integration_doc(res) if doc is None else doc
    tr = res.trajectory
    with OutputFolder(folder) as out:
        np.savez(out.path("integrate.npz"), t=tr.t, x=tr.x, state_names=np.array(list(res.model.state_names)))
        plot_orbit_profile(res.model, np.asarray(tr.t), np.asarray(tr.x), out.path("integrate.png"),
                           title=f"{res.model.name}: {tr.method}")
        p = out.path("integrate.json")
        p.write_text(json.dumps(to_jsonable({**doc, "files": [str(out.folder / f) for f in sorted(out.files)]}),
                                indent=1))
    return out.paths()
