"""Exact gradients of the defining functions of LPC, PD and NS curves of periodic orbits.

On a two-parameter curve of cycles computed by shooting (mesh ``x_0 .. x_{N-1}``,
period ``T``, segments of length ``h = T/N``, parameters ``p``), the defining
function of a minimally augmented system (Govaerts 2000; Kuznetsov 2004,
sec. 10.3) is the border scalar ``g`` of

    [[A, b], [c^T, 0]] [v; g] = [0; 1],      [[A, b], [c^T, 0]]^T [w; s] = [0; 1],

with ``A`` the phase-conditioned shooting Jacobian (fold of cycles, ``LPC``) or
the cyclic matrix of the segment matrices ``Phi_k`` closed by ``+I`` (period
doubling, ``PD``). Differentiating the bordered system gives, for every
unknown ``z_j``,

    dg/dz_j = -w^T (dA/dz_j) v,

and ``dA`` needs the second derivatives of the flow (``Backend.flow_second``):

- ``dPhi_k/dx_k[j] = Phi_xx[:, :, j]``, ``dPhi_k/dp_a = Phi_xp[:, :, a]``,
  ``dPhi_k/dT = J(e_k) Phi_k / N`` (``e_k`` the segment's end: ``Phi' = J Phi``);
- the period column of the LPC matrix, ``f(e_k)/N``, has
  ``d/dx_k = J(e_k) Phi_k / N``, ``d/dT = J(e_k) f(e_k) / N^2`` and
  ``d/dp_a = (J(e_k) de_k/dp_a + f_p(e_k)) / N``.

On NS curves ``g = prod_{i<j} (mu_i mu_j - 1)`` over the multipliers of the
reduced factors (:func:`ns_gradient`).

One second-order variational integration per segment thus replaces the
``N n + 3`` first-order ones of forward differences, and the gradient is exact
to the integrator's accuracy instead of to the square root of its rounding.

Only the contractions ``sum_l Phi_xx[:, l, :] v_l`` and ``sum_l Phi_xp[:, l, :] v_l``
enter ``dg`` (``v`` is contracted, ``w`` too), and by the symmetry of second
derivatives they are the derivatives of ``Phi_k`` and ``d e_k/dp`` along ``v_k``:

    sum_l Phi_xx[i, l, j] v_l = d/de Phi_k(x_k + e v_k)[i, j],

so one first-order variational integration per segment at ``x_k + e v_k``
(:func:`directional_derivatives`, a forward difference along ``v_k``) gives them
to ``O(e)``: ``N`` integrations per Jacobian instead of ``N (N n + 3)`` (forward
differences of ``g``) or ``N`` second-order ones (each ~12 first-order ones on
the capsule).

References
----------
W. Govaerts, Numerical Methods for Bifurcations of Dynamical Equilibria
(SIAM 2000), ch. 4; Yu. A. Kuznetsov, Elements of Applied Bifurcation Theory,
3rd ed. (Springer 2004), sec. 10.3; A. Dhooge, W. Govaerts, Yu. A. Kuznetsov,
MATCONT, ACM TOMS 29, 141 (2003) (minimally augmented cycle curves).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..continuation.defining import compound2, compound2_derivative

__all__ = ["SegmentDerivatives", "segment_derivatives", "DirectionalDerivatives", "directional_derivatives",
           "along_direction", "border_vectors", "curve_gradient", "ns_gradient", "GRADIENTS"]

#: Values of the ``gradient`` option of the curve problems.
GRADIENTS = ("exact", "fd", "directional")


@dataclass(frozen=True)
class SegmentDerivatives:
    """First and second derivatives of every shooting segment (plain data).

    Attributes
    ----------
    ends : ndarray (N, n)
        Segment ends ``e_k = phi_h(x_k)``.
    Phis : ndarray (N, n, n)
        ``d e_k / d x_k``.
    dp : ndarray (N, n, k)
        ``d e_k / d p_a`` for the ``k`` parameters ``params``.
    Phi_xx : ndarray (N, n, n, n)
        ``d^2 e_k / d x_k^2``.
    Phi_xp : ndarray (N, n, n, k)
        ``d^2 e_k / d x_k d p_a``.
    params : tuple of int
        Parameter indices of the last axes.
    N : int
        Number of segments (each over ``T/N``).
    nsteps : int
        Integrator steps of all segments together.
    """

    ends: np.ndarray
    Phis: np.ndarray
    dp: np.ndarray
    Phi_xx: np.ndarray
    Phi_xp: np.ndarray
    params: tuple
    N: int
    nsteps: int


def segment_derivatives(system, u, p, params) -> SegmentDerivatives:
    """Integrate every segment of a shooting system with its second-order variational equations.

    Parameters
    ----------
    system : ShootingSystem
        Gives the backend, its tolerances and the mesh layout.
    u : ndarray (N n + 1,)
        Mesh and period.
    p : ndarray (n_params,)
    params : sequence of int
        Parameters to differentiate in.

    Raises
    ------
    IntegrationError
        For a period that is not positive, or a failed integration.
    """
    X, T, h = system.mesh_and_step(u)
    rs = [system.backend.flow_second(x, h, p, params=params, **system.tol) for x in X]
    return SegmentDerivatives(np.array([r.x for r in rs]), np.array([r.Phi for r in rs]),
                              np.array([r.Phi_p for r in rs]), np.array([r.Phi_xx for r in rs]),
                              np.array([r.Phi_xp for r in rs]), tuple(rs[0].params), system.N,
                              sum(r.nsteps for r in rs))


@dataclass(frozen=True)
class DirectionalDerivatives:
    """First derivatives of every shooting segment and their derivatives along one direction each.

    Attributes
    ----------
    ends, Phis : ndarray (N, n), (N, n, n)
        As in :class:`SegmentDerivatives`.
    dp : ndarray (N, n, k)
        ``d e_k / d p_a`` for the ``k`` parameters ``params``.
    Dx : ndarray (N, n, n)
        ``sum_l d^2 e_k / d x_l d x_j v_{k,l}``: the derivative of ``Phi_k`` along ``v_k``.
    Dp : ndarray (N, n, k)
        ``sum_l d^2 e_k / d x_l d p_a v_{k,l}``.
    directions : ndarray (N, n)
        The ``v_k``.
    params : tuple of int
    N : int
    """

    ends: np.ndarray
    Phis: np.ndarray
    dp: np.ndarray
    Dx: np.ndarray
    Dp: np.ndarray
    directions: np.ndarray
    params: tuple
    N: int


def directional_derivatives(system, u, p, params, ends, Phis, dp, directions,
                            step: float = 1e-7) -> DirectionalDerivatives:
    """The segments' second derivatives along ``directions`` by forward differences of their Jacobians.

    Parameters
    ----------
    system : ShootingSystem
    u : ndarray (N n + 1,)
        Mesh and period.
    p : ndarray (n_params,)
    params : sequence of int
        Parameters of ``dp`` and ``Dp``, in their order.
    ends, Phis, dp : ndarray (N, n), (N, n, n), (N, n, len(params))
        The segments at ``u`` (``ShootingSystem.segments_eval(..., params=params)``): the difference
        along ``v_k`` takes ``Phi_k`` and ``dp_k`` from the same variational system (heyoka: the
        integrator of that parameter set), so that its steps, and their error, are alike at both ends.
    directions : ndarray (N, n)
        ``v_k`` of each segment.
    step : float
        Largest change of a state component: segment ``k`` is integrated again from
        ``x_k + e v_k`` with ``e = step / max|v_k|`` (one first-order variational
        integration; none where ``v_k = 0``).

    Raises
    ------
    IntegrationError
        For a period that is not positive, or a failed integration.
    """
    X, T, h = system.mesh_and_step(u)
    params = tuple(params)
    V = np.asarray(directions, float).reshape(system.N, system.n)
    Dx = np.zeros_like(Phis)
    Dp = np.zeros((system.N, system.n, len(params)))
    for s in range(system.N):
        Dx[s], Dp[s] = along_direction(system, X[s], h, p, params, Phis[s], dp[s], V[s], step)
    return DirectionalDerivatives(np.asarray(ends, float), np.asarray(Phis, float), np.asarray(dp, float),
                                  Dx, Dp, V, params, system.N)


def along_direction(system, x, h, p, params, Phi, dp, direction, step: float = 1e-7):
    """``(Dx (n, n), Dp (n, k))``: the derivatives of one segment's ``Phi`` and of its sensitivities
    ``dp`` (n, k) to the ``k`` parameters ``params`` along ``direction``, by a forward difference from
    ``x`` with the variational system of ``params`` (see :func:`directional_derivatives`; zeros,
    without an integration, for a zero direction)."""
    direction = np.asarray(direction, float)
    vmax = float(np.max(np.abs(direction)))
    if vmax == 0.0:
        return np.zeros_like(Phi), np.zeros((len(x), len(params)))
    e = step / vmax
    _, Phi_e, dp_e = system.backend.flow_jacobian(np.asarray(x, float) + e * direction, h, p, with_params=True,
                                                  params=tuple(params), **system.tol)
    return (Phi_e - Phi) / e, (dp_e - np.asarray(dp)) / e


def border_vectors(A, b, c):
    """``(g, v, w)`` of the bordered matrix ``[[A, b], [c^T, 0]]`` (see module docstring).

    Parameters
    ----------
    A : ndarray (k, k)
    b, c : ndarray (k,)
        Borders.

    Returns
    -------
    g : float
        The border scalar (zero where ``A`` is singular, for generic borders).
    v, w : ndarray (k,)
        Right and left null-vector approximations: ``A v + g b = 0``, ``A^T w + s c = 0``.
    """
    k = A.shape[0]
    B = np.zeros((k + 1, k + 1))
    B[:k, :k], B[:k, k], B[k, :k] = A, b, c
    rhs = np.zeros(k + 1)
    rhs[k] = 1.0
    lu = _lu(B)
    vg = lu(rhs, 0)
    ws = lu(rhs, 1)
    return float(vg[-1]), vg[:k], ws[:k]


def _lu(B):
    from scipy.linalg import lu_factor, lu_solve
    f = lu_factor(B)
    return lambda r, trans: lu_solve(f, r, trans=trans)


def curve_gradient(kind, d: SegmentDerivatives, p, v, w, jac, param_jac, f=None):
    """Exact gradient of ``g`` in ``(x_0 .. x_{N-1}, T, p_params)``, shape (N n + 1 + k,).

    Parameters
    ----------
    kind : {"LPC", "PD"}
        ``A`` is the phase-conditioned shooting Jacobian (LPC; its phase row is constant)
        or the cyclic matrix of the ``Phi_k`` (PD).
    d : SegmentDerivatives or DirectionalDerivatives
        The latter along the segments' blocks of ``v`` (to the accuracy of its differences).
    p : ndarray (n_params,)
    v, w : ndarray
        From :func:`border_vectors` of the same ``A`` (length ``N n + 1`` for LPC, ``N n`` for PD).
    jac, param_jac : callable
        ``jac(x, p) -> (n, n)`` and ``param_jac(x, p) -> (n, n_params)`` of the vector field.
    f : callable
        ``f(x, p) -> (n,)``; needed for LPC.
    """
    if kind not in ("LPC", "PD"):
        raise ValueError(f"kind = {kind!r}; expected 'LPC' or 'PD' (NS curves have no bordered g)")
    N, n = d.N, d.ends.shape[1]
    k = len(d.params)
    grad = np.zeros(N * n + 1 + k)
    vT = float(v[N * n]) if kind == "LPC" else 0.0
    cols = list(d.params)
    directional = isinstance(d, DirectionalDerivatives)
    for s in range(N):
        vs, ws = v[s * n:(s + 1) * n], w[s * n:(s + 1) * n]
        A = jac(d.ends[s], p)
        Phi = d.Phis[s]
        # w_s^T (dPhi_s/dx_s[j]) v_s, with dPhi/dx_j = Phi_xx[:, :, j] (symmetric in the last two):
        # w_s^T Dx_s with Dx_s the derivative of Phi_s along v_s (see the module docstring)
        gx = ws @ d.Dx[s] if directional else np.einsum("i,ilj,l->j", ws, d.Phi_xx[s], vs)
        gT = ws @ (A @ (Phi @ vs)) / N
        gp = ws @ d.Dp[s] if directional else np.einsum("i,ila,l->a", ws, d.Phi_xp[s], vs)
        if kind == "LPC":
            wA = ws @ A
            gx = gx + (wA @ Phi) * vT / N
            gT += wA @ f(d.ends[s], p) * vT / N ** 2
            gp = gp + (wA @ d.dp[s] + ws @ np.asarray(param_jac(d.ends[s], p))[:, cols]) * vT / N
        grad[s * n:(s + 1) * n] = -gx
        grad[N * n] -= gT
        grad[N * n + 1:] -= gp
    return grad


def _completion(v, dvs):
    """The orthogonal completion ``Q`` of :func:`bifurc.periodic.floquet._complete` (first column
    ``v/|v|``, the others those of the Householder reflection taking ``e_0`` to ``-s v/|v|``) and its
    derivatives along the columns of ``dvs`` (n, q), shape (q, n, n).

    With ``u = v/|v| + s e_0`` (``s`` the sign of ``v_0``; ``|u| >= 1``) the reflection is
    ``I - 2 u u^T / (u . u)``, smooth in ``v`` for a fixed ``s``: its derivative along ``du`` is
    ``-2 [(du u^T + u du^T) / (u . u) - 2 (u . du) u u^T / (u . u)^2]``. (A QR of ``[v/|v|, I]``
    gives another completion, but its triangular factor is singular where ``v``'s last component
    vanishes: an orbit in a coordinate plane, as the double-Hopf normal form's cycles.)
    """
    n = len(v)
    nv = float(np.linalg.norm(v))
    vh = v / nv
    sgn = 1.0 if vh[0] >= 0 else -1.0
    u = vh.copy()
    u[0] += sgn
    uu = float(u @ u)
    Q = np.eye(n) - (2.0 / uu) * np.outer(u, u)
    Q[:, 0] = vh
    dvh = (dvs - np.outer(vh, vh @ dvs)) / nv      # (n, q): d(v/|v|), and du = d(v/|v|)
    ud = u @ dvh                                    # (q,)
    dQ = -2.0 * ((np.einsum("iq,j->qij", dvh, u) + np.einsum("i,jq->qij", u, dvh)) / uu
                 - (2.0 / uu ** 2) * ud[:, None, None] * np.outer(u, u)[None])
    dQ[:, :, 0] = dvh.T
    return Q, dQ


def _adjugate(A):
    """``adj(A)`` (``det(A) A^-1`` where ``A`` is invertible), from the singular value decomposition
    ``A = U S V^T``: ``det(U) det(V) V diag(prod_{j != i} s_j) U^T``, finite and smooth where ``A``
    is singular (on an NS curve, ``det(C2(P) - I) = 0`` by definition)."""
    A = np.asarray(A, float)
    if A.shape == (1, 1):
        return np.ones((1, 1))
    U, sv, Vt = np.linalg.svd(A)
    c = np.array([np.prod(np.delete(sv, i)) for i in range(len(sv))])
    return np.linalg.det(U) * np.linalg.det(Vt) * (Vt.T * c) @ U.T


def ns_gradient(d, X, p, jac, param_jac, f, along=None):
    """Exact gradient of the NS defining function in ``(x_0 .. x_{N-1}, T, p_params)``.

    ``g = prod_{i<j} (mu_i mu_j - 1)`` over the eigenvalues of the product of the reduced
    factors ``B_k = Q_{k+1}[:, 1:]^T Phi_k Q_k[:, 1:]`` (``Q_k`` completing the flow
    direction ``f(x_k)``, ``Q_N = Q_0``), as :func:`bifurc.periodic.floquet.multipliers`
    computes them. ``dB_k`` has the terms of ``dPhi_k`` (second-order variational
    equations) and of ``dQ_k`` (the derivative of the completion, through ``J(x_k)`` and
    ``f_p(x_k)``); ``dg = tr(adj(C2(P) - I) dC2(P))`` with ``C2`` the second compound matrix
    (``g = det(C2(P) - I)``), which needs no eigenvectors (they are not differentiable at a
    double multiplier).

    The second derivatives enter through ``T_s(M) = dg(L_s Q_{s+1}^T M Q_s R_s)``, linear in
    ``M``: ``T_s(M) = sum H_s * M`` with ``H_s`` (n, n) of rank ``<= n - 1``. With its singular
    value decomposition ``H_s = sum_r sigma_r a_r b_r^T``, ``T_s(Phi_xx[:, :, j]) = sum_r sigma_r
    a_r^T (d/de Phi_s(x_s + e b_r))[:, j]`` (the symmetry of second derivatives): ``n - 1``
    derivatives of ``Phi_s`` along the ``b_r`` (``along``) replace ``Phi_xx`` and ``Phi_xp``.

    Parameters
    ----------
    d : SegmentDerivatives
        Or, with ``along``, anything with ``ends``, ``Phis``, ``params`` and ``N``.
    X : ndarray (N, n)
        Mesh points (the segment starts).
    p : ndarray (n_params,)
    jac, param_jac, f : callable
        ``J(x, p)``, ``f_p(x, p)`` and ``f(x, p)`` of the vector field.
    along : callable, optional
        ``along(s, b) -> (Dx (n, n), Dp (n, k))``: the derivatives of segment ``s``'s ``Phi``
        and ``d e/dp`` along ``b`` (:func:`along_direction`); without it ``d.Phi_xx`` and
        ``d.Phi_xp`` are used.
    """
    N, n = d.N, d.ends.shape[1]
    k = len(d.params)
    cols = list(d.params)
    Qs, dQx, dQp = [], [], []
    for s in range(N):
        Jx = np.asarray(jac(X[s], p))
        Fp = np.asarray(param_jac(X[s], p))[:, cols]
        Q, dQ = _completion(np.asarray(f(X[s], p), float), np.column_stack([Jx, Fp]))
        Qs.append(Q[:, 1:])
        dQx.append(dQ[:n, :, 1:])
        dQp.append(dQ[n:, :, 1:])
    B = [Qs[(s + 1) % N].T @ d.Phis[s] @ Qs[s] for s in range(N)]

    def left(s):   # B_{N-1} ... B_{s+1}
        M = np.eye(n - 1)
        for r in range(N - 1, s, -1):
            M = M @ B[r]
        return M

    def right(s):  # B_{s-1} ... B_0
        M = np.eye(n - 1)
        for r in range(s):
            M = B[r] @ M
        return M
    Ls, Rs = [left(s) for s in range(N)], [right(s) for s in range(N)]
    P = Ls[0] @ B[0]
    # g = prod_{i<j} (mu_i mu_j - 1) = det(C2(P) - I) (C2 the second compound matrix, eigenvalues
    # mu_i mu_j): dg = tr(adj(C2(P) - I) dC2), smooth where the multipliers are not (a double
    # multiplier, as at a 1:1 resonance R1, where eigenvector derivatives blow up)
    adjC = _adjugate(compound2(P) - np.eye(len(P) * (len(P) - 1) // 2)).T

    def dg(dP):
        return float(np.sum(adjC * compound2_derivative(P, dP)))

    def dP_of(dBs):  # dBs: {segment: dB}
        return sum(Ls[s] @ dB @ Rs[s] for s, dB in dBs.items())

    def T_s(s, M):  # the second-derivative term of segment s (see the docstring)
        return dg(Ls[s] @ Qs[(s + 1) % N].T @ M @ Qs[s] @ Rs[s])
    # sec_x[s, j] = T_s(Phi_xx[s][:, :, j]), sec_p[s, a] = T_s(Phi_xp[s][:, :, a])
    sec_x, sec_p = np.zeros((N, n)), np.zeros((N, k))
    for s in range(N):
        if along is None:
            sec_x[s] = [T_s(s, d.Phi_xx[s][:, :, j]) for j in range(n)]
            sec_p[s] = [T_s(s, d.Phi_xp[s][:, :, a]) for a in range(k)]
            continue
        H = np.array([[T_s(s, np.outer(ei, ej)) for ej in np.eye(n)] for ei in np.eye(n)])
        U, sig, Vt = np.linalg.svd(H)
        for r in range(n):
            # rank <= n - 1 in exact arithmetic; the rest is rounding (~1e-12 of sig[0]) and a term
            # below 1e-9 of the largest is far below the differences' own error (~1e-7)
            if sig[r] <= 1e-9 * max(sig[0], 1e-300):
                break
            Dx, Dp = along(s, Vt[r])
            sec_x[s] += sig[r] * (U[:, r] @ Dx)
            sec_p[s] += sig[r] * (U[:, r] @ Dp)
    grad = np.zeros(N * n + 1 + k)
    for s in range(N):
        sp = (s - 1) % N  # B_{s-1} has Q_s on its left
        for j in range(n):
            dBs = {s: Qs[(s + 1) % N].T @ (d.Phis[s] @ dQx[s][j])}
            dBs[sp] = dBs.get(sp, 0) + dQx[s][j].T @ d.Phis[sp] @ Qs[sp]
            grad[s * n + j] = dg(dP_of(dBs)) + sec_x[s, j]
    grad[N * n] = dg(dP_of({s: Qs[(s + 1) % N].T @ jac(d.ends[s], p) @ d.Phis[s] @ Qs[s] / N
                            for s in range(N)}))
    for a in range(k):
        dBs = {s: dQp[(s + 1) % N][a].T @ d.Phis[s] @ Qs[s] + Qs[(s + 1) % N].T @ d.Phis[s] @ dQp[s][a]
               for s in range(N)}
        grad[N * n + 1 + a] = dg(dP_of(dBs)) + sec_p[:, a].sum()
    return grad
