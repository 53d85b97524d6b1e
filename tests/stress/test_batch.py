"""A batch of 1000 parameter sets with one bad set: the bad one is reported, the others kept.

Truth for the kept rows: the scalar path (``backend.flow``, one run at a time) and a
quadruple-precision reference for one of them.
"""
import numpy as np
import pytest

import bifurc
from bifurc.bench.reference import quad_reference

pytestmark = pytest.mark.stress

N, BAD = 1000, 417


@pytest.fixture(scope="module")
def setup():
    model = bifurc.load_model("capsule")
    P = np.tile(model.param_vector({"eta_in": 5.0, "gamma": 0.05, "k_e": 1.0}), (N, 1))
    P[:, model.param_index("eta_in")] = np.linspace(3.0, 8.0, N)
    X0 = np.tile([0.3, 0.0, 0.0], (N, 1))
    return model, P, X0


@pytest.mark.parametrize("backend", ["heyoka", pytest.param("scipy", marks=pytest.mark.slow)])
@pytest.mark.parametrize("bad_value, why", [(0.0, "out of bounds"), (np.nan, "finite number"),
                                            (-1.0, "out of bounds")])
def test_one_bad_parameter_set(setup, backend, bad_value, why):
    model, P, X0 = setup
    P = P.copy()
    P[BAD, model.param_index("gamma")] = bad_value
    be = bifurc.get_backend(model, backend)
    T = 20.0 if backend == "heyoka" else 2.0
    X, failures = be.flow_many(X0, T, P)
    assert list(failures) == [BAD] and why in failures[BAD] and "gamma" in failures[BAD]
    assert np.all(np.isnan(X[BAD]))
    good = np.delete(np.arange(N), BAD)
    assert np.all(np.isfinite(X[good]))
    # the lanes that shared the bad set's SIMD batch, and a few others, against the scalar path
    for i in [BAD - 2, BAD - 1, BAD + 1, BAD + 2, 0, N - 1]:
        np.testing.assert_allclose(X[i], be.flow(X0[i], T, P[i]), rtol=0, atol=1e-11)
    ref = quad_reference(model, X0[BAD + 1], P[BAD + 1], T)
    np.testing.assert_allclose(X[BAD + 1], ref, rtol=0, atol=1e-11 if backend == "heyoka" else 1e-7)
