"""Issue 10 item 1: a cycle family continued towards its Hopf point ends there, named.

Truth: the Brusselator x' = A - (B + 1) x + x^2 y, y' = B x - x^2 y has its Hopf point at
B = 1 + A^2, equilibrium (A, B/A), frequency omega = A.
"""
import numpy as np
import pytest

from bifurc import run
from bifurc.results import Status


@pytest.mark.parametrize("A", [1.0, 1.5])
def test_family_shrinking_onto_equilibrium_ends_at_the_hopf_point(A):
    BH = 1.0 + A * A
    res = run.continue_cycles("brusselator", "B", (BH - 1.0, BH + 0.6), params={"A": A, "B": BH + 0.4},
                              start=run.CycleStart(from_integration=300.0))
    br = res.branches[-1]
    ends = {br.status, br.status_backward}
    assert Status.HOPF in ends and Status.BOUNDARY in ends
    assert not [sp for sp in br.special_points if sp.kind == "LPC"]   # no false fold at the Hopf point
    hb, = [sp for sp in br.special_points if sp.kind == "HB"]
    assert abs(hb.lam - BH) < 1e-8
    assert np.allclose(hb.state, [A, BH / A], atol=1e-7)
    assert abs(hb.data["omega"] - A) < 1e-7
    msg = br.message if br.status == Status.HOPF else br.message_backward
    assert f"B = {BH:.6g}" in msg
    assert res.failures() == []
    # no orbit of the branch lies below the Hopf point (the family is not walked a second time)
    assert np.all(br.lam >= BH - 1e-9)
