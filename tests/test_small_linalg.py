"""bifurc.small_linalg returns numpy.linalg's numbers bit for bit, and its errors."""
import math

import numpy as np
import pytest

from bifurc import small_linalg as S


def test_same_numbers_as_numpy_linalg():
    rng = np.random.default_rng(7)
    for n in (1, 2, 3, 4, 6):
        for _ in range(50):
            A, b = rng.standard_normal((n, n)), rng.standard_normal(n)
            assert np.array_equal(S.solve(A, b), np.linalg.solve(A, b))
            assert np.array_equal(S.solve(A.T, b), np.linalg.solve(A.T, b))
            e, ref = S.eigvals(A), np.linalg.eigvals(A)
            assert e.dtype == ref.dtype and np.array_equal(e, ref)
            assert S.det(A) == np.linalg.det(A)
    sym = np.array([[2.0, 1.0], [1.0, 3.0]])  # real eigenvalues come back real, as numpy's
    assert S.eigvals(sym).dtype == float and np.allclose(np.sort(S.eigvals(sym)), [(5 - 5 ** .5) / 2, (5 + 5 ** .5) / 2])


def test_singular_and_other_cases_go_to_numpy():
    with pytest.raises(np.linalg.LinAlgError):
        S.solve(np.zeros((2, 2)), np.ones(2))
    with pytest.raises(np.linalg.LinAlgError):
        S.eigvals(np.array([[np.nan, 0.0], [0.0, 1.0]]))
    C = np.array([[1j, 0.0], [0.0, 2.0]])
    assert np.array_equal(S.solve(C, np.ones(2)), np.linalg.solve(C, np.ones(2)))
    assert np.array_equal(S.solve(np.eye(2), np.ones((2, 2))), np.eye(2) @ np.ones((2, 2)))


def test_eig_and_complex_solves_are_numpys():
    rng = np.random.default_rng(11)
    for n in (1, 2, 3, 4, 6):
        for k in range(40):
            A = rng.standard_normal((n, n))
            if k % 3 == 0:
                A = A + A.T  # real eigenvalues: real arrays back, as numpy's
            for M in (A, A.T):
                w, v = S.eig(M)
                w0, v0 = np.linalg.eig(M)
                assert w.dtype == w0.dtype and np.array_equal(w, w0) and np.array_equal(v, v0)
            b = rng.standard_normal(n) + 1j * rng.standard_normal(n)
            for M, r in ((A, b), (A + 0j, b.real), (A + 1j * A.T, b), (2j * np.eye(n) - A, b)):
                x, x0 = S.solve(M, r), np.linalg.solve(M, r)
                assert x.dtype == x0.dtype and np.array_equal(x, x0)
    with pytest.raises(np.linalg.LinAlgError):
        S.eig(np.array([[np.inf, 0.0], [0.0, 1.0]]))
    with pytest.raises(np.linalg.LinAlgError):
        S.solve(np.zeros((2, 2), complex), np.ones(2, complex))


def test_singular_cases_warn_nothing_and_leave_the_error_state_as_it_was():
    """The fast paths silence LAPACK's NaN flags for their own call only (numpy's wrappers raise)."""
    import warnings
    before = np.geterr()
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a RuntimeWarning from inside would fail here
        with pytest.raises(np.linalg.LinAlgError):
            S.solve(np.zeros((3, 3)), np.ones(3))
        with pytest.raises(np.linalg.LinAlgError):
            S.solve(np.zeros((2, 2)) + 0j, np.ones(2) + 0j)
        assert np.array_equal(S.eigvals(np.diag([1.0, 2.0])), [1.0, 2.0])
        assert np.geterr() == before
        with pytest.raises(RuntimeWarning):  # the caller's state again: division by zero warns
            np.array([1.0]) / 0.0
    with np.errstate(divide="raise"):  # a caller's own state is restored after each call
        S.solve(np.eye(2), np.ones(2))
        assert np.geterr()["divide"] == "raise"


