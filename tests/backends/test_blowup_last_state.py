"""Issue 10 item 6: an integration that blows up or leaves where the field is defined reports the
last valid time and state (not NaN), with every method.

Truth: x' = x^2, x(0) = 1 is x = 1/(1 - t) (blows up at t = 1); x' = log(x) + sqrt(y), y' = -1
from (1, 1) has y = 1 - t (sqrt undefined after t = 1).
"""
import numpy as np
import pytest

import bifurc
from bifurc.errors import IntegrationError

BLOW = """name = "blow"
kind = "flow"
[states]
x = 1.0
[parameters]
a = 1.0
[equations]
x = "a*x**2"
"""
LOGM = """name = "logm"
kind = "flow"
[states]
x = 1.0
y = 1.0
[parameters]
a = 1.0
[equations]
x = "log(x) + sqrt(y)"
y = "-a"
"""
METHODS = [("taylor", {}), ("rk4", {"h": 0.01}), ("dop853", {})]


def _model(tmp_path, text, name):
    p = tmp_path / f"{name}.toml"
    p.write_text(text)
    return bifurc.load_model(str(p))


@pytest.mark.parametrize("method,kw", METHODS)
def test_blow_up_reports_last_valid_state(tmp_path, method, kw):
    m = _model(tmp_path, BLOW, "blow")
    with pytest.raises(IntegrationError) as ei:
        bifurc.integrate(m, [1.0], 5.0, {"a": 1.0}, method=method, **kw)
    e = ei.value
    assert np.isfinite(e.t) and np.all(np.isfinite(e.state))
    # rk4's discrete solution blows up a few steps after the exact one
    assert 0.9 < e.t < (1.0 + 5 * kw["h"] if method == "rk4" else 1.0 + 1e-9)
    if method != "rk4":  # rk4's last step is of order h: compare only the adaptive methods with the exact solution
        assert abs(e.state[0] * (1 - e.t) - 1) < 1e-3 or e.state[0] > 1e6
    assert "nan" not in str(e).lower()


@pytest.mark.parametrize("method,kw", METHODS)
def test_field_undefined_reports_last_valid_state(tmp_path, method, kw):
    m = _model(tmp_path, LOGM, "logm")
    with pytest.raises(IntegrationError) as ei:
        bifurc.integrate(m, [1.0, 1.0], 5.0, {"a": 1.0}, method=method, **kw)
    e = ei.value
    assert np.isfinite(e.t) and np.all(np.isfinite(e.state))
    assert 0.9 < e.t <= 1.0 + 1e-6
    assert abs(e.state[1] - (1 - e.t)) < 1e-6
    assert "nan" not in str(e).lower()
