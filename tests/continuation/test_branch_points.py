"""Branch points located exactly, whatever the step (issue 8, item 6).

Truth: f(x, l) = (x - l^2) [(x - 1 + l) + 0.3 (x - l^2)] has the branches x = l^2 and
x = (1 - l + 0.3 l^2)/1.3, crossing transversally where l^2 = 1 - l: l* = (sqrt 5 - 1)/2,
x* = l*^2 (a transcritical branch point on a non-trivial branch). The same as a map
x -> x + f(x, l).
"""
import math

import numpy as np
import pytest
import sympy as sp

import bifurc
from bifurc import Model
from bifurc.continuation import ContinuationOptions, continuation, continue_equilibrium, switch_branch
from bifurc.maps import MapFixedPointProblem

L_BP = (math.sqrt(5) - 1) / 2


def _f():
    x, l = sp.symbols("x l", real=True)
    return (x - l ** 2) * ((x - 1 + l) + sp.Rational(3, 10) * (x - l ** 2))


@pytest.mark.parametrize("ds", [0.0037, 0.005, 0.01, 0.02, 0.05])
def test_transcritical_branch_point_located_to_1e10_whatever_the_step(ds):
    m = Model("tc_bp", {"x": 0.01}, {"l": 0.1}, {"x": _f()})
    b = continue_equilibrium(m, "l", {"l": 0.1}, x0=[0.01], lam_range=(0, 1), ds=ds)
    bps = b.points_of("BP")
    assert len(bps) == 1
    assert bps[0].lam == pytest.approx(L_BP, abs=1e-10)
    assert bps[0].state[0] == pytest.approx(L_BP ** 2, abs=1e-10)
    assert bps[0].data["located"] and bps[0].data["refined"]


def test_switch_at_the_refined_branch_point():
    m = Model("tc_bp", {"x": 0.01}, {"l": 0.1}, {"x": _f()})
    b = continue_equilibrium(m, "l", {"l": 0.1}, x0=[0.01], lam_range=(0, 1), ds=0.02)
    bp, = b.points_of("BP")
    from bifurc.continuation import EquilibriumProblem
    other = switch_branch(EquilibriumProblem(m, "l", {"l": bp.lam}, bp.state), bp,
                          options=ContinuationOptions(ds=0.01, max_points=20, lam_min=0, lam_max=1))
    l = other.lam
    far = np.abs(l - L_BP) > 1e-3
    assert far.sum() > 5
    assert np.allclose(other.u[far, 0], (1 - l[far] + 0.3 * l[far] ** 2) / 1.3, atol=1e-9)


def test_map_branch_point_located_exactly(tmp_path):
    f = tmp_path / "tc_map.toml"
    f.write_text('name = "tc_map"\nkind = "map"\n[states]\nx = 0.01\n[parameters]\nl = 0.1\n'
                 '[equations]\nx = "x + (x - l**2)*((x - 1 + l) + 0.3*(x - l**2))"\n')
    m = bifurc.load_model(str(f))
    for ds in (0.005, 0.02):
        br = continuation(MapFixedPointProblem(m, "l", {"l": 0.1}, [0.01]),
                          options=ContinuationOptions(ds=ds, lam_min=0, lam_max=1))
        bps = [s for s in br.special_points if s.kind == "BP"]
        assert len(bps) == 1 and bps[0].lam == pytest.approx(L_BP, abs=1e-10)
