"""``numpy.linalg``'s solve, eigvals, eig and det for the small real matrices of a continuation step.

A continuation point of a 2- or 3-state system solves several 3 x 3 systems and takes the
eigenvalues of a 2 x 2 Jacobian; ``numpy.linalg``'s wrappers spend most of that time in their
Python checks (``solve`` ~10 us of which ~2 us is LAPACK, ``eigvals`` ~25 us). These functions
call the same LAPACK gufuncs (``numpy.linalg._umath_linalg``, what the wrappers call) on real
float64 input, so they return the same numbers bit for bit; anything else (complex or integer
input, stacks, a singular or non-finite matrix, a numpy without those gufuncs) goes to the
public function, which raises its usual :class:`numpy.linalg.LinAlgError`.

:func:`solve_rows` is the exception: Gaussian elimination on Python lists for the corrector that
runs on Python floats (:func:`bifurc.newton.newton_rows`), equal to :func:`solve` to rounding.
"""
from __future__ import annotations

import cmath
import math

import numpy as np

__all__ = ["solve", "solve_stack", "eigvals", "eigvals_complex", "eig", "det", "solve_rows", "solve_det_rows"]

try:  # private to numpy, stable since numpy 1.8: the public wrappers are the fallback
    from numpy.linalg import _umath_linalg as _U
    _SOLVE1, _EIGVALS, _EIG, _DET = _U.solve1, _U.eigvals, _U.eig, _U.det
except (ImportError, AttributeError):  # pragma: no cover - numpy without the gufuncs
    _SOLVE1 = _EIGVALS = _EIG = _DET = None

try:  # numpy >= 2 keeps the error state in a context variable: set it directly (as np.errstate does)
    from numpy._core._ufunc_config import _extobj_contextvar as _EXTOBJ, _make_extobj
    _IGNORE = _make_extobj(all="ignore")
except (ImportError, AttributeError, TypeError):  # pragma: no cover - older numpy: np.errstate
    _EXTOBJ = None


def _quietly(gufunc, *args, signature):
    """``gufunc(*args, signature=...)`` under ``np.errstate(all="ignore")`` (a singular or
    non-finite case returns NaN without a warning; the callers check): the context variable set
    and reset directly, ~0.2 us instead of np.errstate's ~1.3 us per call."""
    if _EXTOBJ is None:  # pragma: no cover
        with np.errstate(all="ignore"):
            return gufunc(*args, signature=signature)
    token = _EXTOBJ.set(_IGNORE)
    try:
        return gufunc(*args, signature=signature)
    finally:
        _EXTOBJ.reset(token)


_F8 = np.dtype(float)
_C16 = np.dtype(complex)


def _plain(a, ndim) -> bool:
    return type(a) is np.ndarray and a.dtype == _F8 and a.ndim == ndim


def _plain_or_complex(a, ndim) -> bool:
    return type(a) is np.ndarray and (a.dtype == _F8 or a.dtype == _C16) and a.ndim == ndim


def solve(A, b):
    """``numpy.linalg.solve(A, b)`` (same result); fast path for ``A`` (n, n) and ``b`` (n,), real or complex."""
    if _SOLVE1 is not None and _plain_or_complex(A, 2) and _plain_or_complex(b, 1) \
            and A.shape[0] == A.shape[1] == b.shape[0]:
        real = A.dtype == _F8 and b.dtype == _F8
        x = _quietly(_SOLVE1, A, b, signature="dd->d" if real else "DD->D")
        # a few entries: Python's isfinite on the floats, a fraction of np.isfinite(x).all()'s overhead
        if (all(map(math.isfinite, x.tolist())) if real and x.shape[0] <= 64 else np.isfinite(x).all()):
            return x
    return np.linalg.solve(A, b)  # singular (raises LinAlgError), non-finite, or not a plain case


