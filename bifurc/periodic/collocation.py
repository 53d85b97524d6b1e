"""Periodic orbits by orthogonal collocation with mesh adaptation (the discretisation of AUTO and MatCont).

The orbit is ``x(t)``, ``t in [0, 1]``, with ``x' = T f(x, p)`` and
``x(1) = x(0) + shift`` (the winding of the angles). ``[0, 1]`` is cut into
``N`` intervals ``[tau_j, tau_{j+1}]``; on each the orbit is the polynomial
of degree ``m`` through its values at ``m + 1`` equally spaced nodes (the
last node of one interval is the first of the next), and the equation holds
at the ``m`` Gauss-Legendre points of the interval (orthogonal collocation:
the error at the mesh points is ``O(h^{2m})``, elsewhere ``O(h^{m+1})``;
de Boor and Swartz, SIAM J. Numer. Anal. 10 (1973); Doedel, Keller and
Kernevez, Int. J. Bifurcation and Chaos 1 (1991), sec. 4). The phase is fixed
by the integral condition ``int_0^1 <x(t) - x_ref(t), x_ref'(t)> dt = 0``
against a reference orbit (the previous one along a branch).

Unknowns ``u = [x_0, ..., x_{N m - 1}, T]`` (the node values, the closing
node implied by periodicity). The mesh is adapted by equidistributing the
error monitor ``h_j |x^{(m+1)}|_j^{1/(m+1)}`` (``x^{(m+1)}`` from differences
of the pieces' constant ``m``-th derivatives, as in AUTO); along a branch,
re-meshing happens between engine walks (the pieces of
:func:`continue_cycle_collocation`), each walk on a fixed mesh.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..continuation import PALC, Branch, BranchStatus, ContinuationOptions, PointData, ZeroProblem
from ..continuation.engine import result, start_walk, step
from ..continuation.problem import basic_violation
from ..errors import IntegrationError
from .._checks import is_integer

__all__ = ["CollocationMesh", "CollocationCycleProblem", "collocation_from_orbit", "solve_collocation",
           "adapt_mesh", "continue_cycle_collocation"]


def _lagrange(nodes, z):
    """Values ``L[k, i] = l_i(z_k)`` and derivatives ``D[k, i] = l_i'(z_k)`` of the Lagrange basis on ``nodes``."""
    m1 = len(nodes)
    L, D = np.ones((len(z), m1)), np.zeros((len(z), m1))
    for i in range(m1):
        others = [nodes[k] for k in range(m1) if k != i]
        den = np.prod([nodes[i] - o for o in others])
        L[:, i] = np.prod([z - o for o in others], axis=0) / den
        for a in range(m1 - 1):
            D[:, i] += np.prod([z - o for b, o in enumerate(others) if b != a], axis=0) / den
    return L, D


@dataclass(frozen=True)
class CollocationMesh:
    """A mesh of ``[0, 1]``: ``tau`` (N + 1,), increasing from 0 to 1; ``m`` collocation points per interval."""

    tau: tuple
    m: int = 4

    def __post_init__(self):
        t = np.asarray(self.tau, float)
        if t.ndim != 1 or len(t) < 2 or t[0] != 0.0 or t[-1] != 1.0 or np.any(np.diff(t) <= 0):
            raise ValueError(f"CollocationMesh.tau = {self.tau!r}; expected increasing values from 0 to 1")
        if not (is_integer(self.m) and 1 <= self.m <= 7):
            raise ValueError(f"CollocationMesh.m = {self.m!r}; expected an integer from 1 to 7")

    @classmethod
    def uniform(cls, N: int, m: int = 4) -> "CollocationMesh":
        if not is_integer(N) or N < 1:
            raise ValueError(f"N = {N!r}; expected a whole number of intervals >= 1")
        return cls(tuple(np.linspace(0.0, 1.0, int(N) + 1)), m)

    @property
    def N(self) -> int:
        return len(self.tau) - 1

    @property
    def h(self) -> np.ndarray:
        return np.diff(np.asarray(self.tau, float))

    def times(self) -> np.ndarray:
        """The ``N m + 1`` node times (the last is 1)."""
        s = np.arange(self.m) / self.m
        return np.append((np.asarray(self.tau[:-1])[:, None] + self.h[:, None] * s).reshape(-1), 1.0)


