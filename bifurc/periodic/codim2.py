"""Two-parameter continuation of LPC, PD and NS curves of periodic orbits.

:class:`CycleCurveProblem` is a :class:`~bifurc.continuation.ZeroProblem`
with unknowns ``u = [x_0 .. x_{N-1}, T, p1]`` and ``lam = p2``: the shooting
system of :class:`~bifurc.periodic.continuation.CycleContinuationProblem`
plus one scalar defining condition ``g = 0`` (a minimally augmented system,
Govaerts 2000; Kuznetsov 2004, sec. 10.3):

- ``LPC``: ``g`` is the border scalar of ``[[A, b], [c^T, 0]] [v; g] = [0; 1]``
  with ``A`` the phase-conditioned shooting Jacobian in ``(x, T)`` (singular
  at a fold of cycles);
- ``PD``: the same with ``A`` the cyclic matrix ``Phi_k``/``-I`` closed by
  ``+I`` (``M + I`` for single shooting), singular when a multiplier is -1;
- ``NS``: ``g = prod_{i<j} (mu_i mu_j - 1)`` over the nontrivial
  multipliers (a symmetric polynomial of the deflated monodromy, so smooth).

Borders ``b, c`` are the left and right singular vectors of the smallest
singular value at the starting point, kept fixed. The phase section starts
through the special point and moves with the curve (the moving Poincaré
section of :mod:`bifurc.periodic.continuation`). The shooting rows have
exact derivatives (variational equations with parameter sensitivities);
``g``'s gradient is exact (second-order variational equations,
:mod:`bifurc.periodic.second_order`; option ``gradient``, or forward
differences of the Jacobian).

Codimension-two points located on the curves (:func:`codim2_tests`): strong
resonances R1-R4 and fold-NS / flip-NS on NS curves; fold-flip and fold-NS
on LPC curves; fold-flip and flip-NS on PD curves. Their ``data`` has the
period and the multipliers (and ``theta`` on NS curves).
"""
from __future__ import annotations

import numpy as np

from ..continuation import PALC, Branch, ContinuationOptions, PointData, SpecialPoint, ZeroProblem, continuation
from ..continuation.problem import basic_violation, range_violation
from ..errors import IntegrationError
from .continuation import CycleContinuationProblem, move_section, phase_functional
from .floquet import multipliers as periodic_qr
from .second_order import GRADIENTS, border_vectors, curve_gradient, ns_gradient, segment_derivatives

__all__ = ["CycleCurveProblem", "continue_cycle_curve", "codim2_tests"]

CURVES = ("LPC", "PD", "NS")


