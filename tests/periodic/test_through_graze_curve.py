"""A tryout defect (third round): --through-graze followed by --curve GR. Slow (skipped unless -m slow)."""
import json

import pytest

from bifurc.cli.main import main


@pytest.mark.slow  # ~27 s CPU: the branch through the graze and the GR curve
def test_through_graze_then_gr_curve(capsys):
    """``--through-graze --second gamma --curve GR``: the branch through the graze is re-meshed to the most
    segments of either side (u of 5 columns), but the GR point was followed with the problem of the first
    side (one segment): 'bifurc: error: cannot reshape array of size 4 into shape (1,2)', exit 2."""
    assert main(["continue", "vesicle", "--cycle", "--set", "eta_in=5.8,gamma=1", "--vary", "eta_in", "--range",
                 "5.56:6.2", "--from-integration", "500", "--through-graze", "--second", "gamma", "--range",
                 "0.9998:1.0002", "--curve", "GR", "--no-progress", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    cur = d["branches"][-1]
    assert cur["kind"] == "grazing curve"
    # through the one-parameter graze at gamma = 1 (eta_in* = 5.909325, between scipy's 5.909 swinging and
    # 5.9097 tumbling orbits)
    at1 = min(cur["points"], key=lambda p: abs(p["params"]["gamma"] - 1.0))
    assert abs(at1["params"]["gamma"] - 1.0) < 1e-4
    assert 5.909 < at1["params"]["eta_in"] < 5.9097
