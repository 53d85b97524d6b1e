"""Two-parameter continuation of fold (LP) and Hopf (HB) curves of equilibria.

Minimally augmented systems (Govaerts 2000, ch. 4; Kuznetsov 2004, sec. 10.2):
unknowns ``u = (x, p1)`` (shape (n + 1,)), ``lam = p2``, residual
``[f(x, p); g(x, p)]`` where ``g`` comes from a bordered linear system

``[[M, b], [c^T, 0]] [v; g] = [0; 1]``

with ``M = f_x`` for folds and ``M = 2 f_x (.) I`` (the bialternate product,
whose eigenvalues are ``lambda_i + lambda_j``, i < j) for Hopf points.
``g = 0`` exactly where ``M`` is singular, and ``g_z = -w^T M_z v`` with ``w``
from the transposed system, so the Jacobian is analytic: second derivatives
``f_xx`` from the model's generated ``d2`` and the mixed ``f_xp`` compiled from
sympy once (disk-cached). The borders ``b, c`` are reset to the current
null vectors after every accepted point (:meth:`ZeroProblem.update`), and
back to those of the starting point before each walk (:meth:`ZeroProblem.reset`).

Codimension-two points, by sign changes of test functions:

- on fold curves: ``CP`` cusp (``w^T f_xx(v, v)``, the quadratic coefficient),
  ``BT`` Bogdanov-Takens (``w^T v``: the zero eigenvalue becomes double),
  ``ZH`` zero-Hopf (``prod (lambda_i + lambda_j)`` over the non-critical
  eigenvalues, n >= 3);
- on Hopf curves: ``GH`` generalised Hopf / Bautin (first Lyapunov
  coefficient ``l1``), ``BT`` (the product ``kappa = lambda_i lambda_j`` of the
  critical pair: ``omega^2`` on the Hopf part, ``-mu^2`` on the neutral-saddle
  continuation past BT), ``ZH`` (``det f_x``, n >= 3).
"""
from __future__ import annotations

import numpy as np

from .branch import Branch
from .engine import PALC, ContinuationOptions, continuation
from .equilibria import hopf_test
from .normal_forms import critical_pair, first_lyapunov
from .problem import PointData, ZeroProblem, basic_violation, range_violation

__all__ = ["FoldCurveProblem", "HopfCurveProblem", "continue_codim2", "bialternate"]


def _pairs(n):
    return [(p, q) for p in range(1, n) for q in range(p)]


def bialternate(A):
    """``2 A (.) I``, shape (m, m) with m = n (n - 1) / 2 (Kuznetsov 2004, eq. 10.42).

    Rows and columns are indexed by pairs ``(p, q)``, ``p > q``; its eigenvalues
    are ``lambda_i + lambda_j`` (i < j) for the eigenvalues of ``A``.
    """
    A = np.asarray(A)
    n = A.shape[0]
    P = _pairs(n)
    G = np.zeros((len(P), len(P)), dtype=A.dtype)
    for a, (p, q) in enumerate(P):
        for b, (r, s) in enumerate(P):
            if r == q:
                G[a, b] = -A[p, s]
            elif r != p and s == q:
                G[a, b] = A[p, r]
            elif r == p and s == q:
                G[a, b] = A[p, p] + A[q, q]
            elif r == p and s != q:
                G[a, b] = A[q, s]
            elif s == p:
                G[a, b] = -A[q, r]
    return G


_MIXED: dict = {}


def _mixed_derivatives(model, i1, i2):
    """Compiled ``d(f_x)/dp`` for two parameters: ``g(x_list, p_list) -> (2 n n,)``.

    Built from sympy once per model and parameter pair (the generated module
    is also cached on disk), since the symbolic differentiation costs ~0.1 s.
    """
    key = (model.key, id(model), i1, i2)
    if key not in _MIXED:
        n = model.n_states
        J = model.symbolic_jacobian()
        ps = model.param_symbols
        exprs = [J[i, j].diff(ps[k]) for k in (i1, i2) for i in range(n) for j in range(n)]
        _MIXED[key] = model.numeric.function(exprs, name="jac_param_derivs")
    return _MIXED[key]


