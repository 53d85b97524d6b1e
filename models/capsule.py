"""Microcapsule in simple shear flow (Noguchi, Phys. Rev. E 81, 061920 (2010)).

State ``(alpha, theta, phi)``: Taylor deformation, inclination angle and
membrane phase angle; theta and phi have period pi. Time is in shear units
``s = gamma_dot * t``. Equations exactly as pinned down in the project's
MODEL.md (bending force with the corrected sign and odd extension, the F_3
term, membrane viscosity eta_mb refused without f3).

Known values (MODEL.md, "Checks"): k_e = 0 saddle-node of tank-treading at
eta_c = 5.27 (B = 1 at alpha_0); bending barrier F_cv(0) - F_cv(alpha_0) =
0.919; at k_e = 1, gamma = 1.2 the TT/SW boundary at eta_in = 5.7484.

The model is invariant under (alpha, theta, phi) -> (-alpha, theta + pi/2,
phi + pi/2); trajectories do not cross the polar singularity alpha = 0.
"""
import math

from bifurc.model import DomainConstraint, Model, Parameter

REFERENCE = ("H. Noguchi, Dynamic modes of microcapsules in steady shear flow: effects of bending "
             "and shear elasticities, Phys. Rev. E 81, 061920 (2010)")

CONSTANTS = {"Vstar": 0.9, "alpha_max": 0.356, "alpha_0": 0.325, "alpha_c": 0.39}


def _f3_check(values):
    if values["eta_mb"] != 0 and not math.isfinite(values["f3"]):
        return (f"eta_mb = {values['eta_mb']} needs f3 (the membrane shear-stress integral, which "
                "the paper does not give): supply f3=..., or set eta_mb = 0")
    return None


def parameters(kinds=("eta_in", "gamma", "k_e", "k3", "eta_mb", "f3")):
    table = {
        "eta_in": Parameter("eta_in", 5.0, bounds=(0.0, None), description="inner viscosity ratio"),
        "gamma": Parameter("gamma", 1.0, bounds=(0.0, None), strict=(True, False),
                           description="reduced shear rate gamma* (> 0)"),
        "k_e": Parameter("k_e", 1.0, bounds=(0.0, None), description="shear elasticity / bending"),
        "k3": Parameter("k3", 0.0, description="cubic shear-elastic coefficient"),
        "eta_mb": Parameter("eta_mb", 0.0, bounds=(0.0, None), description="membrane viscosity"),
        "f3": Parameter("f3", float("nan"), description="membrane-viscosity factor (needed iff eta_mb != 0)"),
    }
    return {k: table[k] for k in kinds}


