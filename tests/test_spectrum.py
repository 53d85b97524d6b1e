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
