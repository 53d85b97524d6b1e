"""Periodic orbits by orthogonal collocation (issue 11, item 2: the second discretisation).

Truth: the van der Pol period at mu = 1 (6.663286859323130, the model's reference value) and the
shooting orbit; for the FitzHugh-Nagumo canard, long scipy integrations of our own on both sides of
the located fold of cycles (the equilibrium attracts at I = 0.3241, a relaxation cycle at 0.3245).
"""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from bifurc import load_model
from bifurc.continuation import BranchStatus, ContinuationOptions
from bifurc.periodic import CycleGuess, CycleProblem, solve_cycle
from bifurc.periodic.collocation import (CollocationMesh, adapt_mesh, collocation_from_orbit,
                                         continue_cycle_collocation, solve_collocation)
from bifurc.periodic.continuation import start_at_hopf




def test_vanderpol_period_matches_shooting_and_the_known_value():
    m = load_model("vanderpol")
    pr = CycleProblem(m, {"mu": 1.0})
    o = solve_cycle(pr, CycleGuess(np.array([2.0, 0.0]), 6.66))
    cp, u = solve_collocation(collocation_from_orbit(pr, "mu", o.x0, o.period, N=40), adapt=1)
    assert abs(u[-1] - o.period) < 1e-8
    assert abs(u[-1] - 6.663286859323130) < 1e-8
    # the collocation orbit is the shooting orbit (amplitude of x: 2.0086 at mu = 1)
    x = cp.evaluate(u, np.linspace(0, 1, 2001))
    assert np.max(x[:, 0]) == pytest.approx(2.00861986, abs=1e-6)
    # coarser meshes are less accurate: the error falls like h^(2m) at the mesh points
    _, u20 = solve_collocation(collocation_from_orbit(pr, "mu", o.x0, o.period, N=20), adapt=0)
    assert abs(u20[-1] - o.period) > abs(u[-1] - o.period)


def test_mesh_adaptation_equidistributes_and_meshes_validate():
    m = load_model("vanderpol")
    pr = CycleProblem(m, {"mu": 5.0})
    o = solve_cycle(pr, CycleGuess(np.array([2.0, 0.0]), 11.6))
    assert o.converged
    cp, u = solve_collocation(collocation_from_orbit(pr, "mu", o.x0, o.period, N=40), adapt=2)
    e = cp.monitor(u) * cp.mesh.h
    assert e.max() / e.min() < 3.0  # equidistributed (uniform meshes are far from it at mu = 5)
    assert cp.mesh.h.max() / cp.mesh.h.min() > 3.0
    assert abs(u[-1] - o.period) < 1e-7
    with pytest.raises(ValueError, match="increasing"):
        CollocationMesh((0.0, 0.5, 0.4, 1.0))
    with pytest.raises(ValueError, match="m ="):
        CollocationMesh((0.0, 1.0), m=0)
    mesh, v = adapt_mesh(cp, u, N=30)
    assert mesh.N == 30 and len(v) == 30 * 4 * 2 + 1


def _amplitude(I):
    f = lambda t, z: [z[0] - z[0] ** 3 / 3 - z[1] + I, 0.08 * (z[0] + 0.7 - 0.8 * z[1])]
    s = solve_ivp(f, (0, 3000), [2.0, 0.5], rtol=1e-10, atol=1e-12, method="DOP853",
                  t_eval=np.linspace(2000, 3000, 20001))
    return float(np.ptp(s.y[0]))


@pytest.mark.slow  # ~25 s with one BLAS thread, ~150 s where threaded dense solves oversubscribe 2 shared cores
def test_collocation_traverses_the_canard_and_locates_its_fold():
    m = load_model("fitzhugh_nagumo")
    v = -np.sqrt(1 - 0.064)
    w = (v + 0.7) / 0.8
    pr, orb, ph, d = start_at_hopf(m, {"I": w - v + v ** 3 / 3}, "I", np.array([v, w]))
    cp, _ = solve_collocation(collocation_from_orbit(pr, "I", orb.x0, orb.period, N=40), adapt=0)
    br = continue_cycle_collocation(cp, options=ContinuationOptions(direction=d, lam_min=0.2, lam_max=0.34,
                                                                    ds=0.01, ds_max=0.5, max_points=300))
    assert br.status is BranchStatus.BOUNDARY and np.isclose(br.lam.max(), 0.34)
    lpc = [sp for sp in br.special_points if sp.kind == "LPC"]
    assert len(lpc) >= 1  # N = 40 may show the fold as a close cluster (1e-9 in I); shooting finds one
    assert _amplitude(0.3241) < 1e-3 and _amplitude(0.3245) > 3.0  # the fold lies between (scipy)
    assert all(0.3241 < sp.lam < 0.3245 for sp in lpc) and np.ptp([sp.lam for sp in lpc]) < 1e-7
    assert np.max(br.u[:, -1]) > 40  # through the explosion to the large relaxation cycles
    assert len(br.meta["meshes"]) > 1  # the mesh was adapted along the branch
