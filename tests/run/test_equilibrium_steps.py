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
    # from beside the located point (from the point itself fsolve may find nothing left to improve)
    z, info, ier, msg = fsolve(F, np.append(sp.state, sp.lam) + 1e-6, xtol=1e-14, full_output=True)
    assert ier == 1, msg
    return z


def test_longer_steps_locate_the_same_folds(monkeypatch):
    model = bifurc.load_model("vesicle")
    new = run.continue_equilibria(model, "eta_in", (1.0, 8.0), **ARGS)
    monkeypatch.setattr(run_eq, "engine_options",
                        lambda steps, lo, hi, flow_branch=False, **kw: steps.engine_options(lo, hi, **kw))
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
    o = run_eq.engine_options(run.Steps(), 1.0, 8.0, flow_branch=True)
    assert o.ds == o.ds_max == pytest.approx(7.0 * run_eq.BRANCH_DS_MAX)
    o = run_eq.engine_options(run.Steps(ds_max=0.1), 1.0, 8.0, flow_branch=True)
    assert o.ds_max == 0.1  # a given ds_max is kept


def _branch(model, vary, lam_range, params, guess, steps=run.Steps()):
    return run.continue_equilibria(model, vary, lam_range, params=params, start=run.EquilibriumStart(guess=guess),
                                   steps=steps).branches[0]


def test_branches_of_flows_at_a_tenth_of_the_range_find_the_closed_forms_special_points():
    """continue_equilibria's branches of a flow step up to a tenth of their range by default
    (run.equilibria.BRANCH_DS_MAX): every special point of models with closed forms is still found
    where those put it, with fewer points than at a 25th of the range (the default before)."""
    import sympy as sp_
    x, y, b1, b2 = sp_.symbols("x y b1 b2", real=True)
    cusp = bifurc.Model("cusp", {"x": 1.0}, {"b1": 0.0, "b2": 1.0}, {"x": b1 + b2 * x - x ** 3})
    rr = x ** 2 + y ** 2
    bautin = bifurc.Model("bautin", {"x": 0.0, "y": 0.0}, {"b1": -0.5, "b2": -1.0},
                          {"x": b1 * x - y + x * (b2 * rr - rr ** 2), "y": x + b1 * y + y * (b2 * rr - rr ** 2)})
    sigma, beta = 10.0, 8.0 / 3.0
    rho_h = sigma * (sigma + beta + 3) / (sigma - beta - 1)  # Lorenz's Hopf points on C+-
    c_eq = np.sqrt(beta)  # C+- at rho = 2: x = y = sqrt(beta (rho - 1)), z = rho - 1
    cases = [  # model, vary, range, params, guess, [(kind, parameter value)] in order along the branch
        (cusp, "b1", (-1.0, 1.0), {"b1": 0.0, "b2": 1.0}, [1.0], [("LP", 2 / 3 ** 1.5), ("LP", -2 / 3 ** 1.5)]),
        (bautin, "b1", (-1.0, 1.0), {"b1": -0.5, "b2": -1.0}, [0.0, 0.0], [("HB", 0.0)]),
        ("vanderpol", "mu", (-1.0, 1.0), {"mu": -1.0}, [0.0, 0.0], [("HB", 0.0)]),
        ("brusselator", "B", (0.5, 4.0), {"A": 1.0, "B": 1.0}, [1.0, 1.0], [("HB", 2.0)]),  # B = 1 + A^2
        ("lorenz", "rho", (0.5, 30.0), {"rho": 2.0}, [c_eq, c_eq, 1.0], [("HB", rho_h), ("BP", 1.0), ("HB", rho_h)]),
    ]
    for model, vary, rng, params, guess, want in cases:
        new = _branch(model, vary, rng, params, guess)
        old = _branch(model, vary, rng, params, guess, run.Steps(ds_max=(rng[1] - rng[0]) / 25))
        got = [(sp.kind, sp.lam) for sp in new.special_points if sp.kind != "EP"]
        assert [k for k, _ in got] == [k for k, _ in want], (model, got)
        for (_, lam), (_, truth) in zip(got, want):
            assert abs(lam - truth) < 1e-9, (model, lam, truth)
        assert len(new) < len(old), model
        assert not new.warnings, (model, new.warnings)
