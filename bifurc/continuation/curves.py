"""Two-parameter curves of codimension-one points: one minimally augmented formulation.

A curve of fold, Hopf, flip or Neimark-Sacker points of a zero problem
``F(y, p1, p2) = 0`` whose spectrum matrix ``A`` (the Jacobian of a flow, the
Jacobian ``D(f^k)`` of a map's k-th iterate) and its derivatives are known is
the zero set of ``[F; g]`` in ``u = (y, p1)``, ``lam = p2``, with ``g`` the
scalar of a bordered system on a defining matrix ``M(A)``
(:mod:`bifurc.continuation.defining`; Govaerts, *Numerical Methods for
Bifurcations of Dynamical Equilibria*, 2000, ch. 4; Kuznetsov, *Elements of
Applied Bifurcation Theory*, 3rd ed., 2004, sec. 10.2-10.3; MatCont and
MatContM):

========  =====================  ==================================================
point     ``M``                  codimension-two points on the curve
========  =====================  ==================================================
flow LP   ``A``                  CP, BT, ZH (n >= 3)
flow HB   ``2 A (.) I``          GH (``l1``; data ``l2``), BT, ZH (n >= 3), HH (n >= 4)
map LP    ``A - I``              CP, R1, LPPD, LPNS (n >= 3)
map PD    ``A + I``              GPD, R2, LPPD, PDNS (n >= 3)
map NS    ``A (.) A - I``        R1, R2, R3, R4, CH, LPNS, PDNS (n >= 3)
========  =====================  ==================================================

The gradient of ``g`` is exact, ``g_z = -w^T M_z v``: ``A_z`` from the
model's generated second derivatives (chain rule along the orbit for maps)
and the mixed ``f_xp`` compiled once from sympy. The borders follow the
null vectors point by point (:meth:`CurveProblem.update`) and are part of
the problem's saved state (:meth:`CurveProblem.get_state`).

Codimension-two test functions (``v, w`` the bordered null vectors, ``mu``
the multipliers, "rest" the values other than the critical ones):

- GH: the first Lyapunov coefficient ``l1``; the located point carries the
  second, ``l2`` (:func:`~bifurc.continuation.normal_forms.second_lyapunov`);
- CP: ``w . B(v, v)`` (the fold's quadratic coefficient); BT / R1 / R2:
  ``w . v`` (the critical eigenvalue becomes double);
- GPD: the flip's cubic coefficient ``c = 1/6 <p, C(q,q,q)> + 1/2 <p, B(q,
  (I - A)^-1 B(q,q))>`` (Kuznetsov 2004, sec. 5.4), unnormalised (``v, w``
  for ``q, p``) so that it stays finite through R2;
- CH: the NS coefficient ``d = 1/2 Re{e^{-i theta} [<p, C(q,q,qb)> + 2 <p,
  B(q, (I - A)^-1 B(q,qb))> + <p, B(qb, (e^{2 i theta} - A)^-1 B(q,q))>]}``
  (Kuznetsov 2004, sec. 5.4, the multidimensional case);
- R1-R4 on NS curves: ``t - 2, t + 2, t + 1, t`` with ``t = mu_1 + mu_2 =
  2 cos theta`` of the critical pair;
- LPPD, LPNS, PDNS: the fold / flip / NS tests of :mod:`bifurc.spectrum` on
  the rest;
- HH (double Hopf) on Hopf curves: the Hopf test ``prod_{i<j} (lambda_i +
  lambda_j)`` of the rest, which also vanishes at a neutral saddle of the
  rest (a real pair ``lambda' = -lambda``): such zeros are not reported. The
  located point carries ``omega2``, the second pair's frequency.

Each problem also reports stability counts of the non-critical values (the
critical ones are left out by identity), so the engine's count check guards
every curve against stepping over a codimension-two point.

Periodic orbits (LPC, PD, NS curves) go to
:class:`bifurc.periodic.codim2.CycleCurveProblem` through the same
:func:`continue_curve`.
"""
from __future__ import annotations

import numpy as np

from .. import small_linalg, spectrum
from .branch import Branch
from .defining import Borders, bialternate, bialternate_form, compound2, compound2_derivative
from .engine import PALC, ContinuationOptions, continuation
from .normal_forms import eigenvectors, first_lyapunov, null_vectors, second_lyapunov
from .problem import PointData, ZeroProblem, basic_violation

__all__ = ["CurveProblem", "FlowPoints", "MapPoints", "continue_curve", "FoldCurveProblem",
           "HopfCurveProblem", "CURVE_NAMES"]

#: curve names by the kind of point followed
CURVE_NAMES = {"LP": "fold", "HB": "Hopf", "PD": "flip", "NS": "Neimark-Sacker"}