class CycleCurveProblem(ZeroProblem):
    """A curve of ``kind`` ("LPC", "PD" or "NS") in the parameters ``(p1, p2)``.

    Parameters
    ----------
    base : CycleContinuationProblem
        The one-parameter problem the special point was found on (``p1`` is
        its parameter).
    sp : SpecialPoint
        The located special point of ``kind`` on ``base``'s branch.
    second : str
        Name of ``p2``, the continuation parameter of the curve.
    kind : {"LPC", "PD", "NS"}
    fd_step : float
        Relative step of the forward differences of ``g``.
    first_range : (float, float), optional
        Bounds of ``p1``; the curve ends where it leaves them.
    moving_phase : bool
        Move the phase section through every accepted point (as
        :class:`~bifurc.periodic.continuation.CycleContinuationProblem` does;
        the row of ``g`` in the stored Jacobian is not refreshed, only the
        phase row and the tangent).
    gradient : {"exact", "fd"}
        The gradient of ``g``: exact, from the second-order variational equations
        (:mod:`bifurc.periodic.second_order`; backends heyoka and scipy), or by
        forward differences.
    """

    engine_tests = ()
    crossings = {}
    #: codimension-two points detected on each kind of curve (see :meth:`test_functions`)
    CODIM2 = {"LPC": ("LPPD", "LPNS"), "PD": ("LPPD", "PDNS"),
              "NS": ("R1", "R2", "R3", "R4", "LPNS", "PDNS")}

    def __init__(self, base: CycleContinuationProblem, sp: SpecialPoint, second: str, kind: str,
                 fd_step: float = 1e-7, first_range=None, moving_phase: bool = True,
                 gradient: str = "exact"):
        if kind not in CURVES:
            raise ValueError(f"curve kind = {kind!r}; expected one of {CURVES}")
        if gradient not in GRADIENTS:
            raise ValueError(f"gradient = {gradient!r}; expected one of {GRADIENTS}")
        self.gradient = gradient
        if second == base.param_name:
            raise ValueError(f"second parameter {second!r} is the first one; expected another parameter")
        self.base = base
        self.model = base.model
        self.kind_name = kind
        self.kind = f"{kind} curve"
        self.test_names = self.CODIM2[kind]
        self.i1 = base.index
        self.i2 = self.model.param_index(second)
        self.param_name = second
        self.first_name = base.param_name
        self.param_names = base.param_names
        self._params = (self.model.parameters[self.i1], self.model.parameters[self.i2])
        self.m = base.n  # shooting unknowns (x's and T)
        self.n = self.m + 1
        self.p_fixed = np.asarray(sp.params, float).copy()
        self.u0 = np.append(np.asarray(sp.u, float), sp.params[self.i1])
        self.lam0 = float(sp.params[self.i2])
        self.fd_step = float(fd_step)
        self.first_range = None if first_range is None else (float(first_range[0]), float(first_range[1]))
        # Its own phase section, through the special point (the base problem's
        # section moves along the base branch and may be anywhere by now).
        X = np.asarray(sp.u[:-1], float).reshape(base.N, base.n_states)
        self.phase0 = phase_functional(base.cycle.with_params(self.p_fixed), X[0])
        self.phase = self.phase0
        self.moving_phase = bool(moving_phase)
        self.b = self.c = None
        if kind in ("LPC", "PD"):
            A = self._matrix(self._eval(self.u0, self.lam0))
            U, s, Vt = np.linalg.svd(A)
            self.b, self.c = U[:, -1].copy(), Vt[-1].copy()

    # -- pieces -------------------------------------------------------------
    def _p(self, p1, lam):
        p = self.p_fixed.copy()
        p[self.i1], p[self.i2] = float(p1), float(lam)
        return p

    def _eval(self, u, lam, params=False):
        """Shooting residual pieces at ``u`` = [x.., T, p1]."""
        b = self.base
        p = self._p(u[-1], lam)
        w = np.asarray(u[:-1], float)
        why = basic_violation(u, lam, zip(self._params, (u[-1], lam)))
        if why:  # outside a parameter's bounds: a failed step, not an error
            raise IntegrationError(why)
        X, T = b.sys.unpack(w)
        ends, Phis, *dp = b.sys.segments_eval(w, p, params=params)
        return {"p": p, "X": X, "T": T, "ends": ends, "Phis": Phis, "dp": dp[0] if dp else None, "w": w}

    def _shoot_jac(self, e):
        """Phase-conditioned shooting Jacobian in (x, T), (m, m)."""
        return self.base.sys.jacobian(e["ends"], e["Phis"], e["p"], self.phase[0])

    def _matrix(self, e):
        if self.kind_name == "LPC":
            return self._shoot_jac(e)
        b = self.base
        n, N = b.n_states, b.N
        A = np.zeros((N * n, N * n))
        for k in range(N):
            r = slice(k * n, (k + 1) * n)
            A[r, k * n:(k + 1) * n] += e["Phis"][k]
            k1 = (k + 1) % N
            A[r, k1 * n:(k1 + 1) * n] += np.eye(n) if k == N - 1 else -np.eye(n)
        return A

    def _g(self, e):
        if self.kind_name in ("LPC", "PD"):
            A = self._matrix(e)
            k = A.shape[0]
            B = np.zeros((k + 1, k + 1))
            B[:k, :k], B[:k, k], B[k, :k] = A, self.b, self.c
            rhs = np.zeros(k + 1)
            rhs[k] = 1.0
            return float(np.linalg.solve(B, rhs)[-1])
        mu = periodic_qr(list(e["Phis"]), flow_directions=[self.base.sys.f(x, e["p"]) for x in e["X"]]).multipliers
        g = 1.0 + 0j
        for i in range(len(mu)):
            for j in range(i + 1, len(mu)):
                g *= mu[i] * mu[j] - 1.0
        return float(g.real)

    # -- the zero problem -----------------------------------------------------
    def residual_jacobian(self, u, lam):
        u = np.asarray(u, float)
        b = self.base
        exact = self.gradient == "exact"
        if exact:  # one second-order integration per segment gives the rows and g's gradient
            p = self._p(u[-1], lam)
            why = basic_violation(u, lam, zip(self._params, (u[-1], lam)))
            if why:
                raise IntegrationError(why)
            d = segment_derivatives(b.sys, u[:-1], p, (self.i1, self.i2))
            dp = np.zeros((b.N, b.n_states, len(p)))
            dp[:, :, [self.i1, self.i2]] = d.dp
            X, T = b.sys.unpack(u[:-1])
            e = {"p": p, "X": X, "T": T, "ends": d.ends, "Phis": d.Phis, "dp": dp, "w": u[:-1]}
        else:
            e = self._eval(u, lam, params=True)
        c, x_ref = self.phase
        F = np.concatenate((b.sys.matching(e["w"], e["ends"]), [c @ (e["X"][0] - x_ref)], [self._g(e)]))
        J = np.zeros((self.n, self.n))
        J[:self.m, :self.m] = self._shoot_jac(e)
        J[:self.m - 1, self.m] = e["dp"][:, :, self.i1].reshape(-1)
        Jl = np.zeros(self.n)
        Jl[:self.m - 1] = e["dp"][:, :, self.i2].reshape(-1)
        if exact:
            num = self.model.numeric
            if self.kind_name == "NS":
                grad = ns_gradient(d, e["X"], e["p"], num.J, num.Jp, b.sys.f)
            else:
                _, v, w = border_vectors(self._matrix(e), self.b, self.c)
                grad = curve_gradient(self.kind_name, d, e["p"], v, w, num.J, num.Jp, b.sys.f)
            J[-1, :self.m + 1] = grad[:self.m + 1]
            Jl[-1] = grad[self.m + 1]
            return F, J, Jl
        # gradient of g by forward differences (each needs the flow's Jacobian)
        g0 = F[-1]
        z = np.append(u, lam)
        for j in range(self.n + 1):
            h = self.fd_step * (1.0 + abs(z[j])) if j >= self.m - 1 else self.fd_step
            zj = z.copy()
            zj[j] += h
            gj = (self._g(self._eval(zj[:-1], zj[-1])) - g0) / h
            if j < self.n:
                J[-1, j] = gj
            else:
                Jl[-1] = gj
        return F, J, Jl

    def reset(self):
        self.phase = self.phase0

    def update(self, point: PointData):
        if not self.moving_phase:
            return False
        phase = move_section(self.base.sys, point, self.params(point.u, point.lam), self.m - 1)
        if phase is None:
            return False
        self.phase = phase
        return True

    def domain_violation(self, u, lam):
        return (basic_violation(u, lam, zip(self._params, (u[-1], lam)))
                or range_violation(self.first_name, u[-1], self.first_range)
                or self.base.sys.orbit_violation(u[:-1], self._p(u[-1], lam)))

    def state(self, u):
        return np.asarray(u[:self.base.n_states], float)

    def params(self, u, lam):
        return self._p(u[-1], lam)

    def test_functions(self, point: PointData):
        vals = codim2_tests(self.kind_name, point.eigenvalues)
        return np.array([vals[name] for name in self.test_names])

    def accept_special(self, kind, point: PointData):
        mu = np.asarray(point.eigenvalues, complex)
        crit, _ = _split_critical(self.kind_name, mu)
        data = {"period": float(point.u[-2]), "multipliers": mu.copy(), "curve": self.kind_name}
        if self.kind_name == "NS":
            data["theta"] = float(abs(np.angle(crit[0])))
        return True, data

    def eigenvalues(self, point: PointData):
        b = self.base
        n, N = b.n_states, b.N
        Phis = b.sys.factors_from_jacobian(point.Ju)
        X = np.asarray(point.u[:N * n]).reshape(N, n)
        p = self.params(point.u, point.lam)
        return periodic_qr(Phis, flow_directions=[b.sys.f(x, p) for x in X]).multipliers


