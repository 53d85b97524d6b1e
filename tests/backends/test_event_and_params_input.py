"""Issue 10 item 13: backend calls take parameter dicts; events take strings and plain sympy symbols.

Truth: an event's crossings are compared with the crossings of the same condition found on a
dense trajectory (independent of the event machinery) and with each other.
"""
import numpy as np
import pytest
import sympy

import bifurc
from bifurc.backends import get_backend
from bifurc.continuation import ContinuationOptions, continuation
from bifurc.continuation.equilibria import EquilibriumProblem


@pytest.mark.parametrize("backend", ["heyoka", "scipy"])
def test_flow_jacobian_takes_a_parameter_dict(backend):
    m = bifurc.load_model("brusselator")
    b = get_backend(m, backend)
    x1, J1 = b.flow_jacobian([1.0, 2.0], 1.0, {"B": 2.5})[:2]
    x2, J2 = b.flow_jacobian([1.0, 2.0], 1.0, m.param_vector({"B": 2.5}))[:2]
    assert np.allclose(x1, x2, rtol=1e-12) and np.allclose(J1, J2, rtol=1e-12)
    assert np.allclose(b.flow([1.0, 2.0], 1.0, {"B": 2.5}), x2, rtol=1e-12)


@pytest.mark.parametrize("method", ["taylor", "dop853"])
def test_events_as_string_and_plain_symbols(method):
    m = bifurc.load_model("brusselator")
    p = {"A": 1.0, "B": 3.0}
    ts = []
    for expr in ("y - 3", sympy.Symbol("y") - 3):
        tr = bifurc.integrate(m, [1.0, 1.0], 20.0, p, events=[bifurc.Event(expr, -1)], method=method)
        ts.append(tr.events[0].t)
    assert len(ts[0]) >= 2 and np.allclose(ts[0], ts[1], atol=1e-8)
    dense = bifurc.integrate(m, [1.0, 1.0], 20.0, p, t_eval=np.linspace(0, 20, 200001))
    g = dense.x[:, 1] - 3
    down = dense.t[1:][(g[:-1] > 0) & (g[1:] <= 0)]
    assert np.allclose(ts[0], down, atol=2e-4)
    with pytest.raises(ValueError, match="unknown name"):
        bifurc.integrate(m, [1.0, 1.0], 1.0, p, events=[bifurc.Event(sympy.Symbol("q"))], method=method)


def test_start_outside_lam_range_raises():
    m = bifurc.load_model("brusselator")
    prob = EquilibriumProblem(m, "B", {"A": 1.0, "B": 5.0}, [1.0, 5.0])
    with pytest.raises(ValueError, match="outside lam_range"):
        continuation(prob, options=ContinuationOptions(lam_min=0.5, lam_max=3.0))