_MIXED: dict = {}


def mixed_derivatives(model, i1, i2):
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


class _Points:
    """What a curve needs of the underlying points: ``F``, its derivatives, ``A`` and ``A_z``."""

    where = "flow"
    kinds = ()

    def __init__(self, model, i1, i2):
        self.model = model
        self.i1, self.i2 = i1, i2
        self.ny = model.n_states
        num = model.numeric
        self._f, self._J, self._Jp = num.raw("f"), num.raw("J"), num.raw("Jp")
        # f, J, two columns of Jp, d2 and the mixed derivatives in one generated function
        # (one call, one array, subexpressions shared)
        self._fused = num.fused((i1, i2))
        n = self.ny
        self._cuts = np.cumsum([n, n * n, 2 * n, n ** 3]).tolist()

    def _local(self, x, pl):
        """f, J, f_(p1, p2), d2 (n, n, n), J_(p1, p2) (2, n, n) at one state."""
        n = self.ny
        a = self._fused(x if type(x) is list else np.asarray(x, float).tolist(), pl)
        c1, c2, c3, c4 = self._cuts
        return (a[:c1], a[c1:c2].reshape(n, n), a[c2:c3].reshape(n, 2), a[c3:c4].reshape(n, n, n),
                a[c4:].reshape(2, n, n))


class FlowPoints(_Points):
    """Equilibria ``f(x, p) = 0``: ``A = f_x``."""

    where = "flow"
    kinds = ("LP", "HB")

    def evaluate(self, y, p):
        """``F (n,), F_y (n, n), F_(p1,p2) (n, 2), A (n, n), A_z (n + 2, n, n)`` for z = (y, p1, p2)."""
        f, J, Jp, d2, Jpp = self._local(y, p if type(p) is list else np.asarray(p, float).tolist())
        dA = np.concatenate((d2.transpose(2, 0, 1), Jpp))
        return f, J, Jp, J, dA

    def spectrum_matrix(self, Fy):
        return Fy

    def bilinear(self, y, p, u, v):
        return np.asarray(self.model.numeric.B(y, p, u, v), complex)

    def trilinear(self, y, p, u, v, w):
        return np.asarray(self.model.numeric.C(y, p, u, v, w), complex)

    def domain_violation(self, y, p):
        y, p = np.asarray(y, float), np.asarray(p, float)
        return self.model.domain_violation(y, p, checked=y.shape == (self.ny,) and p.shape == (self.model.n_params,))


class MapPoints(_Points):
    """Points of period ``k`` of a map: ``F = f^k(x) - x - shift``, ``A = D(f^k)``.

    Parameters
    ----------
    model : Model
    i1, i2 : int
        Indices of the two parameters.
    period : int
    shift : ndarray, shape (n,)
        ``winding * period of each angle`` (0 for other states).
    """

    where = "map"
    kinds = ("LP", "PD", "NS")

    def __init__(self, model, i1, i2, period=1, shift=None):
        super().__init__(model, i1, i2)
        self.period = int(period)
        self.shift = np.zeros(self.ny) if shift is None else np.asarray(shift, float)
        self._num = model.numeric

    def evaluate(self, y, p):
        """As :meth:`FlowPoints.evaluate`, by the chain rule along ``x_0 .. x_{k-1}``.

        ``x_{j+1} = f(x_j)``, ``X_{j+1} = J_j X_j + [0, f_p]`` (``X = dx/dz``),
        ``D_{j+1} = J_j D_j``, ``dD_{j+1} = dJ_j D_j + J_j dD_j`` with
        ``dJ_j/dz_m = f_xx(x_j)[., ., X_j e_m] + f_xp`` (the latter for p1, p2).
        """
        n = self.ny
        pl = np.asarray(p, float).tolist()
        x = np.asarray(y, float)
        X = np.zeros((n, n + 2))
        X[:, :n] = np.eye(n)
        D = np.eye(n)
        dD = np.zeros((n + 2, n, n))
        for _ in range(self.period):
            f, J, Jp, d2, Jpp = self._local(x, pl)
            dJ = np.einsum("abl,lm->mab", d2, X)
            dJ[n:] += Jpp
            dD = np.einsum("ab,mbc->mac", J, dD) + np.einsum("mab,bc->mac", dJ, D)
            D = J @ D
            X = J @ X
            X[:, n:] += Jp
            x = f
        return x - np.asarray(y, float) - self.shift, D - np.eye(n), X[:, n:], D, dD

    def spectrum_matrix(self, Fy):
        return Fy + np.eye(self.ny)

    def _orbit(self, y, p):
        pl = np.asarray(p, float).tolist()
        x = np.asarray(y, float)
        for _ in range(self.period):
            xl = x.tolist()
            yield x, np.asarray(self._J(xl, pl), float).reshape(self.ny, self.ny)
            x = np.asarray(self._f(xl, pl), float)

    def bilinear(self, y, p, u, v):
        """Second derivative of ``f^k`` at ``y`` on ``(u, v)``: ``B_{g o h} = B_g(Dh u, Dh v) + Dg B_h``."""
        u, v = np.asarray(u, complex), np.asarray(v, complex)
        b = np.zeros(self.ny, complex)
        for x, J in self._orbit(y, p):
            b = np.asarray(self._num.B(x, p, u, v), complex) + J @ b
            u, v = J @ u, J @ v
        return b

    def trilinear(self, y, p, u, v, w):
        """Third derivative of ``f^k`` on ``(u, v, w)`` (Faa di Bruno for a composition)."""
        B, C = self._num.B, self._num.C
        u, v, w = (np.asarray(a, complex) for a in (u, v, w))
        z = np.zeros(self.ny, complex)
        buv, buw, bvw, c = z, z, z, z
        for x, J in self._orbit(y, p):
            Bc = lambda a, b_: np.asarray(B(x, p, a, b_), complex)
            c = (np.asarray(C(x, p, u, v, w), complex) + Bc(u, bvw) + Bc(v, buw) + Bc(w, buv) + J @ c)
            buv, buw, bvw = Bc(u, v) + J @ buv, Bc(u, w) + J @ buw, Bc(v, w) + J @ bvw
            u, v, w = J @ u, J @ v, J @ w
        return c

    def domain_violation(self, y, p):
        y, p = np.asarray(y, float), np.asarray(p, float)
        return self.model.domain_violation(y, p, checked=y.shape == (self.ny,) and p.shape == (self.model.n_params,))


