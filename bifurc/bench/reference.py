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
