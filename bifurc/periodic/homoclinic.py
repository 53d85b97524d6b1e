"""Cycle families that end on a homoclinic loop: the period diverges at a parameter value.

Along a family of periodic orbits that approaches a homoclinic loop the
period grows without bound as the parameter ``p`` tends to a value ``p*``:

- loop to a hyperbolic **saddle** (eigenvalues ``lambda_s < 0 < lambda_u``):
  ``T ~ -(1/lambda) ln|p - p*|``, where ``lambda = lambda_u`` for a
  dissipative saddle (``lambda_s + lambda_u < 0``, the cycle is stable) and
  ``|lambda_s|`` otherwise (time reversed); the orbit spends its time near the
  saddle, where it passes ever closer;
- **saddle-node on the cycle** (SNIC, a saddle-node on an invariant circle):
  ``T ~ C |p - p*|^(-1/2)``; the orbit slows near the "ghost" of the
  saddle-node, which is not yet an equilibrium for ``p`` short of ``p*``:
  ``p*`` is the fold of equilibria found from the slowest point of the orbit,
  ``C`` comes from its normal form.

:func:`homoclinic_end` reads the tail of a cycle branch: the period grows
monotonically while the parameter converges; the slowest point of the last
orbit locates the equilibrium (Newton from there: a saddle; no equilibrium
near, one eigenvalue of the Jacobian near zero: a saddle-node ghost); the
period law is fitted on the tail to extrapolate ``p*``. For a saddle the
fit uses the coefficient ``1/lambda`` of the saddle's eigenvalues, which makes
the law linear in the unknowns, ``p_i = p* + K exp(-lambda T_i)``; a free fit
of the coefficient is reported beside it as a check.

:func:`mark_homoclinic_ends` ends a branch with status ``HOMOCLINIC`` (and a
special point ``HOM`` at its last orbit, data below) where the evidence holds.

References
----------
Yu. A. Kuznetsov, Elements of Applied Bifurcation Theory, 3rd ed. (Springer
2004), sec. 6.2 (homoclinic loops, period asymptotics), sec. 7.1 (saddle-node
on an invariant circle), sec. 8.4 (Bogdanov-Takens); P. Gaspard, J. Phys.
Chem. 94, 1 (1990) (period scaling near homoclinic orbits).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..continuation.branch import BranchStatus
from ..newton import NewtonOptions, newton
from .roundoff import parameter_resolution
from .._checks import is_integer

__all__ = ["HomoclinicOptions", "HomoclinicEnd", "homoclinic_end", "mark_homoclinic_ends", "fit_period_law"]

SADDLE_LAW = "log"                # T ~ -(1/lambda) ln|p - p*|
SADDLE_NODE_LAW = "inverse square root"  # T ~ C |p - p*|^(-1/2)


@dataclass(frozen=True)
class HomoclinicOptions:
    """When the tail of a cycle branch is taken for the approach to a homoclinic loop (validated).

    Parameters
    ----------
    tail : int
        Number of last points read (>= 5).
    growth : float
        The period at the end must exceed ``growth`` times the smallest period of the branch.
    samples : int
        Points of the last orbit sampled to find its slowest point.
    """

    tail: int = 12
    growth: float = 2.0
    samples: int = 4001

    def __post_init__(self):
        if not (is_integer(self.tail) and self.tail >= 5):
            raise ValueError(f"HomoclinicOptions.tail = {self.tail!r}; expected an integer >= 5")
        if not (np.isfinite(self.growth) and self.growth > 1):
            raise ValueError(f"HomoclinicOptions.growth = {self.growth!r}; expected a number > 1")
        if not (is_integer(self.samples) and self.samples >= 100):
            raise ValueError(f"HomoclinicOptions.samples = {self.samples!r}; expected an integer >= 100")


@dataclass
class HomoclinicEnd:
    """How a cycle family ends on a homoclinic loop (plain data).

    Attributes
    ----------
    lam_star : float
        Extrapolated parameter value ``p*`` of the loop.
    kind : str
        ``"saddle"`` or ``"saddle-node"``.
    law : str
        ``"log"`` (``T ~ -A ln|p - p*| + c``) or ``"inverse square root"`` (``T ~ A |p - p*|^(-1/2) + c``).
    coefficient : float
        ``A`` predicted from the equilibrium: saddle ``1/lambda`` (its eigenvalues);
        saddle-node ``pi / sqrt(kappa w . f_p)`` (its normal form).
    coefficient_fitted : float
        ``A`` fitted on the tail (a check of the law): saddle, a free three-parameter fit;
        saddle-node, with ``lam_star`` held.
    lam_star_fitted : float
        ``p*`` of a free three-parameter fit (poorly determined where the tail is far from ``p*``).
    equilibrium : ndarray (n,)
        The saddle (converged), or the slowest point of the last orbit (the saddle-node's ghost).
    eigenvalues : ndarray (n,) complex
        Of the Jacobian there.
    distance : float
        Distance from the last orbit to ``equilibrium``.
    period : float
        Period of the last orbit; ``lam_end`` its parameter.
    fit_residual : float
        Max deviation of the tail's periods from the law used.
    """

    lam_star: float
    kind: str
    law: str
    coefficient: float
    coefficient_fitted: float
    lam_star_fitted: float
    equilibrium: np.ndarray
    eigenvalues: np.ndarray
    distance: float
    period: float
    lam_end: float
    fit_residual: float
    points: int = 0
    notes: list = field(default_factory=list)

    def describe(self, param: str) -> str:
        eig = ", ".join(f"{complex(e).real:.6g}" if abs(complex(e).imag) < 1e-12 else f"{complex(e):.6g}"
                        for e in self.eigenvalues)
        law = (f"T ~ -{self.coefficient:.6g} ln|{param} - {param}*|" if self.law == SADDLE_LAW else
               f"T ~ {self.coefficient:.6g} |{param} - {param}*|^(-1/2)")
        return (f"the period diverges towards a homoclinic loop to a {self.kind} at {param}* = "
                f"{self.lam_star:.10g} (eigenvalues {eig}; {law}; last orbit: period {self.period:.6g} at "
                f"{param} = {self.lam_end:.10g})")


def _law(law):
    if law == SADDLE_LAW:
        return lambda d: -np.log(d)
    if law == SADDLE_NODE_LAW:
        return lambda d: d ** -0.5
    raise ValueError(f"law = {law!r}; expected {SADDLE_LAW!r} or {SADDLE_NODE_LAW!r}")


def fit_period_law(lam, T, law: str, coefficient: float | None = None):
    """Fit ``T = A g(|lam - lam*|) + c`` on points approaching ``lam*`` (``g`` of the law).

    Parameters
    ----------
    lam, T : array_like (k,)
        Parameter and period of the tail, in order towards its end (``lam`` monotone).
    law : str
        ``"log"`` (``g(d) = -ln d``) or ``"inverse square root"`` (``g(d) = d^(-1/2)``).
    coefficient : float, optional
        ``A`` held fixed (log law only: then ``lam_i = lam* + s K exp(-T_i / A)`` is linear in
        ``(lam*, K)``); otherwise ``lam*`` is searched beyond the last point and ``A, c`` solved
        linearly for each.

    Returns
    -------
    (lam_star, A, c, max_residual)
    """
    lam = np.asarray(lam, float)
    T = np.asarray(T, float)
    s = float(np.sign(lam[-1] - lam[0]))
    if s == 0:
        raise ValueError("the tail does not move in the parameter")
    g = _law(law)
    if coefficient is not None and law == SADDLE_LAW:
        A = float(coefficient)
        E = np.exp(-(T - T[-1]) / A)  # scaled: K' = K exp(-T_end / A)
        M = np.column_stack([np.ones_like(E), -s * E])
        (lam_star, Kp), *_ = np.linalg.lstsq(M, lam, rcond=None)
        d = s * (lam_star - lam)
        if not np.all(d > 0):
            return float(lam_star), A, np.nan, np.inf
        c = float(np.mean(T - A * g(d)))
        return float(lam_star), A, c, float(np.max(np.abs(T - A * g(d) - c)))
    from scipy.optimize import minimize_scalar

    span = abs(lam[-1] - lam[0])
    gap0 = max(abs(lam[-1] - lam[-2]), 1e-15 * (1 + abs(lam[-1])))

    def solve(q):
        d = s * (lam[-1] - lam) + np.exp(q)
        M = np.column_stack([g(d), np.ones_like(d)])
        (A, c), *_ = np.linalg.lstsq(M, T, rcond=None)
        return A, c, float(np.max(np.abs(M @ [A, c] - T))), float(np.sum((M @ [A, c] - T) ** 2))

    lo, hi = np.log(gap0 * 1e-6), np.log(10 * span + gap0)
    qs = np.linspace(lo, hi, 60)
    q0 = qs[int(np.argmin([solve(q)[3] for q in qs]))]
    r = minimize_scalar(lambda q: solve(q)[3], bounds=(max(lo, q0 - 0.5), min(hi, q0 + 0.5)), method="bounded")
    A, c, res, _ = solve(r.x)
    return float(lam[-1] + s * np.exp(r.x)), float(A), float(c), res


def _equilibrium_near(model, x, p):
    """Newton for an equilibrium from ``x`` at parameters ``p``: (x_eq or None)."""
    res = newton(lambda z: model.rhs(z, p), lambda z: model.jacobian(z, p), np.asarray(x, float),
                 NewtonOptions(tol=1e-12, step_tol=1e-10, max_iter=40))
    return res.x if res.converged else None


def _saddle_node_near(model, x, p, index):
    """The fold of equilibria nearest ``(x, p[index])``: ``(x*, p*, eigenvalues, A)`` or None.

    Newton on ``[f(x, p); det f_x(x, p)] = 0`` in ``(x, p_index)`` (finite-difference
    Jacobian; the system is small). ``A = pi / sqrt(kappa * w . f_p)`` is the coefficient of
    the bottleneck time ``T ~ A |p - p*|^(-1/2)`` of the normal form ``s' = (w . f_p)(p - p*)
    + kappa s^2`` with ``kappa = w . D^2 f(v, v) / 2`` (``v``, ``w``: right and left null
    vectors of ``f_x``, ``w . v = 1``).
    """
    x = np.asarray(x, float)
    p = np.asarray(p, float).copy()
    n = len(x)
    scale = float(np.max(np.abs(np.linalg.eigvals(model.jacobian(x, p))))) or 1.0

    def G(z):
        q = p.copy()
        q[index] = z[-1]
        return np.append(model.rhs(z[:-1], q), np.linalg.det(model.jacobian(z[:-1], q)) / scale ** (n - 1))

    def GJ(z):
        g = G(z)
        h = 1e-7 * (1 + np.abs(z))
        return g, np.column_stack([(G(z + h[j] * e) - G(z - h[j] * e)) / (2 * h[j])
                                   for j, e in enumerate(np.eye(n + 1))])
    res = newton(None, None, np.append(x, p[index]), NewtonOptions(tol=1e-11, step_tol=1e-9, max_iter=40),
                 fun_jac=GJ)
    if not res.converged:
        return None
    xs, ps = res.x[:-1], p.copy()
    ps[index] = res.x[-1]
    Jx = model.jacobian(xs, ps)
    ev, V = np.linalg.eig(Jx)
    evl, W = np.linalg.eig(Jx.T)
    v = np.real(V[:, int(np.argmin(np.abs(ev)))])
    w = np.real(W[:, int(np.argmin(np.abs(evl)))])
    w = w / (w @ v)
    H = np.asarray(model.hessian(xs, ps), float)  # (n, n, n): H[i, j, k] = d2 f_i / dx_j dx_k
    kappa = 0.5 * float(w @ np.einsum("ijk,j,k->i", H, v, v))
    fp = float(w @ np.asarray(model.param_jacobian(xs, ps), float)[:, index])
    A = np.pi / np.sqrt(abs(kappa * fp)) if kappa * fp != 0 else np.nan
    return xs, float(res.x[-1]), ev, float(A)


def homoclinic_end(problem, branch, end: int = 1, options: HomoclinicOptions = HomoclinicOptions()):
    """The homoclinic loop that one end of a cycle branch approaches, or None.

    Parameters
    ----------
    problem : CycleContinuationProblem
        The problem the branch was computed with (its model, parameters, shooting system).
    branch : Branch
        A cycle branch (rows ``[x_0 .. x_{N-1}, T]``).
    end : int
        ``1``: the forward end (last rows); ``-1``: the backward end (first rows).
    options : HomoclinicOptions

    Returns
    -------
    HomoclinicEnd or None
        None where the tail does not show a diverging period (monotone growth to at least
        ``options.growth`` times the branch's smallest period, the parameter converging), or no
        equilibrium or slow point explains it.
    """
    k = options.tail
    if len(branch) < k or end not in (1, -1):
        return None
    order = np.arange(len(branch)) if end == 1 else np.arange(len(branch))[::-1]
    # close to the loop the parameter stops changing in double precision (p - p* ~ exp(-lambda T)):
    # the tail is read where it still resolves, the period of the very end kept for the report
    lam_all = np.asarray(branch.lam[order], float)
    last = len(order) - 1
    res_tol = parameter_resolution(lam_all[-1])
    while last >= k and abs(lam_all[last] - lam_all[last - 1]) <= res_tol:
        last -= 1
    idx = order[last - k + 1:last + 1]
    T = np.asarray(branch.u[idx, -1], float)
    lam = np.asarray(branch.lam[idx], float)
    if not (T[-1] >= options.growth * float(np.min(branch.u[:, -1])) and np.all(np.diff(T) > 0)):
        return None
    dl = np.diff(lam)
    if not (np.all(dl * dl[-1] > 0) and abs(dl[-1]) <= abs(dl[0])):
        return None  # the parameter must converge monotonically
    sys_, model = problem.sys, problem.model
    if float(branch.u[order[-1], -1]) < T[-1]:
        return None  # the period turned back after the resolved tail
    u_end = np.asarray(branch.u[idx[-1]], float)
    p = np.asarray(branch.params[idx[-1]], float)
    X, T_end = sys_.unpack(u_end)
    from ..errors import IntegrationError
    from .segments import _sample
    ts = np.linspace(0.0, T_end, options.samples, endpoint=False)
    try:  # each segment from its own mesh point: an unstable orbit is not integrated over its period
        xs = _sample(problem, u_end, float(branch.lam[idx[-1]]), ts)
    except IntegrationError:
        return None
    speed = np.linalg.norm([model.rhs(x, p) for x in xs], axis=1)
    x_slow = xs[int(np.argmin(speed))]
    size = float(np.max(np.ptp(xs, axis=0)))
    x_eq = _equilibrium_near(model, x_slow, p)
    notes = []
    if x_eq is not None:
        dist = float(np.min(np.linalg.norm(xs - x_eq, axis=1)))
        if dist > 0.1 * size:
            x_eq = None
    if x_eq is not None:
        ev = np.linalg.eigvals(model.jacobian(x_eq, p))
        re = np.sort(ev.real)
        if not (np.all(np.abs(ev.imag) <= 1e-9 * np.max(np.abs(ev))) and re[0] < 0 < re[-1]):
            return None  # not a saddle: a slow focus or node is no end of the family
        lam_u, lam_s = float(re[re > 0].min()), float(re[re < 0].max())
        lead = lam_u if lam_u + lam_s < 0 else -lam_s
        kind, law, A0 = "saddle", SADDLE_LAW, 1.0 / lead
        ls, A, c, res = fit_period_law(lam, T, law, coefficient=A0)
        eq, eig = x_eq, ev
    else:
        # no equilibrium near the slowest point: the ghost of a saddle-node that the family approaches;
        # the saddle-node itself (the fold of equilibria) is the end, found from the slowest point
        sn = _saddle_node_near(model, x_slow, p, problem.index)
        if sn is None:
            return None
        eq, ls, eig, A0 = sn
        s = np.sign(lam[-1] - lam[0])
        d = s * (ls - lam)
        if not np.all(d > 0) or np.min(np.linalg.norm(xs - eq, axis=1)) > 0.1 * size:
            return None
        kind, law = "saddle-node", SADDLE_NODE_LAW
        M = np.column_stack([d ** -0.5, np.ones_like(d)])
        (A, c), *_ = np.linalg.lstsq(M, T, rcond=None)
        res = float(np.max(np.abs(M @ [A, c] - T)))
        dist = float(np.min(np.linalg.norm(xs - eq, axis=1)))
        A_free, A = A, A0
        if not (np.isfinite(A0) and A0 > 0 and 0.5 <= A_free / A0 <= 2.0):
            # the tail does not follow the saddle-node's bottleneck law (a degenerate fold, kappa ~ 0:
            # a circle of equilibria, Stuart-Landau at mu = omega / c, where T ~ |p - p*|^(-1))
            return None
    if not np.isfinite(ls) or res > 0.05 * (T[-1] - T[0]) + 1e-9:
        return None
    try:
        ls_free, A_fit, _, _ = fit_period_law(lam, T, law)
    except (ValueError, np.linalg.LinAlgError):
        ls_free, A_fit = np.nan, np.nan
    if kind == "saddle":
        A_free = A_fit
    return HomoclinicEnd(float(ls), kind, law, float(A), float(A_free), float(ls_free), np.asarray(eq, float),
                         np.asarray(eig, complex), float(dist), float(T_end), float(lam[-1]), float(res), k, notes)


def mark_homoclinic_ends(problem, branch, options: HomoclinicOptions = HomoclinicOptions()):
    """End ``branch`` with status ``HOMOCLINIC`` where an end approaches a homoclinic loop.

    Every end whose status is the minimum step, the maximum number of points,
    the domain or the parameter no longer resolving (how such families end today) is read by :func:`homoclinic_end`;
    where it finds a loop, that end's status becomes ``HOMOCLINIC``, its message
    :meth:`HomoclinicEnd.describe`, and a special point ``HOM`` is added at its last
    orbit with data ``lam_star``, ``kind``, ``law``, ``coefficient``,
    ``coefficient_fitted``, ``lam_star_fitted``, ``equilibrium``, ``eigenvalues``,
    ``period`` (the last orbit's) and ``previous_status`` (what the end was).

    Returns
    -------
    Branch
        ``branch``, changed in place.
    """
    for end, status, _ in branch.ends():
        if status not in (BranchStatus.MIN_STEP, BranchStatus.MAX_POINTS, BranchStatus.DOMAIN,
                          BranchStatus.UNRESOLVED):
            continue
        h = homoclinic_end(problem, branch, end, options)
        if h is None:
            continue
        data = {"lam_star": h.lam_star, "kind": h.kind, "law": h.law, "coefficient": h.coefficient,
                "coefficient_fitted": h.coefficient_fitted, "lam_star_fitted": h.lam_star_fitted,
                "equilibrium": h.equilibrium, "eigenvalues": h.eigenvalues, "period": h.period,
                "distance": h.distance, "fit_residual": h.fit_residual}
        branch.mark_end(end, "HOM", data, BranchStatus.HOMOCLINIC, h.describe(branch.param_name))
    return branch