def _defining_matrix(where, kind, A):
    n = A.shape[0]
    if where == "flow":
        return A if kind == "LP" else bialternate(A)
    if kind == "LP":
        return A - np.eye(n)
    if kind == "PD":
        return A + np.eye(n)
    return compound2(A) - np.eye(n * (n - 1) // 2)


def _defining_matrix_derivative(where, kind, A, dA):
    if where == "flow":
        return dA if kind == "LP" else bialternate(dA)
    if kind in ("LP", "PD"):
        return dA
    return compound2_derivative(A, dA)


# names and number of values crossing the boundary at each codimension-two point
_CODIM2 = {
    ("flow", "LP"): (("CP", 0), ("BT", 1), ("ZH", 2)),
    ("flow", "HB"): (("GH", 0), ("BT", 0), ("ZH", 1), ("HH", 2)),
    ("map", "LP"): (("CP", 0), ("R1", 1), ("LPPD", 1), ("LPNS", 2)),
    ("map", "PD"): (("GPD", 0), ("R2", 1), ("LPPD", 1), ("PDNS", 2)),
    ("map", "NS"): (("R1", 0), ("R2", 0), ("R3", 0), ("R4", 0), ("CH", 0), ("LPNS", 1), ("PDNS", 1)),
}
# tests that need n >= 3 (another pair besides the critical value(s))
_NEEDS3 = {"ZH", "LPNS", "PDNS"}
# tests that need n >= 4 (a second pair besides the critical one)
_NEEDS4 = {"HH"}


class CurveProblem(ZeroProblem):
    """A curve of ``kind`` points (LP, HB; LP, PD, NS for maps) in ``(p1, p2)``.

    Parameters
    ----------
    points : FlowPoints or MapPoints
        The underlying points (model, parameter indices, period of a map).
    kind : str
        ``"LP"`` or ``"HB"`` (flows), ``"LP"``, ``"PD"`` or ``"NS"`` (maps).
    p1, p2 : str
        ``p1`` joins the unknowns, ``p2`` is the continuation parameter.
    params : mapping or array
        All parameter values at the starting point.
    y0 : array_like, shape (n,)
        The point (equilibrium, or first point of the map's orbit).
    first_range : (float, float), optional
        Bounds of ``p1``; the curve ends where it leaves them.

    Notes
    -----
    Unknowns ``u = (y, p1)`` (n + 1,), ``lam = p2``. Eigenvalues reported to
    the engine are those of ``A`` (multipliers for maps).
    """

    engine_tests = ()

    @property
    def rows_corrector(self) -> bool:
        """Flows: the corrector of a few states on Python floats (a generated ``f`` and its
        derivatives); maps keep the numpy corrector, as their points' own problem does."""
        return self.where == "flow"

    def __init__(self, points, kind: str, p1: str, p2: str, params, y0, first_range=None):
        model = points.model
        if kind not in points.kinds:
            raise ValueError(f"curve kind = {kind!r}; expected one of {points.kinds} for a {points.where}")
        self.points, self.model, self.where, self.kind_name = points, model, points.where, kind
        self.kind = f"{CURVE_NAMES[kind]} curve"
        self.i1, self.i2 = model.param_index(p1), model.param_index(p2)
        if self.i1 == self.i2:
            raise ValueError(f"the two parameters must differ (both {p1!r})")
        self.p1_name, self.param_name = p1, p2
        self.p0 = model.param_vector(params)
        self.param_names = tuple(model.param_names)
        self.ns = points.ny
        if kind in ("HB", "NS") and self.ns < 2:
            raise ValueError(f"{CURVE_NAMES[kind]} curves need at least two states")
        self.n = self.ns + 1
        self.u0 = np.append(np.asarray(y0, float), self.p0[self.i1])
        self.lam0 = float(self.p0[self.i2])
        self.first_range = None if first_range is None else (float(first_range[0]), float(first_range[1]))
        self._params = (model.parameters[self.i1], model.parameters[self.i2])
        tests = [(name, c) for name, c in _CODIM2[(self.where, kind)]
                 if (self.ns >= 3 or name not in _NEEDS3) and (self.ns >= 4 or name not in _NEEDS4)]
        self.test_names = tuple(name for name, _ in tests)
        self.crossings = dict(tests)
        A = points.evaluate(self.u0[:-1], self.p0)[3]
        self.borders = Borders(self._matrix(A))
        self._l1_memo = {}  # l1 by (state, parameters, kappa) bytes: the GH test's values, reused by the branch's meta

    # -- pieces ---------------------------------------------------------------
    def _p(self, u, lam):
        p = self.p0.copy()
        p[self.i1] = u[-1]
        p[self.i2] = lam
        return p

    def params(self, u, lam):
        return self._p(np.asarray(u, float), lam)

    def state(self, u):
        return np.asarray(u, float)[: self.ns]

    def _matrix(self, A):
        return _defining_matrix(self.where, self.kind_name, A)

    def l1_at(self, x, p, kappa, A=None) -> float:
        """First Lyapunov coefficient at state ``x``, parameters ``p`` (``kappa = omega^2``; ``A = f_x``
        there, the generated Jacobian where not given).

        Computed once per point: the GH test (again after the borders adapt) and the branch's
        per-point ``meta["l1"]`` ask for the same points; ``A`` is the generated Jacobian at
        ``x, p`` either way, so ``x, p, kappa`` determine the value.
        """
        key = (np.asarray(x, float).tobytes(), np.asarray(p, float).tobytes(), float(kappa))
        if key not in self._l1_memo:
            A = self.model.numeric.J(x, p) if A is None else A
            self._l1_memo[key] = _l1(self.model, x, p, A, kappa)
        return self._l1_memo[key]

    def spectrum_matrix(self, point: PointData):
        """``A`` at a point (from its stored Jacobian)."""
        return self.points.spectrum_matrix(point.Ju[: self.ns, : self.ns])

    def defining_gradient(self, A, dA, v, w) -> np.ndarray:
        """``dg/dz = -w^T M_z v`` for ``z = (y, p1, p2)``, shape (n + 2,)."""
        if self.where == "flow":
            # linear in A_z (M = A, or 2 A (.) I): -sum_ij K_ij (A_z)_ij with K = w v^T or its
            # bialternate form, one contraction for every z instead of a product per z
            n = A.shape[0]
            K = np.multiply.outer(w, v) if self.kind_name == "LP" else bialternate_form(w, v, n)
            return -(dA.reshape(len(dA), n * n) @ K.reshape(n * n))
        return np.array([-(w @ (_defining_matrix_derivative(self.where, self.kind_name, A, D) @ v)) for D in dA])

    # -- the zero problem -------------------------------------------------------
    def _pieces(self, u, lam):
        """``F (ns,), F_y (ns, ns), F_(p1, p2) (ns, 2), g, g_z (n + 1,)`` at ``(u, lam)``: what
        :meth:`residual_jacobian` and :meth:`residual_jacobian_rows` assemble."""
        if type(u) is list:  # the rows corrector's floats: the lists evaluate takes, no arrays between
            y, p = u[: self.ns], self.p0.tolist()
            p[self.i1], p[self.i2] = float(u[-1]), float(lam)
        else:
            u = np.asarray(u, float)
            y, p = u[: self.ns], self._p(u, lam)
        F, Fy, Fp, A, dA = self.points.evaluate(y, p)
        v, w, g = self.borders.solve(self._matrix(A))
        return F, Fy, Fp, g, self.defining_gradient(A, dA, v, w)

    def residual_jacobian_rows(self, u, lam):
        """:meth:`residual_jacobian`'s numbers as the rows corrector's lists, taken from the pieces
        (the default fills the arrays, then converts them: ~a tenth of a curve's evaluation)."""
        if type(self).residual_jacobian is not CurveProblem.residual_jacobian or "residual_jacobian" in vars(self):
            return ZeroProblem.residual_jacobian_rows(self, u, lam)  # a residual of its own: its numbers
        F, Fy, Fp, g, gz = self._pieces(u, lam)
        rows = [fy + fp for fy, fp in zip(Fy.tolist(), Fp.tolist())]  # [F_y, F_p1 | F_p2] per state
        rows.append(gz.tolist())  # [g_y, g_p1 | g_p2]
        G = F.tolist()
        G.append(g)
        return G, rows

    def residual_jacobian(self, u, lam):
        F, Fy, Fp, g, gz = self._pieces(u, lam)
        ns, n = self.ns, self.n
        Ju = np.empty((n, n))
        Ju[:ns, :ns] = Fy
        Ju[:ns, ns] = Fp[:, 0]
        Ju[ns, :] = gz[:n]
        G, Jl = np.empty(n), np.empty(n)  # filled, not np.append'ed (its ravel and concatenate per call)
        G[:ns], G[ns] = F, g
        Jl[:ns], Jl[ns] = Fp[:, 1], gz[n]
        return G, Ju, Jl

    def update(self, point: PointData):
        # new borders: the current approximate null vectors (the point stays a solution to
        # the corrector's tolerance; the equations elsewhere are better conditioned)
        self.borders.adapt(self._matrix(self.spectrum_matrix(point)))

    def reset(self):
        # each walk (each half of a two-way run) starts from the borders of the starting point
        self.borders.reset()

    def get_state(self) -> dict:
        return {"borders": self.borders.get_state()}

    def set_state(self, state: dict) -> None:
        if state:
            self.borders.set_state(state["borders"])

    def unknown_bounds(self):
        """The first parameter's range (``u[-1]``): the curve ends there as at ``lam``'s bounds."""
        if self.first_range is None:
            return ()
        return ((self.n - 1, self.first_range[0], self.first_range[1], self.p1_name),)

    def domain_violation(self, u, lam):
        why = basic_violation(u, lam, zip(self._params, (u[-1], lam)))
        if why:
            return why
        return self.points.domain_violation(self.state(u), self._p(np.asarray(u, float), lam))

    # -- spectrum -------------------------------------------------------------
    def eigenvalues(self, point: PointData):
        ev = small_linalg.eigvals_complex(np.asarray(self.spectrum_matrix(point), float))
        return ev[np.argsort(-np.abs(ev), kind="stable")] if self.where == "map" else ev

    def critical(self, ev):
        """Indices of the critical values of ``ev`` on this curve (1 for LP, PD; 2 for HB, NS)."""
        if self.where == "map":
            return critical_multipliers(self.kind_name, ev)
        if self.kind_name == "HB":
            return list(spectrum.critical_pair(ev, "flow"))
        return [spectrum.critical_index(ev, "LP")]

    def _rest(self, ev):
        """``ev`` less its critical values (``np.delete``'s array, built from the few values directly)."""
        ev = np.asarray(ev, complex)
        drop = set(self.critical(ev))
        return np.array([a for k, a in enumerate(ev.tolist()) if k not in drop], complex)

    def stable(self, point: PointData):
        return spectrum.is_stable(self._rest(point.eigenvalues), self.where)

    def stability_counts(self, point: PointData, exclude: int = 0):
        return spectrum.stability_counts(self._rest(point.eigenvalues), self.where, exclude)

    # -- codimension-two points --------------------------------------------------
    def _vw(self, point):
        v, w, _ = self.borders.solve(self._matrix(self.spectrum_matrix(point)))
        return v, w

    def test_functions(self, point: PointData):
        ev = np.asarray(point.eigenvalues, complex)
        rest = self._rest(ev)
        x, p = self.state(point.u), self._p(point.u, point.lam)
        A = self.spectrum_matrix(point)
        out = {}
        names = set(self.test_names)
        if self.kind_name in ("LP", "PD"):
            v, w = self._vw(point)
            out["BT" if self.where == "flow" else ("R1" if self.kind_name == "LP" else "R2")] = float(w @ v)
        if "CP" in names:
            out["CP"] = float(np.real(w @ self.points.bilinear(x, p, v, v)))
        if "GPD" in names:
            out["GPD"] = _flip_coefficient(self.points, x, p, A, v, w)
        if self.kind_name == "NS":
            nd = spectrum.ns_data(ev)
            out["CH"] = _ns_coefficient(self.points, x, p, A, nd["multiplier"]) if nd else float("nan")
        if self.kind_name == "HB":
            kappa, _ = _kappa(ev)
            out["BT"] = kappa
            out["GH"] = self.l1_at(x, p, kappa, A)
            if "ZH" in names:
                out["ZH"] = float(np.linalg.det(A))
            if "HH" in names:
                out["HH"] = spectrum.hopf_test(rest)
        elif self.where == "flow":
            if "ZH" in names:
                out["ZH"] = spectrum.hopf_test(rest)
        else:
            out.update(multiplier_tests(self.kind_name, ev, names))
        return np.array([out[name] for name in self.test_names])

    def accept_special(self, kind, point: PointData):
        ev = point.eigenvalues
        if pair_event(self.where, self.kind_name, kind) and not pair_is_complex(self.where, self._rest(ev)):
            return False, {"neutral_saddle": True}  # a real pair of the rest: mu mu' = 1 or lambda = -lambda'
        data = {"eigenvalues" if self.where == "flow" else "multipliers": ev, "curve": self.kind_name}
        if self.kind_name == "HB":
            kappa, _ = _kappa(ev)
            data["kappa"] = kappa
            if kappa > 0:
                data["omega"] = float(np.sqrt(kappa))
                if kind == "GH":
                    try:
                        data["l2"] = second_lyapunov(self.model, self.state(point.u),
                                                     self._p(point.u, point.lam), A=self.spectrum_matrix(point),
                                                     omega=data["omega"])
                    except np.linalg.LinAlgError:
                        data["l2"] = float("nan")
            if kind == "HH":
                data["omega2"] = spectrum.hopf_data(self._rest(ev))["omega"]
        elif self.kind_name == "NS":
            nd = spectrum.ns_data(ev)
            if nd:
                data.update(nd)
        return True, data

    def coefficient(self, point: PointData) -> float:
        """The normal-form coefficient at a point of the curve, in Kuznetsov's normalisation.

        ``a`` (fold of a flow or map: ``1/2 <p, B(q, q)>``), ``c`` (flip), ``d`` (NS), ``l1`` (Hopf).
        """
        x, p, A = self.state(point.u), self._p(point.u, point.lam), self.spectrum_matrix(point)
        if self.kind_name == "PD":
            return _flip_coefficient(self.points, x, p, A)
        if self.kind_name == "NS":
            nd = spectrum.ns_data(point.eigenvalues)
            return _ns_coefficient(self.points, x, p, A, nd["multiplier"]) if nd else float("nan")
        if self.kind_name == "HB":
            return self.l1_at(x, p, _kappa(point.eigenvalues)[0], A)
        q, pl = null_vectors(A if self.where == "flow" else A - np.eye(self.ns))
        return float(0.5 * np.real(pl @ self.points.bilinear(x, p, q, q)))


def critical_multipliers(kind, mu):
    """Indices of the critical multipliers on a ``kind`` ("LP"/"LPC", "PD", "NS") curve of a map or cycle."""
    mu = np.asarray(mu, complex)
    if kind == "NS":
        return list(spectrum.critical_pair(mu, "map"))
    return [spectrum.critical_index(mu, "PD" if kind == "PD" else "LPm")]


def multiplier_tests(kind, mu, names=None) -> dict:
    """Codimension-two tests from the multipliers on a ``kind`` curve of a map or cycle.

    - NS curves (critical pair ``mu_1 mu_2 = 1``, trace ``t = 2 cos theta``): ``R1: t - 2``,
      ``R2: t + 2``, ``R3: t + 1``, ``R4: t``; ``LPNS``: fold test of the rest, ``PDNS``: flip test.
    - fold curves (``LP`` of maps, ``LPC`` of cycles): ``LPPD``: flip test of the rest, ``LPNS``: NS test.
    - flip curves: ``LPPD``: fold test of the rest, ``PDNS``: NS test.

    ``mu`` are the nontrivial multipliers (a cycle's trivial 1 split off). Returns the tests in
    ``names`` (default: all of the kind).
    """
    mu = np.asarray(mu, complex)
    crit = critical_multipliers(kind, mu)
    rest = np.delete(mu, crit)
    out = {}
    if kind == "NS":
        t = float(np.real(mu[crit].sum()))
        out.update({"R1": t - 2.0, "R2": t + 2.0, "R3": t + 1.0, "R4": t,
                    "LPNS": spectrum.fold_test(rest, "map"), "PDNS": spectrum.flip_test(rest)})
    elif kind == "PD":
        out.update({"LPPD": spectrum.fold_test(rest, "map"), "PDNS": spectrum.ns_test(rest)})
    else:
        out.update({"LPPD": spectrum.flip_test(rest), "LPNS": spectrum.ns_test(rest)})
    return out if names is None else {k: v for k, v in out.items() if k in names}


def pair_event(where, curve, kind) -> bool:
    """Whether ``kind`` on a ``curve`` curve is a second pair reaching the boundary (ZH on folds
    and HH on Hopf curves of flows, LPNS on folds and PDNS on flips of maps and cycles), whose test
    also vanishes at a neutral saddle of the other values."""
    if where == "flow":
        return (curve == "LP" and kind == "ZH") or (curve == "HB" and kind == "HH")
    return (curve in ("LP", "LPC") and kind == "LPNS") or (curve == "PD" and kind == "PDNS")


def pair_is_complex(where, rest) -> bool:
    """A genuine Hopf (flow) or NS (map) pair among ``rest`` by :mod:`bifurc.spectrum`'s policy."""
    return (spectrum.hopf_data(rest) if where == "flow" else spectrum.ns_data(rest)) is not None


def _kappa(ev):
    """Product of the critical pair (``omega^2`` on a Hopf curve, ``-mu^2`` past BT) and ``|Im|``."""
    i, j = spectrum.critical_pair(ev, "flow")
    return float((ev[i] * ev[j]).real), float(abs(ev[i].imag))


def _l1(model, x, p, A, kappa):
    if not kappa > 0:
        return float("nan")
    try:
        return first_lyapunov(model, x, p, A=A, omega=np.sqrt(kappa))[0]
    except np.linalg.LinAlgError:
        return float("nan")


def _flip_coefficient(points, x, p, A, q=None, pl=None):
    """The flip's cubic coefficient ``c = 1/6 <p, C(q,q,q)> + 1/2 <p, B(q, (I - A)^-1 B(q,q))>``.

    With ``q, pl`` omitted: Kuznetsov's normalisation (``A q = -q``, ``|q| = 1``, ``p . q = 1``),
    ``c`` itself. Given (the bordered null vectors ``v, w`` of ``A + I``): the same expression
    unnormalised, ``c |q|^2 (p . q)`` up to a positive factor, smooth through R2 (where
    ``p . q`` vanishes and the normalised ``c`` passes through infinity): the GPD test.
    """
    if q is None:
        q, pl = eigenvectors(A, -1.0)
        q, pl = np.real(q), np.real(pl)  # a real eigenvalue -1: real vectors, p . q = 1
    n = A.shape[0]
    try:
        h = np.linalg.solve(np.eye(n) - A, np.real(points.bilinear(x, p, q, q)))
    except np.linalg.LinAlgError:
        return float("nan")
    c = np.real(pl @ points.trilinear(x, p, q, q, q)) / 6 + np.real(pl @ points.bilinear(x, p, q, h)) / 2
    return float(c)


def _ns_coefficient(points, x, p, A, mu):
    """The NS normal-form coefficient ``d`` (its zero: a Chenciner point), ``A q = mu q``, ``|mu| = 1``."""
    q, pl = eigenvectors(A, mu)
    qb = np.conj(q)
    n = A.shape[0]
    try:
        h11 = np.linalg.solve(np.eye(n) - A, points.bilinear(x, p, q, qb))
        h20 = np.linalg.solve(mu ** 2 * np.eye(n) - A, points.bilinear(x, p, q, q))
    except np.linalg.LinAlgError:
        return float("nan")
    c = (np.vdot(pl, points.trilinear(x, p, q, q, qb)) + 2 * np.vdot(pl, points.bilinear(x, p, q, h11))
         + np.vdot(pl, points.bilinear(x, p, qb, h20)))
    return float(0.5 * np.real(np.conj(mu) * c))


class FoldCurveProblem(CurveProblem):
    """Fold curve of equilibria in ``(p1, p2)``; tests CP, BT (and ZH for n >= 3).

    Parameters
    ----------
    model : Model
    p1, p2 : str
    params : mapping or array
        All parameter values at the starting fold point.
    x0 : array_like, shape (n,)
        The equilibrium at the starting fold point.
    first_range : (float, float), optional
    """

    def __init__(self, model, p1, p2, params, x0, first_range=None):
        i1, i2 = model.param_index(p1), model.param_index(p2)
        super().__init__(FlowPoints(model, i1, i2), "LP", p1, p2, params, x0, first_range)


class HopfCurveProblem(CurveProblem):
    """Hopf curve of equilibria in ``(p1, p2)``; tests GH, BT (and ZH for n >= 3, HH for n >= 4).

    Same parameters as :class:`FoldCurveProblem`. Past a BT point the curve
    continues as a neutral-saddle curve (``kappa < 0``, no ``l1``).
    """

    def __init__(self, model, p1, p2, params, x0, first_range=None):
        if model.n_states < 2:
            raise ValueError("Hopf curves need at least two states")
        i1, i2 = model.param_index(p1), model.param_index(p2)
        super().__init__(FlowPoints(model, i1, i2), "HB", p1, p2, params, x0, first_range)

    def _kappa(self, ev):
        return _kappa(ev)


def curve_problem(problem, sp, second: str, kind=None, first_range=None):
    """The two-parameter :class:`ZeroProblem` through ``sp`` of a one-parameter ``problem``.

    Each one-parameter problem builds its own through its method
    ``curve_problem(sp, second, kind, first_range)`` (equilibria and map
    points: a :class:`CurveProblem` over :class:`FlowPoints` or
    :class:`MapPoints`; periodic orbits: :mod:`bifurc.periodic.cycle_curves`),
    so that this layer never imports the layers above it.
    """
    kind = sp.kind if kind is None else kind
    own = getattr(problem, "curve_problem", None)
    if own is None:
        raise TypeError(f"problem is a {type(problem).__name__}, which has no curve_problem(); expected an "
                        "EquilibriumProblem, MapFixedPointProblem or CycleContinuationProblem")
    return own(sp, second, kind, first_range)


def continue_curve(problem, sp, second: str, *, kind=None, first_range=None, second_range=None,
                   options: ContinuationOptions | None = None, method: PALC = PALC()) -> Branch:
    """Follow the special point ``sp`` of a one-parameter branch of ``problem`` in two parameters.

    Parameters
    ----------
    problem : EquilibriumProblem, MapFixedPointProblem or CycleContinuationProblem
        The one-parameter problem whose branch holds ``sp`` (its parameter
        becomes ``p1``; a map keeps its period and winding).
    sp : SpecialPoint
        ``LP`` or ``HB`` (equilibria), ``LP``, ``PD`` or ``NS`` (maps), ``LPC``,
        ``PD`` or ``NS`` (cycles).
    second : str
        The second parameter, the curve's continuation parameter.
    kind : str, optional
        The kind of curve (default ``sp.kind``).
    first_range, second_range : (float, float), optional
        Bounds of the two parameters; the curve ends where it leaves them.
    options : ContinuationOptions, optional
        Default: both ways, the engine's steps (``ds = 0.005``,
        ``ds_max = 0.05``, 200 points for cycles), ``second_range`` as
        ``lam_min``/``lam_max``.
    method : PALC

    Returns
    -------
    Branch
        ``u = (y, p1)``, ``lam = p2`` (cycles: ``u = (x.., T, p1)``); special
        points the codimension-two points of the curve (see the module notes).
        Hopf curves carry ``meta["kappa"]``, ``meta["l1"]`` and ``meta["hopf"]``
        per point.
    """
    prob = curve_problem(problem, sp, second, kind, first_range)
    if options is None:
        options = default_options(second_range, getattr(prob, "default_steps", None))
    branch = continuation(prob, method, options)
    branch.kind = prob.kind
    if isinstance(prob, CurveProblem) and prob.kind_name == "HB" and len(branch):
        _hopf_meta(prob, branch)
    finish = getattr(prob, "finish_curve", None)  # a curve problem's own per-row data (GR: the graze)
    return branch if finish is None else finish(branch)


def default_options(second_range=None, steps=None) -> ContinuationOptions:
    """Both ways, ``second_range`` as ``lam_min``/``lam_max``, the ``steps`` given (else the engine's)."""
    kw = {"direction": 0, **(steps or {})}
    if second_range is not None:
        kw.update(lam_min=float(second_range[0]), lam_max=float(second_range[1]))
    return ContinuationOptions(**kw)


def _hopf_meta(prob, branch):
    # per point: kappa (omega^2 on the Hopf part, < 0 on the neutral-saddle part) and l1
    kap, l1 = np.full(len(branch), np.nan), np.full(len(branch), np.nan)
    for i in range(len(branch)):
        kap[i], _ = _kappa(branch.eigenvalues[i])
        l1[i] = prob.l1_at(branch.state[i], branch.params[i], kap[i])  # the GH test's value, where it ran
    branch.meta["kappa"], branch.meta["l1"] = kap, l1
    branch.meta["hopf"] = kap > 0
