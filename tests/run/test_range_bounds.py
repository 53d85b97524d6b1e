"""A --range past a parameter's own closed bound ends the branch on that bound (bifurc.run.common.within_bounds).

Truth: x' = b + c - x^2 with b >= 0 has the equilibria x = +-sqrt(b + c); its fold is at b = -c.
Before, the range -1:1 ended 7.7e-9 short of b = 0 with status DOMAIN ('parameter b = -1.2e-09 is
out of bounds'), and with the fold on the bound (c = 0) the fold was 'not located: approximate'.
"""
import numpy as np
import pytest
import sympy as sp

from bifurc import Model, run
from bifurc.model.model import Parameter


def _model(c):
    x, b = sp.symbols("x b", real=True)
    return Model(f"bounded_fold_{int(c)}", {"x": 1.0}, {"b": Parameter("b", 0.5, bounds=(0.0, 2.0))},
                 {"x": b + c - x ** 2})


def test_the_branch_ends_on_the_parameters_bound():
    r = run.continue_equilibria(_model(1.0), "b", (-1.0, 1.0), start=run.EquilibriumStart([1.2]))
    br = r.branches[0]
    assert br.status.name == "BOUNDARY" and br.status_backward.name == "BOUNDARY"
    assert br.lam.min() == 0.0 and br.lam.max() == 1.0
    k = int(np.argmin(br.lam))
    assert abs(br.u[k, 0] - 1.0) < 1e-9                         # sqrt(0 + 1), to the corrector's tolerance
    assert np.abs(br.u[:, 0] - np.sqrt(br.lam + 1.0)).max() < 1e-9


def test_a_fold_on_the_bound_is_located_there():
    r = run.continue_equilibria(_model(0.0), "b", (-1.0, 1.0), start=run.EquilibriumStart([0.7]))
    lp, = r.branches[0].points_of("LP")
    assert lp.lam == 0.0 and abs(lp.state[0]) < 1e-8 and lp.data["located"]


def test_a_range_wholly_outside_the_bounds_is_refused():
    """The first parameter's range always holds its start; a second parameter's need not."""
    from bifurc.run.common import within_bounds
    with pytest.raises(ValueError, match=r"--range -3:-1 of b: outside the parameter's bounds \[0, 2\]"):
        within_bounds(_model(1.0), "b", (-3.0, -1.0))
    assert within_bounds(_model(1.0), "b", (-3.0, 0.5)) == (0.0, 0.5)
    assert within_bounds(_model(1.0), "b", (0.5, 7.0)) == (0.5, 2.0)
