"""Defining functions of minimally augmented systems: matrix products and the bordered solve.

A codimension-one condition "``M(z)`` is singular" becomes one smooth scalar
equation ``g(z) = 0`` through the bordered system (Govaerts, *Numerical
Methods for Bifurcations of Dynamical Equilibria*, 2000, sec. 4.4; Kuznetsov,
*Elements of Applied Bifurcation Theory*, 3rd ed., 2004, sec. 10.2)::

    [[M, b], [c^T, 0]] [v; g] = [0; 1],    [[M^T, c], [b^T, 0]] [w; h] = [0; 1]

``g = h``, and ``dg/dz_k = -w^T (dM/dz_k) v``. The matrices ``M``:

- ``A`` (fold of a flow), ``A - I`` (fold of a map), ``A + I`` (flip);
- ``2 A (.) I`` (:func:`bialternate`, eigenvalues ``lambda_i + lambda_j``:
  Hopf);
- ``A (.) A - I`` (:func:`compound2`, eigenvalues ``mu_i mu_j``: Neimark-Sacker).

:class:`Borders` holds ``b, c`` and moves them to the current null vectors
after every accepted point (so ``M`` stays far from the bordered system's
own singularity), with ``get_state``/``set_state`` for checkpoints.
"""
from __future__ import annotations

import numpy as np

from .. import small_linalg

__all__ = ["bialternate", "bialternate_form", "compound2", "compound2_derivative", "bordered_solve", "Borders"]


def _pairs(n):
    return [(p, q) for p in range(1, n) for q in range(p)]


def bialternate(A):
    """``2 A (.) I``, shape (m, m) with m = n (n - 1) / 2 (Kuznetsov 2004, eq. 10.42).

    Rows and columns are indexed by pairs ``(p, q)``, ``p > q``; its eigenvalues
    are ``lambda_i + lambda_j`` (i < j) for the eigenvalues of ``A``. Linear in
    ``A``, so ``d(2 A (.) I) = 2 dA (.) I``.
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


def bialternate_form(w, v, n):
    """The matrix ``K`` (n, n) with ``sum_ij K_ij D_ij = w^T (2 D (.) I) v`` for every ``D`` (n, n).

    :func:`bialternate` is linear in its matrix, so the derivative of a Hopf curve's defining
    function along ``z``, ``-w^T (2 A_z (.) I) v``, is ``-sum_ij K_ij (A_z)_ij``: one contraction
    for all ``z`` in place of a bialternate product per ``z``. ``w, v`` have ``n (n - 1) / 2``
    entries (real or complex).
    """
    w, v = np.asarray(w), np.asarray(v)
    if w.dtype == _F8 and v.dtype == _F8 and w.ndim == v.ndim == 1:
        terms = _bialternate_terms(n)
        if len(terms) <= _SMALL_TERMS:
            # real borders (a flow's Hopf curve, at every evaluation of its Jacobian): np.add.at's
            # products and sums in its order on Python floats, without its ~10 us of overhead
            wl, vl = w.tolist(), v.tolist()
            K = [0.0] * (n * n)
            for k, s, a, b in terms:
                K[k] += s * (wl[a] * vl[b])
            return np.array(K).reshape(n, n)
    return _bialternate_form_at(w, v, n)


def _bialternate_form_at(w, v, n):
    """:func:`bialternate_form` by ``np.add.at`` (any size, real or complex)."""
    i, j, sign, a, b = _bialternate_entries(n)
    K = np.zeros((n, n), dtype=np.result_type(w, v, float))
    np.add.at(K, (i, j), sign * (w[a] * v[b]))
    return K


_F8 = np.dtype(float)
#: Largest number of terms that :func:`bialternate_form` sums on Python floats (n = 2: 2, 3: 12, 4: 36).
_SMALL_TERMS = 64
_ENTRIES: dict = {}
_TERMS: dict = {}


def _bialternate_terms(n):
    """:func:`_bialternate_entries` as a list ``(i n + j, sign, a, b)``, in their order."""
    if n not in _TERMS:
        i, j, sign, a, b = _bialternate_entries(n)
        _TERMS[n] = [(ii * n + jj, s, aa, bb) for ii, jj, s, aa, bb in
                     zip(i.tolist(), j.tolist(), sign.tolist(), a.tolist(), b.tolist())]
    return _TERMS[n]


def _bialternate_entries(n):
    """Which entry ``A[i, j]`` (with its sign) each term of :func:`bialternate`'s ``G[a, b]`` is, per ``n``."""
    if n not in _ENTRIES:
        rows = []
        for a, (p, q) in enumerate(_pairs(n)):
            for b, (r, s) in enumerate(_pairs(n)):
                if r == q:
                    rows.append((p, s, -1.0, a, b))
                elif r != p and s == q:
                    rows.append((p, r, 1.0, a, b))
                elif r == p and s == q:
                    rows += [(p, p, 1.0, a, b), (q, q, 1.0, a, b)]
                elif r == p and s != q:
                    rows.append((q, s, 1.0, a, b))
                elif s == p:
                    rows.append((q, r, -1.0, a, b))
        e = np.array(rows, float).reshape(-1, 5)
        _ENTRIES[n] = (e[:, 0].astype(int), e[:, 1].astype(int), e[:, 2], e[:, 3].astype(int), e[:, 4].astype(int))
    return _ENTRIES[n]


