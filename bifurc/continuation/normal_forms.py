"""Normal-form coefficients of equilibria at codimension-one bifurcations.

All from the model's symbolic derivatives (``model.numeric.B``, ``.C``),
following Yu. A. Kuznetsov, *Elements of Applied Bifurcation Theory*,
3rd ed. (2004), sections 3.5 and 8.7 (the "invariant" projection formulas):

- fold: ``a = 1/2 <p, B(q, q)>`` with ``A q = 0``, ``A^T p = 0``, ``<p, q> = 1``;
- Hopf: first Lyapunov coefficient (eq. 3.20)
  ``l1 = 1/(2 w) Re[<p, C(q, q, qb)> - 2 <p, B(q, A^-1 B(q, qb))>
  + <p, B(qb, (2 i w I - A)^-1 B(q, q))>]``
  with ``A q = i w q``, ``A^T p = -i w p``, ``<p, q> = 1``, ``<q, q> = 1``,
  ``<p, x> = conj(p)^T x``.

``l1 < 0``: supercritical (a stable cycle is born); ``l1 > 0``: subcritical.
"""
from __future__ import annotations

import numpy as np

from ..spectrum import critical_pair

__all__ = ["hopf_eigenvectors", "eigenvectors", "first_lyapunov", "fold_coefficient", "critical_pair", "null_vectors"]


def hopf_eigenvectors(A, omega):
    """Right and left critical eigenvectors at a Hopf point.

    Parameters
    ----------
    A : ndarray, shape (n, n)
        Jacobian at the Hopf point.
    omega : float
        Frequency (> 0), ``i omega`` being (nearly) an eigenvalue of ``A``.

    Returns
    -------
    q, p : complex ndarrays, shape (n,)
        ``A q = i w q``, ``A^T p = -i w p``, ``conj(q) . q = 1``, ``conj(p) . q = 1``.
    """
    return eigenvectors(A, 1j * omega)


def eigenvectors(A, value):
    """Right and adjoint eigenvectors for the eigenvalue of ``A`` nearest ``value`` (complex).

    Returns
    -------
    q, p : complex ndarrays, shape (n,)
        ``A q = mu q``, ``A^T p = conj(mu) p``, ``conj(q) . q = 1``, ``conj(p) . q = 1``
        (Kuznetsov 2004's normalisation of the critical eigenvectors).
    """
    ev, V = np.linalg.eig(A)
    k = int(np.argmin(np.abs(ev - value)))
    q = V[:, k]
    q = q / np.linalg.norm(q)
    evl, W = np.linalg.eig(np.asarray(A).T)
    k = int(np.argmin(np.abs(evl - np.conj(value))))
    p = W[:, k]
    p = p / np.conj(np.vdot(p, q))  # makes vdot(p, q) = conj(p) . q = 1
    return q, p


def first_lyapunov(model, x, p, A=None, omega=None):
    """First Lyapunov coefficient of an equilibrium at a Hopf point.

    Parameters
    ----------
    model : Model
    x : ndarray, shape (n,)
        Equilibrium (at the Hopf point).
    p : ndarray, shape (n_params,)
        Parameter vector.
    A : ndarray, shape (n, n), optional
        Jacobian (computed when omitted).
    omega : float, optional
        Frequency (default: the largest imaginary part among the eigenvalues
        nearest the imaginary axis).

    Returns
    -------
    l1 : float
        In Kuznetsov's normalisation (time scaled with ``1/omega``).
    omega : float
    """
    x = np.asarray(x, float)
    p = np.asarray(p, float)
    A = model.numeric.J(x, p) if A is None else np.asarray(A, float)
    if omega is None:
        ev = np.linalg.eigvals(A)
        i, j = critical_pair(ev)
        omega = abs(ev[i].imag)
    n = A.shape[0]
    q, pl = hopf_eigenvectors(A, omega)
    qb = np.conj(q)
    B = lambda u, v: np.asarray(model.numeric.B(x, p, u, v), complex)
    C = lambda u, v, w: np.asarray(model.numeric.C(x, p, u, v, w), complex)
    h11 = np.linalg.solve(A, B(q, qb))
    h20 = np.linalg.solve(2j * omega * np.eye(n) - A, B(q, q))
    c = np.vdot(pl, C(q, q, qb)) - 2 * np.vdot(pl, B(q, h11)) + np.vdot(pl, B(qb, h20))
    return float(np.real(c) / (2 * omega)), float(omega)


def fold_coefficient(model, x, p, A=None):
    """Quadratic normal-form coefficient ``a = 1/2 <p, B(q, q)>`` at a fold.

    ``q`` spans the null space of ``A`` (unit norm), ``p`` that of ``A^T`` with
    ``p . q = 1``. ``a != 0`` is the fold's nondegeneracy; its zero along a fold
    curve is a cusp.
    """
    x = np.asarray(x, float)
    p = np.asarray(p, float)
    A = model.numeric.J(x, p) if A is None else np.asarray(A, float)
    q, pl = null_vectors(A)
    return float(0.5 * pl @ np.asarray(model.numeric.B(x, p, q, q), float))


def null_vectors(A):
    """Right and left (near-)null vectors of a square matrix: ``q`` unit, ``p . q = 1``.

    When ``p . q`` vanishes (a Bogdanov-Takens point) ``p`` is left unit-normed.
    """
    U, s, Vt = np.linalg.svd(A)
    q = Vt[-1]
    q = q if q[np.argmax(np.abs(q))] > 0 else -q  # deterministic sign: largest component positive
    pl = U[:, -1]
    d = pl @ q
    if abs(d) > 1e-14:
        pl = pl / d
    return q, pl
