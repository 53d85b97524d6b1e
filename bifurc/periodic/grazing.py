"""Cycle families that graze the boundary of their coordinate chart (GR points).

The capsule and the fluid vesicle are written in polar-like coordinates: the
deformation ``alpha`` and the angle ``theta`` (and ``phi``) of the shape, with
a coordinate singularity at ``alpha = 0`` that trajectories do not cross
(``../shared/MODEL.md``, "Where it is hard"). A family of swinging orbits whose
minimum of ``alpha`` goes to 0 does not collapse: the orbit grazes
``alpha = 0``, where ``theta`` jumps by about ``+-pi/2``, and beyond it the
motion tumbles (``theta`` winds). In shooting coordinates the family cannot
go on with its winding; today it ends at the minimum step or with a spurious
"collapsed" domain message.

:func:`grazing_end` reads the tail of a cycle branch: the minimum over the
orbit of the chart coordinate (``|alpha|``) decreases monotonically towards 0;
a power law ``min alpha = C |p* - p|^k`` fitted on the tail gives the grazing
parameter ``p*`` and the exponent ``k`` (1 for a transversal passage).
:func:`mark_grazing_ends` ends such a branch with status ``GRAZING`` and a
special point ``GR`` whose data has the minimum of alpha, ``p*``, ``k`` and the
windings on both sides (before: the branch's; after: a long integration just
beyond ``p*``).

Which coordinate bounds the chart: ``model.chart_boundary`` (a state name)
where the model declares it, else :data:`CHART_BOUNDARIES` by model name.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..continuation.branch import BranchStatus
from ..errors import IntegrationError

__all__ = ["CHART_BOUNDARIES", "chart_boundary", "minimum_of", "orbit_minimum", "GrazingEnd", "grazing_end",
           "continue_through_graze",
           "mark_grazing_ends"]

#: models whose chart has a boundary at ``state = 0`` (the symmetry of MODEL.md joins its two sides)
CHART_BOUNDARIES = {"vesicle": "alpha", "capsule": "alpha"}


def chart_boundary(model) -> int | None:
    """Index of the state whose zero bounds the model's chart, or None."""
    name = getattr(model, "chart_boundary", None) or CHART_BOUNDARIES.get(model.name)
    if name is None or name not in model.state_names:
        return None
    return model.state_index(name)


