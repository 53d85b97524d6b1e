"""The 'directional' gradients of the LPC, PD and NS defining functions (second derivatives of the
flow along directions, by differences of first-order variational solutions) against central
differences of g and against the exact (second-order variational) gradient; what each costs in
integrations; the last evaluation of a cycle problem reused only for the same arguments and state."""
import numpy as np
import pytest

from bifurc import load_model
from bifurc.continuation import SpecialPoint
from bifurc.periodic import (CycleContinuationProblem, CycleProblem, MultipleShooting, SingleShooting,
                             guess_from_integration, solve_cycle)
from bifurc.periodic.codim2 import CycleCurveProblem


def _problems(model, params, first, second, kind, method, transient=100):
    pr = CycleProblem(model, params)
    o = solve_cycle(pr, guess_from_integration(pr, transient=transient), method)
    assert o.converged, o.message
    base = CycleContinuationProblem(pr, first, o)
    u = np.append(o.mesh.reshape(-1), o.period)
    # any orbit will do as the "special point": g and its gradient exist everywhere
    sp = SpecialPoint(kind, u, float(pr.p[model.param_index(first)]), o.x0.copy(), pr.p.copy())
    return {g: CycleCurveProblem(base, sp, second, kind, gradient=g) for g in ("exact", "fd", "directional")}


def _row(prob, z):
    _, J, Jl = prob.residual_jacobian(z[:-1], z[-1])
    return np.append(J[-1], Jl[-1])


def _central(prob, z, h=1e-5):
    def g(zz):
        return prob._g(prob._eval(zz[:-1], zz[-1]))
    return np.array([(g(z + h * e) - g(z - h * e)) / (2 * h) for e in np.eye(len(z))])


@pytest.mark.parametrize("kind", ["LPC", "PD"])
@pytest.mark.parametrize("method", [SingleShooting(), MultipleShooting(3)])
def test_bordered_directional_gradient(kind, method):
    probs = _problems(load_model("brusselator"), {"A": 1.0, "B": 2.4}, "B", "A", kind, method)
    ex, dr = probs["exact"], probs["directional"]
    z0 = np.concatenate((ex.u0, [ex.lam0]))
    rng = np.random.default_rng(3)
    for z in (z0, z0 + 1e-3 * rng.standard_normal(len(z0))):  # on the orbit and off it
        central = _central(ex, z)
        scale = np.max(np.abs(central))
        row = _row(dr, z)
        assert np.max(np.abs(row - central)) < 1e-5 * scale
        assert np.max(np.abs(row - _row(ex, z))) < 1e-5 * scale
        np.testing.assert_allclose(dr.residual_jacobian(z[:-1], z[-1])[0], ex.residual_jacobian(z[:-1], z[-1])[0],
                                   rtol=0, atol=1e-12)  # the same residual


@pytest.mark.parametrize("method", [SingleShooting(), MultipleShooting(3)])
def test_ns_directional_gradient(method, rossler):
    probs = _problems(rossler, {"c": 2.5}, "c", "a", "NS", method)
    ex, fd, dr = probs["exact"], probs["fd"], probs["directional"]
    z0 = np.concatenate((ex.u0, [ex.lam0]))
    rng = np.random.default_rng(1)
    for z in (z0, z0 + 1e-3 * rng.standard_normal(len(z0))):
        central = _central(ex, z)
        scale = np.max(np.abs(central))
        err, err_fd = np.max(np.abs(_row(dr, z) - central)), np.max(np.abs(_row(fd, z) - central))
        assert err < 1e-5 * scale
        assert err < 0.1 * err_fd  # forward differences of g are O(h) off; these are not as far
        assert np.max(np.abs(_row(dr, z) - _row(ex, z))) < 1e-6 * scale