class CollocationCycleProblem(ZeroProblem):
    """Periodic orbits by collocation, continued in one parameter (a :class:`ZeroProblem`).

    Parameters
    ----------
    cycle : CycleProblem
        Model, parameters and winding.
    param : str
        The continuation parameter.
    mesh : CollocationMesh
    X : ndarray (N m, n)
        Node values of the starting orbit (the closing node left out); ``T`` its period.
    reference : (ndarray (N m, n), CollocationMesh), optional
        The phase reference (default the starting orbit); it moves to every accepted orbit.
    """

    kind = "periodic orbit"
    engine_tests = ("LP",)

    def __init__(self, cycle, param: str, mesh: CollocationMesh, X, T: float, reference=None):
        self.cycle, self.model = cycle, cycle.model
        self.param_name = param
        self.index = self.model.param_index(param)
        self.param_names = tuple(self.model.param_names)
        self.mesh = mesh
        self.n_states = cycle.n
        m, N, n = mesh.m, mesh.N, cycle.n
        X = np.asarray(X, float).reshape(N * m, n)
        self.n = N * m * n + 1
        self.u0 = np.append(X.reshape(-1), float(T))
        self.lam0 = float(cycle.p[self.index])
        g, w = np.polynomial.legendre.leggauss(m)
        self.gauss, self.weights = (g + 1) / 2, w / 2
        self.L, self.D = _lagrange(np.arange(m + 1) / m, self.gauss)
        num = self.model.numeric
        self._f, self._J, self._Jp = num.raw("f"), num.raw("J"), num.raw("Jp")
        self.ref0 = self._ref_of(X)
        self.ref = self.ref0

    # -- pieces -----------------------------------------------------------------
    def _p(self, lam):
        p = self.cycle.p.copy()
        p[self.index] = float(lam)
        return p

    def nodes(self, u):
        """All ``N m + 1`` node values (N m + 1, n), the closing one included."""
        X = np.asarray(u[:-1], float).reshape(-1, self.n_states)
        return np.vstack([X, X[0] + self.cycle.shift])

    def _ref_of(self, X):
        """``(x, x')`` of an orbit at the Gauss points (N, m, n), ``x'`` in t in [0, 1]."""
        Y = np.vstack([X, X[0] + self.cycle.shift])
        m, h = self.mesh.m, self.mesh.h
        P = np.stack([Y[j * m:j * m + m + 1] for j in range(self.mesh.N)])  # (N, m+1, n)
        return np.einsum("ki,jin->jkn", self.L, P), np.einsum("ki,jin->jkn", self.D, P) / h[:, None, None]

    def _indices(self):
        """Scatter indices of the Jacobian's blocks: rows (j, k, a), columns (j, i, b) (cached)."""
        if getattr(self, "_idx", None) is None:
            m, N, n = self.mesh.m, self.mesh.N, self.n_states
            j, k, i, a, b = np.meshgrid(np.arange(N), np.arange(m), np.arange(m + 1), np.arange(n), np.arange(n),
                                        indexing="ij")
            rows = (j * m + k) * n + a
            cols = ((j * m + i) % (N * m)) * n + b
            jj, ii, bb = np.meshgrid(np.arange(N), np.arange(m + 1), np.arange(n), indexing="ij")
            self._idx = (rows.reshape(-1), cols.reshape(-1), np.arange(N)[:, None] * m + np.arange(m + 1),
                         (((jj * m + ii) % (N * m)) * n + bb))
        return self._idx

    def residual_jacobian(self, u, lam):
        u = np.asarray(u, float)
        why = basic_violation(u, lam, [(self.model.parameters[self.index], lam)])
        if why:
            raise IntegrationError(why)
        T = float(u[-1])
        pl = self._p(lam).tolist()
        m, N, n = self.mesh.m, self.mesh.N, self.n_states
        rows, cols, nodes_of, pcols = self._indices()
        P = self.nodes(u)[nodes_of]  # (N, m+1, n): each interval's nodes
        xc = np.einsum("ki,jin->jkn", self.L, P)
        f = np.empty((N, m, n))
        A = np.empty((N, m, n, n))
        fp = np.empty((N, m, n))
        for j in range(N):  # the model's generated functions, at each Gauss point
            for k in range(m):
                xl = xc[j, k].tolist()
                f[j, k] = self._f(xl, pl)
                A[j, k] = np.reshape(self._J(xl, pl), (n, n))
                fp[j, k] = np.reshape(self._Jp(xl, pl), (n, -1))[:, self.index]
        h = self.mesh.h[:, None, None]
        F = np.empty(self.n)
        F[:-1] = (np.einsum("ki,jin->jkn", self.D, P) - h * T * f).reshape(-1)
        hT = (self.mesh.h * T)[:, None, None, None, None]
        blocks = (self.D[None, :, :, None, None] * np.eye(n)
                  - hT * self.L[None, :, :, None, None] * A[:, :, None, :, :])  # (N, m, m+1, n, n)
        J = np.zeros((self.n, self.n))
        np.add.at(J, (rows, cols), blocks.reshape(-1))
        J[:-1, -1] = (-h * f).reshape(-1)
        Jl = np.zeros(self.n)
        Jl[:-1] = (-h * T * fp).reshape(-1)
        xr, dxr = self.ref
        w = self.mesh.h[:, None] * self.weights[None, :]  # (N, m) quadrature weights
        F[-1] = float(np.sum(w[..., None] * (xc - xr) * dxr))
        np.add.at(J[-1], pcols.reshape(-1), np.einsum("jk,ki,jkn->jin", w, self.L, dxr).reshape(-1))
        return F, J, Jl

    def domain_violation(self, u, lam):
        u = np.asarray(u, float)
        if not (u[-1] > 0):
            return f"period T = {u[-1]} is not positive"
        p = self._p(lam)
        for x in self.nodes(u)[::max(self.mesh.m, 1)]:
            why = self.model.domain_violation(x, p)
            if why:
                return why
        return basic_violation(u, lam)

    def state(self, u):
        return np.asarray(u[:self.n_states], float)

    def params(self, u, lam):
        return self._p(lam)

    def period(self, u) -> float:
        return float(u[-1])

    def reset(self):
        self.ref = self.ref0

    def update(self, point: PointData):
        # the phase reference moves to the accepted orbit (AUTO's integral condition against the last one)
        self.ref = self._ref_of(np.asarray(point.u[:-1], float).reshape(-1, self.n_states))
        F, J, Jl = self.residual_jacobian(point.u, point.lam)
        point.F, point.Ju, point.Jlam = F, J, Jl
        return True

    def get_state(self) -> dict:
        return {"ref_x": np.array(self.ref[0]), "ref_dx": np.array(self.ref[1])}

    def set_state(self, state: dict) -> None:
        if state:
            self.ref = (np.array(state["ref_x"], float), np.array(state["ref_dx"], float))

    # -- the piecewise polynomial -------------------------------------------------
    def evaluate(self, u, t):
        """The orbit at times ``t`` in ``[0, 1]`` (k, n) (lifted angles)."""
        t = np.atleast_1d(np.asarray(t, float))
        tau = np.asarray(self.mesh.tau, float)
        m = self.mesh.m
        j = np.clip(np.searchsorted(tau, t, side="right") - 1, 0, self.mesh.N - 1)
        s = (t - tau[j]) / self.mesh.h[j]
        Y = self.nodes(u)
        out = np.empty((len(t), self.n_states))
        nodes = np.arange(m + 1) / m
        for q in range(len(t)):
            Lq, _ = _lagrange(nodes, np.array([s[q]]))
            out[q] = Lq[0] @ Y[j[q] * m:j[q] * m + m + 1]
        return out

    def monitor(self, u) -> np.ndarray:
        """Error monitor per interval, ``|x^{(m+1)}|_j^{1/(m+1)}`` (N,), from the pieces' m-th derivatives."""
        m, N = self.mesh.m, self.mesh.N
        h = self.mesh.h
        Y = self.nodes(u)
        nodes = np.arange(m + 1) / m
        c = _mth(nodes)
        dm = np.stack([c @ Y[j * m:j * m + m + 1] / h[j] ** m for j in range(N)])  # (N, n)
        # (m+1)-th derivative: differences of neighbours' m-th derivatives (periodic)
        nxt, prv = np.roll(dm, -1, axis=0), np.roll(dm, 1, axis=0)
        hn, hp = np.roll(h, -1), np.roll(h, 1)
        d1 = np.linalg.norm(nxt - dm, axis=1) / ((h + hn) / 2)
        d0 = np.linalg.norm(dm - prv, axis=1) / ((h + hp) / 2)
        return (0.5 * (d0 + d1)) ** (1.0 / (m + 1))


