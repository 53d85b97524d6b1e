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

from .. import small_linalg
from ..spectrum import critical_pair

__all__ = ["hopf_eigenvectors", "eigenvectors", "second_lyapunov", "first_lyapunov", "fold_coefficient", "critical_pair", "null_vectors"]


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
    ev, V = small_linalg.eig(np.asarray(A))
    k = int(np.argmin(np.abs(ev - value)))
    q = V[:, k]
    q = q / np.linalg.norm(q)
    evl, W = small_linalg.eig(np.asarray(A).T)
    k = int(np.argmin(np.abs(evl - np.conj(value))))
    p = W[:, k]
    p = p / np.conj(np.vdot(p, q))  # makes vdot(p, q) = conj(p) . q = 1
    return q, p


def _hopf_setup(model, x, p, A, omega):
    """Arrays, the Jacobian, ``omega``, the critical eigenvectors ``q, p`` and the forms ``B, C``."""
    x = np.asarray(x, float)
    p = np.asarray(p, float)
    A = model.numeric.J(x, p) if A is None else np.asarray(A, float)
    if omega is None:
        ev = np.linalg.eigvals(A)
        i, _ = critical_pair(ev)
        omega = abs(ev[i].imag)
    q, pl = hopf_eigenvectors(A, omega)
    # the generated forms on lists (what model.numeric.B and .C convert to on every call), x and p once
    rawB, rawC, xl, plist = model.numeric.raw("B"), model.numeric.raw("C"), x.tolist(), p.tolist()
    B = lambda u, v: np.asarray(rawB(xl, plist, np.asarray(u).tolist(), np.asarray(v).tolist()), complex)
    C = lambda u, v, w: np.asarray(rawC(xl, plist, np.asarray(u).tolist(), np.asarray(v).tolist(),
                                        np.asarray(w).tolist()), complex)
    return x, p, A, float(omega), q, pl, B, C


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
    x, p, A, omega, q, pl, B, C = _hopf_setup(model, x, p, A, omega)
    n, qb = A.shape[0], np.conj(q)
    h11 = small_linalg.solve(A, B(q, qb))
    h20 = small_linalg.solve(2j * omega * np.eye(n) - A, B(q, q))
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


_HIGHER: dict = {}


def _derivative_tensor(model, order):
    """``x, p -> T`` (n,) + (n,) * order: the ``order``-th derivative of ``f`` in ``x`` (symmetric).

    Compiled from sympy once per model and order (unique index multisets only; cached on disk
    like the model's own functions). For the fourth and fifth derivatives of the second
    Lyapunov coefficient, which the generated ``B`` and ``C`` do not reach.
    """
    import itertools
    key = (model.key, id(model), order)
    if key not in _HIGHER:
        n = model.n_states
        xs = model.state_symbols
        combos = list(itertools.combinations_with_replacement(range(n), order))
        exprs = []
        for i, e in enumerate(model.equations):
            for c in combos:
                exprs.append(e.diff(*[xs[k] for k in c]))
        fn = model.numeric.function(exprs, name=f"d{order}_f")
        index = {c: j for j, c in enumerate(combos)}

        def tensor(x, p, _fn=fn):
            vals = np.asarray(_fn(np.asarray(x, float).tolist(), np.asarray(p, float).tolist()), float)
            vals = vals.reshape(n, len(combos))
            T = np.empty((n,) + (n,) * order)
            for idx in itertools.product(range(n), repeat=order):
                T[(slice(None),) + idx] = vals[:, index[tuple(sorted(idx))]]
            return T
        _HIGHER[key] = tensor
    return _HIGHER[key]


def _apply(T, *vs):
    out = T.astype(complex)
    for v in reversed(vs):
        out = out @ np.asarray(v, complex)
    return out