class _Codim2Problem(ZeroProblem):
    """Common part: unknowns (x, p1), lam = p2, residual [f; g]."""

    engine_tests = ()
    crossings = {}

    def __init__(self, model, p1: str, p2: str, params, x0, first_range=None):
        self.model = model
        self.i1, self.i2 = model.param_index(p1), model.param_index(p2)
        if self.i1 == self.i2:
            raise ValueError(f"the two parameters must differ (both {p1!r})")
        self.p1_name, self.param_name = p1, p2
        self.p0 = model.param_vector(params)
        self.param_names = tuple(model.param_names)
        self.ns = model.n_states
        self.n = self.ns + 1
        self.u0 = np.append(np.asarray(x0, float), self.p0[self.i1])
        self.lam0 = float(self.p0[self.i2])
        self.first_range = None if first_range is None else (float(first_range[0]), float(first_range[1]))
        num = model.numeric
        self._f, self._J, self._Jp, self._d2 = num.raw("f"), num.raw("J"), num.raw("Jp"), num.raw("d2")
        self._Jpp = model.numeric.mixed(self.i1, self.i2)  # generated once, then from the disk cache
        self._params = (model.parameters[self.i1], model.parameters[self.i2])

    # -- helpers ---------------------------------------------------------------
    def _p(self, u, lam):
        p = self.p0.copy()
        p[self.i1] = u[-1]
        p[self.i2] = lam
        return p

    def params(self, u, lam):
        return self._p(np.asarray(u, float), lam)

    def state(self, u):
        return np.asarray(u, float)[: self.ns]

    def _derivs(self, u, lam):
        """f, J, [f_p1, f_p2], list of dJ/dz_k for z = (x, p1, p2)."""
        x = np.asarray(u, float)[: self.ns]
        pl = self._p(np.asarray(u, float), lam).tolist()
        xl = x.tolist()
        n = self.ns
        f = np.asarray(self._f(xl, pl), float)
        J = np.asarray(self._J(xl, pl), float).reshape(n, n)
        Jp = np.asarray(self._Jp(xl, pl), float).reshape(n, -1)
        d2 = np.asarray(self._d2(xl, pl), float).reshape(n, n, n)
        Jpp = np.asarray(self._Jpp(xl, pl), float).reshape(2, n, n)
        dJ = [d2[:, :, k] for k in range(n)] + [Jpp[0], Jpp[1]]
        return f, J, Jp[:, [self.i1, self.i2]], dJ

    def _bordered(self, M):
        m = M.shape[0]
        A = np.zeros((m + 1, m + 1))
        A[:m, :m] = M
        A[:m, m] = self.b
        A[m, :m] = self.c
        rhs = np.zeros(m + 1)
        rhs[m] = 1.0
        vg = np.linalg.solve(A, rhs)
        wg = np.linalg.solve(A.T, rhs)
        return vg[:m], wg[:m], vg[m]

    def _matrix(self, J):
        raise NotImplementedError

    def _matrix_derivative(self, dJ):
        raise NotImplementedError

    def residual_jacobian(self, u, lam):
        f, J, Jp, dJ = self._derivs(u, lam)
        M = self._matrix(J)
        v, w, g = self._bordered(M)
        gz = np.array([-(w @ (self._matrix_derivative(D) @ v)) for D in dJ])
        F = np.append(f, g)
        Ju = np.zeros((self.n, self.n))
        Ju[: self.ns, : self.ns] = J
        Ju[: self.ns, self.ns] = Jp[:, 0]
        Ju[self.ns, :] = gz[: self.n]
        Jl = np.append(Jp[:, 1], gz[self.n])
        return F, Ju, Jl

    def _init_borders(self, J):
        M = self._matrix(J)
        U, s, Vt = np.linalg.svd(M)
        self.c, self.b = Vt[-1].copy(), U[:, -1].copy()
        self._borders0 = (self.c.copy(), self.b.copy())

    def reset(self):
        # each walk (each half of a two-way run) starts from the borders of the starting point,
        # not from where the other half left them
        self.c, self.b = self._borders0[0].copy(), self._borders0[1].copy()

    def get_state(self) -> dict:
        """The borders now: ``{"b": b, "c": c}`` (plain arrays)."""
        return {"b": self.b.copy(), "c": self.c.copy()}

    def set_state(self, state: dict) -> None:
        """Put the borders where :meth:`get_state` found them."""
        if state:
            self.b, self.c = np.array(state["b"], float), np.array(state["c"], float)

    def update(self, point: PointData):
        J = point.Ju[: self.ns, : self.ns]
        M = self._matrix(J)
        try:
            v, w, _ = self._bordered(M)
        except np.linalg.LinAlgError:
            return
        # new borders: the current approximate null vectors, oriented like the old ones
        v, w = v / np.linalg.norm(v), w / np.linalg.norm(w)
        self.c = v if v @ self.c >= 0 else -v
        self.b = w if w @ self.b >= 0 else -w

    def domain_violation(self, u, lam):
        why = (basic_violation(u, lam, zip(self._params, (u[-1], lam)))
               or range_violation(self.p1_name, u[-1], self.first_range))
        if why:
            return why
        return self.model.domain_violation(self.state(u), self._p(np.asarray(u, float), lam))

    def eigenvalues(self, point: PointData):
        return np.linalg.eigvals(point.Ju[: self.ns, : self.ns]).astype(complex)

    def _vw(self, point):
        M = self._matrix(point.Ju[: self.ns, : self.ns])
        v, w, _ = self._bordered(M)
        return v, w