def solve_stack(A, b):
    """``[solve(A[i], b[i]) for i]`` as one array: a stack of systems in one call.

    The same gufunc as :func:`solve` on each system (its loop over the stack runs in C), so the
    same numbers bit for bit, for the overhead of one call (a curve's two bordered systems,
    :func:`bifurc.continuation.defining.bordered_solve`).

    Parameters
    ----------
    A : ndarray, shape (k, n, n)
    b : ndarray, shape (k, n)

    Returns
    -------
    ndarray, shape (k, n)

    Raises
    ------
    numpy.linalg.LinAlgError
        A singular system: where one is singular or a solution is not finite (or the input is not
        a real stack of these shapes), the systems go to :func:`solve` one by one, which raises
        at the first singular one as it would alone.
    """
    if _SOLVE1 is not None and type(A) is np.ndarray and type(b) is np.ndarray and A.dtype == _F8 \
            and b.dtype == _F8 and A.ndim == 3 and b.ndim == 2 and A.shape[1] == A.shape[2] == b.shape[1] \
            and A.shape[0] == b.shape[0]:
        x = _quietly(_SOLVE1, A, b, signature="dd->d")
        if all(map(math.isfinite, x.ravel().tolist())) if x.size <= 64 else np.isfinite(x).all():
            return x
    return np.array([solve(Ai, bi) for Ai, bi in zip(A, b)], float).reshape(np.shape(b))


def eig(A):
    """``numpy.linalg.eig(A)`` as ``(w, v)`` (same result: real when every eigenvalue is); fast path for real (n, n)."""
    if _EIG is not None and _plain(A, 2) and A.shape[0] == A.shape[1] and np.isfinite(A).all():
        w, v = _quietly(_EIG, A, signature="d->DD")
        if np.isfinite(w).all() and np.isfinite(v).all():
            return (w.real, v.real) if not w.imag.any() else (w, v)
    w, v = np.linalg.eig(A)
    return w, v


def eigvals(A):
    """``numpy.linalg.eigvals(A)`` (same result: real when every eigenvalue is); fast path for real (n, n)."""
    if _EIGVALS is not None and _plain(A, 2) and A.shape[0] == A.shape[1] and np.isfinite(A).all():
        w = _quietly(_EIGVALS, A, signature="d->D")
        if np.isfinite(w).all():
            return w.real.copy() if not w.imag.any() else w
    return np.linalg.eigvals(A)


def eigvals_complex(A):
    """``eigvals(A).astype(complex)`` (the same numbers bit for bit: a real spectrum's imaginary
    parts +0.0) for a small real (n, n) ``A``, with its finiteness checks on Python floats: a
    continuation point of a few states asks for this at every point, where the checks and the
    copies of :func:`eigvals` cost more than LAPACK's 2 x 2 eigenvalues."""
    if _EIGVALS is not None and _plain(A, 2) and A.shape[0] == A.shape[1] and A.size <= 64 \
            and all(map(math.isfinite, A.ravel().tolist())):
        w = _quietly(_EIGVALS, A, signature="d->D")
        wl = w.tolist()
        if all(map(cmath.isfinite, wl)):
            if not any([v.imag for v in wl]):
                w.imag = 0.0  # as eigvals' real copy cast back: +0.0, never a -0.0 left by LAPACK
            return w
    return eigvals(A).astype(complex)


def det(A) -> float:
    """``numpy.linalg.det(A)`` for a real square matrix (same result)."""
    if _DET is not None and _plain(A, 2) and A.shape[0] == A.shape[1]:
        return _DET(A, signature="d->d")
    return np.linalg.det(A)


def solve_rows(rows, b):
    """The solution of ``A x = b`` for a few unknowns on Python floats, or None where ``A`` is singular.

    Gaussian elimination with partial pivoting (LAPACK's ``getrf``/``getrs`` order of pivots), on
    ``rows`` (the rows of ``A``, lists of floats; not modified) and ``b`` (a list). For the 3 x 3
    or 4 x 4 corrector of a continuation step of a small model this is faster than building arrays
    for :func:`solve`; the numbers agree with it to rounding (not bit for bit: the operations are
    LAPACK's, their order not always). None also where the solution is not finite (as
    :func:`solve`'s ``LinAlgError`` and its non-finite results are one failure to the callers).
    """
    return solve_det_rows(rows, b)[0]


