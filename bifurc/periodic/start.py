"""Starting guesses for periodic orbits: from a long integration or from a Hopf point.

From an integration: run past a transient, then look for the first close
return of the trajectory to its own starting point on the torus (angles
compared modulo their periods). The time of the return estimates the period;
how far each angle's lift advanced, in whole periods, is the winding vector.

From a Hopf point: at an equilibrium ``x_e`` whose Jacobian has a pair of
eigenvalues ``+-i omega`` (the one closest to the imaginary axis is taken),
the emerging cycle is ``x_e + eps Re(q e^{i omega t})`` to first order, with
period ``2 pi / omega`` (Kuznetsov 2004, sec. 3.5; ``q`` is the critical
eigenvector).
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..backends.options import IntegratorOptions
from ..angles import Winding, lift_difference as torus_difference, torus_distance, winding_dict
from ..results import Status
from .cycles import CycleGuess

__all__ = ["guess_from_integration", "returns_from_integration", "cycle_from_integration", "guess_from_hopf",
           "solve_from_hopf", "hopf_data", "torus_distance", "torus_difference"]


def _closest_on_polyline(D, X, cand):
    """Smallest distance from ``xa`` to the sampled path on ``[i-1, i+1]`` (straight pieces), for every
    candidate sample ``i`` in ``cand`` (k,): ``(dist (k,), s (k,))`` with ``s`` the fractional sample index.

    ``D`` (m, n) is ``X - xa`` with the angles reduced (:func:`torus_difference` of every sample); a piece
    ``[j, j+1]`` keeps the lift step ``X[j+1] - X[j]``, so nothing wraps inside it.
    """
    best_d = np.full(len(cand), np.inf)
    best_s = cand.astype(float)
    for j in (cand - 1, cand):
        a = D[j]
        v = X[j + 1] - X[j]
        vv = np.einsum("ij,ij->i", v, v)
        s = np.where(vv == 0, 0.0, np.clip(-np.einsum("ij,ij->i", a, v) / np.where(vv == 0, 1.0, vv), 0.0, 1.0))
        dist = np.linalg.norm(a + s[:, None] * v, axis=1)
        closer = dist < best_d  # ties keep the earlier piece
        best_d = np.where(closer, dist, best_d)
        best_s = np.where(closer, j + s, best_s)
    return best_d, best_s


def _section_return(D, X, t, c, i, s):
    """The time the sampled path crosses the section through ``xa`` normal to ``c = f(xa)`` near the
    close return at sample ``i`` (``s``: its fractional sample index on the polyline).

    The closest point of the polyline puts the return time within O(dt^2) of the orbit's period, which
    leaves Newton a residual of ~1e-7 on the capsule: two iterations where the converged step is
    checked against ``step_tol``. The section's values ``c . (x_k - xa)`` at the four samples around
    the return (along one lift: the steps ``X[k] - X[j]`` from the piece's start) give the crossing
    by inverse cubic interpolation, to O(dt^4) (~1e-10: one iteration). Where they do not bracket
    a zero monotonically within a sample of ``s`` (no transversal crossing: a near miss of a torus or
    chaotic path, the window's ends), the polyline's time is kept.
    """
    dt = t[1] - t[0]
    j = min(int(np.floor(s)), i)
    linear = float(s * dt)  # linear interpolation between samples
    if not (1 <= j and j + 2 < len(X)):
        return linear
    gv = (D[j] + (X[j - 1:j + 3] - X[j])) @ c  # (4,)
    dg = np.diff(gv)
    if not (np.all(dg > 0) or np.all(dg < 0)) or not gv[0] * gv[3] < 0:
        return linear
    tk = t[j - 1:j + 3]
    T = 0.0  # inverse Lagrange interpolation of t(g) at g = 0
    for k in range(4):
        wk = 1.0
        for m_ in range(4):
            if m_ != k:
                wk *= gv[m_] / (gv[m_] - gv[k])
        T += wk * tk[k]
    T = float(T)
    return T if (np.isfinite(T) and abs(T - linear) <= dt) else linear


def guess_from_integration(problem, x0=None, transient: float = 1000.0, *, window: float | None = None,
                           samples_per_unit: float = 20.0, return_tol: float = 1e-2,
                           min_period: float | None = None, **tol) -> CycleGuess:
    """A cycle guess from a long integration (period and winding detected).

    Parameters
    ----------
    problem : CycleProblem
        Model and parameters (its winding is ignored: it is detected).
    x0 : ndarray (n,), optional
        Initial state (default the model's).
    transient : float
        Integration time discarded before looking for a return (> 0).
    window : float, optional
        Time searched for the return after the transient (default
        ``max(transient, 50)``).
    samples_per_unit : float
        Sampling density of the search (per model time unit); the candidate
        return is refined to the local minimum of the sampled distance.
    return_tol : float
        Accept the first local minimum of the torus distance below this.
    min_period : float, optional
        Returns closer in time than this are ignored (default: 5 samples).
    **tol
        Integrator options (fields of :class:`~bifurc.backends.options.IntegratorOptions`,
        over the problem's; an unknown one is an error).

    Returns
    -------
    CycleGuess
        With ``winding`` (dict), ``mesh``/``times`` (one period of samples) and
        ``source = "integration"``.

    Raises
    ------
    ValueError
        No return within ``return_tol`` in the window (the attractor may be a
        torus, chaotic, an equilibrium, or the window too short); the message
        gives the closest return found.
    """
    guesses, msg = _returns(problem, x0, transient, window, samples_per_unit, return_tol, min_period, tol,
                            limit=1)
    if not guesses:
        raise ValueError(msg)
    return guesses[0]


def returns_from_integration(problem, x0=None, transient: float = 1000.0, *, window: float | None = None,
                             samples_per_unit: float = 20.0, return_tol: float = 0.1,
                             min_period: float | None = None, **tol) -> list:
    """Every close return of a long integration, as guesses in time order (see :func:`guess_from_integration`).

    Same parameters, but with a looser default ``return_tol``; returns an
    empty list when there is none.
    """
    return _returns(problem, x0, transient, window, samples_per_unit, return_tol, min_period, tol)[0]


def _returns(problem, x0, transient, window, samples_per_unit, return_tol, min_period, tol, *, winding=None,
             limit=None, first=None):
    """The close returns as guesses in time order, and a message when there is none.

    ``winding`` (a dict) keeps only returns with that winding, ``limit`` stops after that many
    guesses (a long integration has hundreds of returns; a caller trying a few needs only those),
    ``first`` (a dict, filled in) receives the winding of the earliest return.
    """
    model = problem.model
    if not (transient >= 0 and np.isfinite(transient)):
        raise ValueError(f"transient = {transient!r}; expected a finite number >= 0")
    window = max(float(transient), 50.0) if window is None else float(window)
    if not window > 0:
        raise ValueError(f"window = {window!r}; expected a positive number")
    if not return_tol > 0:
        raise ValueError(f"return_tol = {return_tol!r}; expected a positive number")
    be, tol = problem.resolve(IntegratorOptions.coerce(tol, "integrator options"))
    xs = model.x0 if x0 is None else np.asarray(x0, float)
    xa = be.flow(xs, float(transient), problem.p, **tol) if transient > 0 else xs.copy()
    k = max(int(np.ceil(window * samples_per_unit)), 10)
    t_all = np.linspace(0.0, window, k + 1)
    # A caller that wants the first few returns (``limit``) usually has them in the first part of
    # the window (T3 of issue 14: 6 returns of a period ~12 in a window of 3000): that part of the
    # same sample grid is searched first, and the whole window only where it holds too few.
    m = len(t_all) if limit is None else min(len(t_all), max(k // 16, int(np.ceil(100.0 * samples_per_unit))) + 1)
    while True:
        out, msg = _returns_in(problem, model, be, tol, xa, t_all[:m], transient, window, return_tol, min_period,
                               winding, limit, first)
        if m == len(t_all) or len(out) >= limit:
            return out, msg
        m = len(t_all)
        if first is not None:
            first.clear()


def _returns_in(problem, model, be, tol, xa, t, transient, window, return_tol, min_period, winding, limit, first):
    """:func:`_returns` on the samples at the times ``t`` (a leading part of the window's grid)."""
    tr = be.trajectory(xa, (0.0, float(t[-1])), problem.p, t_eval=t, **tol)
    X = tr.x
    t = tr.t[:len(X)]
    D = torus_difference(model, X, xa)
    d = np.linalg.norm(D, axis=1)  # torus_distance(model, X, xa)
    i_min = 5 if min_period is None else max(int(np.searchsorted(t, min_period)), 1)
    # Local minima of the sampled distance after the initial departure (vectorised: a long
    # integration has ~10^5 samples), each with two samples after it (_section_return reads them:
    # a leading part of the grid then refines its returns as the whole window does).
    idx = np.arange(max(i_min, 1), len(d) - 2)
    cand = idx[(d[idx] <= d[idx - 1]) & (d[idx] <= d[idx + 1])]
    scale = np.max(d) if len(X) else 1.0
    if scale < 1e-9:  # a start that found nothing (the CLI's exit 1), not bad input
        from ..errors import StartFailed
        raise StartFailed("the trajectory does not move (an equilibrium?); no cycle to detect")
    dist, s_ret = _closest_on_polyline(D, X, cand)
    good = np.flatnonzero(dist < return_tol)
    if not len(good):
        j = int(np.argmin(dist)) if len(dist) else None
        msg = (f"closest return {dist[j]:.3g} at t = {s_ret[j] * (t[1] - t[0]):.6g}" if j is not None
               else "no return")
        return [], (f"no return of the trajectory within return_tol = {return_tol} in a window of "
                    f"{window:g} after a transient of {transient:g} ({msg}); try a longer transient "
                    "or window, or a larger return_tol")
    out = []
    # Every guess's mesh is a leading slice (a view) of the one sampled path: copying it for each
    # of hundreds of returns cost O(returns * samples). Read-only, as the guesses share it.
    X.flags.writeable = False
    t.flags.writeable = False
    c = None  # f(xa): the normal of the section through xa (evaluated at the first return)
    for g in good:
        i = int(cand[g])
        w = winding_dict(model, Winding.from_lift(model, X[i] - xa))
        if first is not None and not first:
            first.update(w)
        if winding is not None and w != winding:
            continue
        if c is None:
            c = np.asarray(model.rhs(xa, problem.p), float)
        T = _section_return(D, X, t, c, i, float(s_ret[g]))
        keep = int(np.searchsorted(t, T, side="left"))  # t is increasing: t[:keep] is t < T
        out.append(CycleGuess(xa, T, mesh=X[:keep], times=t[:keep], winding=w, source="integration"))
        if limit is not None and len(out) >= limit:
            break
    return out, ""


def cycle_from_integration(problem, x0=None, transient: float = 1000.0, method=None, options=None, *,
                           winding=None, return_tol: float = 0.1, max_tries: int = 6, **kw):
    """The periodic orbit a long integration settles on, converged by shooting.

    Close returns (:func:`returns_from_integration`, loose tolerance) are
    tried in time order; the first that converges to an orbit without
    multipliers outside the unit circle (what an attractor has) is returned,
    else the first that converges at all. Unlike a single tight return
    tolerance, this finds the period also where the orbit attracts slowly
    (near a torus or fold bifurcation, where returns stay far apart for long).

    Parameters
    ----------
    problem : CycleProblem
        Model and parameters (its winding is not used).
    x0, transient
        As for :func:`guess_from_integration`.
    method, options
        As for :func:`~bifurc.periodic.shooting.solve_cycle`.
    winding : mapping, optional
        Only returns with this winding are tried.
    return_tol : float
    max_tries : int
    **kw
        Passed to :func:`returns_from_integration`.

    Returns
    -------
    (PeriodicOrbit, CycleGuess)
        The orbit (status says whether it converged) and the guess it came from.

    Raises
    ------
    ValueError
        No close return at all (message as in :func:`guess_from_integration`).
    """
    from .cycles import CycleProblem
    from .shooting import ShootingOptions, SingleShooting, solve_cycle
    method = SingleShooting() if method is None else method
    options = ShootingOptions() if options is None else options
    want = winding_dict(problem.model, winding) if winding is not None else None
    first_w = {}  # the earliest return's winding: one period; later ones are its multiples
    guesses, msg = _returns(problem, x0, transient, kw.pop("window", None), kw.pop("samples_per_unit", 20.0),
                            return_tol, kw.pop("min_period", None), kw, winding=want, limit=max_tries,
                            first=first_w)
    if not guesses and not first_w:
        raise ValueError(msg)
    if not guesses:
        fmt = lambda w: ",".join(f"{k}={v}" for k, v in w.items())  # noqa: E731
        raise ValueError(f"no close return with winding {fmt(want)} after a transient of {transient:g}: "
                         f"the orbit turns {fmt(first_w)} per period; try --winding {fmt(first_w)}")
    first = None
    for g in guesses[:max_tries]:
        orbit = solve_cycle(CycleProblem(problem.model, problem.p, g.winding, problem.backend), g, method, options)
        half = None if orbit.converged else _half_guess(g)
        if half is not None:
            # At a period doubling the attractor's returns come at twice the orbit's period, where the
            # orbit traversed twice has the multiplier (-1)^2 = 1 twice and shooting stalls (Rossler at
            # its PD c = 2.832445028: 30 iterations, residual 1.9e-12); the orbit itself is regular
            once = solve_cycle(CycleProblem(problem.model, problem.p, half.winding, problem.backend), half,
                               method, options)
            if once.converged:
                orbit, g = once, half
        if orbit.converged:
            if np.all(np.abs(orbit.multipliers) <= 1.0 + 1e-6):
                return orbit, g
            first = first or (orbit, g)
    if first is not None:
        return first
    # None converged: on a chaotic (or quasi-periodic) attractor the close returns are only near
    # misses, and the last, longest one is where shooting is hopeless; say so instead of its failure.
    tried = guesses[:max_tries]
    periods = ", ".join(f"{x.period:.6g}" for x in tried)
    msg = (f"{Status.APERIODIC.message} (tried {len(tried)} close returns of the integration, periods "
           f"{periods}; the last: {orbit.status}: {orbit.message}); the attractor may be chaotic or a torus: "
           "try another start, a guess, or other parameters")
    return replace(orbit, status=Status.APERIODIC, message=msg), g


def _half_guess(g: CycleGuess):
    """``g`` at half its period (its mesh up to there, its winding halved), or None where a winding
    is odd: the guess of the orbit a return at twice its period went round twice."""
    w = g.winding or {}
    if any(v % 2 for v in w.values()):
        return None
    T = 0.5 * g.period
    mesh = times = None
    if g.mesh is not None and g.times is not None:
        keep = max(int(np.searchsorted(g.times, T, side="left")), 1)
        mesh, times = g.mesh[:keep], g.times[:keep]
    winding = None if g.winding is None else {a: v // 2 for a, v in w.items()}
    return CycleGuess(g.x0, T, mesh=mesh, times=times, winding=winding, source=g.source)


def hopf_data(model, x_eq, params=None):
    """Critical pair at an equilibrium: ``(omega, q, lam)``.

    Parameters
    ----------
    model : Model
    x_eq : ndarray (n,)
        Equilibrium (not checked beyond a warning-free evaluation).
    params : mapping or array, optional

    Returns
    -------
    omega : float
        ``Im lam > 0`` of the complex eigenvalue closest to the imaginary axis.
    q : ndarray (n,) complex
        Its eigenvector, normalised to ``|q| = 1`` with ``Re q . Im q = 0``.
    lam : complex
        The eigenvalue (``Re lam ~ 0`` at a Hopf point).

    Raises
    ------
    ValueError
        No complex eigenvalue pair.
    """
    A = model.jacobian(np.asarray(x_eq, float), params)
    lam, V = np.linalg.eig(A)
    idx = [i for i in range(len(lam)) if lam[i].imag > 1e-12 * max(1.0, abs(lam[i]))]
    if not idx:
        raise ValueError(f"the Jacobian at {list(map(float, x_eq))} has no complex eigenvalue pair "
                         f"(eigenvalues {lam}); not a Hopf point")
    i = min(idx, key=lambda j: abs(lam[j].real))
    q = V[:, i]
    # Rotate q so that its real and imaginary parts are orthogonal: a
    # well-conditioned start of the phase condition.
    a = np.real(q @ q)
    b = np.imag(q @ q)
    q = q * np.exp(-0.5j * np.arctan2(b, a))
    q = q / np.linalg.norm(q)
    return float(lam[i].imag), q, complex(lam[i])


def guess_from_hopf(model, x_eq, params=None, amplitude: float = 1e-2, samples: int = 32) -> CycleGuess:
    """The first-order cycle ``x_e + amplitude * Re(q e^{i omega t})``, period ``2 pi / omega``.

    Parameters
    ----------
    model : Model
    x_eq : ndarray (n,)
        Equilibrium at (or near) the Hopf point.
    params : mapping or array, optional
    amplitude : float
        ``eps`` above (in state units); the cycle's true amplitude grows like
        the square root of the distance to the Hopf point.
    samples : int
        Mesh rows of the guess (for multiple shooting).
    """
    if not (amplitude > 0 and np.isfinite(amplitude)):
        raise ValueError(f"amplitude = {amplitude!r}; expected a positive number")
    omega, q, _ = hopf_data(model, x_eq, params)
    T = 2 * np.pi / omega
    t = np.arange(samples) * T / samples
    mesh = np.asarray(x_eq, float)[None, :] + amplitude * np.real(q[None, :] * np.exp(1j * omega * t)[:, None])
    return CycleGuess(mesh[0], T, mesh=mesh, times=t, winding=winding_dict(model, None), source="hopf")


def solve_from_hopf(problem, x_eq, method=None, options=None,
                    amplitudes=(0.01, 0.03, 0.1, 0.2, 0.3, 0.5, 1.0)):
    """Converge the cycle near a Hopf point at the problem's parameters, trying amplitudes in turn.

    At fixed parameters the cycle is isolated and its amplitude unknown (it
    scales like the square root of the distance to the Hopf point, with a
    coefficient set by the first Lyapunov coefficient), so guesses of
    increasing amplitude are tried; solves that fail or collapse onto the
    equilibrium are skipped. Following the family from the Hopf point itself
    is the continuation's job.

    Parameters
    ----------
    problem : CycleProblem
    x_eq : ndarray (n,)
        The equilibrium at these parameters.
    method, options
        As for :func:`bifurc.periodic.shooting.solve_cycle`.
    amplitudes : sequence of float
        Relative to ``1 + |x_eq|``.

    Returns
    -------
    PeriodicOrbit
        The first converged orbit, or the last failure.
    """
    from .shooting import ShootingOptions, SingleShooting, solve_cycle
    method = SingleShooting() if method is None else method
    options = ShootingOptions() if options is None else options
    scale = 1.0 + float(np.linalg.norm(x_eq))
    orbit = None
    for a in amplitudes:
        g = guess_from_hopf(problem.model, x_eq, problem.p, amplitude=a * scale)
        orbit = solve_cycle(problem, g, method, options)
        if orbit.converged:
            return orbit
    return orbit