@pytest.mark.parametrize("kind, per_segment", [("LPC", 2), ("PD", 2), ("NS", 3)])
def test_directional_cost(kind, per_segment, rossler, count_flows):
    """Integrations per Jacobian: 1 + 1 per segment (LPC, PD: along v), 1 + (n - 1) (NS: along the
    singular vectors of the rank-(n-1) second-derivative term), against 1 + (N n + 3) of forward
    differences of g (each evaluating every segment)."""
    probs = _problems(rossler, {"c": 2.5}, "c", "a", kind, MultipleShooting(2))
    assert probs["directional"].gradient == "directional"
    assert CycleCurveProblem(probs["exact"].base, SpecialPoint(kind, probs["exact"].u0[:-1], 2.5,
                             probs["exact"].u0[:3], probs["exact"].p_fixed), "a", kind).gradient == "directional"
    z = np.concatenate((probs["exact"].u0, [probs["exact"].lam0]))
    for g, expected in (("directional", 2 * per_segment), ("fd", 2 * (1 + 2 * 3 + 3))):
        count_flows.clear()
        probs[g].residual_jacobian(z[:-1], z[-1])
        assert len(count_flows) == expected, g


def test_last_evaluation_reused_only_for_the_same_point(count_flows):
    m = load_model("brusselator")
    pr = CycleProblem(m, {"A": 1.0, "B": 2.4})
    o = solve_cycle(pr, guess_from_integration(pr, transient=100))
    prob = CycleContinuationProblem(pr, "B", o)
    u = prob.u0.copy()
    count_flows.clear()
    F1, J1, l1 = prob.residual_jacobian(u, 2.4)
    J1[0, 0] = 1e300  # callers change Jacobians in place: the remembered one is not theirs
    F2, J2, l2 = prob.residual_jacobian(u, 2.4)
    assert len(count_flows) == 1 and J2[0, 0] != 1e300
    fresh = CycleContinuationProblem(pr, "B", o)
    np.testing.assert_array_equal(J2, fresh.residual_jacobian(u, 2.4)[1])
    prob.residual_jacobian(u, 2.4 + 1e-9)  # another lam
    assert len(count_flows) == 2 + 1  # (+1: the fresh problem)
    prob.phase = (prob.phase[0], prob.phase[1] + 1e-3)  # another section: the same flows, another phase residual
    F3, J3, _ = prob.residual_jacobian(u, 2.4)
    assert len(count_flows) == 2 + 1 and F3[-1] != F2[-1]
    F3f, J3f, _ = CycleContinuationProblem(pr, "B", o, phase=prob.phase).residual_jacobian(u, 2.4)
    np.testing.assert_array_equal(F3, F3f)
    np.testing.assert_array_equal(J3, J3f)


def test_the_start_is_remembered_across_other_evaluations(count_flows):
    """Each walk of a branch begins at its start on the initial section, after the other walk's
    evaluations: that one is given again (the same numbers, no flow), also on another section (a
    branch that starts on its range's bound locates its end there once the section has moved)."""
    m = load_model("brusselator")
    pr = CycleProblem(m, {"A": 1.0, "B": 2.4})
    o = solve_cycle(pr, guess_from_integration(pr, transient=100))
    prob = CycleContinuationProblem(pr, "B", o)
    count_flows.clear()
    F1, J1, l1 = prob.residual_jacobian(prob.u0, prob.lam0)
    prob.residual_jacobian(prob.u0, prob.lam0 + 1e-3)  # the walk goes on elsewhere
    prob.phase = (prob.phase[0], prob.phase[1] + 1e-3)  # on a moved section
    F3, _, _ = prob.residual_jacobian(prob.u0, prob.lam0)
    assert len(count_flows) == 2 and F3[-1] != F1[-1]
    assert F3[-1] == CycleContinuationProblem(pr, "B", o, phase=prob.phase).residual_jacobian(prob.u0, prob.lam0)[0][-1]
    count_flows.clear()
    prob.reset()  # the next walk: back on the initial section
    F4, J4, l4 = prob.residual_jacobian(prob.u0.copy(), prob.lam0)
    assert len(count_flows) == 0
    np.testing.assert_array_equal(J4, J1)
    np.testing.assert_array_equal(F4, F1)
    np.testing.assert_array_equal(J4, CycleContinuationProblem(pr, "B", o).residual_jacobian(prob.u0, prob.lam0)[1])