def minimum_of(sys, u, p, index: int, around: float | None = None):
    """The minimum of ``|x_index|`` over the orbit ``u = [x_0 .. x_{N-1}, T]`` of a ShootingSystem at ``p``.

    Samples (4000 over the period, or 401 over ``+-2 %`` of it around the phase ``around`` of a
    previous minimum), then zooms around the smallest sample (201 samples over two spacings) until
    the samples there differ by less than ``1e-6`` of the minimum: the passage near the boundary is
    fast (its duration is of the order of the minimum over the speed), so the zoom goes on until it
    resolves it. Each sample is integrated from the mesh point that starts its segment.

    Returns
    -------
    (k, t_rel, value, phase)
        Segment, time from its start, ``min |x_index|``, and the time over the period.
    """
    X, T = sys.unpack(np.asarray(u, float))
    h = T / sys.N

    def values(ts):
        out = np.empty(len(ts))
        k_of = np.minimum((ts // h).astype(int), sys.N - 1)
        for k in np.unique(k_of):
            sel = np.nonzero(k_of == k)[0]
            rel = ts[sel] - k * h
            if rel.max() <= 0:
                out[sel] = abs(X[k, index])
                continue
            tr = sys.backend.trajectory(X[k], (0.0, float(rel.max())), p, t_eval=rel, **sys.tol)
            if len(tr.t) < len(sel):
                raise IntegrationError("the orbit could not be re-integrated to its minimum")
            out[sel] = np.abs(tr.x[:len(sel), index])
        return out

    full = around is None
    center, half, count = (T / 2, T / 2, 4000) if full else (float(around) * T, 0.02 * T, 401)
    for it in range(16):
        grid = center + np.linspace(-half, half, count)
        ts, inv = np.unique(np.mod(grid, T), return_inverse=True)  # a window may wrap around t = 0
        vals = values(ts)[inv]
        i = int(np.argmin(vals))
        if it == 0 and not full and i in (0, count - 1):
            return minimum_of(sys, u, p, index)  # the minimum moved out of the window
        best, t_best = float(vals[i]), float(np.mod(grid[i], T))
        spacing = 2 * half / (count - 1)
        if float(np.max(np.abs(np.diff(vals)))) < 1e-6 * best:
            break
        center, half, count = grid[i], spacing, 201
    k = min(int(t_best // h), sys.N - 1)
    return k, t_best - k * h, best, t_best / T


def orbit_minimum(problem, u, lam, index: int) -> float:
    """``min |x_index|`` over the orbit ``u`` of a CycleContinuationProblem (:func:`minimum_of`)."""
    return minimum_of(problem.sys, u, problem._p(lam), index)[2]


@dataclass
class GrazingEnd:
    """A cycle family that grazes its chart's boundary (plain data).

    Attributes
    ----------
    lam_star : float
        Extrapolated parameter of the graze.
    exponent, coefficient : float
        ``min |x_b| ~ coefficient * |lam_star - lam|^exponent`` on the tail.
    minimum : float
        ``min |x_b|`` over the last orbit; ``lam_end`` its parameter.
    coordinate : str
        The chart coordinate ``x_b``.
    winding_before, winding_after : dict
        Windings of the angles per period: the branch's; from a long integration beyond ``lam_star``
        (None where it could not be measured).
    """

    lam_star: float
    exponent: float
    coefficient: float
    minimum: float
    lam_end: float
    coordinate: str
    winding_before: dict
    winding_after: dict | None


def _power_fit(lam, m):
    """``m = C (s (p* - lam))^k``: (p*, k, C) by a scan over p* beyond the last point."""
    s = float(np.sign(lam[-1] - lam[0]))
    gap = abs(lam[-1] - lam[-2])
    best = None
    for q in np.linspace(np.log(1e-4 * gap), np.log(100 * abs(lam[-1] - lam[0]) + gap), 400):
        d = s * (lam[-1] - lam) + np.exp(q)
        A = np.column_stack([np.log(d), np.ones_like(d)])
        (k, lc), *_ = np.linalg.lstsq(A, np.log(m), rcond=None)
        r = float(np.sum((A @ [k, lc] - np.log(m)) ** 2))
        if best is None or r < best[0]:
            best = (r, lam[-1] + s * np.exp(q), k, np.exp(lc))
    return best[1], best[2], best[3]


def _winding_after(problem, u, lam_after, periods: float = 30.0):
    """Angle windings per period of a long integration at ``lam_after`` from the orbit's ``x_0``."""
    X, T = problem.sys.unpack(np.asarray(u, float))
    p = problem._p(lam_after)
    model = problem.model
    try:
        tr = problem.sys.backend.trajectory(X[0], (0.0, periods * T), p,
                                            t_eval=np.linspace(periods * T / 2, periods * T, 2000), **problem.sys.tol)
    except IntegrationError:
        return None
    if len(tr.t) < 2000:
        return None
    out = {}
    span = (tr.t[-1] - tr.t[0]) / T
    for i, (name, P) in enumerate(zip(model.state_names, model.periods)):
        if np.isfinite(P) and P > 0:
            out[name] = int(np.round((tr.x[-1, i] - tr.x[0, i]) / P / span))
    return out


def grazing_end(problem, branch, end: int = 1, tail: int = 8):
    """The graze of the chart boundary that one end of a cycle branch approaches, or None.

    Parameters
    ----------
    problem : CycleContinuationProblem
    branch : Branch
    end : int
        ``1`` forward (last rows), ``-1`` backward (first rows).
    tail : int
        Points read.

    Returns
    -------
    GrazingEnd or None
        None unless the model has a chart boundary and ``min |x_b|`` over the orbit decreases
        monotonically along the tail to below a tenth of its value at the tail's start and below
        5 % of the orbit's range in ``x_b``.
    """
    ib = chart_boundary(problem.model)
    if ib is None or len(branch) < tail:
        return None
    idx = np.arange(len(branch) - tail, len(branch)) if end == 1 else np.arange(tail - 1, -1, -1)
    lam = np.asarray(branch.lam[idx], float)
    if not np.all(np.diff(lam) * (lam[-1] - lam[0]) > 0):
        return None
    try:
        m = np.array([orbit_minimum(problem, branch.u[j], branch.lam[j], ib) for j in idx])
    except IntegrationError:
        return None
    X, _ = problem.sys.unpack(np.asarray(branch.u[idx[-1]], float))
    # a tenth of the tail's first value; or, where the walk stalled at the minimum step right at the
    # graze (steps of 1e-7 that move min |x_b| by less than that), a minimum below 1e-5 of the
    # orbit's extent in x_b: an orbit that close to the boundary grazes it (k_e = 100, gamma = 3:
    # 5.2e-7 -> 1.9e-7 over the last 8 points, the extent ~0.4)
    extent = float(np.max(np.abs(X[:, ib])))
    if not (np.all(np.diff(m) < 0) and m[-1] > 0 and (m[-1] < 0.1 * m[0] or m[-1] < 1e-5 * extent)):
        return None
    s0 = np.sign(lam[-1] - lam[0])
    lam_star, k, C = _power_fit(lam, m)
    if m[-1] < 1e-3 * m[-2]:
        # the last orbit sits on the graze: the secant of the last two points (a linear law over a
        # distance of order m[-1]) places it to ~m[-1], where the power fit's p* is off by its misfit
        lam_star = float(lam[-1] + s0 * m[-1] * abs(lam[-1] - lam[-2]) / (m[-2] - m[-1]))
    # the exponent with lam_star held, over the tail less its last point (which sits on the graze
    # itself, where the fit is dominated by one value of order round-off)
    d = s0 * (lam_star - lam[:-1])
    if np.all(d > 0):
        k, lc = np.polyfit(np.log(d), np.log(m[:-1]), 1)
        C = float(np.exp(lc))
    s = np.sign(lam[-1] - lam[0])
    after = _winding_after(problem, branch.u[idx[-1]], lam_star + s * max(abs(lam_star - lam[-1]), 1e-3))
    return GrazingEnd(float(lam_star), float(k), float(C), float(m[-1]), float(lam[-1]),
                      problem.model.state_names[ib], dict(problem.cycle.winding_map), after)


def mark_grazing_ends(problem, branch, tail: int = 8):
    """End ``branch`` with status ``GRAZING`` and a ``GR`` point where an end grazes the chart boundary.

    Ends whose status is the minimum step or the domain are read by :func:`grazing_end`. The ``GR``
    point sits on the last orbit, with data ``lam_star``, ``minimum`` (of ``|x_b|`` there),
    ``coordinate``, ``exponent``, ``coefficient``, ``winding_before``, ``winding_after``, ``period``
    and ``previous_status``. Returns ``branch`` (changed in place).
    """
    for end, status, _ in branch.ends():
        if status not in (BranchStatus.MIN_STEP, BranchStatus.DOMAIN):
            continue
        g = grazing_end(problem, branch, end, tail)
        if g is None:
            continue
        data = {"lam_star": g.lam_star, "minimum": g.minimum, "coordinate": g.coordinate, "exponent": g.exponent,
                "coefficient": g.coefficient, "winding_before": g.winding_before, "winding_after": g.winding_after,
                "period": float(branch.u[branch.end_index(end), -1])}
        branch.mark_end(end, "GR", data, BranchStatus.GRAZING,
                        f"the orbit grazes {g.coordinate} = 0 at {branch.param_name}* = {g.lam_star:.10g} "
                        f"(min |{g.coordinate}| = {g.minimum:.3g} at {branch.param_name} = {g.lam_end:.10g}, "
                        f"~ |{branch.param_name}* - {branch.param_name}|^{g.exponent:.3g}); winding "
                        f"{g.winding_before} before, {g.winding_after} after")
    return branch


def _to_segments(b, prob, N):
    """Re-mesh the rows and special points of branch ``b`` of ``prob`` to ``N`` segments, in place."""
    from .segments import _polish, _problem_with, remesh
    if prob.N == N:
        return
    target = _problem_with(prob, prob.u0, prob.lam0, N, None)
    b.u = np.array([_polish(target, remesh(prob, u, lam, N), lam) for u, lam in zip(b.u, b.lam)])
    for sp in b.special_points:
        sp.u = _polish(target, remesh(prob, sp.u, sp.lam, N), sp.lam)


def continue_through_graze(problem, branch, options, method=None, *, transient: float = 300.0):
    """Go on past the ``GR`` end of ``branch`` with the new winding, as one branch.

    Beyond the graze (``lam* + delta``, ``delta`` twice the last orbit's distance to it, at least
    1e-3) a long integration from the last orbit settles on the orbit with the winding after
    (:func:`~bifurc.periodic.start.cycle_from_integration`); it is continued both ways: back to the
    graze (that walk ends there too, from the other side) and on to the end of the range.

    Parameters
    ----------
    problem : CycleContinuationProblem
        The problem of ``branch``.
    branch : Branch
        A cycle branch whose forward end is ``GRAZING`` (:func:`mark_grazing_ends`).
    options : ContinuationOptions
        For the continuation beyond (its ``direction`` is ignored).
    method : PALC, optional

    Returns
    -------
    Branch
        The rows of ``branch``, then those of the new winding in the order of the parameter away
        from the graze (``s`` continues across the gap at the graze), special points of both;
        ``meta["winding"]`` one dict per row; status: how the part beyond ended. Unchanged
        ``branch`` where no orbit with the new winding is found beyond the graze (a warning says so).
    """
    from dataclasses import replace

    from ..continuation import PALC
    from .cycles import CycleProblem
    from .segments import continue_cycle_adaptive
    from .start import cycle_from_integration
    method = PALC() if method is None else method
    if branch.status is not BranchStatus.GRAZING:
        raise ValueError(f"branch status {branch.status!r}; expected GRAZING at its forward end")
    gr = branch.special_points[-1]
    after = gr.data.get("winding_after")
    if not after:
        branch.warnings.append("no winding measured beyond the graze; not continued through")
        return branch
    s = float(np.sign(branch.lam[-1] - branch.lam[-2]))
    lam_star = float(gr.data["lam_star"])
    delta = max(2 * abs(lam_star - float(branch.lam[-1])), 1e-3)
    p_after = problem._p(lam_star + s * delta)
    X, _ = problem.sys.unpack(np.asarray(branch.u[-1], float))
    cyc = CycleProblem(problem.model, p_after, after, problem.cycle.backend)
    try:
        orb, _ = cycle_from_integration(cyc, X[0], transient, winding=after)
    except (IntegrationError, ValueError) as exc:
        branch.warnings.append(f"no orbit with winding {after} beyond the graze: {exc}")
        return branch
    if not orb.converged:
        branch.warnings.append(f"no orbit with winding {after} beyond the graze: {orb.message}")
        return branch
    prob2 = type(problem)(cyc, problem.param_name, orb, integrator=problem.sys.tol)
    back, pb = continue_cycle_adaptive(prob2, method, replace(options, direction=-int(s)))
    if back.status is BranchStatus.INTERRUPTED:  # Ctrl-C: stop, as the engine does; the points before kept
        branch.status, branch.message = back.status, f"{back.message} (beyond the graze; not continued through)"
        return branch
    on, po = continue_cycle_adaptive(prob2, method, replace(options, direction=int(s)))
    N = max(problem.N, pb.N, po.N)
    for b, pq in ((branch, problem), (back, pb), (on, po)):
        _to_segments(b, pq, N)
    # rows: the old branch, the new winding from the graze (back reversed) to the end (on)
    parts = [(branch, slice(None), dict(problem.cycle.winding_map)), (back, slice(None, None, -1), after),
             (on, slice(1, None), after)]
    n_old = len(branch)
    U = np.vstack([b.u[sl] for b, sl, _ in parts])
    # the orbits beyond on the lift of the angles nearest the graze's (the long integration that found
    # them drifted by whole turns): every mesh point shifted by the same multiple of each angle's period
    n = problem.n_states
    P = np.asarray(problem.model.periods, float)
    ang = np.isfinite(P) & (P > 0)
    lift = np.zeros(n)
    if np.any(ang) and len(U) > n_old:
        lift[ang] = np.round((U[n_old - 1, :n][ang] - U[n_old, :n][ang]) / P[ang]) * P[ang]
        U[n_old:, :-1] += np.tile(lift, (U.shape[1] - 1) // n)
        for sp in back.special_points + on.special_points:
            sp.u = np.asarray(sp.u, float) + np.append(np.tile(lift, (len(sp.u) - 1) // n), 0.0)
            sp.state = np.asarray(sp.state, float) + lift
    lam = np.concatenate([b.lam[sl] for b, sl, _ in parts])
    gap = abs(float(back.lam[-1]) - float(branch.lam[-1]))
    s_new = np.concatenate([branch.s, branch.s[-1] + gap + (back.s[0] - back.s[::-1]),
                            branch.s[-1] + gap + (back.s[0] - back.s[-1]) + on.s[1:]])
    st = U[:, :n].copy()
    pr = np.vstack([b.params[sl] for b, sl, _ in parts])
    ev = None
    if all(b.eigenvalues is not None for b, _, _ in parts):
        ev = np.array([e for b, sl, _ in parts for e in b.eigenvalues[sl]])
    stable = None
    if all(b.stable is not None for b, _, _ in parts):
        stable = np.concatenate([b.stable[sl] for b, sl, _ in parts])
    sps = list(branch.special_points)
    nb = len(back)
    for sp in back.special_points:  # reversed rows: renumber
        sp.index = n_old + max(nb - 2 - sp.index, 0)
        sps.append(sp)
    for sp in on.special_points:
        sp.index = n_old + nb - 1 + sp.index
        sps.append(sp)
    windings = [w for b, sl, w in parts for _ in range(len(b.lam[sl]))]
    D = np.gradient(np.column_stack([U, lam]), axis=0)
    nrm = np.linalg.norm(D, axis=1, keepdims=True)
    from ..continuation import Branch
    return Branch(U, lam, s_new, st, pr, branch.param_names, branch.param_name, ev, stable, sps, on.status,
                  on.message, branch.status_backward, branch.message_backward,
                  branch.warnings + back.warnings + on.warnings, branch.kind,
                  {"tangent": D / np.where(nrm > 0, nrm, 1), "winding": windings,
                   "graze_end_other_side": back.status.name})