def second_lyapunov(model, x, p, A=None, omega=None):
    """Second Lyapunov coefficient ``l2 = Re(c2) / omega`` at a generalised Hopf (Bautin) point.

    The normal form on the centre manifold ``w' = i omega w + c1 w|w|^2 + c2 w|w|^4`` by the
    homological equations (Kuznetsov 2004, sec. 8.7; Kuznetsov, SIAM J. Numer. Anal. 36, 1104
    (1999), sec. 3.4), with ``x = q w + conj(q w) + sum h_jk w^j wb^k / (j! k!)``::

        h20 = (2 i w - A)^-1 B(q, q),   h11 = -A^-1 B(q, qb)
        c1  = 1/2 <p, C(q,q,qb) + B(qb,h20) + 2 B(q,h11)>
        h30 = (3 i w - A)^-1 [C(q,q,q) + 3 B(q,h20)]
        (i w - A) h21 = C(q,q,qb) + B(qb,h20) + 2 B(q,h11) - 2 c1 q,   <p, h21> = 0
        h31 = (2 i w - A)^-1 [D(q,q,q,qb) + 3 C(q,q,h11) + 3 C(q,qb,h20) + 3 B(h20,h11)
                              + B(qb,h30) + 3 B(q,h21) - 6 c1 h20]
        h22 = -A^-1 [D(q,q,qb,qb) + 4 C(q,qb,h11) + C(qb,qb,h20) + C(q,q,h02) + 2 B(h11,h11)
                     + 2 B(q,h12) + 2 B(qb,h21) + B(h20,h02) - 8 Re(c1) h11]
        c2  = 1/12 <p, E(q,q,q,qb,qb) + D(q,q,q,h02) + 6 D(q,q,qb,h11) + 3 D(q,qb,qb,h20)
                       + 3 C(q,q,h12) + 6 C(q,qb,h21) + C(qb,qb,h30) + 6 C(q,h11,h11)
                       + 3 C(q,h20,h02) + 6 C(qb,h20,h11) + 3 B(q,h22) + 2 B(qb,h31)
                       + 6 B(h11,h21) + 3 B(h20,h12) + B(h30,h02)>

    (``h02 = conj(h20)``, ``h12 = conj(h21)``; ``<p, q> = 1``, ``|q| = 1``). ``l1 = Re(c1)/omega``
    is :func:`first_lyapunov`; ``l2`` is meaningful where ``l1 = 0``.

    Returns
    -------
    l2 : float
    """
    x, p, A, omega, q, pl, B, C = _hopf_setup(model, x, p, A, omega)
    n, qb = A.shape[0], np.conj(q)
    I = np.eye(n)
    T4, T5 = _derivative_tensor(model, 4)(x, p), _derivative_tensor(model, 5)(x, p)
    D = lambda *v: _apply(T4, *v)
    E = lambda *v: _apply(T5, *v)
    iw = 1j * omega
    h20 = np.linalg.solve(2 * iw * I - A, B(q, q))
    h11 = -np.linalg.solve(A, B(q, qb))
    r21 = C(q, q, qb) + B(qb, h20) + 2 * B(q, h11)
    c1 = 0.5 * np.vdot(pl, r21)
    h30 = np.linalg.solve(3 * iw * I - A, C(q, q, q) + 3 * B(q, h20))
    # (i w - A) h21 = r21 - 2 c1 q is singular but consistent; bordered with <p, h21> = 0
    K = np.zeros((n + 1, n + 1), complex)
    K[:n, :n], K[:n, n], K[n, :n] = iw * I - A, q, np.conj(pl)
    h21 = np.linalg.solve(K, np.append(r21 - 2 * c1 * q, 0.0))[:n]
    h02, h12 = np.conj(h20), np.conj(h21)
    h31 = np.linalg.solve(2 * iw * I - A, D(q, q, q, qb) + 3 * C(q, q, h11) + 3 * C(q, qb, h20)
                          + 3 * B(h20, h11) + B(qb, h30) + 3 * B(q, h21) - 6 * c1 * h20)
    h22 = -np.linalg.solve(A, D(q, q, qb, qb) + 4 * C(q, qb, h11) + C(qb, qb, h20) + C(q, q, h02)
                           + 2 * B(h11, h11) + 2 * B(q, h12) + 2 * B(qb, h21) + B(h20, h02)
                           - 8 * np.real(c1) * h11)
    c2 = np.vdot(pl, E(q, q, q, qb, qb) + D(q, q, q, h02) + 6 * D(q, q, qb, h11) + 3 * D(q, qb, qb, h20)
                 + 3 * C(q, q, h12) + 6 * C(q, qb, h21) + C(qb, qb, h30) + 6 * C(q, h11, h11)
                 + 3 * C(q, h20, h02) + 6 * C(qb, h20, h11) + 3 * B(q, h22) + 2 * B(qb, h31)
                 + 6 * B(h11, h21) + 3 * B(h20, h12) + B(h30, h02)) / 12
    return float(np.real(c2) / omega)
