"""Cycles whose multipliers span 1e-20..1 and a fold pair close to a cusp.

Truths: Liouville's formula (a planar cycle's nontrivial multiplier is
``exp(int_0^T div f dt)``, the integral by Gauss-Legendre along the orbit) and
the cusp normal form ``x' = a + b x - x^3``, whose folds lie at
``x = -+sqrt(b/3)``, ``a = +-2 (b/3)^(3/2)``.
"""
import numpy as np
import pytest

import bifurc
from bifurc.bench.reference import liouville_exponent
from bifurc.continuation.equilibria import continue_equilibrium
from bifurc.periodic import CycleProblem, MultipleShooting, SingleShooting, cycle_from_integration

pytestmark = pytest.mark.stress

CUSP = """name = "cusp"
kind = "flow"
description = "cusp normal form"
[states]
x = 0.0
[parameters]
a = -1.0
b = 1e-2
[equations]
x = "a + b*x - x**3"
"""


@pytest.mark.parametrize("mu, method", [(1.0, SingleShooting()), (3.0, SingleShooting()),
                                        (3.5, MultipleShooting(16)), (4.0, MultipleShooting(16)),
                                        pytest.param(4.0, SingleShooting(), marks=pytest.mark.slow)])
def test_van_der_pol_multiplier_against_liouville(mu, method):
    model = bifurc.load_model("vanderpol")
    orb, _ = cycle_from_integration(CycleProblem(model, {"mu": mu}), transient=200.0, method=method)
    assert orb.converged, orb.message
    m = orb.multipliers[0]
    L = liouville_exponent(model, orb.x0, orb.period, orb.p)
    assert abs(m.imag) == 0 and m.real > 0
    assert abs(np.log(m.real) - L) < 1e-8  # relative error of the multiplier
    assert abs(orb.trivial_multiplier - 1) < 1e-8
    if mu >= 3.5:
        assert m.real < 1e-19  # the case really spans 1e-20..1


@pytest.fixture
def cusp(tmp_path):
    def load(b):
        p = tmp_path / f"cusp_{b:g}.toml".replace("-", "m")
        p.write_text(CUSP.replace("b = 1e-2", f"b = {b!r}"))
        return bifurc.load_model(p)
    return load


def _start(a0, b):
    r = np.roots([-1.0, 0.0, b, a0])
    return float(r[np.isreal(r)].real[0])


@pytest.mark.parametrize("b, a0, kw", [(1e-2, -1.0, {}), (1e-4, -1e-3, {"ds": 1e-3, "ds_max": 1e-3})])
def test_fold_pair_near_cusp(cusp, b, a0, kw):
    model = cusp(b)
    br = continue_equilibrium(model, "a", {"a": a0, "b": b}, x0=[_start(a0, b)], lam_range=(a0, -a0),
                              direction=1, **kw)
    lps = sorted(br.points_of("LP"), key=lambda sp: sp.lam)
    a_f, x_f = 2 * (b / 3) ** 1.5, np.sqrt(b / 3)
    assert len(lps) == 2
    assert lps[0].lam == pytest.approx(-a_f, rel=1e-9) and lps[1].lam == pytest.approx(a_f, rel=1e-9)
    assert lps[0].state[0] == pytest.approx(x_f, rel=1e-9) and lps[1].state[0] == pytest.approx(-x_f, rel=1e-9)


@pytest.mark.xfail(strict=True, reason="limit: with the default ds_max the continuation steps over an S-bend "
                   "smaller than one step (b = 1e-3: the folds are 2.4e-5 apart in a, 0.037 in x); det J "
                   "changes sign twice within a step and neither fold is reported")
def test_fold_pair_near_cusp_default_steps(cusp):
    b, a0 = 1e-3, -1.0
    br = continue_equilibrium(cusp(b), "a", {"a": a0, "b": b}, x0=[_start(a0, b)], lam_range=(a0, -a0),
                              direction=1)
    assert len(br.points_of("LP")) == 2
