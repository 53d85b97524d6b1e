"""Periodic-QR Floquet multipliers against products with known eigenvalues and closed forms."""
import numpy as np
import pytest

from bifurc.periodic.floquet import multipliers, multipliers_from_monodromy


def _chain(D, N, rng):
    """Factors A_k = S_{k+1} D^(1/N) S_k^{-1} whose product is S_0 D S_0^{-1} (eigenvalues known)."""
    from scipy.linalg import fractional_matrix_power
    Dr = np.real(fractional_matrix_power(D, 1.0 / N))
    S = [rng.normal(size=D.shape) for _ in range(N)]
    S.append(S[0])
    return [S[k + 1] @ Dr @ np.linalg.inv(S[k]) for k in range(N)], S[0]


def _block_diag(lam_real, pairs):
    n = len(lam_real) + 2 * len(pairs)
    D = np.zeros((n, n))
    for i, l in enumerate(lam_real):
        D[i, i] = l
    k = len(lam_real)
    for r, a in pairs:
        D[k:k + 2, k:k + 2] = r * np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
        k += 2
    return D


@pytest.mark.parametrize("N", [1, 5, 16])
def test_spread_of_twelve_orders_with_a_complex_pair(N):
    rng = np.random.default_rng(N)
    D = _block_diag([1.0, 1e-11, 3e-6], [(0.5, 0.3)])
    A, S0 = _chain(D, N, rng)
    res = multipliers(A, S0[:, 0])  # S0[:, 0] is the eigenvector of eigenvalue 1: the "flow" direction
    assert res.trivial == pytest.approx(1.0, abs=1e-10)
    mu = res.multipliers
    assert len(mu) == 4
    pair = mu[np.abs(mu) > 0.1]
    assert np.sort_complex(pair) == pytest.approx(np.sort_complex(0.5 * np.exp([-0.3j, 0.3j])), abs=1e-12)
    small = np.sort(np.abs(mu[np.abs(mu) < 0.1]))
    if N > 1:  # the requirement: modulus ~1e-11 correct to 1e-3 relative (we get far better)
        assert small[0] == pytest.approx(1e-11, rel=1e-6)
        assert small[1] == pytest.approx(3e-6, rel=1e-9)
    else:
        assert small[0] == pytest.approx(1e-11, rel=1e-3)


def test_extreme_spread_beats_the_multiplied_monodromy():
    rng = np.random.default_rng(7)
    D = _block_diag([1.0, 0.7, 1e-40], [])
    A, S0 = _chain(D, 10, rng)
    res = multipliers(A, S0[:, 0])
    assert np.abs(res.multipliers) == pytest.approx([0.7, 1e-40], rel=1e-8)
    M = np.eye(3)
    for a in A:
        M = a @ M
    plain = multipliers_from_monodromy(M, S0[:, 0])
    assert plain.multipliers[0] == pytest.approx(0.7, rel=1e-8)
    assert abs(plain.multipliers[1]) > 1e-30  # rounding swamps it: why the periodic QR exists


def test_without_flow_direction_all_multipliers_and_jordan_fold():
    # A fold of cycles: multiplier 1 twice (a Jordan block); the trivial one is the flow's.
    M = np.array([[1.0, 1.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.2]])
    res = multipliers([M])
    assert np.sort(np.abs(res.multipliers)) == pytest.approx([0.2, 1.0, 1.0], abs=1e-7)
    assert np.isnan(res.trivial)
    res = multipliers([M], flow_direction=[1.0, 0.0, 0.0])
    assert res.trivial == pytest.approx(1.0, abs=1e-15)
    assert np.abs(res.multipliers) == pytest.approx([1.0, 0.2], abs=1e-12)


def test_bad_factors():
    with pytest.raises(ValueError, match="expected at least one"):
        multipliers([])
    with pytest.raises(ValueError, match="equal square"):
        multipliers([np.eye(2), np.eye(3)])
    with pytest.raises(ValueError, match="non-finite"):
        multipliers([np.full((2, 2), np.nan)])