def solve_det_rows(rows, b):
    """:func:`solve_rows`'s solution and ``det A`` from the same elimination: ``(x or None, det)``.

    ``det`` is the product of the pivots with the sign of the row swaps (what ``numpy.linalg.det``
    computes from LAPACK's ``getrf``, equal to it to rounding); 0.0 where a pivot is zero. A
    continuation step's tangent solve gives the branch-point test this way at no extra cost
    (:meth:`bifurc.continuation.engine._Walker.tangent_rows`).
    """
    n = len(b)
    if n == 3:
        return _solve_det_rows3(rows, b)
    if n == 4:
        return _solve_det_rows4(rows, b)
    return _solve_det_rows_loops(rows, b)


def _solve_det_rows_loops(rows, b):
    """:func:`solve_det_rows` for any size: the elimination's loops."""
    n = len(b)
    a = [list(r) for r in rows]
    x = list(b)
    det = 1.0
    for k in range(n):
        p = k
        big = abs(a[k][k])
        for i in range(k + 1, n):
            v = abs(a[i][k])
            if v > big:  # the first largest, as LAPACK's idamax
                p, big = i, v
        if not big > 0.0:  # zero pivot (or NaN): singular
            return None, (0.0 if big == 0.0 else float("nan"))
        if p != k:
            a[k], a[p] = a[p], a[k]
            x[k], x[p] = x[p], x[k]
            det = -det
        rk = a[k]
        piv = rk[k]
        det *= piv
        for i in range(k + 1, n):
            ri = a[i]
            m = ri[k] / piv
            if m != 0.0:
                for j in range(k + 1, n):
                    ri[j] -= m * rk[j]
                x[i] -= m * x[k]
    for k in range(n - 1, -1, -1):
        rk = a[k]
        s = x[k]
        for j in range(k + 1, n):
            s -= rk[j] * x[j]
        x[k] = s / rk[k]
    if not all(map(math.isfinite, x)):
        return None, det
    return x, det


def _solve_det_rows3(rows, b):
    """:func:`solve_det_rows` for 3 x 3, unrolled: the same operations in the same order (pivots,
    skipped zero multipliers, back substitution), so the same numbers bit for bit. A continuation
    step of a two-state model solves ~7 of these (its 3 x 3 corrector and tangent), where the
    general loops' Python overhead was ~60% of the solve."""
    (a00, a01, a02), (a10, a11, a12), (a20, a21, a22) = rows
    x0, x1, x2 = b
    # column 0: the first largest |a_i0| (LAPACK's idamax), rows swapped in place of copying
    big = abs(a00)
    p = 0
    v = abs(a10)
    if v > big:
        p, big = 1, v
    v = abs(a20)
    if v > big:
        p, big = 2, v
    if not big > 0.0:
        return None, (0.0 if big == 0.0 else float("nan"))
    det = 1.0
    if p == 1:
        a00, a01, a02, a10, a11, a12 = a10, a11, a12, a00, a01, a02
        x0, x1 = x1, x0
        det = -det
    elif p == 2:
        a00, a01, a02, a20, a21, a22 = a20, a21, a22, a00, a01, a02
        x0, x2 = x2, x0
        det = -det
    det *= a00
    m = a10 / a00
    if m != 0.0:
        a11 -= m * a01
        a12 -= m * a02
        x1 -= m * x0
    m = a20 / a00
    if m != 0.0:
        a21 -= m * a01
        a22 -= m * a02
        x2 -= m * x0
    # column 1
    big = abs(a11)
    v = abs(a21)
    swap = v > big
    if swap:
        big = v
    if not big > 0.0:
        return None, (0.0 if big == 0.0 else float("nan"))
    if swap:
        a11, a12, a21, a22 = a21, a22, a11, a12
        x1, x2 = x2, x1
        det = -det
    det *= a11
    m = a21 / a11
    if m != 0.0:
        a22 -= m * a12
        x2 -= m * x1
    # column 2
    big = abs(a22)
    if not big > 0.0:
        return None, (0.0 if big == 0.0 else float("nan"))
    det *= a22
    x2 = x2 / a22
    x1 = (x1 - a12 * x2) / a11
    x0 = ((x0 - a01 * x1) - a02 * x2) / a00
    x = [x0, x1, x2]
    if not all(map(math.isfinite, x)):
        return None, det
    return x, det


