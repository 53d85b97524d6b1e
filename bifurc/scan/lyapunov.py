"""Lyapunov exponents from the variational equations (Benettin et al., periodic QR).

The tangent dynamics is integrated with the backend's ``flow_jacobian`` over
short intervals ``dt``; after each interval the propagated frame ``Phi Q`` is
re-orthonormalised by a QR factorisation and ``log |R_ii|`` accumulated
(Benettin, Galgani, Giorgilli, Strelcyn, Meccanica 15, 9 (1980); Shimada and
Nagashima, Prog. Theor. Phys. 61, 1605 (1979)). The exponents are the sums
divided by the elapsed time; the error bar is the difference between the
estimates over the whole window and over its first half, as for the Birkhoff
averages of :mod:`bifurc.rotation.birkhoff`.

Units: inverse time units of the model (for the capsule, per shear unit).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..backends import get_backend
from ..errors import IntegrationError
from ..model import load_model
from .._checks import is_integer, is_real

__all__ = ["LyapunovOptions", "LyapunovResult", "lyapunov_spectrum", "MAX_MERGE"]

#: Most intervals ``dt`` integrated between two renormalisations (:attr:`LyapunovOptions.spread`).
MAX_MERGE = 32


@dataclass(frozen=True)
class LyapunovOptions:
    """How to compute the exponents (validated).

    Parameters
    ----------
    T : float
        Averaging window (time units), after ``transient``.
    transient : float
        Time integrated before the window (without the tangent dynamics).
    dt : float
        Renormalisation interval (time units): short enough that ``Phi`` stays
        well conditioned (``exp(lambda_1 dt)`` far below 1/eps).
    k : int or None
        Number of exponents (the largest ``k``); None: all.
    tol : float
        Integrator tolerance.
    spread : float
        Largest stretching ratio ``max |R_ii| / min |R_ii|`` allowed over one
        renormalisation: where the frame stretches slowly (the capsule's
        exponents are ~0.01-0.1) up to :data:`MAX_MERGE` intervals ``dt`` are
        integrated at once, as many as keep the ratio measured over the last
        interval below ``spread``. The sums of ``log |R_ii|`` over the window
        do not depend on where the frame is renormalised (the QR factors of a
        product telescope), so this changes rounding only, not the exponents;
        the integrations, QR factorisations and their overhead are fewer (the
        Lorenz system, ratio ~2e3 per dt = 0.5, is never merged). 1 merges
        nothing.
    """

    T: float = 200.0
    transient: float = 0.0
    dt: float = 0.5
    k: int | None = None
    tol: float = 1e-12
    spread: float = 1e6

    def __post_init__(self):
        for name in ("T", "dt", "tol"):
            v = getattr(self, name)
            if not (is_real(v) and math.isfinite(v) and v > 0):
                raise ValueError(f"LyapunovOptions.{name} = {v!r}; expected a positive finite number")
        if not (math.isfinite(self.transient) and self.transient >= 0):
            raise ValueError(f"LyapunovOptions.transient = {self.transient!r}; expected a finite number >= 0")
        if self.dt > self.T / 4:
            raise ValueError(f"LyapunovOptions.dt = {self.dt!r}; expected at most T/4 = {self.T / 4:g}")
        if not (is_real(self.spread) and math.isfinite(self.spread) and self.spread >= 1):
            raise ValueError(f"LyapunovOptions.spread = {self.spread!r}; expected a finite number >= 1")
        if self.k is not None and not (is_integer(self.k) and self.k >= 1):
            raise ValueError(f"LyapunovOptions.k = {self.k!r}; expected None or an integer >= 1")

    @classmethod
    def from_dict(cls, d: dict) -> "LyapunovOptions":
        """Build from a mapping; an unknown key is an error naming the valid ones."""
        from ..run.options import options_from
        return options_from(cls, d)


@dataclass
class LyapunovResult:
    """Exponents (plain data).

    Attributes
    ----------
    exponents : numpy.ndarray, shape (k,)
        Largest first (per time unit); empty when the run failed.
    errors : numpy.ndarray, shape (k,)
        ``|estimate over T - estimate over T/2|``.
    x_end : numpy.ndarray, shape (n,)
    status : str
        ``"ok"`` or ``"failed"``.
    message : str
    """

    exponents: np.ndarray
    errors: np.ndarray
    x_end: np.ndarray
    status: str = "ok"
    message: str = ""

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def largest(self) -> float:
        return float(self.exponents[0]) if self.ok and self.exponents.size else math.nan


def lyapunov_spectrum(model, params=None, x0=None, options: LyapunovOptions = LyapunovOptions()) -> LyapunovResult:
    """The largest ``k`` Lyapunov exponents of the motion from ``x0``.

    Parameters
    ----------
    model : Model or str
        A flow.
    params : dict or array, optional
    x0 : array_like, shape (n,), optional
    options : LyapunovOptions

    Returns
    -------
    LyapunovResult
        ``status="failed"`` (no numbers) when the run left the domain.
    """
    model = load_model(model)
    p = model.param_vector(params)
    x = np.array(model.x0 if x0 is None else x0, float)
    n = model.n_states
    k = n if options.k is None else min(options.k, n)
    be = get_backend(model)
    steps = max(4, int(round(options.T / options.dt)))
    dt = options.T / steps
    half = steps // 2
    Q = np.eye(n)[:, :k]
    sums = np.zeros(k)
    sums_half = None
    t = 0.0
    try:
        if options.transient > 0:
            x = be.flow(x, (0.0, options.transient), p, tol=options.tol)
            t = options.transient
        i, m, renorm = 0, 1, 0
        while i < steps:
            j = min(i + m, half if i < half else steps)  # the half window ends on a renormalisation
            x, Phi = be.flow_jacobian(x, (t, t + (j - i) * dt), p, tol=options.tol)
            t += (j - i) * dt
            Q, R = np.linalg.qr(Phi @ Q)
            d = np.abs(np.diag(R))
            if not np.all(np.isfinite(d)) or np.any(d == 0):
                return LyapunovResult(np.zeros(0), np.zeros(0), x, "failed",
                                      f"the tangent frame degenerated at t = {t:.6g}")
            ld = np.log(d)
            sums += ld
            renorm += 1
            # log of the stretching ratio per interval dt, measured over this renormalisation
            rate = (np.max(ld) - np.min(ld)) / (j - i) if k > 1 else abs(ld[0]) / (j - i)
            m = int(min(MAX_MERGE, max(1, math.floor(math.log(options.spread) / max(rate, 1e-300)))))
            i = j
            if i == half:
                sums_half = sums.copy()
    except IntegrationError as exc:
        return LyapunovResult(np.zeros(0), np.zeros(0), x, "failed", str(exc))
    full = sums / (steps * dt)
    first = sums_half / (half * dt)
    order = np.argsort(-full)
    return LyapunovResult(full[order], np.abs(full - first)[order], x, "ok",
                          f"Benettin, {renorm} QR renormalisations (every {dt:.3g} or a multiple) over "
                          f"T = {options.T:g}")
