"""Curves of cycles end where their cycles collapse onto an equilibrium (bifurc.periodic.collapse).

Truth:
- the Bautin normal form (tests/cli/test_tryout_round2.BAUTIN): cycles r^2 = (c +- sqrt(c^2 + 4 mu))/2,
  their fold curve mu = -c^2/4 with r^2 = c/2, born at the Bautin point (mu, c) = (0, 0);
- the double-Hopf normal form (tests/continuation/test_double_hopf.py): the cycles r1^2 = mu1 (r2 = 0)
  have the second pair's multipliers exp((mu2 - 2 r1^2) T +- i sqrt(2) T), so their torus curve is
  mu2 = 2 mu1, born at the HH point (0, 0);
- the Bautin (GH) points of AUTO's demos tor (the origin) and plp, computed here without bifurc: the
  equilibrium, the Hopf condition on the characteristic polynomial and the first Lyapunov
  coefficient l1 = Re(<p, C(q,q,qb)> - 2 <p, B(q, A^-1 B(q,qb))> + <p, B(qb, (2 i w - A)^-1 B(q,q))>)
  / (2 w) (Kuznetsov, Elements of Applied Bifurcation Theory, 3rd ed., eq. 3.20) from sympy's
  derivatives of the model's equations, solved for l1 = 0 by scipy's fsolve.
Before, each of these curves stepped past the collapse and walked back over itself (tor's LPC curve:
131 points, both ends at (rn, be) = (-0.8448, 0); plp's: 254, both at (rho, s0) = (1.6849, 100);
the Bautin curve: 42, both at (mu, c) = (-1, 2)).
"""
import numpy as np
import sympy as sp
from scipy.optimize import fsolve

import bifurc
from bifurc import run
from bifurc.periodic.collapse import collapse_end
from bifurc.periodic.cycle_curves import continue_cycle_curve

from tests.cli.test_tryout_round2 import BAUTIN
from tests.continuation.test_double_hopf import double_hopf


def _gh_point(model, p1, p2, guess, params):
    """(x, p1, p2) of a Bautin point from the model's equations by sympy and fsolve (see module doc)."""
    xs, ps = list(model.state_symbols), list(model.param_symbols)
    F = sp.Matrix(model.equations)  # the parsed equations; every derivative below is sympy's
    n = len(xs)
    J = F.jacobian(xs)
    H = [[[sp.diff(F[k], xs[i], xs[j]) for j in range(n)] for i in range(n)] for k in range(n)]
    T = [[[[sp.diff(F[k], xs[i], xs[j], xs[l]) for l in range(n)] for j in range(n)] for i in range(n)]
         for k in range(n)]
    fF, fJ = sp.lambdify((xs, ps), F, "numpy"), sp.lambdify((xs, ps), J, "numpy")
    fH, fT = sp.lambdify((xs, ps), H, "numpy"), sp.lambdify((xs, ps), T, "numpy")
    i1, i2 = model.param_index(p1), model.param_index(p2)

    def pars(z):
        p = np.array(params, float)
        p[i1], p[i2] = z[n], z[n + 1]
        return p

    def l1_and_hopf(x, p):
        A = np.array(fJ(x, p), float)
        c = np.poly(A)  # l^n + c[1] l^(n-1) + ...
        hopf = c[1] if n == 2 else c[1] * c[2] - c[3]
        ev, V = np.linalg.eig(A)
        k = np.argmax(ev.imag)
        w, q = ev[k].imag, V[:, k]
        evT, W = np.linalg.eig(A.T)
        pv = W[:, np.argmin(np.abs(evT + 1j * w))]
        pv = pv / np.conj(np.conj(pv) @ q)  # <p, q> = conj(p) . q = 1
        Hn, Tn = np.array(fH(x, p), float), np.array(fT(x, p), float)
        B = lambda u, v: np.einsum("kij,i,j->k", Hn, u, v)
        C = lambda u, v, s: np.einsum("kijl,i,j,l->k", Tn, u, v, s)
        qb = np.conj(q)
        g = (np.conj(pv) @ C(q, q, qb) - 2 * np.conj(pv) @ B(q, np.linalg.solve(A, B(q, qb)))
             + np.conj(pv) @ B(qb, np.linalg.solve(2j * w * np.eye(n) - A, B(q, q))))
        return g.real / (2 * w), hopf

    def eqs(z):
        x, p = z[:n], pars(z)
        l1, hopf = l1_and_hopf(x, p)
        return np.concatenate([np.array(fF(x, p), float).ravel(), [hopf, l1]])
    z, info, ok, msg = fsolve(eqs, np.asarray(guess, float), xtol=1e-13, full_output=True)
    assert ok == 1, msg
    return z[:n], z[n], z[n + 1]


def _bautin_model(tmp_path):
    f = tmp_path / "bautin.toml"
    f.write_text(BAUTIN)
    return str(f)


def test_bautin_fold_curve_ends_at_the_bautin_point(tmp_path):
    res = run.continue_cycles(_bautin_model(tmp_path), "mu", (-1, 1), params={"mu": -0.1},
                              start=run.CycleStart(from_hopf=True, equilibrium=run.EquilibriumStart([0, 0, 0])),
                              second=run.SecondParameter("c", (-0.5, 2.0), "LPC"))
    cb = res.branches[-1]
    assert {cb.status.name, cb.status_backward.name} == {"HOPF", "BOUNDARY"}
    gh, = cb.points_of("GH")
    assert abs(gh.u[-1]) < 1e-8 and abs(gh.lam) < 1e-8 and gh.data["located"]
    assert np.max(np.abs(gh.state)) < 1e-8 and abs(gh.data["omega"] - 1.0) < 1e-8
    assert "GH point (mu, c)" in (cb.message if cb.status.name == "HOPF" else cb.message_backward)
    assert np.abs(cb.u[:, -1] + cb.lam ** 2 / 4).max() < 1e-8  # every row on mu = -c^2/4
    assert len(cb) <= 35 and cb.lam.min() >= -1e-8                # not past c = 0, not walked twice