def _mth(nodes):
    """The constant m-th derivatives of the Lagrange basis on ``nodes`` (m + 1 of them)."""
    import math
    m = len(nodes) - 1
    return np.array([math.factorial(m) / np.prod([nodes[i] - nodes[k] for k in range(m + 1) if k != i])
                     for i in range(m + 1)])


def adapt_mesh(prob: CollocationCycleProblem, u, N: int | None = None):
    """A mesh equidistributing ``h_j rho_j`` (rho the :meth:`~CollocationCycleProblem.monitor`, with a
    floor of 5 % of its mean so that flat stretches keep some intervals) and ``u`` interpolated on it.

    Returns ``(mesh, u_new)``.
    """
    N = prob.mesh.N if N is None else int(N)
    rho = prob.monitor(u)
    rho = rho + 0.05 * max(float(np.mean(rho)), 1e-300)
    cum = np.concatenate([[0.0], np.cumsum(rho * prob.mesh.h)])
    tau = np.interp(np.linspace(0.0, cum[-1], N + 1), cum, np.asarray(prob.mesh.tau, float))
    tau[0], tau[-1] = 0.0, 1.0
    mesh = CollocationMesh(tuple(tau), prob.mesh.m)
    X = prob.evaluate(u, mesh.times()[:-1])
    return mesh, np.append(X.reshape(-1), u[-1])


