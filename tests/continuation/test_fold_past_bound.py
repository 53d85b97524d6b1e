"""A fold just past the range's bound (the step goes out through the bound and turns back inside):
the branch ends on the bound, and no fold is reported outside the range; a value of lam asked for
(UZ) is located exactly on it.

Truth: u^2 + lam = 0 has its fold at lam = 0 (u = 0); from (u, lam) = (1, -1) the branch reaches
lam = b < 0 at u = sqrt(-b); the vesicle's equilibria solve f = 0.
"""
import pytest

from bifurc.continuation import ContinuationOptions, continuation
from continuation.test_engine import Fold  # tests/ is importable (tests/conftest.py)


@pytest.mark.parametrize("bound", [-1e-2, -1e-3, -1e-9])
@pytest.mark.parametrize("ds", [0.3, 0.4, 0.6])
def test_a_fold_just_past_the_bound_is_not_stepped_over(bound, ds):
    # at these steps a step goes out past lam = 0 and back inside (before: an LP at lam = 0, outside
    # the range, and the branch back down to lam ~ -0.012)
    opts = ContinuationOptions(direction=1, lam_min=-2.0, lam_max=bound, ds=ds, ds_max=ds, max_points=50,
                               correct_on_bound=True)
    br = continuation(Fold(), options=opts)
    assert br.status.name == "BOUNDARY", br.message
    assert not [sp for sp in br.special_points if sp.kind == "LP"]
    assert br.lam[-1] == pytest.approx(bound, abs=1e-15)
    u = br.u[-1, 0]  # on the branch u = sqrt(-bound) (the corrector's residual: next to the fold, u's error is
    assert u > 0 and abs(u * u + bound) < 1e-10  # that residual over 2u)
    assert max(br.lam) <= bound


def test_the_fold_inside_the_range_is_still_found():
    opts = ContinuationOptions(direction=1, lam_min=-2.0, lam_max=1e-3, ds=0.5, ds_max=0.5, max_points=50,
                               correct_on_bound=True)
    br = continuation(Fold(), options=opts)
    lp, = [sp for sp in br.special_points if sp.kind == "LP"]
    assert abs(lp.lam) < 1e-10


def test_a_value_of_lam_asked_for_is_located_on_it():
    """The vesicle's branch (T1) with --at eta_in=2,3.5,7.9: each UZ exactly at its value (the root
    finder on the step's arclength put the last at 7.900000000000728), an equilibrium there."""
    import numpy as np

    from bifurc import load_model, run
    values = (2.0, 3.5, 7.9)
    res = run.continue_equilibria("vesicle", "eta_in", (1.0, 8.0), params={"gamma": 0.5, "eta_in": 1.0},
                                  start=run.EquilibriumStart(from_integration=200),
                                  steps=run.Steps(at=tuple(("eta_in", v) for v in values)))
    uz = sorted(res.branches[0].points_of("UZ"), key=lambda sp: sp.lam)
    assert [sp.lam for sp in uz] == list(values)
    m = load_model("vesicle")
    for sp in uz:
        assert np.max(np.abs(m.rhs(sp.state, dict(zip(m.param_names, sp.params))))) < 1e-10
