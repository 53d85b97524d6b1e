"""The capsule's dynamic modes (TT, TB, SW, ...) named from a classification's evidence.

Names as the seed paper and the project's MODEL.md define them, from the
measured frequencies (turns per shear unit, counted positive):
``f_theta`` (inclination), ``f_phi`` (membrane phase) and ``f_psi`` (the
swinging frequency: crossings of ``theta = 0 (mod pi)`` at ``alpha < 0.2``,
:data:`SWING_SECTION`). An angle "turns" when its frequency is outside its
more than once (net) over the averaging window (:func:`_turns`):

- ``TT``: theta does not turn, no swinging (``0:1``; at ``k_e = 0`` an
  equilibrium of the vesicle's ``(alpha, theta)``);
- for the vesicle model (no phi) every periodic orbit whose theta does not
  turn is ``SW`` (born small at the Hopf curve of TT);
- ``SW``: theta does not turn but swings (``f_psi > 0``), or (``k_e > 0``)
  moves on a torus (born at the TT orbit's torus bifurcation, the paper's
  TT/SW boundary 5.7484 at k_e = 1, gamma = 1.2); ``Sync SW 0:q:r`` when
  ``f_phi : f_psi = q : r`` on a converged orbit;
- ``TB with no TT``: theta turns, phi does not (``1:0``); at ``k_e = 0`` (the
  fluid vesicle, where phi does not feed back) plain ``TB``;
- ``TB with TT``: both turn; ``Sync p:q`` when locked (a converged p:q orbit);
- ``SW+TB``: theta turns and swings in one attractor (intermittent);
- several distinct attractors: their names joined by ``" | "`` (coexistence).

Orbits that are period-doubled or chaotic keep those names (``PD TT``,
``chaotic``): they are not forced into TT or TB.
"""
from __future__ import annotations

import math

import numpy as np

from .classify import Classification, ClassifyOptions, classify

__all__ = ["SWING_SECTION", "CAPSULE_STARTS", "mode_name", "capsule_modes", "capsule_label", "frequency_triple"]

#: Section whose crossings count the swinging (MODEL.md, "Dynamic modes").
SWING_SECTION = "theta=0,alpha<0.2"
#: Default initial states (alpha, theta, phi) of the capsule: near tank-treading and near tumbling.
CAPSULE_STARTS = ((0.3, 0.3, 0.0), (0.3, -1.2, 1.4))


def _turns(ev, name):
    """More than one net turn (or crossing) of ``name`` over the averaging window.

    The window's net count, not the T vs T/2 error bar, decides: intermittent
    motion (SW+TB) has frequencies whose error bars are large, yet turns
    tens of times per window, while a libration's net count stays below one.
    """
    f = ev.get("frequencies", {}).get(name)
    if f is None or not math.isfinite(f):
        return False
    return abs(f) * float(ev.get("window", 0.0)) > 1.5


def mode_name(att, k_e: float) -> str:
    """The capsule's name of one :class:`~bifurc.scan.classify.Attractor`."""
    ev = att.evidence
    if att.kind == "equilibrium":
        return "TT"  # the vesicle's (alpha, theta) at rest: tank-treading
    if att.kind in ("chaotic", "undecided"):
        return att.kind
    th, ph = _turns(ev, "theta"), _turns(ev, "phi")
    w = ev.get("winding") or {}
    if "theta" in w and "frequencies" not in ev:  # an orbit of the vesicle (one angle)
        th = w["theta"] != 0
    sw = _turns(ev, SWING_SECTION)
    prefix = "PD " if att.kind == "period-doubled" else ""
    fluid = k_e == 0
    if not th:
        if fluid and att.kind in ("periodic", "period-doubled") and "phi" not in ev.get("frequencies", {}):
            # the vesicle's (alpha, theta): tank-treading is the equilibrium, so an orbit whose theta
            # does not turn is swinging, however small (it is born at the Hopf curve)
            return prefix + "SW"
        if att.kind in ("periodic", "locked") and list(ev.get("ratio") or [])[:2] == [0, 1]:
            # the 0:1 orbit is tank-treading even where theta's swing reaches (0, 0.2) (0:1:1): the
            # paper's "not a phase boundary either" (k_e = 100)
            return prefix + "TT"
        if not fluid and att.kind == "quasi-periodic":
            # a torus with theta not turning: born from the TT orbit at its torus (NS) bifurcation,
            # the paper's unsynchronized SW even before its loops reach (0, 0.2)
            return prefix + "SW"
        if not sw:
            return prefix + "TT"
        r = ev.get("ratio") or []
        if not fluid and len(r) == 3 and att.kind in ("locked", "period-doubled"):
            return prefix + f"Sync SW {r[0]}:{r[1]}:{r[2]}"
        return prefix + "SW"
    if sw:
        return prefix + "SW+TB"
    if fluid:
        return prefix + "TB"
    if not ph:
        return prefix + "TB with no TT"
    if att.kind in ("locked", "period-doubled") and ev.get("ratio"):
        p, q = ev["ratio"]
        if att.kind == "period-doubled":
            return f"PD Sync {p // 2}:{q // 2}"
        return f"Sync {p}:{q}"
    return "TB with TT"


def capsule_label(cl: Classification) -> str:
    """The name of a point: one mode, or the distinct modes joined by ``" | "`` (coexistence)."""
    k_e = float(cl.params.get("k_e", 0.0))
    names = list(dict.fromkeys(mode_name(a, k_e) for a in cl.attractors))
    return " | ".join(names)


def frequency_triple(att) -> dict:
    """``f_theta, f_phi, f_psi`` (turns per shear unit, positive) of one attractor."""
    f = att.evidence.get("frequencies", {})
    get = lambda k: abs(float(f[k])) if k in f and math.isfinite(f[k]) else None
    return {"f_theta": get("theta"), "f_phi": get("phi"), "f_psi": get(SWING_SECTION)}


def capsule_modes(model, params, starts=CAPSULE_STARTS, options: ClassifyOptions = ClassifyOptions()):
    """Classify the capsule at one point and name its modes.

    Parameters
    ----------
    model : Model or str
        ``"capsule"`` (states alpha, theta, phi) or ``"vesicle"`` (alpha, theta).
    params : dict
    starts : array_like, shape (k, n)
        Initial states; for the vesicle only their first two columns are used.
    options : ClassifyOptions

    Returns
    -------
    Classification
        ``label`` replaced by the capsule's name (:func:`capsule_label`); each
        attractor's evidence gains ``mode`` and ``f_theta``, ``f_phi``, ``f_psi``.
    """
    from ..model import load_model
    model = load_model(model)
    X = np.atleast_2d(np.asarray(starts, float))[:, :model.n_states]
    secs = (SWING_SECTION,) if "alpha" in model.state_names else ()
    cl = classify(model, params, X, sections=secs, options=options)
    k_e = float(cl.params.get("k_e", 0.0))
    for a in cl.attractors:
        a.evidence["mode"] = mode_name(a, k_e)
        a.evidence.update(frequency_triple(a))
    cl.label = capsule_label(cl)
    return cl
