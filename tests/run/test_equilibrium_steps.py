"""Step control of equilibrium runs (run.equilibria.engine_options, issue 14): the first step at
``ds_max`` and steps doubled after an easy correction take fewer points and locate the same folds.

Truth: each located fold re-solved independently by scipy's ``fsolve`` on the minimally extended
system ``f(x, eta) = 0, det f_x(x, eta) = 0`` (started from the located point), and the run with the
engine's default step control (growth 1.5, first step ``width / 200``).
"""
import numpy as np
import pytest
from scipy.optimize import fsolve

import bifurc
from bifurc import run
from bifurc.run import equilibria as run_eq

ARGS = dict(params={"gamma": 0.5, "eta_in": 1.0}, start=run.EquilibriumStart(from_integration=200.0))


def _folds(res):
    return sorted(res.branches[0].points_of("LP"), key=lambda sp: sp.lam)


def _fsolve_fold(model, sp, params):
    p = model.param_vector(params)
    k = model.param_index("eta_in")

    def F(z):
        q = p.copy()
        q[k] = z[-1]
        return np.append(model.numeric.f(z[:-1], q), np.linalg.det(model.numeric.J(z[:-1], q)))
    z, info, ier, msg = fsolve(F, np.append(sp.state, sp.lam), xtol=1e-14, full_output=True)
    assert ier == 1, msg
    return z


def test_longer_steps_locate_the_same_folds(monkeypatch):
    model = bifurc.load_model("vesicle")
    new = run.continue_equilibria(model, "eta_in", (1.0, 8.0), **ARGS)
    monkeypatch.setattr(run_eq, "engine_options", lambda steps, lo, hi, **kw: steps.engine_options(lo, hi, **kw))
    old = run.continue_equilibria(model, "eta_in", (1.0, 8.0), **ARGS)
    assert len(new.branches[0]) < len(old.branches[0])  # the point of it
    assert [sp.kind for sp in new.branches[0].special_points] == [sp.kind for sp in old.branches[0].special_points]
    folds = _folds(new)
    assert len(folds) == 2  # the S-shaped pair (eta_in ~ 4.26 and ~ 5.29): neither stepped over
    for a, b in zip(folds, _folds(old)):
        z = _fsolve_fold(model, a, {"gamma": 0.5})
        assert abs(a.lam - z[-1]) < 1e-9 and np.max(np.abs(a.state - z[:-1])) < 1e-9
        assert abs(a.lam - b.lam) < 1e-10 and np.max(np.abs(a.state - b.state)) < 1e-10


def test_a_given_first_step_is_kept():
    steps = run.Steps(ds=0.01)
    o = run_eq.engine_options(steps, 1.0, 8.0)
    assert o.ds == 0.01 and o.grow == run_eq.GROW
    o = run_eq.engine_options(run.Steps(), 1.0, 8.0)
    assert o.ds == o.ds_max == pytest.approx(7.0 / 25)