def compound2(A):
    """``A (.) A``, the second compound matrix (2 x 2 minors), shape (m, m), m = n (n - 1) / 2.

    ``(A (.) A)_{(p,q),(r,s)} = A_pr A_qs - A_ps A_qr`` for pairs ``p > q``,
    ``r > s``; its eigenvalues are ``mu_i mu_j`` (i < j) (Govaerts 2000,
    sec. 2.4; the matrix of ``A`` acting on ``e_r ^ e_s``).
    """
    A = np.asarray(A)
    P = np.array(_pairs(A.shape[0]), int).reshape(-1, 2)
    p, q = P[:, 0][:, None], P[:, 1][:, None]
    r, s = P[:, 0][None, :], P[:, 1][None, :]
    return A[p, r] * A[q, s] - A[p, s] * A[q, r]


def compound2_derivative(A, dA):
    """Derivative of :func:`compound2` at ``A`` along ``dA`` (product rule on the minors)."""
    A, dA = np.asarray(A), np.asarray(dA)
    P = np.array(_pairs(A.shape[0]), int).reshape(-1, 2)
    p, q = P[:, 0][:, None], P[:, 1][:, None]
    r, s = P[:, 0][None, :], P[:, 1][None, :]
    return (dA[p, r] * A[q, s] + A[p, r] * dA[q, s]) - (dA[p, s] * A[q, r] + A[p, s] * dA[q, r])


def bordered_solve(M, b, c):
    """``v, w, g`` of the bordered systems above (raises LinAlgError when they are singular).

    Parameters
    ----------
    M : ndarray, shape (m, m)
    b, c : ndarray, shape (m,)
        Borders (column ``b``, row ``c^T``).

    Returns
    -------
    v, w : ndarray, shape (m,)
        ``M v = -g b`` (``c . v = 1``) and ``M^T w = -g c`` (``b . w = 1``).
    g : float
    """
    m = M.shape[0]
    A = np.zeros((2, m + 1, m + 1))  # the bordered matrix and its transpose: both solved in one call
    A[0, :m, :m] = M
    A[0, :m, m] = b
    A[0, m, :m] = c
    A[1] = A[0].T
    rhs = np.zeros((2, m + 1))
    rhs[:, m] = 1.0
    vg, wg = small_linalg.solve_stack(A, rhs)
    return vg[:m], wg[:m], float(vg[m])


class Borders:
    """Border vectors ``b`` (column) and ``c`` (row) of a bordered system, adapted per point.

    Parameters
    ----------
    M : ndarray, shape (m, m)
        The (nearly singular) matrix at the starting point: the borders start
        as its singular vectors of the smallest singular value.
    """

    def __init__(self, M):
        U, s, Vt = np.linalg.svd(np.asarray(M, float))
        self.b, self.c = U[:, -1].copy(), Vt[-1].copy()
        self._start = (self.b.copy(), self.c.copy())

    def solve(self, M):
        """:func:`bordered_solve` with the current borders."""
        return bordered_solve(M, self.b, self.c)

    def adapt(self, M) -> bool:
        """Move the borders to the current approximate null vectors of ``M`` (oriented as before)."""
        try:
            v, w, _ = self.solve(M)
        except np.linalg.LinAlgError:
            return False
        v, w = v / np.linalg.norm(v), w / np.linalg.norm(w)
        self.c = v if v @ self.c >= 0 else -v
        self.b = w if w @ self.b >= 0 else -w
        return True

    def reset(self) -> None:
        """Back to the borders of the starting point."""
        self.b, self.c = self._start[0].copy(), self._start[1].copy()

    def get_state(self) -> dict:
        return {"b": self.b.copy(), "c": self.c.copy()}

    def set_state(self, state: dict) -> None:
        self.b = np.array(state["b"], float)
        self.c = np.array(state["c"], float)
