"""Floquet multipliers of a periodic orbit from segment transition matrices.

The monodromy matrix of an orbit cut into ``N`` segments is the product
``M = A_{N-1} ... A_1 A_0`` of the segment state-transition matrices
(``A_k = d x(t_{k+1}) / d x(t_k)``). Multiplying them out loses the small
multipliers of stiff or strongly attracting orbits: rounding errors of size
``eps * ||M||`` swamp eigenvalues of modulus ``1e-11``. :func:`multipliers`
instead runs the periodic QR (orthogonal/subspace) iteration

    A_k Q_k = Q_{k+1} R_k,        Q_0 <- Q_N,  repeated,

which converges to a periodic Schur form: ``Q_0^T M Q_0 = (Q_0^T Q_N) R_{N-1}
... R_0`` with ``Q_0^T Q_N`` block diagonal. Each multiplier is then a product
of diagonal entries of the ``R_k`` (or an eigenvalue of a small block of
equal-modulus multipliers, e.g. a complex pair), accurate to relative
precision whatever its size.

The trivial multiplier is split off exactly: with the flow directions
``f(x(t_k))`` at the segment starts, every factor is reduced to the quotient
by the flow direction (``A_k`` maps ``f(x(t_k))`` to ``f(x(t_{k+1}))``), and
the nontrivial multipliers are those of the reduced product, so they are
never confused with the trivial one, not even at a fold of cycles where a
second multiplier is 1. (Propagating the flow direction through the factors
instead would drift towards the unstable direction of an unstable orbit.)

References
----------
A. Bojanczyk, G. Golub, P. Van Dooren, The periodic Schur decomposition.
Algorithms and applications, Proc. SPIE 1770, 31 (1992).
K. Lust, Improved numerical Floquet multipliers, Int. J. Bifurc. Chaos 11,
2389 (2001).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import small_linalg
from .._checks import is_integer

__all__ = ["FloquetResult", "multipliers", "multipliers_from_monodromy", "orbit_factors"]


@dataclass
class FloquetResult:
    """Floquet multipliers (plain data).

    Attributes
    ----------
    multipliers : ndarray (n-1,) complex
        Nontrivial multipliers by decreasing modulus (all ``n`` when no flow
        direction was given).
    trivial : complex
        Multiplier along the flow (NaN when no flow direction was given).
    sweeps : int
        Periodic QR sweeps done.
    converged : bool
        Whether the periodic Schur form separated to ``tol``.
    method : str
    """

    multipliers: np.ndarray
    trivial: complex
    sweeps: int
    converged: bool
    method: str

    @property
    def all(self) -> np.ndarray:
        """Every multiplier, trivial first."""
        if np.isnan(self.trivial):
            return self.multipliers
        return np.concatenate(([self.trivial], self.multipliers))


def _complete(v, n):
    """Orthogonal matrix whose first column is ``v / |v|`` (a Householder reflection)."""
    v = np.asarray(v, float)
    v = v / math.sqrt(float(v @ v))  # np.linalg.norm's number for a vector (sqrt of the dot), without its checks
    s = 1.0 if v[0] >= 0 else -1.0
    u = v.copy()
    u[0] += s  # |u| >= 1: no cancellation
    Q = np.eye(n) - (2.0 / (u @ u)) * np.outer(u, u)  # Q e_0 = -s v
    Q[:, 0] = v
    return Q


def _qr_pos(Y):
    Q, R = np.linalg.qr(Y)
    s = np.sign(np.diag(R))
    s[s == 0] = 1.0
    return Q * s, R * s[:, None]


def _blocks(Z, tol):
    """Partition 0..n-1 into diagonal blocks of ``Z`` with lower-left parts below ``tol``."""
    n = Z.shape[0]
    cuts = [0]
    for k in range(1, n):
        if np.max(np.abs(Z[k:, cuts[-1]:k])) <= tol and np.max(np.abs(Z[k:, :k])) <= tol:
            cuts.append(k)
    cuts.append(n)
    return [(a, b) for a, b in zip(cuts[:-1], cuts[1:])]


def _complex_pair(Z2, Rs, a0):
    P = np.eye(2)
    for R in Rs:
        P = R[a0:a0 + 2, a0:a0 + 2] @ P
    B = Z2 @ P
    tr, det = B[0, 0] + B[1, 1], B[0, 0] * B[1, 1] - B[0, 1] * B[1, 0]
    return tr * tr - 4 * det < 0


def _periodic_qr(A, max_sweeps, tol):
    """Eigenvalues of ``A[-1] @ ... @ A[0]`` by periodic QR (no deflation): (mults, sweeps, converged).

    One factor is nothing to multiply out: its eigenvalues (LAPACK's shifted QR) are what the
    unshifted iteration converges to, as accurate and without its sweeps (up to ``max_sweeps``
    where two multipliers have nearly the same modulus).
    """
    n = A[0].shape[0]
    if n == 0:
        return np.zeros(0, complex), 0, True
    if len(A) == 1:  # small_linalg: numpy.linalg.eigvals's numbers without its checks (~20 us a call)
        return small_linalg.eigvals(A[0]).astype(complex), 0, True
    Q0 = np.eye(n)
    converged = False
    Rs, blocks, sweeps = [], [], 0
    for sweeps in range(1, max_sweeps + 1):
        Q = Q0
        Rs = []
        for a in A:
            Q, R = _qr_pos(a @ Q)
            Rs.append(R)
        Z = Q0.T @ Q
        blocks = _blocks(Z, tol)
        if all(b - a_ == 1 or (b - a_ == 2 and _complex_pair(Z[a_:b, a_:b], Rs, a_)) for a_, b in blocks):
            # A converged periodic Schur form has 1x1 blocks (real multipliers)
            # and 2x2 blocks that hold complex pairs; anything else still separates.
            converged = True
            break
        Q0 = Q
    mults = []
    for a0, b0 in blocks:
        if b0 - a0 == 1:
            # A product of diagonal entries: summed in logs, never under/overflows early.
            d = np.array([R[a0, a0] for R in Rs])
            if np.any(d == 0):
                mults.append(0.0 + 0j)
                continue
            mults.append(complex(Z[a0, a0] * np.exp(np.sum(np.log(np.abs(d)))) * np.prod(np.sign(d))))
        else:
            P = np.eye(b0 - a0)
            for R in Rs:
                P = R[a0:b0, a0:b0] @ P
            mults.extend(np.linalg.eigvals(Z[a0:b0, a0:b0] @ P).astype(complex))
    return np.array(mults, complex), sweeps, converged


def multipliers(factors, flow_direction=None, *, flow_directions=None, max_sweeps: int = 60,
                tol: float = 1e-15) -> FloquetResult:
    """Floquet multipliers of ``M = factors[-1] @ ... @ factors[0]`` by periodic QR.

    Parameters
    ----------
    factors : sequence of ndarray (n, n)
        Segment transition matrices in time order (one matrix is allowed: its eigenvalues, no sweeps).
    flow_direction : ndarray (n,), optional
        ``f(x)`` at the start of the first segment; splits off the trivial
        multiplier. With several factors and no ``flow_directions``, the
        direction at later segment starts is propagated by the factors, which
        drifts on strongly unstable orbits: give ``flow_directions`` there.
    flow_directions : sequence of ndarray (n,), optional
        ``f(x_k)`` at the start of every segment (``len(factors)`` vectors);
        the trivial multiplier is then split off exactly at each segment.
    max_sweeps : int
        Bound on periodic QR sweeps.
    tol : float
        Separation threshold on the off-block entries of ``Q_0^T Q_N``.

    Returns
    -------
    FloquetResult

    Notes
    -----
    Deflation: with ``Q_k = [f_k/|f_k|, P_k]`` orthogonal (``Q_N = Q_0``, the
    orbit being periodic), the factors act on the quotient by the flow
    direction as ``B_k = P_{k+1}^T A_k P_k``; the nontrivial multipliers are
    the eigenvalues of ``B_{N-1} ... B_0`` (by periodic QR) and the trivial one
    is ``prod_k (f_{k+1}/|f_{k+1}|)^T A_k f_k/|f_k|``.
    """
    if flow_directions is not None and len(factors) == 1 and len(flow_directions) == 1:
        one = _one_factor(factors[0], flow_directions[0])
        if one is not None:
            return one
    A = [np.asarray(a, float) for a in factors]
    if not A:
        raise ValueError("factors is empty; expected at least one (n, n) matrix")
    n = A[0].shape[0]
    if any(a.shape != (n, n) for a in A):
        raise ValueError(f"factors have shapes {[a.shape for a in A]}; expected equal square matrices")
    if not all(np.isfinite(a).all() for a in A):
        raise ValueError("factors contain non-finite entries")
    N = len(A)
    if flow_directions is not None:
        F = [np.asarray(v, float) for v in flow_directions]
        if len(F) != N or any(v.shape != (n,) for v in F):
            raise ValueError(f"flow_directions: {len(F)} vectors; expected {N} of length {n} "
                             "(f at the start of every segment)")
    elif flow_direction is not None and np.linalg.norm(flow_direction) > 0:
        F = [np.asarray(flow_direction, float)]
        for a in A[:-1]:
            v = a @ F[-1]
            F.append(v / np.linalg.norm(v))
    else:
        mu, sweeps, conv = _periodic_qr(A, max_sweeps, tol)
        mu = mu[np.argsort(-np.abs(mu), kind="stable")]
        return FloquetResult(mu, complex("nan"), sweeps, conv, _method(N))
    if any(not float(v @ v) > 0 for v in F):  # |v| > 0
        raise ValueError("a flow direction is zero (an equilibrium on the orbit?)")
    Qs = [_complete(v, n) for v in F]
    Qs.append(Qs[0])
    B = [Qs[k + 1][:, 1:].T @ A[k] @ Qs[k][:, 1:] for k in range(N)]
    diag = [Qs[k + 1][:, 0] @ A[k] @ Qs[k][:, 0] for k in range(N)]
    trivial = complex(diag[0] if N == 1 else np.prod(diag))
    mu, sweeps, conv = _periodic_qr(B, max_sweeps, tol)
    mu = mu[np.argsort(-np.abs(mu), kind="stable")]
    return FloquetResult(mu, trivial, sweeps, conv, _method(N))


#: ``np.eye(n)`` by size (read only): :func:`_one_factor` runs at every point of a cycle branch.
_EYE = {}


def _one_factor(A, v):
    """:func:`multipliers` of one factor ``A`` (n, n) with the flow direction ``v`` (n,): the same numbers.

    Single shooting asks for this at every point of a cycle branch (the monodromy and ``f(x_0)``),
    where the general path's checks and copies (a list of factors, ``np.eye`` and ``np.outer`` for
    the reflection, numpy's reductions on 2 x 2 data) cost ~0.15 ms, more than a plain flow of the
    capsule's orbit. The arithmetic is the general path's, in its order, so the result is the same
    bit for bit (tests/periodic/test_floquet.py). None where the general path must decide (not plain
    float data of matching shapes, non-finite entries, a zero direction): it raises the errors.
    """
    if not (type(A) is np.ndarray and A.dtype == float and A.ndim == 2 and type(v) is np.ndarray
            and v.dtype == float and v.ndim == 1):
        return None
    n = v.shape[0]
    if A.shape != (n, n) or n < 2 or not all(map(math.isfinite, A.ravel().tolist())):
        return None
    vv = float(v @ v)
    if not vv > 0:
        return None
    # _complete(v, n), with the identity kept
    w = v / math.sqrt(vv)
    u = w.copy()
    u[0] += 1.0 if w[0] >= 0 else -1.0
    eye = _EYE.get(n)
    if eye is None:
        eye = _EYE[n] = np.eye(n)
        eye.flags.writeable = False
    Q = eye - (2.0 / (u @ u)) * np.outer(u, u)
    Q[:, 0] = w
    P = Q[:, 1:]
    B = P.T @ A @ P
    trivial = complex(Q[:, 0] @ A @ Q[:, 0])
    mu = small_linalg.eigvals_complex(B)  # eigvals(B).astype(complex), as _periodic_qr's one factor
    if len(mu) == 2:  # argsort(-|mu|, kind="stable") of two values
        if abs(mu[1]) > abs(mu[0]):
            mu = mu[::-1].copy()
    else:
        mu = mu[np.argsort(-np.abs(mu), kind="stable")]
    return FloquetResult(mu, trivial, 0, True, "eig (1 factor)")


def _method(N):
    return "eig (1 factor)" if N == 1 else f"periodic QR ({N} factors)"


def multipliers_from_monodromy(M, flow_direction=None) -> FloquetResult:
    """Multipliers from the eigenvalues of one monodromy matrix (the plain method).

    With ``flow_direction`` the trivial multiplier is split off by the same
    deflation as in :func:`multipliers`: ``Q^T M Q`` with ``Q[:, 0]`` along the
    flow, trivial = its (0, 0) entry, the rest = eigenvalues of its trailing block.
    Accurate to about ``eps * ||M||`` in absolute terms only.
    """
    M = np.asarray(M, float)
    n = M.shape[0]
    if flow_direction is not None and np.linalg.norm(flow_direction) > 0:
        Q = _complete(flow_direction, n)
        B = Q.T @ M @ Q
        mu = np.linalg.eigvals(B[1:, 1:]).astype(complex)
        trivial = complex(B[0, 0])
    else:
        mu = np.linalg.eigvals(M).astype(complex)
        trivial = complex("nan")
    mu = mu[np.argsort(-np.abs(mu), kind="stable")]
    return FloquetResult(mu, trivial, 0, True, "eig(monodromy)")


def orbit_factors(problem, x0, period, segments: int = 8, **tol):
    """Transition matrices of ``segments`` equal time slices of the orbit through ``x0``.

    Parameters
    ----------
    problem : CycleProblem
    x0 : ndarray (n,)
    period : float
    segments : int
    **tol
        Integrator tolerances passed to ``flow_jacobian``.

    Returns
    -------
    factors : list of ndarray (n, n)
    points : ndarray (segments + 1, n)
        States at the slice ends (``points[-1]`` should equal ``x0 + shift``).
    """
    if not (is_integer(segments) and segments >= 1):
        raise ValueError(f"segments = {segments!r}; expected an integer >= 1")
    be = problem.get_backend()
    h = float(period) / segments
    x = np.asarray(x0, float)
    pts = [x]
    fac = []
    for _ in range(segments):
        x, Phi = be.flow_jacobian(x, h, problem.p, **tol)
        fac.append(Phi)
        pts.append(x)
    return fac, np.array(pts)
