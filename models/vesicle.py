"""Fluid vesicle: the capsule model at k_e = 0, reduced to (alpha, theta).

With no shear elasticity dphi does not feed back, so (alpha, theta) is a
closed 2-D system whose equilibria are tank-treading states. At fixed shape
dtheta = (-1 + B cos 2 theta)/2, B = f0 (f1 + 1/(f1 (1 + f2 (eta_in - 1)))),
so theta_0 = arccos(1/B)/2, and the TT state disappears where B = 1
(eta_c = 5.27 at alpha_0 for gamma -> 0). Source: Noguchi, PRE 81, 061920.
"""
import importlib.util
import math
from pathlib import Path

from bifurc.model import DomainConstraint, Model

_spec = importlib.util.spec_from_file_location("_bifurc_capsule_base", Path(__file__).with_name("capsule.py"))
capsule = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(capsule)


def build_model():
    import sympy as sp  # here, not at the top: loading a cached model needs no sympy
    s, c = capsule.symbols()
    e = capsule.equations(s["alpha"], s["theta"], s["phi"], s["eta_in"], s["gamma"], 0, 0,
                          s["eta_mb"], s["f3"], c)
    return Model(
        "vesicle",
        {"alpha": 0.3, "theta": 0.3},
        capsule.parameters(("eta_in", "gamma", "eta_mb", "f3")),
        {"alpha": e["dalpha"], "theta": e["dtheta"]},
        angles={"theta": math.pi},
        constants=capsule.CONSTANTS,
        domain=[DomainConstraint(c["alpha_max"] - sp.Abs(s["alpha"]), "|alpha| < alpha_max")],
        outputs={"F_cv": e["F_cv"], "B": e["B_ks"]},
        parameter_checks=[capsule._f3_check],
        description=__doc__.strip().splitlines()[0],
        references=[capsule.REFERENCE],
        source=__file__,
    )