def collocation_from_orbit(cycle, param: str, x0, T: float, N: int = 40, m: int = 4, integrator=None):
    """A :class:`CollocationCycleProblem` whose start is the orbit through ``x0`` of period ``T`` (sampled
    by integration on a uniform mesh)."""
    from .shooting import ShootingSystem
    if not (np.isfinite(T) and T > 0):
        raise ValueError(f"T = {T!r}; expected a positive finite period")
    mesh = CollocationMesh.uniform(N, m)
    t = mesh.times()[:-1] * T
    sys = ShootingSystem(cycle, 1, integrator)  # the problem's integrator, resolved
    tr = sys.backend.trajectory(np.asarray(x0, float), (0.0, float(T)), cycle.p, t_eval=t, **sys.tol)
    if len(tr.t) < len(t):
        raise IntegrationError("the orbit could not be sampled for collocation")
    return CollocationCycleProblem(cycle, param, mesh, tr.x[:len(t)], T)


def solve_collocation(prob: CollocationCycleProblem, adapt: int = 2, tol: float = 1e-11):
    """Correct the start of ``prob`` at its parameter (Newton), re-meshing ``adapt`` times.

    Returns ``(problem, u)`` (the problem on the last mesh); ValueError where Newton fails.
    """
    from ..newton import NewtonOptions, newton
    u = prob.u0
    for a in range(adapt + 1):
        res = newton(None, None, u, NewtonOptions(tol=tol, step_tol=1e-10, max_iter=30, noise=1e-13),
                     fun_jac=lambda v: prob.residual_jacobian(v, prob.lam0)[:2])
        if not res.converged:
            raise ValueError(f"collocation did not converge: {res.message}")
        u = res.x
        if a < adapt:
            mesh, u = adapt_mesh(prob, u)
            X = u[:-1].reshape(-1, prob.n_states)
            prob = CollocationCycleProblem(prob.cycle, prob.param_name, mesh, X, u[-1])
    prob.u0 = u
    prob.ref0 = prob.ref = prob._ref_of(u[:-1].reshape(-1, prob.n_states))
    return prob, u


def _uneven(prob, u) -> float:
    """max/min of the monitor's ``h_j rho_j`` over the intervals: 1 on an equidistributed mesh."""
    e = prob.monitor(u) * prob.mesh.h + 1e-300
    return float(e.max() / e.min())