def _pair_products(mu):
    g = 1.0 + 0j
    for i in range(len(mu)):
        for j in range(i + 1, len(mu)):
            g *= mu[i] * mu[j] - 1.0
    return float(g.real)


def _split_critical(kind, mu):
    """(critical multipliers, the others) on a curve of ``kind``."""
    mu = np.asarray(mu, complex)
    if kind == "LPC":
        k = int(np.argmin(np.abs(mu - 1)))
        return mu[[k]], np.delete(mu, k)
    if kind == "PD":
        k = int(np.argmin(np.abs(mu + 1)))
        return mu[[k]], np.delete(mu, k)
    pairs = [(abs(mu[i] * mu[j] - 1), i, j) for i in range(len(mu)) for j in range(i + 1, len(mu))]
    _, i, j = min(pairs)
    return mu[[i, j]], np.delete(mu, [i, j])


def codim2_tests(kind, mu) -> dict:
    """Test functions of codimension-two points on a ``kind`` curve, from the nontrivial multipliers.

    - NS curves (critical pair ``mu_1 mu_2 = 1``, trace ``t = mu_1 + mu_2 = 2 cos theta``): strong
      resonances ``R1: t - 2`` (theta = 0), ``R2: t + 2`` (theta = pi), ``R3: t + 1``
      (theta = 2 pi/3), ``R4: t`` (theta = pi/2); past R1/R2 the curve goes on as a neutral-saddle
      curve (a real pair ``mu, 1/mu``). ``LPNS`` (fold-NS): another multiplier 1,
      ``prod (mu_k - 1)`` over the others; ``PDNS`` (flip-NS): ``prod (mu_k + 1)``.
    - LPC curves: ``LPPD`` (fold-flip): ``prod (mu_k + 1)`` over the others; ``LPNS``:
      ``prod_{k<l} (mu_k mu_l - 1)`` over the others.
    - PD curves: ``LPPD``: ``prod (mu_k - 1)`` over the others; ``PDNS``: pair products as above.

    (Kuznetsov 2004, sec. 10.3; cusp of cycles and generalised flip need normal-form
    coefficients and are not detected.)
    """
    crit, rest = _split_critical(kind, mu)
    out = {}
    if kind == "NS":
        t = float(np.real(crit.sum()))
        out.update({"R1": t - 2.0, "R2": t + 2.0, "R3": t + 1.0, "R4": t})
        out["LPNS"] = float(np.real(np.prod(rest - 1.0)))
        out["PDNS"] = float(np.real(np.prod(rest + 1.0)))
    elif kind == "LPC":
        out["LPPD"] = float(np.real(np.prod(rest + 1.0)))
        out["LPNS"] = _pair_products(rest)
    else:
        out["LPPD"] = float(np.real(np.prod(rest - 1.0)))
        out["PDNS"] = _pair_products(rest)
    return out


