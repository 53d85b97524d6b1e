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


def test_sw_tb_boundary_is_the_grazing_curve(diagram):
    """SW/TB: the GR curve (the tracer registered for GR, bifurc.scan.boundaries); truth: one-parameter
    cycle continuations in eta_in at the points' gamma, each ending GRAZING at its own located graze."""
    from bifurc.continuation import BranchStatus, ContinuationOptions
    from bifurc.periodic import CycleProblem, cycle_from_integration
    from bifurc.periodic.continuation import CycleContinuationProblem
    from bifurc.periodic.segments import continue_cycle_adaptive
    bs = [b for b in diagram.boundaries if b["between"] == ["SW", "TB"]]
    assert bs and bs[0]["type"] == "GR", [(b["type"], b["between"], b.get("message")) for b in bs]
    P = np.array(bs[0]["points"])
    assert len(P) >= 5
    m = bifurc.load_model("vesicle")
    # two curve points well inside the swinging region (at low gamma the SW orbit's period grows without
    # bound, near its homoclinic birth: a long one-parameter branch)
    for eta, gamma in P[[int(np.argmin(np.abs(P[:, 1] - g))) for g in (1.0, 1.25)]]:
        pr = CycleProblem(m, {"eta_in": eta - 0.01, "gamma": gamma})
        orb, _ = cycle_from_integration(pr, None, 500.0)
        assert orb.winding == {"theta": 0}  # swinging below the graze
        br, _ = continue_cycle_adaptive(CycleContinuationProblem(pr, "eta_in", orb), options=ContinuationOptions(
            direction=1, lam_max=eta + 0.1, ds=0.002, ds_max=0.05, max_points=200))
        assert br.status is BranchStatus.GRAZING, br.message
        assert br.special_points[-1].data["lam_star"] == pytest.approx(eta, abs=1e-6)
