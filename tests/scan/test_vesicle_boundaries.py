"""The issue's acceptance test: the vesicle's TT/SW boundary is its Hopf curve, TT/TB its fold curve.

Truth: at a point's gamma, an independent one-parameter continuation in eta_in locates the
Hopf (LP) point; the traced boundary must pass within 1e-6 of it.
"""
import numpy as np
import pytest

import bifurc
from bifurc.continuation import continue_equilibrium
from bifurc.scan.classify import ClassifyOptions
from bifurc.scan.phase_diagram import PhaseDiagramOptions, phase_diagram


@pytest.fixture(scope="module")
def diagram():
    o = PhaseDiagramOptions(resolution=5, coarse=3, classify=ClassifyOptions(transient=300.0, T=400.0))
    return phase_diagram("vesicle", None, "eta_in", (4.6, 6.6), "gamma", (0.3, 1.5), options=o)


def _one_parameter(kind, gamma):
    m = bifurc.load_model("vesicle")
    b = continue_equilibrium(m, "eta_in", {"eta_in": 1.0, "gamma": gamma}, x0=[0.33, 0.5],
                             lam_range=(0.5, 12), ds_max=0.5)
    return [p.lam for p in b.points_of(kind)]


@pytest.mark.parametrize("pair, kind", [(["SW", "TT"], "HB"), (["TB", "TT"], "LP")])
def test_boundary_is_the_bifurcation_curve(diagram, pair, kind):
    bs = [b for b in diagram.boundaries if b["between"] == pair]
    assert bs and bs[0]["type"] == kind, [(b["type"], b["between"]) for b in diagram.boundaries]
    P = np.array(bs[0]["points"])
    assert len(P) >= 5
    for eta, gamma in P[[1, len(P) // 2, -2]]:
        etas = _one_parameter(kind, gamma)
        assert min(abs(e - eta) for e in etas) < 1e-6
