"""The NS test of a one-segment cycle curve from the deflated monodromy ``P^T M P`` equals the
one from periodic QR, and the multipliers equal numpy's eigenvalues of ``M`` less the trivial one."""
import numpy as np

import bifurc
from bifurc import run
from bifurc.periodic import CycleContinuationProblem, continue_cycle
from bifurc.periodic.cycle_curves import CycleCurveProblem
from bifurc.periodic.floquet import multipliers as periodic_qr
from bifurc import spectrum


def test_one_segment_ns_multipliers_match_periodic_qr():
    m = bifurc.load_model("tor")
    found = run.find_cycle(m, {"rn": -0.6}, run.CycleStart(from_integration=1000, x0=[0.1, 0.1, 0.1]))
    br = continue_cycle(found.problem, found.orbit, "rn", lam_range=(-0.6, -0.58), direction=1)
    ns = br.points_of("NS")[0]
    prob = CycleCurveProblem(CycleContinuationProblem(found.problem, "rn", found.orbit), ns, "be", "NS")
    for shift in (0.0, 0.01, -0.02):  # at the NS point and off it (the test is then nonzero)
        u = prob.u0.copy()
        u[-1] += shift
        e = prob._eval(u, prob.lam0)
        mine = np.sort_complex(prob._nontrivial_multipliers(e))
        ref = np.sort_complex(periodic_qr(list(e["Phis"]), flow_directions=[
            prob.base.sys.f(e["X"][0], e["p"])]).multipliers)
        assert np.allclose(mine, ref, atol=1e-12)
        full = np.linalg.eigvals(e["Phis"][0])
        rest = np.sort_complex(np.delete(full, np.argmin(np.abs(full - 1.0))))
        if shift == 0.0:  # a periodic orbit only at the located point: M f = f there
            assert np.allclose(mine, rest, atol=1e-8)
        assert abs(prob._g(e) - spectrum.ns_test(ref)) < 1e-12
