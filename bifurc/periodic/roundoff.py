"""The round-off level of shooting residuals: when a stalled Newton solve is converged.

A shooting residual ``phi_T(x_0) - x_0`` cannot be evaluated more accurately
than the integrator computes the flow: relative accuracy ``acc`` (heyoka's
``tol``, scipy's ``rtol``, never below machine epsilon) times the size of the
orbit. Newton iterates whose residual sits at that level make no more progress
(the line search sees only noise); :class:`bifurc.newton.NewtonOptions` takes
the level as ``noise`` and calls such an iterate converged when its Newton step
is below the step tolerance too.
"""
from __future__ import annotations

import numpy as np

__all__ = ["flow_accuracy", "residual_noise", "parameter_resolution"]

# what the backends use when no tolerance is given (see their docstrings)
_DEFAULTS = {"heyoka": ("tol", 1e-15), "scipy": ("rtol", 1e-10)}
_EPS = float(np.finfo(float).eps)


def flow_accuracy(backend, integrator: dict | None = None) -> float:
    """Relative accuracy of one flow evaluation by ``backend`` with tolerances ``integrator``.

    Parameters
    ----------
    backend : Backend
        Its ``name`` picks the tolerance key (``"tol"`` for heyoka, ``"rtol"``
        for scipy); unknown backends: the largest of ``tol``/``rtol`` given, else 1e-10.
    integrator : dict, optional

    Returns
    -------
    float
        At least machine epsilon.
    """
    tol = dict(integrator or {})
    key, default = _DEFAULTS.get(getattr(backend, "name", ""), (None, 1e-10))
    if key is not None:
        acc = float(tol.get(key, default))
    else:
        given = [float(tol[k]) for k in ("tol", "rtol") if k in tol]
        acc = max(given) if given else default
    return max(acc, _EPS)


def residual_noise(backend, integrator, mesh, period: float, factor: float = 10.0) -> float:
    """Round-off level of the max-norm shooting residual of an orbit through ``mesh``.

    ``factor * acc * (1 + max |x| + max |T|)``: the flow's accuracy ``acc``
    (:func:`flow_accuracy`) relative to the size of the states and of the
    period (the phase row and the ``T`` column scale with them).

    Parameters
    ----------
    backend : Backend
    integrator : dict or None
    mesh : array_like, shape (N, n)
        Shooting points (angles as lifts).
    period : float
    factor : float
        Safety factor for the accumulation of local errors over a period.

    Returns
    -------
    float
        Absolute residual level (``inf`` never: a non-finite mesh gives 0, no noise allowance).
    """
    X = np.asarray(mesh, float)
    size = float(np.max(np.abs(X))) if X.size else 0.0
    if not (np.isfinite(size) and np.isfinite(period)):
        return 0.0
    return float(factor * flow_accuracy(backend, integrator) * (1.0 + size + abs(float(period))))


def parameter_resolution(lam: float) -> float:
    """The smallest change of a cycle branch's parameter near ``lam`` that counts as one.

    Above what the corrected orbits determine of the parameter, ~1e-12: a re-mesh of the
    shooting segments alone moves it by 5e-12, which is no turn of the parameter.

    Parameters
    ----------
    lam : float

    Returns
    -------
    float
        ``1e5 eps (1 + |lam|)``.
    """
    return 1e5 * _EPS * (1 + abs(lam))