class FoldCurveProblem(_Codim2Problem):
    """Fold curve of equilibria in ``(p1, p2)``; tests CP, BT (and ZH for n >= 3).

    Parameters
    ----------
    model : Model
    p1, p2 : str
        ``p1`` joins the unknowns, ``p2`` is the continuation parameter.
    params : mapping or array
        All parameter values at the starting fold point.
    x0 : array_like, shape (n,)
        The equilibrium at the starting fold point.
    first_range : (float, float), optional
        Bounds of ``p1``; the curve ends where it leaves them.
    """

    kind = "fold curve"

    def __init__(self, model, p1, p2, params, x0, first_range=None):
        super().__init__(model, p1, p2, params, x0, first_range)
        self.test_names = ("CP", "BT") + (("ZH",) if self.ns >= 3 else ())
        f, J, _, _ = self._derivs(self.u0, self.lam0)
        self._init_borders(J)

    def _matrix(self, J):
        return J

    def _matrix_derivative(self, dJ):
        return dJ

    def test_functions(self, point: PointData):
        v, w = self._vw(point)
        x = self.state(point.u)
        pl = self._p(point.u, point.lam).tolist()
        d2 = np.asarray(self._d2(x.tolist(), pl), float).reshape(self.ns, self.ns, self.ns)
        vals = [float(w @ np.einsum("ijk,j,k->i", d2, v, v)), float(w @ v)]
        if self.ns >= 3:
            ev = point.eigenvalues
            k = int(np.argmin(np.abs(ev)))
            vals.append(hopf_test(np.delete(ev, k)))
        return np.array(vals)

    def accept_special(self, kind, point: PointData):
        return True, {"eigenvalues": point.eigenvalues}


