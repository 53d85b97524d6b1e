"""Damped Newton: quadratic convergence on closed forms, statuses, validated options."""
import numpy as np
import pytest

from bifurc.errors import IntegrationError
from bifurc.newton import NewtonOptions, NewtonStatus, newton


def test_converges_quadratically_to_closed_form():
    F = lambda x: np.array([x[0] ** 2 - 2, x[1] - x[0] ** 3])
    J = lambda x: np.array([[2 * x[0], 0], [-3 * x[0] ** 2, 1]])
    r = newton(F, J, [1.0, 0.0])
    assert r.converged and r.residual <= 1e-11
    np.testing.assert_allclose(r.x, [2**0.5, 2**1.5], rtol=1e-14)
    h = [e for e in r.history if e > 1e-14]
    # quadratic: e_{k+1} ~ C e_k^2 once close
    assert h[-1] < 10 * h[-2] ** 2 * 10


def test_start_at_solution_and_singular_and_domain():
    r = newton(lambda x: x - 1, lambda x: np.eye(1), [1.0])
    assert r.converged and r.iterations == 0
    r = newton(lambda x: np.array([x[0] ** 2 + 1]), lambda x: np.array([[0.0]]), [0.0])
    assert r.status is NewtonStatus.SINGULAR

    def bad(x):
        raise IntegrationError("left the domain")
    r = newton(bad, lambda x: np.eye(1), [0.0])
    assert r.status is NewtonStatus.DOMAIN and not r.converged


def test_no_real_root_does_not_converge():
    r = newton(lambda x: np.array([x[0] ** 2 + 1]), lambda x: np.array([[2 * x[0]]]), [0.5],
               NewtonOptions(max_iter=30))
    assert not r.converged and r.status in (NewtonStatus.NO_DESCENT, NewtonStatus.MAX_ITERATIONS)


@pytest.mark.parametrize("kw,msg", [({"tol": -1}, "tol"), ({"max_iter": 0}, "max_iter"),
                                    ({"step_tol": float("nan")}, "step_tol")])
def test_options_validated(kw, msg):
    with pytest.raises(ValueError, match=msg):
        NewtonOptions(**kw)


def test_the_small_array_checks_are_numpys():
    # newton's Python-float paths for small arrays give np.isfinite(v).all() and np.abs(v).max()
    from bifurc.newton import _amax, _finite
    rng = np.random.default_rng(3)
    for shape in ((0,), (1,), (3,), (4, 4), (8, 8), (65,), (9, 9)):
        v = rng.normal(size=shape) * 10.0 ** rng.integers(-300, 300, size=shape)
        assert _finite(v) and _amax(v) == (np.abs(v).max() if v.size else 0.0)
        if v.size:
            for bad in (np.nan, np.inf, -np.inf):
                w = v.copy()
                w.flat[rng.integers(v.size)] = bad
                assert not _finite(w)
    assert not _finite(np.array([1.0, complex(np.inf, 0.0)])) and _finite(np.array([1 + 2j]))