def test_exact_deflation_at_every_segment_on_a_repelling_orbit():
    """Multiplier 1e12 beside the trivial 1: propagating the flow direction through the factors drifts
    towards the unstable direction; giving f at every segment start keeps the split exact."""
    rng = np.random.default_rng(3)
    N = 12
    D = _block_diag([1.0, 1e12, 1e-9], [])
    A, _ = _chain(D, N, rng)
    # rebuild the chain keeping its S_k: the flow direction at segment k is S_k[:, 0]
    from scipy.linalg import fractional_matrix_power
    Dr = np.real(fractional_matrix_power(D, 1.0 / N))
    S = [rng.normal(size=(3, 3)) for _ in range(N)]
    S.append(S[0])
    A = [S[k + 1] @ Dr @ np.linalg.inv(S[k]) for k in range(N)]
    exact = multipliers(A, flow_directions=[S[k][:, 0] for k in range(N)])
    assert exact.trivial == pytest.approx(1.0, rel=1e-9)
    assert np.abs(exact.multipliers) == pytest.approx([1e12, 1e-9], rel=1e-8)
    with pytest.raises(ValueError, match="flow_directions"):
        multipliers(A, flow_directions=[S[0][:, 0]])


def test_one_factor_by_its_eigenvalues_also_where_the_unshifted_iteration_stalls():
    """Single shooting's one monodromy: multipliers 0.6 and -0.6 (equal modulus, real) beside the trivial
    1, which the unshifted periodic iteration never separates; known to rounding, no sweeps."""
    rng = np.random.default_rng(11)
    D = _block_diag([1.0, 0.6, -0.6, 1e-9], [])
    A, S0 = _chain(D, 1, rng)
    res = multipliers(A, flow_directions=[S0[:, 0]])
    assert res.sweeps == 0 and res.converged and res.method == "eig (1 factor)"
    assert res.trivial == pytest.approx(1.0, abs=1e-12)
    assert np.sort(res.multipliers.real) == pytest.approx([-0.6, 1e-9, 0.6], abs=1e-12)
    assert np.all(res.multipliers.imag == 0)


@pytest.mark.parametrize("n", [2, 3, 5])
def test_one_factor_fast_path_is_the_general_path_bit_for_bit_and_exact_on_a_known_spectrum(n):
    """The single-factor path (single shooting, every point of a cycle branch) against the general
    one, reached with the factor as nested lists (not an ndarray): equal numbers; and both against a
    monodromy S D S^-1 with the flow direction S e_0 (trivial 1, the rest D's, a complex pair)."""
    rng = np.random.default_rng(20 + n)
    lam = [1.0] + ([0.3] if n == 2 else [0.5, -0.2] if n == 3 else [2.0, 1e-7])
    pairs = [] if n <= 3 else [(0.8, 1.1)]
    D = _block_diag(lam, pairs)
    A, S0 = _chain(D, 1, rng)
    fast = multipliers(A, flow_directions=[S0[:, 0]])
    slow = multipliers([A[0].tolist()], flow_directions=[S0[:, 0].tolist()])
    assert fast.multipliers.tobytes() == slow.multipliers.tobytes()
    assert fast.trivial == slow.trivial and fast.method == slow.method == "eig (1 factor)"
    assert fast.trivial == pytest.approx(1.0, abs=1e-12)
    want = np.sort_complex(np.array(lam[1:] + [r * np.exp(s * 1j * a) for r, a in pairs for s in (1, -1)]))
    assert np.sort_complex(fast.multipliers) == pytest.approx(want, abs=1e-11)
    assert list(np.abs(fast.multipliers)) == sorted(np.abs(fast.multipliers), reverse=True)
    for _ in range(20):  # random monodromies: the same numbers whatever the spectrum
        M, v = rng.normal(size=(n, n)), rng.normal(size=n)
        a, b = multipliers([M], flow_directions=[v]), multipliers([M.tolist()], flow_directions=[v.tolist()])
        assert a.multipliers.tobytes() == b.multipliers.tobytes() and a.trivial == b.trivial


def test_one_factor_fast_path_leaves_bad_input_to_the_general_checks():
    with pytest.raises(ValueError, match="non-finite"):
        multipliers([np.full((3, 3), np.nan)], flow_directions=[np.ones(3)])
    with pytest.raises(ValueError, match="flow direction is zero"):
        multipliers([np.eye(3)], flow_directions=[np.zeros(3)])
    with pytest.raises(ValueError, match="flow_directions"):
        multipliers([np.eye(3)], flow_directions=[np.ones(2)])