def _solve_det_rows4(rows, b):
    """:func:`solve_det_rows` for 4 x 4 (a two-state model's curve corrector), the loops unrolled
    over columns on row lists (swapped by reference): their operations in their order, bit for bit."""
    r0, r1, r2, r3 = [list(r) for r in rows]
    x0, x1, x2, x3 = b
    det = 1.0
    # column 0: the first largest |a_i0|
    p, big = 0, abs(r0[0])
    v = abs(r1[0])
    if v > big:
        p, big = 1, v
    v = abs(r2[0])
    if v > big:
        p, big = 2, v
    v = abs(r3[0])
    if v > big:
        p, big = 3, v
    if not big > 0.0:
        return None, (0.0 if big == 0.0 else float("nan"))
    if p == 1:
        r0, r1, x0, x1, det = r1, r0, x1, x0, -det
    elif p == 2:
        r0, r2, x0, x2, det = r2, r0, x2, x0, -det
    elif p == 3:
        r0, r3, x0, x3, det = r3, r0, x3, x0, -det
    piv = r0[0]
    det *= piv
    a1, a2, a3 = r0[1], r0[2], r0[3]
    m = r1[0] / piv
    if m != 0.0:
        r1[1] -= m * a1
        r1[2] -= m * a2
        r1[3] -= m * a3
        x1 -= m * x0
    m = r2[0] / piv
    if m != 0.0:
        r2[1] -= m * a1
        r2[2] -= m * a2
        r2[3] -= m * a3
        x2 -= m * x0
    m = r3[0] / piv
    if m != 0.0:
        r3[1] -= m * a1
        r3[2] -= m * a2
        r3[3] -= m * a3
        x3 -= m * x0
    # column 1: rows 1..3
    p, big = 1, abs(r1[1])
    v = abs(r2[1])
    if v > big:
        p, big = 2, v
    v = abs(r3[1])
    if v > big:
        p, big = 3, v
    if not big > 0.0:
        return None, (0.0 if big == 0.0 else float("nan"))
    if p == 2:
        r1, r2, x1, x2, det = r2, r1, x2, x1, -det
    elif p == 3:
        r1, r3, x1, x3, det = r3, r1, x3, x1, -det
    piv = r1[1]
    det *= piv
    a2, a3 = r1[2], r1[3]
    m = r2[1] / piv
    if m != 0.0:
        r2[2] -= m * a2
        r2[3] -= m * a3
        x2 -= m * x1
    m = r3[1] / piv
    if m != 0.0:
        r3[2] -= m * a2
        r3[3] -= m * a3
        x3 -= m * x1
    # column 2: rows 2..3
    big = abs(r2[2])
    v = abs(r3[2])
    swap = v > big
    if swap:
        big = v
    if not big > 0.0:
        return None, (0.0 if big == 0.0 else float("nan"))
    if swap:
        r2, r3, x2, x3, det = r3, r2, x3, x2, -det
    piv = r2[2]
    det *= piv
    m = r3[2] / piv
    if m != 0.0:
        r3[3] -= m * r2[3]
        x3 -= m * x2
    # column 3
    big = abs(r3[3])
    if not big > 0.0:
        return None, (0.0 if big == 0.0 else float("nan"))
    det *= r3[3]
    x3 = x3 / r3[3]
    x2 = (x2 - r2[3] * x3) / r2[2]
    x1 = ((x1 - r1[2] * x2) - r1[3] * x3) / r1[1]
    x0 = (((x0 - r0[1] * x1) - r0[2] * x2) - r0[3] * x3) / r0[0]
    x = [x0, x1, x2, x3]
    if not all(map(math.isfinite, x)):
        return None, det
    return x, det