class HopfCurveProblem(_Codim2Problem):
    """Hopf curve of equilibria in ``(p1, p2)``; tests GH, BT (and ZH for n >= 3).

    Same parameters as :class:`FoldCurveProblem`. Each point carries the Hopf
    frequency and ``l1`` in the special-point data; past a BT point the curve
    continues as a neutral-saddle curve (``kappa < 0``, no ``l1``).
    """

    kind = "Hopf curve"

    def __init__(self, model, p1, p2, params, x0, first_range=None):
        if model.n_states < 2:
            raise ValueError("Hopf curves need at least two states")
        super().__init__(model, p1, p2, params, x0, first_range)
        self.test_names = ("GH", "BT") + (("ZH",) if self.ns >= 3 else ())
        f, J, _, _ = self._derivs(self.u0, self.lam0)
        self._init_borders(J)

    def _matrix(self, J):
        return bialternate(J)

    def _matrix_derivative(self, dJ):
        return bialternate(dJ)

    def _kappa(self, ev):
        i, j = critical_pair(ev)
        return float((ev[i] * ev[j]).real), float(abs(ev[i].imag))

    def test_functions(self, point: PointData):
        ev = point.eigenvalues
        kappa, omega = self._kappa(ev)
        l1 = float("nan")
        if kappa > 0 and omega > 0:
            try:
                l1, _ = first_lyapunov(self.model, self.state(point.u), self._p(point.u, point.lam),
                                       A=point.Ju[: self.ns, : self.ns], omega=np.sqrt(kappa))
            except np.linalg.LinAlgError:
                pass
        vals = [l1, kappa]
        if self.ns >= 3:
            vals.append(float(np.linalg.det(point.Ju[: self.ns, : self.ns])))
        return np.array(vals)

    def accept_special(self, kind, point: PointData):
        kappa, omega = self._kappa(point.eigenvalues)
        data = {"eigenvalues": point.eigenvalues, "kappa": kappa}
        if kappa > 0:
            data["omega"] = float(np.sqrt(kappa))
        return True, data


def continue_codim2(model, start, p1: str, p2: str, *, options: ContinuationOptions | None = None,
                    method: PALC = PALC(), first_range=None) -> Branch:
    """Follow a fold or Hopf point of an equilibrium branch in two parameters.

    Parameters
    ----------
    model : Model
    start : SpecialPoint
        An ``LP`` or ``HB`` point from an equilibrium branch in ``p1``.
    p1 : str
        The parameter of that branch (joins the unknowns).
    p2 : str
        The second parameter (continuation parameter of the curve).
    options : ContinuationOptions, optional
        Default: both ways, ``ds = 0.01``.
    first_range : (float, float), optional
        Bounds of ``p1``.

    Returns
    -------
    Branch
        ``u = (x, p1)``, ``lam = p2``; ``state``/``params`` as for equilibria;
        special points CP, BT, ZH (fold curves) or GH, BT, ZH (Hopf curves).
    """
    if start.kind == "LP":
        cls = FoldCurveProblem
    elif start.kind == "HB":
        cls = HopfCurveProblem
    else:
        raise ValueError(f"start point is a {start.kind!r}; expected an 'LP' or 'HB' point")
    prob = cls(model, p1, p2, start.params, start.state, first_range)
    opts = options if options is not None else ContinuationOptions(direction=0)
    branch = continuation(prob, method, opts)
    if cls is HopfCurveProblem and len(branch):
        # per point: kappa (omega^2 on the Hopf part, < 0 on the neutral-saddle part) and l1
        kap, l1 = np.full(len(branch), np.nan), np.full(len(branch), np.nan)
        for i in range(len(branch)):
            ev = branch.eigenvalues[i]
            kap[i], _ = prob._kappa(ev)
            if kap[i] > 0:
                J = model.numeric.J(branch.state[i], branch.params[i])
                try:
                    l1[i], _ = first_lyapunov(model, branch.state[i], branch.params[i], A=J,
                                              omega=np.sqrt(kap[i]))
                except np.linalg.LinAlgError:
                    pass
        branch.meta["kappa"], branch.meta["l1"] = kap, l1
        branch.meta["hopf"] = kap > 0
    return branch