def test_torus_curve_ends_at_the_double_hopf_point():
    """The cycles lie in the plane (x2, y2) = 0, where the NS curve's gradient (its completion of the
    flow direction, from a QR of [f/|f|, I]) was singular there: the curve did not start (a singular
    matrix). Both of the HH point's pairs are near the imaginary axis as the cycles collapse: the
    cycles' own is the one at their period."""
    m = double_hopf("double_hopf_ns", transformed=False)
    r = run.continue_cycles(m, "mu1", (-0.5, 0.5), params={"mu1": -0.1, "mu2": 0.2},
                            start=run.CycleStart(from_hopf=True, equilibrium=run.EquilibriumStart([0, 0, 0, 0])),
                            second=run.SecondParameter("mu2", (-0.5, 0.5), "NS"))
    ns, = r.branches[-2].points_of("NS")
    assert abs(ns.lam - 0.1) < 1e-8                               # mu1 = mu2 / 2 at mu2 = 0.2
    cb = r.branches[-1]
    assert {cb.status.name, cb.status_backward.name} == {"HOPF", "BOUNDARY"}
    assert np.abs(cb.lam - 2 * cb.u[:, -1]).max() < 1e-9          # every row on mu2 = 2 mu1
    hh, = cb.points_of("HH")
    assert abs(hh.u[-1]) < 1e-8 and abs(hh.lam) < 1e-8 and np.max(np.abs(hh.state)) < 1e-8
    assert abs(hh.data["omega"] - 1.0) < 1e-8                      # the cycles' pair, not sqrt(2)
    assert len(cb) <= 25 and cb.lam.min() >= -1e-8


def test_tor_fold_curve_ends_at_the_origins_bautin_point(tor):
    m, prob, branch = tor
    cb = continue_cycle_curve(prob, branch.points_of("LPC")[0], "be", first_range=(-0.9, -0.4),
                              second_range=(0.0, 2.0))
    assert {cb.status.name, cb.status_backward.name} == {"HOPF", "BOUNDARY"}
    assert len(cb) <= 80
    gh, = cb.points_of("GH")
    x, rn, be = _gh_point(m, "rn", "be", [0, 0, 0, gh.u[-1] + 1e-3, gh.lam - 1e-3], m.param_vector())
    assert np.max(np.abs(x)) < 1e-12
    assert abs(gh.u[-1] - rn) < 1e-7 and abs(gh.lam - be) < 1e-7, (gh.u[-1], gh.lam, rn, be)


def test_plp_fold_curve_ends_at_its_bautin_point():
    r = run.continue_cycles("plp", "rho", (0.5, 6.0), params={"rho": 2.021628},
                            start=run.CycleStart(from_hopf=True, equilibrium=run.EquilibriumStart([45.55974, 177.7987])),
                            second=run.SecondParameter("s0", (100.0, 120.0), "LPC"))
    m = bifurc.load_model("plp")
    cb = r.branches[-1]
    assert {cb.status.name, cb.status_backward.name} == {"HOPF", "BOUNDARY"}
    assert len(cb) <= 200
    gh, = cb.points_of("GH")
    x, rho, s0 = _gh_point(m, "rho", "s0", list(gh.state) + [gh.u[-1] + 1e-3, gh.lam - 1e-2], gh.params)
    assert np.allclose(gh.state, x, atol=1e-6 * (1 + np.abs(x)))
    assert abs(gh.u[-1] - rho) < 1e-7 and abs(gh.lam - s0) < 1e-6 * (1 + abs(s0)), (gh.u[-1], gh.lam, rho, s0)


def test_tor_torus_curve_from_the_run_layer_ends_at_the_zero_hopf_point():
    """The CLI's NS curve of tor (its steps and ranges): near the zero-Hopf point (rn, be) = (-0.6, 0.6)
    (closed form: tests/periodic/test_auto_demos.py) two more equilibria sit 0.01 from the origin (the
    fold of the symmetric ones), with Hopf pairs of the same period; the curve must end at the origin's
    point, not walk back to rn = -0.7 (which it did when Newton started from the mean of two x_0)."""
    r = run.continue_cycles("tor", "rn", (-0.7, -0.4), params={"rn": -0.6},
                            start=run.CycleStart(from_integration=1000, x0=[0.1, 0.1, 0.1]),
                            second=run.SecondParameter("be", (0.0, 2.0), "NS"), orbit_profiles=False)
    cb = r.branches[-1]
    assert {cb.status.name, cb.status_backward.name} == {"HOPF", "BOUNDARY"}
    zh, = cb.points_of("ZH")
    assert abs(zh.u[-1] + 0.6) < 1e-8 and abs(zh.lam - 0.6) < 1e-8 and np.max(np.abs(zh.state)) < 1e-8
    assert len(cb) <= 45


def test_a_pd_curve_never_ends_at_a_collapse():
    class Curve:  # collapse_end reads nothing else of a PD curve
        kind_name = "PD"
    assert collapse_end(Curve(), None, None) is None
