"""A cycle sought from a guess on a model with angles and no winding: the failure says which winding
the guess's own flow suggests (bifurc.run.cycles.find_cycle).

Truth: a torqued damped pendulum th' = v, v' = I - b v - sin th rotates for I = 1.5, b = 0.5 (I > 1:
no equilibrium); its rotation advances th by 2 pi per period, measured here by scipy's solve_ivp on
the orbit found with the suggested winding.
"""
import numpy as np
from scipy.integrate import solve_ivp

from bifurc import Model, run
import sympy as sp


def _pendulum():
    th, v, I, b = sp.symbols("th v I b", real=True)
    return Model("pendulum_winding_hint", {"th": 0.0, "v": 1.0}, {"I": 1.5, "b": 0.5},
                 {"th": v, "v": I - b * v - sp.sin(th)}, angles={"th": 2 * sp.pi})


def test_a_rotation_sought_without_winding_names_the_winding_to_try():
    m = _pendulum()
    bad = run.find_cycle(m, None, run.CycleStart(guess=[0.0, 3.0, 2.1]))
    assert not bad.orbit.converged
    assert "angle state th and no winding was given" in bad.orbit.message
    assert "try the winding th=1" in bad.orbit.message
    good = run.find_cycle(m, None, run.CycleStart(guess=[0.0, 3.0, 2.1], winding={"th": 1}))
    assert good.orbit.converged
    x0, T = good.orbit.x0, good.orbit.period
    sol = solve_ivp(lambda t, y: [y[1], 1.5 - 0.5 * y[1] - np.sin(y[0])], (0, T), x0, rtol=1e-11, atol=1e-12)
    assert abs(sol.y[0, -1] - x0[0] - 2 * np.pi) < 1e-7 and abs(sol.y[1, -1] - x0[1]) < 1e-7


def test_no_hint_where_a_winding_was_given_or_nothing_winds():
    m = _pendulum()
    r = run.find_cycle(m, {"I": 0.5}, run.CycleStart(guess=[0.0, 0.1, 0.5]))  # I < 1: a stable equilibrium
    assert not r.orbit.converged and "needs one (--winding NAME=K" in r.orbit.message
    r = run.find_cycle(m, {"I": 0.5}, run.CycleStart(guess=[0.0, 0.1, 0.5], winding={"th": 1}))
    assert "no winding was given" not in r.orbit.message
