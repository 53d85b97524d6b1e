"""Tight references for benchmarks and stress tests: a final state in quadruple precision."""
from __future__ import annotations

import numpy as np

from ..errors import BifurcError


def quad_reference(model, x0, p, t_end: float, tol: str = "1e-24") -> np.ndarray:
    """Final state of ``x' = f(x, p)`` from ``x0`` at ``t_end`` by heyoka in ``real128``.

    The system is the heyoka backend's own translation of the model, so model
    constants are the same doubles the double-precision runs use: the
    difference measures the integrator alone.

    Parameters
    ----------
    model : Model
    x0 : array_like (n,)
    p : array_like (n_params,)
        Parameter vector (:meth:`Model.param_vector`).
    t_end : float
    tol : str
        Taylor tolerance, as a string (parsed in quadruple precision).

    Returns
    -------
    ndarray (n,)
        The state rounded to double (its own error is far below double's).

    Raises
    ------
    BifurcError
        When heyoka lacks real128 or the reference run stops early.
    """
    import heyoka as hy
    from ..backends import get_backend
    if not (hasattr(hy, "real128") and hy._with_real128()):
        raise BifurcError("heyoka was built without real128: no quadruple-precision reference")
    fp = hy.real128
    sys_, _ = get_backend(model, "heyoka")._system()
    ta = hy.taylor_adaptive(sys_, [fp(float(v)) for v in np.asarray(x0, float)],
                            pars=[fp(float(v)) for v in np.asarray(p, float)], tol=fp(tol), fp_type=fp,
                            compact_mode=True)
    res = ta.propagate_until(fp(float(t_end)))
    if res[0] != hy.taylor_outcome.time_limit:
        raise BifurcError(f"quadruple-precision reference stopped with {res[0]} at t = {float(ta.time)}")
    return np.array([float(v) for v in ta.state])


def liouville_exponent(model, x0, period: float, p, slices: int = 200, nodes: int = 16) -> float:
    """``int_0^T trace J(x(t)) dt`` along the trajectory from ``x0``: the log of the product of
    all Floquet multipliers of a periodic orbit of period ``T`` (Liouville's formula).

    Gauss-Legendre with ``nodes`` points on each of ``slices`` equal slices; the states come
    from heyoka's dense output at tol 1e-15, so the result is good to ~1e-13 absolute for
    smooth orbits.

    Parameters
    ----------
    model : Model
    x0 : array_like (n,)
    period : float
    p : array_like (n_params,)
    slices, nodes : int

    Returns
    -------
    float
    """
    from ..backends import get_backend
    g, w = np.polynomial.legendre.leggauss(nodes)
    edges = np.linspace(0.0, float(period), slices + 1)
    h = np.diff(edges)
    ts = (edges[:-1, None] + 0.5 * h[:, None] * (g[None, :] + 1)).ravel()
    tr = get_backend(model, "heyoka").trajectory(np.asarray(x0, float), (0.0, float(period)), p, t_eval=ts,
                                                 tol=1e-15)
    div = np.array([np.trace(model.numeric.J(x, p)) for x in tr.x])
    return float(np.sum((0.5 * h[:, None] * w[None, :]).ravel() * div))