def equations(alpha, theta, phi, eta_in, gamma, k_e, k3, eta_mb, f3, c):
    """The capsule's (dalpha, dtheta, dphi) and energies as sympy expressions.

    ``c`` maps constant names to their symbols. ``alpha`` may be a number
    (the fixed-shape reduction).
    """
    import sympy as sp  # here, not at the top: loading a cached model needs no sympy
    Vs, amax, a0, ac = c["Vstar"], c["alpha_max"], c["alpha_0"], c["alpha_c"]
    aa = sp.Abs(alpha)
    D = 32 + 23 * eta_in + 16 * eta_mb
    A0 = 45 / (8 * sp.pi * D * Vs)
    A1 = 30 / D
    f0 = (1 - alpha**2) / (1 + alpha**2)
    f1 = 2 * alpha / (1 - alpha**2)
    # alpha_c is a symbol so that sympy keeps exp(124*(|a| - 0.39)) from becoming 1e-21*exp(124 a).
    f2 = sp.Rational(3185, 10000) + sp.Rational(3, 5) * alpha**2 + 14 * alpha**6 + sp.exp(124 * (aa - ac))
    c0 = 3 * f2 / (8 * sp.pi * f1 * Vs)
    # Bending force -dF_cv/dalpha: the printed fit for alpha >= 0, extended as an odd function.
    Fcv_force = 30 * alpha - 820 * alpha**5 + sp.sign(alpha) * sp.Rational(17, 10) * (1 / sp.sqrt(amax) - 1 / sp.sqrt(amax - aa))
    F_cv = (-15 * aa**2 + sp.Rational(820, 6) * aa**6 - sp.Rational(34, 10) * sp.sqrt(amax - aa)
            - sp.Rational(17, 10) * aa / sp.sqrt(amax) + sp.Rational(34, 10) * sp.sqrt(amax))
    a_ = sp.Symbol("_a_dummy", real=True)
    p_ = sp.Symbol("_p_dummy", real=True)
    # F_mu = k_e/2 ((a - a0)^2 cos^2 phi + (a + a0)^2 sin^2 phi) and
    # F_3 = k_e k3/3 ((a - a0)^3 cos^2 phi - (a + a0)^3 sin^2 phi), written with
    # cos^2 = (1 + cos 2phi)/2, sin^2 = (1 - cos 2phi)/2 (exactly equal): the derivatives
    # are then a few terms, and the compiled Taylor integrator ~1.5x cheaper per step.
    c2 = sp.cos(2 * p_)
    F_mu = k_e / 2 * (a_**2 + a0**2 - 2 * a_ * a0 * c2)
    F_3 = k_e * k3 / 6 * (((a_ - a0)**3 - (a_ + a0)**3) + ((a_ - a0)**3 + (a_ + a0)**3) * c2)
    F_el = F_mu + F_3
    dFel_da = sp.diff(F_el, a_).xreplace({a_: alpha, p_: phi})
    dFel_dphi = sp.diff(F_el, p_).xreplace({a_: alpha, p_: phi})
    F_el = F_el.xreplace({a_: alpha, p_: phi})
    dphi = -((c0 / gamma) * dFel_dphi + sp.cos(2 * theta)) / (
        2 * f1 * (1 + f2 * (eta_in - 1) + f2 * f3 * eta_mb))
    dalpha = (1 - (alpha / amax)**2) * ((A0 / gamma) * (Fcv_force - dFel_da) + A1 * sp.sin(2 * theta))
    dtheta = sp.Rational(1, 2) * (-1 + f0 * f1 * sp.cos(2 * theta)) - f0 * dphi
    return {"dalpha": dalpha, "dtheta": dtheta, "dphi": dphi, "F_cv": F_cv, "F_el": F_el,
            "B_ks": f0 * (f1 + 1 / (f1 * (1 + f2 * (eta_in - 1))))}


def symbols():
    import sympy as sp
    s = {n: sp.Symbol(n, real=True) for n in
         ("alpha", "theta", "phi", "eta_in", "gamma", "k_e", "k3", "eta_mb", "f3")}
    c = {n: sp.Symbol(n, real=True) for n in CONSTANTS}
    return s, c


def build_model():
    import sympy as sp
    s, c = symbols()
    e = equations(s["alpha"], s["theta"], s["phi"], s["eta_in"], s["gamma"], s["k_e"], s["k3"],
                  s["eta_mb"], s["f3"], c)
    return Model(
        "capsule",
        {"alpha": 0.3, "theta": 0.0, "phi": 0.0},
        parameters(),
        {"alpha": e["dalpha"], "theta": e["dtheta"], "phi": e["dphi"]},
        angles={"theta": math.pi, "phi": math.pi},
        constants=CONSTANTS,
        domain=[DomainConstraint(c["alpha_max"] - sp.Abs(s["alpha"]), "|alpha| < alpha_max")],
        outputs={"F_cv": e["F_cv"], "F_el": e["F_el"], "F": e["F_cv"] + e["F_el"],
                 "psi": s["theta"] + s["phi"]},
        parameter_checks=[_f3_check],
        description=__doc__.strip().splitlines()[0],
        references=[REFERENCE],
        source=__file__,
    )
