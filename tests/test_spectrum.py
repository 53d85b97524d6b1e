"""bifurc.spectrum: the test functions are determinants of the defining matrices; one policy.

Truth: for a matrix A with eigenvalues lambda_i, det A = prod lambda_i, det(A - I) =
prod (lambda_i - 1), det(A + I) = prod (lambda_i + 1), det(2 A (.) I) = prod_{i<j} (lambda_i +
lambda_j), det(A (.) A - I) = prod_{i<j} (lambda_i lambda_j - 1); the matrices are built
independently (bifurc.continuation.defining) and their determinants taken by LU.
"""
import numpy as np
import pytest

from bifurc import spectrum
from bifurc.continuation.defining import bialternate, compound2


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_test_functions_are_determinants(seed):
    A = np.random.default_rng(seed).normal(size=(4, 4))
    ev = np.linalg.eigvals(A)
    I = np.eye(4)
    assert spectrum.fold_test(ev, "flow") == pytest.approx(np.linalg.det(A), rel=1e-10)
    assert spectrum.fold_test(ev, "map") == pytest.approx(np.linalg.det(A - I), rel=1e-10)
    assert spectrum.flip_test(ev) == pytest.approx(np.linalg.det(A + I), rel=1e-10)
    assert spectrum.hopf_test(ev) == pytest.approx(np.linalg.det(bialternate(A)), rel=1e-10)
    assert spectrum.ns_test(ev) == pytest.approx(np.linalg.det(compound2(A) - np.eye(6)), rel=1e-10)


def test_critical_pair_and_data_keys():
    ev = np.array([-3.0, 0.5 + 2j, 0.5 - 2j, -0.1])
    assert spectrum.critical_pair(ev, "flow") == (1, 2)
    assert spectrum.hopf_data(np.array([-3.0, 2j, -2j]))["omega"] == pytest.approx(2.0)
    assert spectrum.hopf_data(np.array([-3.0, 1.5, -1.5])) is None  # neutral saddle
    mu = np.array([0.2, np.exp(-0.7j), np.exp(0.7j)])
    d = spectrum.ns_data(mu)
    assert d["angle"] == pytest.approx(0.7) and d["multiplier"].imag > 0
    assert spectrum.ns_data(np.array([0.2, 2.0, 0.5])) is None  # mu mu' = 1, real
    assert spectrum.critical_index(np.array([0.3, -0.99, 2.0]), "PD") == 1
    assert spectrum.critical_index(np.array([0.3, 1.01, 2.0]), "LPm") == 1


def test_one_counting_policy():
    # on the boundary counts as stable, for eigenvalues and multipliers alike
    assert spectrum.stability_counts([0.0, -1.0, 2.0], "flow") == (1, 2)
    assert spectrum.stability_counts([1.0, 0.5, 2.0], "map") == (1, 2)
    assert spectrum.stability_counts(np.exp([0.3j, -0.3j]), "map") == (0, 2)
    assert not spectrum.is_stable([1.0, 0.5], "map") and spectrum.is_stable([0.99, -0.5], "map")
    # exclude: the values nearest the boundary are left out
    assert spectrum.stability_counts([1.001, 0.2, 3.0], "map", exclude=1) == (1, 1)
    with pytest.raises(ValueError, match="where"):
        spectrum.stability_counts([1.0], "circle")


def _numpy_reference(values, exclude):
    """hopf_test, stability_counts and is_stable written out in numpy (the general path's formulas)."""
    v = np.asarray(values, complex)
    sums = np.array([v[i] + v[j] for i in range(len(v)) for j in range(i + 1, len(v))], complex)
    d = np.real(v)
    de = d[np.argsort(np.abs(d), kind="stable")][exclude:]
    return (float(np.real(np.prod(sums))), (int(np.sum(de > 0)), int(np.sum(de <= 0))), bool(np.all(d < 0)))


@pytest.mark.parametrize("seed", range(40))
def test_small_spectra_in_python_floats_match_numpy_bit_for_bit(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 9))
    re, im = rng.normal(size=n), rng.normal(size=n)
    if seed % 4 == 0:
        im[:] = 0.0  # a real spectrum (eigvals' float output)
    if seed % 5 == 0:
        re[0] = 0.0  # a value on the boundary counts as stable
    vals = re if seed % 4 == 0 else re + 1j * im
    for exclude in range(n + 1):
        hopf, counts, stable = _numpy_reference(vals, exclude)
        assert spectrum.hopf_test(vals) == hopf or (np.isnan(hopf) and np.isnan(spectrum.hopf_test(vals)))
        assert spectrum.stability_counts(vals, "flow", exclude) == counts
        assert spectrum.is_stable(vals, "flow") is stable
    # a list and a long array take the same numbers (the long one through numpy)
    assert spectrum.hopf_test(list(vals)) == spectrum.hopf_test(vals)
    long_ = np.concatenate([vals, vals])
    assert spectrum.stability_counts(long_, "flow", 1) == _numpy_reference(long_, 1)[1]


def test_small_spectra_closed_forms():
    # lambda = -1 +- 2i, -3: sums (-2), (-4 + 2i), (-4 - 2i): product -2 * 20 = -40
    assert spectrum.hopf_test(np.array([-1 + 2j, -1 - 2j, -3])) == -40.0
    assert spectrum.hopf_test(np.array([0.5])) == 1.0
    assert spectrum.stability_counts(np.array([1e-3, -2.0, 3.0]), "flow", exclude=1) == (1, 1)
    assert spectrum.is_stable(np.array([-1.0, 0.0]), "flow") is False
    with pytest.raises(ValueError, match="where"):
        spectrum.stability_counts(np.array([1.0]), "disc")


@pytest.mark.parametrize("seed", range(30))
def test_small_critical_pair_and_index_match_numpy(seed):
    rng = np.random.default_rng(100 + seed)
    n = int(rng.integers(1, 9))
    vals = rng.normal(size=n) + 1j * rng.normal(size=n) * (seed % 3 != 0)
    if seed % 7 == 0 and n >= 2:
        vals[1] = vals[0]  # ties: the first, as argmin
    P = [(i, j) for i in range(n) for j in range(i + 1, n)]
    v = np.asarray(vals, complex)
    for where, d in (("flow", lambda i, j: np.abs(v[i] + v[j])), ("map", lambda i, j: np.abs(v[i] * v[j] - 1.0))):
        ref = P[int(np.argmin([d(i, j) for i, j in P]))] if P else None
        assert spectrum.critical_pair(vals, where) == ref
    for kind, c in (("LP", 0.0), ("LPm", 1.0), ("PD", -1.0)):
        assert spectrum.critical_index(vals, kind) == int(np.argmin(np.abs(v - c)))
    assert spectrum.critical_index(np.array([2.0, np.nan, 0.0]), "LP") == 1  # numpy's NaN rule