def continue_cycle_collocation(prob: CollocationCycleProblem, method: PALC = PALC(),
                               options: ContinuationOptions = ContinuationOptions(), *, remesh_above: float = 3.0):
    """Continue the orbits of ``prob`` by collocation, re-meshing along the branch.

    The engine walks on a fixed mesh; where the error monitor of an accepted orbit is more than
    ``remesh_above`` times as uneven as on the mesh it was re-meshed to (or than uniform at the
    start), the walk ends, the orbit is re-meshed (:func:`adapt_mesh`) and corrected, and a new walk
    goes on from it along the secant's direction, as one branch (the rows keep the node values of
    their own mesh; ``meta["meshes"]`` the mesh of each piece, ``meta["piece"]`` each row's).

    Returns
    -------
    Branch
        One way (``options.direction`` +1 or -1; 0 runs both, the backward piece first); special
        points: the engine's ``LP`` named ``LPC`` (folds of the family).
    """
    from ..newton import newton
    dirs = (-1, 1) if options.direction == 0 else (options.direction,)
    rows, lams, meshes, piece_of, sps, status, message = [], [], [], [], [], None, ""
    for d in dirs:
        p, u_start, lam_start, t_start, corrected = prob, prob.u0, prob.lam0, None, False
        base = max(_uneven(prob, prob.u0), 1.0)
        budget = options.max_points
        ds = options.ds
        part_rows, part_lams, part_piece, part_sps = [], [], [], []
        while True:
            opts = replace(options, direction=d, max_points=max(budget, 2), ds=ds, checkpoint=None)
            state = start_walk(p, method, opts, u_start, lam_start, corrected=corrected, tangent=t_start)
            remesh = False
            while not state.done:
                step(p, state)
                w = state.current
                if not w.ended and len(w.points) >= 2 and _uneven(p, w.points[-1].u) > remesh_above * base:
                    w.end(BranchStatus.MAX_POINTS, "re-meshed")
                    remesh = True
                    break
            br = result(p, state)
            k = len(meshes)
            meshes.append(p.mesh)
            a = 0 if not part_rows else 1
            part_rows += list(br.u[a:])
            part_lams += list(br.lam[a:])
            part_piece += [k] * (len(br) - a)
            off = len(part_rows) - len(br)
            for sp in br.special_points:
                if sp.kind == "LP":
                    sp.kind = "LPC"
                sp.index += off
                part_sps.append(sp)
            budget -= len(br) - a
            status, message = br.status, br.message
            w = state.current
            if not remesh or budget <= 1 or len(w.points) < 2:
                break
            P, Q = w.points[-2], w.points[-1]
            ds = float(min(max(w.h, options.ds_min), options.ds_max))
            mesh, u_new = adapt_mesh(p, Q.u)
            nxt = CollocationCycleProblem(p.cycle, p.param_name, mesh, u_new[:-1].reshape(-1, p.n_states), u_new[-1])
            res = newton(None, None, u_new, replace(options.newton, max_iter=max(options.newton.max_iter, 15)),
                         fun_jac=lambda v: nxt.residual_jacobian(v, Q.lam)[:2])
            if not res.converged:
                # the re-meshed orbit is not solved to the corrector's tolerance: go on on the old mesh,
                # re-meshing again only where the monitor grows three times as uneven as here
                p.ref = p._ref_of(Q.u[:-1].reshape(-1, p.n_states))
                p.ref0 = p.ref
                base = max(_uneven(p, Q.u), 1.0)
                u_start, lam_start, t_start, corrected = Q.u, Q.lam, Q.tangent, True
                continue
            nxt.ref0 = nxt.ref = nxt._ref_of(res.x[:-1].reshape(-1, nxt.n_states))
            F, Ju, Jl = nxt.residual_jacobian(res.x, Q.lam)
            t = np.linalg.svd(np.column_stack([Ju, Jl]))[2][-1]
            if np.array([t[-2], t[-1]]) @ np.array([Q.u[-1] - P.u[-1], Q.lam - P.lam]) < 0:
                t = -t
            base = max(_uneven(nxt, res.x), 1.0)
            p, u_start, lam_start, t_start, corrected = nxt, res.x, Q.lam, t, True
        if d < 0:  # the backward part first, reversed
            n0 = len(part_rows)
            for sp in part_sps:
                sp.index = n0 - 1 - sp.index
            part_rows, part_lams, part_piece = part_rows[::-1], part_lams[::-1], part_piece[::-1]
            back_status, back_message = status, message
        skip = 1 if (d > 0 and rows) else 0  # the shared start
        for sp in part_sps:
            sp.index += len(rows) - skip
        rows += part_rows[skip:]
        lams += part_lams[skip:]
        piece_of += part_piece[skip:]
        sps += sorted(part_sps, key=lambda s: s.index)
    U = np.array(rows)
    lam = np.array(lams, float)
    s = np.concatenate([[0.0], np.cumsum(np.abs(np.diff(lam)))])
    st = U[:, :prob.n_states]
    pr = np.array([prob._p(v) for v in lam])
    br = Branch(U, lam, s, st, pr, prob.param_names, prob.param_name, None, None, sps, status, message,
                kind="periodic orbit (collocation)",
                meta={"meshes": [np.asarray(mm.tau) for mm in meshes], "piece": np.array(piece_of)})
    if len(dirs) == 2:
        br.status_backward, br.message_backward = back_status, back_message
    return br