def continue_cycle_curve(base: CycleContinuationProblem, sp: SpecialPoint, second: str, *,
                         first_range=None, second_range=None, method: PALC = PALC(),
                         options: ContinuationOptions | None = None, gradient: str = "exact",
                         **option_kw) -> Branch:
    """Continue the LPC, PD or NS point ``sp`` (its ``kind``) in ``(base.param_name, second)``.

    Parameters
    ----------
    base : CycleContinuationProblem
        The problem whose branch holds ``sp``.
    sp : SpecialPoint
    second : str
        The second parameter (the curve's continuation parameter ``lam``).
    first_range, second_range : (float, float), optional
        Bounds of the two parameters (the curve ends where it leaves them).
    method, options
        Default options: both directions, ``ds = 0.005``, ``ds_max = 0.05``.
    gradient : {"exact", "fd"}
        How the gradient of the defining function is computed (see :class:`CycleCurveProblem`).

    Returns
    -------
    Branch
        ``kind`` ``"LPC curve"`` etc.; ``params`` hold both parameters along
        the curve, ``u[:, -2]`` the period, ``u[:, -1]`` the first parameter.
    """
    prob = CycleCurveProblem(base, sp, second, sp.kind, first_range=first_range, gradient=gradient)
    if options is None:
        kw = {"direction": 0, "ds": 0.005, "ds_max": 0.05, "max_points": 200, "check_counts": False}
        if second_range is not None:
            kw["lam_min"], kw["lam_max"] = float(second_range[0]), float(second_range[1])
        kw.update(option_kw)
        options = ContinuationOptions(**kw)
    br = continuation(prob, method, options)
    br.kind = prob.kind
    return br
