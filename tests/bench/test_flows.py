"""bifurc.bench.flows counts each heyoka integration once, by kind, and weighs them."""
import numpy as np
import pytest

import bifurc
from bifurc.backends.heyoka_backend import HAVE_HEYOKA
from bifurc.backends.registry import get_backend
from bifurc.bench import flows


@pytest.mark.skipif(not HAVE_HEYOKA, reason="heyoka not installed")
def test_counts_by_kind_and_weights():
    m = bifurc.load_model("brusselator")
    b = get_backend(m, "heyoka")
    p = m.param_vector()
    counts = flows.count_flows()
    assert flows.count_flows() is counts  # wrapping twice counts each call once
    flows.reset()
    b.flow([1.0, 1.0], 1.0, p)
    b.flow([1.0, 1.0], 1.0, p)
    b.flow_jacobian([1.0, 1.0], 1.0, p)
    assert counts == {"flow": 2, "flow_jacobian": 1, "flow_second": 0}
    assert flows.weighted() == 1 and flows.weighted(plain=0.5, first=2) == 3
    flows.reset()
    assert not any(counts.values())
    x = b.flow([1.0, 1.0], 0.5, p)  # the wrapper returns what the method returns
    assert np.allclose(x, get_backend(m, "scipy").flow([1.0, 1.0], 0.5, p, rtol=1e-12, atol=1e-12), atol=1e-9)