def test_solve_rows_is_numpys_solution_to_rounding():
    rng = np.random.default_rng(3)
    for n in (1, 2, 3, 4, 5, 8):
        for k in range(60):
            A, b = rng.standard_normal((n, n)), rng.standard_normal(n)
            if k % 4 == 0:
                A[0] *= 1e-6  # a small first pivot: the rows swap
            rows, bl = A.tolist(), b.tolist()
            x = S.solve_rows(rows, bl)
            ref = np.linalg.solve(A, b)
            cond = np.linalg.cond(A)
            assert np.max(np.abs(np.array(x) - ref)) <= 1e-14 * cond * (1 + np.max(np.abs(ref)))
            # the residual of the solution itself, independently of numpy's
            assert np.max(np.abs(A @ np.array(x) - b)) <= 1e-13 * cond * (1 + np.max(np.abs(b)))
            assert rows == A.tolist() and bl == b.tolist()  # inputs untouched
    assert S.solve_rows([[1.0, 2.0], [2.0, 4.0]], [1.0, 1.0]) is None  # singular
    assert S.solve_rows([[0.0, 0.0], [0.0, 1.0]], [1.0, 1.0]) is None
    assert S.solve_rows([[float("nan"), 0.0], [0.0, 1.0]], [1.0, 1.0]) is None
    assert S.solve_rows([[1e-300, 0.0], [0.0, 1.0]], [1e300, 1.0]) is None  # overflows: not finite
    assert S.solve_rows([[0.0, 2.0], [4.0, 0.0]], [2.0, 8.0]) == [2.0, 1.0]


def test_solve_det_rows_gives_numpys_determinant_to_rounding():
    rng = np.random.default_rng(5)
    for n in (1, 2, 3, 4, 6):
        for k in range(60):
            A, b = rng.standard_normal((n, n)), rng.standard_normal(n)
            if k % 3 == 0:
                A[0] *= 1e-6  # a small first pivot: the rows swap, the sign flips
            x, d = S.solve_det_rows(A.tolist(), b.tolist())
            assert x == S.solve_rows(A.tolist(), b.tolist())
            ref = np.linalg.det(A)
            assert abs(d - ref) <= 1e-13 * np.linalg.cond(A) * abs(ref)
    # closed forms: a swap negates, a triangular matrix's is the product of its diagonal
    assert S.solve_det_rows([[0.0, 2.0], [4.0, 0.0]], [2.0, 8.0]) == ([2.0, 1.0], -8.0)
    assert S.solve_det_rows([[2.0, 1.0, 5.0], [0.0, 3.0, 1.0], [0.0, 0.0, -0.5]], [1.0, 1.0, 1.0])[1] == -3.0
    assert S.solve_det_rows([[1.0, 2.0], [2.0, 4.0]], [1.0, 1.0]) == (None, 0.0)  # singular: det 0


def test_eigvals_complex_is_eigvals_as_complex_bit_for_bit():
    rng = np.random.default_rng(8)
    for n in (1, 2, 3, 4):
        for k in range(80):
            A = rng.standard_normal((n, n))
            if k % 4 == 0:
                A = A + A.T  # symmetric: a real spectrum
            elif k % 4 == 1:
                A = np.diag(rng.standard_normal(n)) * (-1.0)  # diagonal: exact real eigenvalues
            ref = S.eigvals(A).astype(complex)
            got = S.eigvals_complex(A)
            assert got.dtype == complex and got.tobytes() == ref.tobytes()  # same bits, +0.0 imaginary parts
            # and the eigenvalues of the matrix (independent: the characteristic polynomial's roots)
            assert np.allclose(np.sort_complex(got), np.sort_complex(np.roots(np.poly(A))), atol=1e-8)
    bad = np.array([[np.nan, 0.0], [0.0, 1.0]])
    with pytest.raises(np.linalg.LinAlgError):  # as numpy's: a NaN named, no numbers from it
        S.eigvals_complex(bad)


def _same(a, b) -> bool:
    """Equal bit for bit: NaN to NaN, and the sign of a zero counts."""
    return (math.isnan(a) and math.isnan(b)) or (a == b and math.copysign(1.0, a) == math.copysign(1.0, b))


