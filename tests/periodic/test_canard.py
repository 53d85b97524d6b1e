"""The FitzHugh-Nagumo canard explosion traversed by adapted multiple shooting (issue 11, item 2).

Truth: long scipy integrations of our own on both sides of the fold of cycles: at I = 0.32415 the
attractor is the equilibrium, at I = 0.3242 a relaxation cycle of amplitude ~3.6 in v.
"""
import numpy as np
from scipy.integrate import solve_ivp

from bifurc import load_model
from bifurc.continuation import BranchStatus, ContinuationOptions
from bifurc.periodic.continuation import CycleContinuationProblem, start_at_hopf
from bifurc.periodic.segments import continue_cycle_adaptive




def _amplitude(I):
    f = lambda t, z: [z[0] - z[0] ** 3 / 3 - z[1] + I, 0.08 * (z[0] + 0.7 - 0.8 * z[1])]
    s = solve_ivp(f, (0, 3000), [2.0, 0.5], rtol=1e-10, atol=1e-12, method="DOP853",
                  t_eval=np.linspace(2000, 3000, 20001))
    return float(np.ptp(s.y[0]))


def test_fitzhugh_nagumo_family_goes_through_the_canard_explosion():
    m = load_model("fitzhugh_nagumo")
    v = -np.sqrt(1 - 0.064)  # Hopf: trace 1 - v^2 - 0.064 = 0
    w = (v + 0.7) / 0.8
    pr, orb, ph, d = start_at_hopf(m, {"I": w - v + v ** 3 / 3}, "I", np.array([v, w]))
    prob = CycleContinuationProblem(pr, "I", orb, ph)
    br, fin = continue_cycle_adaptive(prob, options=ContinuationOptions(direction=d, lam_min=0.2, lam_max=0.34,
                                                                        ds=0.01, ds_max=0.5, max_points=220))
    # single shooting stopped here: "corrector failed at the minimum step at I = 0.3241789872"
    assert br.status is BranchStatus.BOUNDARY and br.lam[-1 if br.lam[-1] > 0.33 else 0] > 0.339
    assert max(br.meta["segments"]) > 4
    lpc = [sp for sp in br.special_points if sp.kind == "LPC"]
    assert len(lpc) == 1
    assert _amplitude(0.32415) < 1e-3 and _amplitude(0.3242) > 3.0  # the fold lies between
    assert 0.32415 < lpc[0].lam < 0.3242
    assert br.u[-1, -1] > 40  # large relaxation cycles at the end
