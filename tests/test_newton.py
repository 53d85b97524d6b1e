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


def _rows_of(F, J):
    return lambda x: (F(np.array(x)).tolist(), J(np.array(x)).tolist())


@pytest.mark.filterwarnings("ignore::RuntimeWarning")  # the undamped arctan case overflows, as it should
@pytest.mark.parametrize("options", [NewtonOptions(), NewtonOptions(max_halvings=0), NewtonOptions(damping=False),
                                     NewtonOptions(max_iter=3), NewtonOptions(noise=1e-6, tol=1e-14)])
def test_newton_rows_takes_newtons_steps(options):
    from bifurc.newton import newton_rows
    cases = [  # (F, J, x0): a closed-form root, one without a real root, a singular start, a far start
        (lambda x: np.array([x[0] ** 2 - 2, x[1] - x[0] ** 3]),
         lambda x: np.array([[2 * x[0], 0.0], [-3 * x[0] ** 2, 1.0]]), [1.0, 0.0]),
        (lambda x: np.array([x[0] ** 2 + 1]), lambda x: np.array([[2 * x[0]]]), [0.5]),
        (lambda x: np.array([x[0] ** 2 + 1]), lambda x: np.array([[0.0]]), [0.0]),
        (lambda x: np.array([np.arctan(x[0]), x[1] + x[0]]), lambda x: np.array([[1 / (1 + x[0] ** 2), 0.0],
                                                                               [1.0, 1.0]]), [1.5, 0.0]),
        (lambda x: np.array([x[0] - 1.0, x[1] - 2.0, x[0] * x[2]]),
         lambda x: np.array([[1.0, 0, 0], [0, 1.0, 0], [x[2], 0, x[0]]]), [3.0, 1.0, 1.0]),
    ]
    for F, J, x0 in cases:
        a = newton(F, J, x0, options)
        b = newton_rows(_rows_of(F, J), x0, options)
        assert (a.status, a.iterations, len(a.history)) == (b.status, b.iterations, len(b.history))
        assert np.allclose(a.x, b.x, rtol=1e-13, atol=1e-15)
        assert np.allclose(a.history, b.history, rtol=1e-10, atol=1e-15)
        assert (a.jacobian is None) == (b.jacobian is None)
        if a.jacobian is not None:
            assert np.allclose(a.jacobian, b.jacobian, rtol=1e-13, atol=1e-15)
    r = newton_rows(_rows_of(*cases[0][:2]), [1.0, 0.0])
    assert r.converged and np.allclose(r.x, [2 ** 0.5, 2 ** 1.5], rtol=1e-14)  # the closed form


def test_newton_rows_statuses():
    from bifurc.newton import newton_rows

    def bad(x):
        raise IntegrationError("left the domain")
    assert newton_rows(bad, [0.0]).status is NewtonStatus.DOMAIN
    assert newton_rows(lambda x: ([float("nan")], [[1.0]]), [0.0]).status is NewtonStatus.NOT_FINITE
    r = newton_rows(lambda x: ([x[0] - 1.0], [[1.0]]), [1.0])
    assert r.converged and r.iterations == 0 and isinstance(r.x, np.ndarray) and r.jacobian.shape == (1, 1)


def test_a_residual_whose_own_linear_system_is_singular():
    """A residual that raises LinAlgError (a bordered defining system at a point of higher
    codimension) ends the solve as SINGULAR at the start and halves the step in the line search:
    x^2 = 4 from x = 1, its residual undefined at x = 2.5, where the full Newton step lands."""
    from bifurc.newton import newton_rows

    def fj(x):
        if abs(x[0] - 2.5) < 1e-12:
            raise np.linalg.LinAlgError("Singular matrix")
        return np.array([x[0] ** 2 - 4.0]), np.array([[2.0 * x[0]]])

    r = newton(None, None, [1.0], fun_jac=fj)
    assert r.converged and abs(r.x[0] - 2.0) < 1e-12
    r = newton(None, None, [2.5], fun_jac=fj)
    assert r.status is NewtonStatus.SINGULAR and r.residual == np.inf

    def fj_rows(x):
        F, J = fj(x)
        return F.tolist(), J.tolist()
    r = newton_rows(fj_rows, [1.0])
    assert r.converged and abs(r.x[0] - 2.0) < 1e-12
    assert newton_rows(fj_rows, [2.5]).status is NewtonStatus.SINGULAR