@pytest.mark.parametrize("n", [3, 4])
def test_solve_det_rows_unrolled_is_the_loops_bit_for_bit(n):
    """The unrolled 3 x 3 and 4 x 4 eliminations against the general loops: the same solution and
    determinant bit for bit, on random matrices and on the cases their branches handle (every pivot
    row of every column, ties, zero multipliers and -0.0 entries, singular and NaN pivots, overflow)."""
    rng = np.random.default_rng(11)
    cases = []
    for k in range(4000):
        A = rng.standard_normal((n, n))
        b = rng.standard_normal(n)
        kind = k % 10
        if kind == 1:
            A[rng.integers(n), rng.integers(n)] = 0.0  # a zero multiplier or pivot
        elif kind == 2:
            A[:, :n - 1] = np.round(A[:, :n - 1])  # ties between pivot candidates
        elif kind == 3:
            A[rng.integers(n)] = -0.0  # a zero row: singular
        elif kind == 4:
            A[n - 1] = A[0] + A[1]  # singular to rounding
        elif kind == 5:
            A[rng.integers(n), rng.integers(n)] = float("nan")
        elif kind == 6:
            A[rng.integers(n), rng.integers(n)] = float("inf")
        elif kind == 7:
            A *= 1e-300  # underflow in the elimination
            b *= 1e300
        elif kind == 8:
            A = np.where(rng.random((n, n)) < 0.5, -0.0, A)  # -0.0 entries and zero multipliers
            b = np.where(rng.random(n) < 0.5, -0.0, b)
        elif kind == 9:
            A = np.round(A * 2) / 2  # small integers: exact cancellations
        cases.append((A.tolist(), b.tolist()))
    eye = np.eye(n)
    for i in range(n):  # a zero pivot in each column in turn
        A = eye.copy()
        A[i, i] = 0.0
        cases.append((A.tolist(), [1.0] * n))
    cases += [(np.roll(eye, 1, axis=0).tolist(), list(map(float, range(1, n + 1)))),  # a swap in every column
              ([[float("nan")] * n] * n, [1.0] * n)]
    pivots = [set() for _ in range(n - 1)]
    for rows, b in cases:
        x, d = S.solve_det_rows(rows, b)
        x_ref, d_ref = S._solve_det_rows_loops(rows, b)
        assert _same(d, d_ref), (rows, b, d, d_ref)
        assert (x is None) == (x_ref is None), (rows, b)
        if x is not None:
            assert all(_same(u, v) for u, v in zip(x, x_ref)), (rows, b, x, x_ref)
            # the pivot row of each column (the elimination, once more, by numpy's LU's order of swaps)
            a = np.array(rows)
            with np.errstate(all="ignore"):
                for k in range(n - 1):
                    p = k + int(np.argmax(np.abs(a[k:, k])))
                    pivots[k].add(p - k)
                    a[[k, p]] = a[[p, k]]
                    a[k + 1:] -= np.outer(a[k + 1:, k] / a[k, k], a[k])
    assert all(pv == set(range(n - k)) for k, pv in enumerate(pivots))  # every pivot row was taken


def test_solve_stack_is_solve_per_system_bit_for_bit():
    """One gufunc call for a stack: each solution is solve's for its system, bit for bit (also for a
    transposed matrix, the bordered solves' pair); a singular system raises solve's LinAlgError."""
    rng = np.random.default_rng(23)
    for n in (1, 2, 3, 4, 5, 9):
        for k in (1, 2, 3):
            for _ in range(40):
                A, b = rng.standard_normal((k, n, n)), rng.standard_normal((k, n))
                if k == 2:
                    A[1] = A[0].T
                x = S.solve_stack(A, b)
                assert x.shape == (k, n)
                for i in range(k):
                    assert x[i].tolist() == S.solve(A[i], b[i]).tolist()
    A = np.stack([np.eye(2), np.zeros((2, 2))])
    with pytest.raises(np.linalg.LinAlgError):
        S.solve_stack(A, np.ones((2, 2)))
    A = np.stack([np.eye(2), np.array([[1e-300, 0.0], [0.0, 1.0]])])
    b = np.array([[1.0, 1.0], [1e300, 1.0]])
    x = S.solve_stack(A, b)  # a solution that overflows: solve's (numpy's) per system
    assert x.tolist() == [S.solve(A[0], b[0]).tolist(), S.solve(A[1], b[1]).tolist()] == [[1.0, 1.0], [np.inf, 1.0]]
