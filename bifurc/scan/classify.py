"""What a flow settles on, with the evidence: a generic classification of attractors.

For each initial state the motion after a transient is named as one of
:data:`KINDS`:

- ``equilibrium``: the vector field vanishes there (Newton converged, no
  eigenvalue with a positive real part); evidence: state, eigenvalues;
- ``periodic``: a periodic orbit (converged by shooting, no Floquet
  multiplier outside the unit circle); evidence: period, winding vector
  (turns of each angle per period), multipliers;
- ``locked``: a periodic orbit on which two angles both rotate, ``p:q``
  (the ratio named by :func:`bifurc.rotation.rotation`, the orbit converged);
- ``quasi-periodic``: two rotating angles (or one angle and a section's
  oscillation) whose frequency ratio has no ``p:q`` with ``q <= max_q``
  inside its error bar, the error bar below ``qp_tol`` (ratio and error bar
  as evidence); or, where the ratio converges too slowly for that test,
  Lyapunov exponents with exactly two zeros and the rest negative, or no
  positive exponent next to a ``p:q`` orbit that has just lost stability
  through a complex pair of multipliers (the torus born at its NS point);
- ``period-doubled``: the simplest ratio's orbit is unstable, but the orbit
  with the doubled winding ``2p:2q`` converges and is stable;
- ``chaotic``: the largest Lyapunov exponent (Benettin with periodic QR on the
  variational equations, :mod:`.lyapunov`) exceeds its error bar and
  ``chaos_floor``;
- ``undecided``: none of the above could be shown (the message says why).

Several initial states per point find coexisting attractors; attractors with
the same kind and frequencies are merged. The model-specific names (the
capsule's TT, TB, SW, ...) are in :mod:`.modes`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..angles import same_point
from ..backends import get_backend
from ..errors import IntegrationError, ModelError
from ..model import load_model
from .lyapunov import LyapunovOptions, lyapunov_spectrum
from .._checks import is_integer, is_real

__all__ = ["KINDS", "ClassifyOptions", "Attractor", "Classification", "classify", "classify_one"]

KINDS = ("equilibrium", "periodic", "locked", "quasi-periodic", "period-doubled", "chaotic", "undecided")


@dataclass(frozen=True)
class ClassifyOptions:
    """Options of :func:`classify` (validated).

    Parameters
    ----------
    transient : float
        Time integrated before anything is measured (time units).
    T : float
        Averaging window of the frequencies (time units).
    max_q : int
        Largest ``p``, ``q`` named as a locking ratio.
    qp_tol : float
        Largest relative error bar of an unlocked ratio called quasi-periodic.
    eq_tol : float
        ``max |f(x)|`` after the transient below which an equilibrium is sought
        by Newton.
    lyapunov : {"auto", "always", "never"}
        ``auto``: only when neither an equilibrium, an orbit nor a torus was shown.
    lyapunov_T, lyapunov_dt : float
        Window and renormalisation interval of the exponents.
    lyapunov_spread : float
        :attr:`~bifurc.scan.lyapunov.LyapunovOptions.spread`: intervals merged
        where the tangent frame stretches slowly (1: none).
    chaos_floor : float
        Smallest largest-exponent called chaotic (per time unit): exponents of
        regular motion converge to 0 only like ``1/T`` (a capsule torus near
        its bifurcations gave 0.011 +- 0.0015 over T = 400, and 0.0035 from
        another start on the same torus).
    tol : float
        Integrator tolerance.
    periodic_tol : float
        Largest relative error bar of the turning angles' frequencies for
        which an unstable ``p:q`` orbit's doubled ``2p:2q`` orbit is sought:
        the averages over a periodic orbit (doubled or not) converge to ~1e-10
        over the window, while intermittent or chaotic motion leaves error
        bars of 1e-4 to 1e-2 (the capsule at k_e = 10), where the search
        (Newton on a long multi-turn orbit) costs seconds and never converges.
    reuse : bool
        A start whose state after the transient lies on a periodic orbit
        already found (it returns to itself after that orbit's period, with
        its winding) joins that attractor without being classified again.
    """

    transient: float = 500.0
    T: float = 1000.0
    max_q: int = 12
    qp_tol: float = 1e-5
    eq_tol: float = 1e-4
    lyapunov: str = "auto"
    lyapunov_T: float = 400.0
    lyapunov_dt: float = 0.5
    lyapunov_spread: float = 1e6
    chaos_floor: float = 0.02
    tol: float = 1e-13
    periodic_tol: float = 1e-3
    reuse: bool = True

    def __post_init__(self):
        for name in ("transient", "T", "qp_tol", "eq_tol", "lyapunov_T", "lyapunov_dt", "chaos_floor", "tol",
                     "periodic_tol"):
            v = getattr(self, name)
            if not (is_real(v) and math.isfinite(v) and v >= 0):
                raise ValueError(f"ClassifyOptions.{name} = {v!r}; expected a finite number >= 0")
        if self.T <= 0:
            raise ValueError(f"ClassifyOptions.T = {self.T!r}; expected a positive number")
        if not (is_integer(self.max_q) and self.max_q >= 1):
            raise ValueError(f"ClassifyOptions.max_q = {self.max_q!r}; expected an integer >= 1")
        if not isinstance(self.reuse, bool):
            raise ValueError(f"ClassifyOptions.reuse = {self.reuse!r}; expected True or False")
        if self.lyapunov not in ("auto", "always", "never"):
            raise ValueError(f"ClassifyOptions.lyapunov = {self.lyapunov!r}; expected 'auto', 'always' or 'never'")
        try:  # here, not at the first point that needs the exponents (in a worker, hours into a scan)
            self.lyapunov_options()
        except ValueError as exc:
            msg = str(exc)
            for a, b in (("LyapunovOptions.T ", "ClassifyOptions.lyapunov_T "),
                         ("LyapunovOptions.dt ", "ClassifyOptions.lyapunov_dt "),
                         ("LyapunovOptions.spread ", "ClassifyOptions.lyapunov_spread "), ("T/4", "lyapunov_T/4")):
                msg = msg.replace(a, b)
            raise ValueError(msg) from None

    def lyapunov_options(self) -> LyapunovOptions:
        """The options of the exponents' computation (:func:`~bifurc.scan.lyapunov.lyapunov_spectrum`)."""
        return LyapunovOptions(T=self.lyapunov_T, dt=self.lyapunov_dt, spread=self.lyapunov_spread,
                               tol=max(self.tol, 1e-12))

    @classmethod
    def from_dict(cls, d: dict) -> "ClassifyOptions":
        """Build from a mapping; an unknown key is an error naming the valid ones."""
        from ..run.options import options_from
        return options_from(cls, d)


@dataclass
class Attractor:
    """One attractor (plain data).

    Attributes
    ----------
    kind : str
        One of :data:`KINDS`.
    evidence : dict
        JSON-ready numbers backing the kind: ``frequencies``/``errors``
        (turns per time unit, signed), ``ratio``/``ratio_error``, ``winding``,
        ``period``, ``multipliers`` ([re, im] pairs), ``eigenvalues``,
        ``lyapunov``/``lyapunov_error``, ``window`` (the averaging window
        of the frequencies), ``starts`` (indices of the initial
        states that reached it) and a ``message``.
    x : numpy.ndarray, shape (n,)
        A state on (or near) the attractor.
    """

    kind: str
    evidence: dict
    x: np.ndarray

    def to_dict(self) -> dict:
        return {"kind": self.kind, "evidence": self.evidence, "state": [float(v) for v in self.x]}


@dataclass
class Classification:
    """All attractors found at one parameter point (plain data).

    Attributes
    ----------
    params : dict
    attractors : list of Attractor
        Distinct attractors, in the order of the first start that found each.
    label : str
        The kinds joined by ``" + "`` (coexistence) — a model's names
        (:mod:`.modes`) replace it where they apply.
    """

    params: dict
    attractors: list
    label: str

    def to_dict(self) -> dict:
        return {"params": dict(self.params), "label": self.label,
                "attractors": [a.to_dict() for a in self.attractors]}


def _c(z):
    return [float(np.real(z)), float(np.imag(z))]


def _equilibrium(model, p, x, options, gate=True):
    """The equilibrium near ``x`` (Attractor; ``kind="undecided"`` when unstable) or None."""
    from ..newton import NewtonOptions, newton
    num = model.numeric
    f = np.asarray(num.f(x, p), float)
    if not np.all(np.isfinite(f)) or (gate and np.max(np.abs(f)) >= options.eq_tol):
        return None
    res = newton(lambda y: num.f(y, p), lambda y: num.J(y, p), x, NewtonOptions())
    if not res.converged:
        return None
    ev = np.linalg.eigvals(np.asarray(num.J(res.x, p), float))
    if np.max(ev.real) > 0:
        # the start sat (or the run stalled) on an unstable equilibrium: exponents measured there are
        # its eigenvalues' real parts, not evidence of chaos
        return Attractor("undecided", {"eigenvalues": [_c(e) for e in ev], "message":
                         "the motion sits on an unstable equilibrium (max Re(eigenvalue) = "
                         f"{np.max(ev.real):.6g}): start elsewhere"}, res.x)
    return Attractor("equilibrium", {"eigenvalues": [_c(e) for e in ev],
                                     "residual": float(np.max(np.abs(num.f(res.x, p)))),
                                     "message": f"Newton converged ({res.message}); "
                                                f"max Re(eigenvalue) = {np.max(ev.real):.6g}"}, res.x)


def _orbit_evidence(orb, extra=None):
    ev = {"period": float(orb.period), "winding": {k: int(v) for k, v in orb.winding.items()},
          "multipliers": [_c(m) for m in np.atleast_1d(orb.multipliers)],
          "residual": float(orb.residual)}
    ev.update(extra or {})
    return ev


def _cycle(model, p, x, options, winding=None):
    """An attracting periodic orbit from an integration (PeriodicOrbit) or None, and why not."""
    from ..periodic import CycleProblem, cycle_from_integration
    try:
        orb, _ = cycle_from_integration(CycleProblem(model, p), x, transient=0.0, winding=winding,
                                        window=min(options.T, 400.0))
    except (ValueError, IntegrationError) as exc:
        return None, f"no periodic orbit from the integration ({exc})"
    if not orb.converged:
        return None, f"the periodic orbit did not converge ({orb.message})"
    if np.max(np.abs(model.numeric.f(np.asarray(orb.x0, float), p))) < 1e-8:  # the flow is at rest there
        return None, "the periodic orbit collapsed onto an equilibrium (no amplitude)"
    mu = np.atleast_1d(orb.multipliers)
    if mu.size and np.max(np.abs(mu)) > 1 + 1e-6:
        return None, f"the periodic orbit found is unstable (|mu| = {np.max(np.abs(mu)):.6g})"
    return orb, ""


def _lyapunov(model, p, x, options):
    res = lyapunov_spectrum(model, p, x, options.lyapunov_options())
    if not res.ok:
        return None, res.message
    return res, ""


def _one_angle(model, p, x, angles, sections, average):
    """Frequencies (evidence) of a one-angle flow and the end state; ({}, x) if the averages failed."""
    from ..rotation import frequencies
    av = frequencies(model, p, x, angles=angles, sections=sections, options=average)
    if not av.ok and sections:
        av = frequencies(model, p, x, angles=angles, options=average)
    if not av.ok:
        return {}, x
    return ({"frequencies": {k: float(v) for k, v in av.frequencies.items()},
             "errors": {k: float(v) for k, v in av.errors.items()}, "window": float(av.T)},
            np.asarray(av.x_end, float))


def _freq_evidence(rot, sections):
    ev = {"frequencies": {k: float(v) for k, v in rot.frequencies.items()},
          "errors": {k: float(v) for k, v in rot.errors.items()}, "window": float(rot.averages.T)}
    if math.isfinite(rot.estimate):
        ev["ratio_estimate"] = float(rot.estimate)
        ev["ratio_error"] = float(rot.error)
    return ev


def _torus_parent(model, p, rot, angles, ratio, max_mu=2.0):
    """The ``p:q`` orbit near the motion, if it is unstable through one complex pair only (NS-type).

    Returns ``{"ratio", "period", "mu", "multipliers"}`` or None.
    """
    from ..periodic import CycleGuess, CycleProblem, solve_cycle
    f = rot.frequencies
    a, b = angles
    pn, qn = ratio
    if not (abs(f.get(a, 0.0)) > 0 or abs(f.get(b, 0.0)) > 0):
        return None
    sa, sb = int(np.sign(f[a])) or 1, int(np.sign(f[b])) or 1
    winding = {c: 0 for c in model.angles}
    winding.update({a: sa * pn, b: sb * qn})
    T = pn / abs(f[a]) if pn > 0 else qn / abs(f[b])
    try:
        orb = solve_cycle(CycleProblem(model, p, winding), CycleGuess(np.asarray(rot.averages.x_end, float), T))
    except (ValueError, IntegrationError, ModelError):
        return None
    if not orb.converged:
        return None
    mu = np.atleast_1d(orb.multipliers)
    out = mu[np.abs(mu) > 1]
    if len(out) != 2 or np.min(np.abs(out.imag)) < 1e-8 or np.max(np.abs(out)) > max_mu:
        return None
    return {"ratio": [int(pn), int(qn)], "period": float(orb.period), "mu": float(np.max(np.abs(out))),
            "multipliers": [_c(m) for m in mu]}


def _section_torus(model, p, rot, angles, sections, ropts, evidence):
    """One turning angle against a section's oscillation: locked ``0:q:r`` or quasi-periodic, or None.

    A libration in one angle (the capsule's swinging theta) while another
    turns (phi) is a 2-torus whose second frequency is the section's; its
    ratio is named like two angles' (:func:`bifurc.rotation.name_ratio`), and
    ``q:r`` is locked only when the orbit with ``q`` turns of the angle per
    ``r`` section crossings converges and is stable.
    """
    from ..periodic import CycleGuess, CycleProblem, solve_cycle
    from ..rotation import name_ratio
    f, e = rot.frequencies, rot.errors
    turning = [a for a in angles if rot.senses.get(a, 0) != 0]
    secs = [s for s in sections if s in f and math.isfinite(f[s]) and f[s] > 0 and math.isfinite(e.get(s, math.nan))]
    if len(turning) != 1 or not secs:
        return None
    a, s = turning[0], secs[0]
    cand, r, er = name_ratio(f[a], e[a], f[s], e[s], max_q=ropts.max_q, sigma=ropts.sigma)
    ev = dict(evidence, ratio_estimate=float(r), ratio_error=float(er), ratio_of=[a, s])
    if cand is not None and cand[0] > 0 and cand[1] > 0:
        q, rr = cand
        winding = {b: 0 for b in model.angles}
        winding[a] = int(np.sign(f[a])) * q
        T = rr / f[s]
        try:
            orb = solve_cycle(CycleProblem(model, p, winding), CycleGuess(np.asarray(rot.averages.x_end, float), T))
        except (ValueError, IntegrationError):
            orb = None
        if orb is not None and orb.converged:
            mu = np.atleast_1d(orb.multipliers)
            if not mu.size or np.max(np.abs(mu)) <= 1 + ropts.stable_tol:
                ev = _orbit_evidence(orb, ev)
                ev["ratio"] = [0, int(q), int(rr)]
                ev["message"] = (f"{a} turns {q} times per {rr} crossings of {s!r}: orbit converged "
                                 f"(period {orb.period:.10g})")
                return Attractor("locked", ev, np.asarray(orb.x0, float))
        return None
    rel = er / max(abs(r), 1e-300) if math.isfinite(r) else math.inf
    if cand is None and rel <= ropts.qp_tol:
        ev["message"] = (f"{a} against {s!r}: no ratio with q <= {ropts.max_q} within the error bar "
                         f"{er:.2e} (relative {rel:.1e})")
        return Attractor("quasi-periodic", ev, np.asarray(rot.averages.x_end, float))
    return None


def classify_one(model, params=None, x0=None, *, sections=(), options: ClassifyOptions = ClassifyOptions()):
    """The attractor reached from ``x0`` (:class:`Attractor`).

    Parameters
    ----------
    model : Model or str
        A flow.
    params : dict or array, optional
    x0 : array_like, shape (n,), optional
    sections : sequence of str
        Oscillations whose frequencies join the evidence (e.g. the capsule's
        swinging ``"theta=0,alpha<0.2"``).
    options : ClassifyOptions
    """
    model = load_model(model)
    p = model.param_vector(params)
    x, failed = _transient(model, p, model.x0 if x0 is None else x0, options)
    if failed is not None:
        return failed
    return _settled(model, p, x, sections, options)


def _transient(model, p, x0, options):
    """The state after the transient, and None; or the start and an undecided Attractor saying why."""
    x = np.array(x0, float)
    try:
        return get_backend(model).flow(x, (0.0, options.transient), p, tol=options.tol), None
    except IntegrationError as exc:
        return x, Attractor("undecided", {"message": f"the transient failed: {exc}"}, x)


def _on_orbit(model, p, x, att, options) -> bool:
    """Whether ``x`` lies on the periodic attractor ``att``: back to itself after its period, with its winding.

    A state after the transient that returns to itself after the period of
    a stable orbit already found (to 1e-7 relative) is on that orbit or on
    one of the same period and winding, which :func:`_same` merges anyway.
    """
    from ..angles import winding_shift
    ev = att.evidence
    if att.kind not in ("periodic", "locked", "period-doubled") or "period" not in ev:
        return False
    try:
        y = get_backend(model).flow(np.asarray(x, float), (0.0, float(ev["period"])), p, tol=options.tol)
    except IntegrationError:
        return False
    d = y - x - winding_shift(model, ev.get("winding") or None)
    return bool(np.all(np.isfinite(d)) and np.max(np.abs(d)) < 1e-7 * (1.0 + np.max(np.abs(x))))


def _relative_error(rot, angles) -> float:
    """Largest error bar of the turning angles' frequencies relative to the frequency (inf if none turns)."""
    f, e = rot.frequencies, rot.errors
    rel = [e[a] / abs(f[a]) for a in angles
           if rot.senses.get(a, 0) != 0 and a in e and abs(f.get(a, 0.0)) > 0 and math.isfinite(e[a])]
    return max(rel) if rel else math.inf


def _settled(model, p, x, sections, options):
    """:func:`classify_one` after the transient: the attractor the state ``x`` is on."""
    from ..rotation import AverageOptions, RotationOptions, rotation
    from ..rotation.locking import locked_orbit
    eq = _equilibrium(model, p, x, options)
    if eq is not None:
        return eq
    evidence, why = {}, ""
    angles = tuple(model.angles)[:2]
    ropts = None
    rot = None
    ns = None
    if angles:
        ropts = RotationOptions(average=AverageOptions(T=options.T, transient=0.0, tol=options.tol),
                                max_q=options.max_q, qp_tol=options.qp_tol)
        if len(angles) == 1:
            # one angle cannot lock against another: its frequency (and the sections') is evidence,
            # and the orbit comes from the integration below
            evidence, x = _one_angle(model, p, x, angles, sections, ropts.average)
        else:
            try:
                rot = rotation(model, p, x, angles=angles, sections=sections, options=ropts)
                if rot.status == "failed" and sections:  # a section with too few crossings spoils the averages
                    rot = rotation(model, p, x, angles=angles, options=ropts)
            except (ModelError, IntegrationError, np.linalg.LinAlgError) as exc:
                # a locked-orbit search that left the model's domain: go on without the rotation test
                why = f"the rotation test failed ({exc})"
    if rot is not None:
        if rot.status != "failed":
            evidence = _freq_evidence(rot, sections)
            x = np.asarray(rot.averages.x_end, float)
        if rot.status == "locked" and isinstance(rot.orbit, dict) and rot.orbit.get("kind") == "equilibrium":
            # a one-angle flow locks at an equilibrium (its frequency 0)
            eq = _equilibrium(model, p, np.asarray(rot.orbit["state"], float), options, gate=False)
            if eq is not None:
                eq.evidence.update(evidence)
                return eq
        if rot.status == "locked" and hasattr(rot.orbit, "period"):
            both = len(angles) == 2 and all(rot.ratio)
            ev = _orbit_evidence(rot.orbit, evidence)
            ev["ratio"] = [int(v) for v in rot.ratio]
            ev["message"] = rot.message
            return Attractor("locked" if both else "periodic", ev, np.asarray(rot.orbit.x0, float))
        if rot.status in ("quasi-periodic", "resonant") and len(angles) == 2:
            # a resonant torus (a rational ratio with neutral orbits) is a torus too, not a locked state
            evidence["message"] = rot.message
            return Attractor("quasi-periodic", evidence, x)
        why = rot.message
        torus = _section_torus(model, p, rot, angles, sections, ropts, evidence)
        if torus is not None:
            return torus
        if rot.candidate is not None and len(angles) == 2 and _relative_error(rot, angles) > options.periodic_tol:
            # the averages do not converge like a periodic orbit's: no orbit, doubled or not, is the attractor
            why = f"{why}; frequencies' relative error {_relative_error(rot, angles):.2g} > {options.periodic_tol:g}"
            pn, qn = rot.candidate
            ns = (pn, qn)  # its orbit is sought only if the Lyapunov test needs it (below)
        elif rot.candidate is not None and len(angles) == 2:
            pn, qn = rot.candidate
            orb, winding, mu, why2 = locked_orbit(model, p, rot.averages, angles, (2 * pn, 2 * qn), ropts)
            if orb is not None:
                ev = _orbit_evidence(orb, evidence)
                ev["ratio"] = [2 * pn, 2 * qn]
                ev["message"] = (f"the {pn}:{qn} orbit is unstable or absent; the doubled {2 * pn}:{2 * qn} "
                                 f"orbit converged ({why2})")
                return Attractor("period-doubled", ev, np.asarray(orb.x0, float))
            ns = (pn, qn)  # its orbit is sought only if the Lyapunov test needs it (below)
    if rot is None or rot.status in ("no rotation", "chaotic or undecided") or len(angles) == 1:
        if rot is not None:
            still = all(rot.senses.get(a, 0) == 0 for a in angles)
        else:
            still = bool(angles) and "frequencies" in evidence and all(
                abs(evidence["frequencies"][a]) * options.T < 0.5 for a in angles)
        if rot is None or still or len(angles) == 1:
            # a libration (no angle turns), a flow with no angles, or one turning angle: an orbit
            # from the integration's close returns (one angle cannot lock against another)
            zero = {a: 0 for a in model.angles} if (still and model.angles) else None
            orb, why3 = _cycle(model, p, x, options, winding=zero)
            if orb is not None:
                return Attractor("periodic", _orbit_evidence(orb, {**evidence, "message":
                                 "periodic orbit converged from the integration"}), np.asarray(orb.x0, float))
            why = "; ".join(w for w in (why, why3) if w)
    if options.lyapunov == "never":
        return Attractor("undecided", {**evidence, "message": why or "no test applied"}, x)
    lr, why4 = _lyapunov(model, p, x, options)
    if lr is None:
        return Attractor("undecided", {**evidence, "message": "; ".join(w for w in (why, why4) if w)}, x)
    lam, err = lr.largest, float(lr.errors[0])
    evidence.update({"lyapunov": [float(v) for v in lr.exponents], "lyapunov_error": [float(v) for v in lr.errors]})
    if lam > max(options.chaos_floor, 3 * err):
        evidence["message"] = (f"largest Lyapunov exponent {lam:.4g} +- {err:.2g} > 0 ({lr.message})"
                               + (f"; {why}" if why else ""))
        return Attractor("chaotic", evidence, lr.x_end)
    ex, er = lr.exponents, lr.errors
    if ns is not None and ex[0] <= max(options.chaos_floor, 3 * er[0]):
        # the p:q orbit nearby (Newton on a long orbit: seconds) is sought only now, where no positive
        # exponent was found
        ns = _torus_parent(model, p, rot, angles, ns)
    if ns is not None and ex[0] <= max(options.chaos_floor, 3 * er[0]):
        # the motion stays by a p:q orbit that has just lost stability through a complex pair (a torus
        # bifurcation), with no positive exponent: the small torus born there (which attracts too
        # slowly, its transverse exponent near 0, for the other tests)
        evidence.update(lyapunov=[float(v) for v in ex], lyapunov_error=[float(v) for v in er])
        evidence["message"] = (f"{why}; the {ns['ratio'][0]}:{ns['ratio'][1]} orbit nearby has a complex pair of "
                               f"multipliers just outside the unit circle (|mu| = {ns['mu']:.6g}) and the largest "
                               f"Lyapunov exponent is {ex[0]:.2g} +- {er[0]:.1g}: the torus born at its torus "
                               "bifurcation")
        evidence["torus_of"] = ns
        return Attractor("quasi-periodic", evidence, lr.x_end)
    if ex[0] < -3 * er[0]:
        # every exponent negative: the motion contracts to a point (a slowly attracting
        # equilibrium, e.g. just before a Hopf bifurcation)
        eq = _equilibrium(model, p, lr.x_end, options, gate=False)
        if eq is not None and eq.kind == "equilibrium":
            eq.evidence.update(lyapunov=[float(v) for v in ex], lyapunov_error=[float(v) for v in er])
            eq.evidence["message"] += f"; slowly attracting (largest Lyapunov exponent {ex[0]:.3g})"
            return eq
    zero = np.abs(ex) <= np.maximum(options.chaos_floor, 3 * er)
    if ex.size >= 3 and zero[0] and zero[1] and np.all(ex[2:] < -np.maximum(options.chaos_floor, 3 * er[2:])):
        # two exponents 0 and the rest negative: an attracting 2-torus whose frequency ratio
        # converges too slowly for the qp_tol test (near its bifurcations)
        evidence["message"] = (f"{why}; Lyapunov exponents {ex[0]:.2g}, {ex[1]:.2g} ~ 0 and the rest negative "
                               "(an attracting 2-torus)")
        return Attractor("quasi-periodic", evidence, lr.x_end)
    slow = _slow_equilibrium(model, p, lr.x_end, options)
    if slow is not None:
        slow.evidence.update(lyapunov=[float(v) for v in ex], lyapunov_error=[float(v) for v in er])
        return slow
    evidence["message"] = (f"{why}; largest Lyapunov exponent {lam:.3g} +- {err:.2g} is not clearly positive "
                           "(regular motion not shown to be an orbit or a torus)")
    return Attractor("undecided", evidence, lr.x_end)


def _slow_equilibrium(model, p, x, options):
    """The stable equilibrium that the motion from ``x`` approaches too slowly for the other tests, or None.

    Next to a Hopf point its exponents, ``Re(eigenvalue) ~ -1e-4``, are below their error bars and the
    orbit it spirals on is no periodic orbit. Newton from ``x`` must converge to an equilibrium with no
    eigenvalue of non-negative real part, and the distance to it (angles modulo their periods) must
    shrink over a further window ``T``: its largest value over each tenth below that over the tenth
    before, and over the last below 0.9 of that over the first. (A stable orbit around an unstable
    equilibrium fails the first test; a motion that stays away, or comes and goes, the second.)"""
    from ..angles import torus_distance
    eq = _equilibrium(model, p, x, options, gate=False)
    if eq is None or eq.kind != "equilibrium":
        return None
    re = max(e[0] for e in eq.evidence["eigenvalues"])
    if not re < 0:
        return None
    try:
        tr = get_backend(model).trajectory(np.asarray(x, float), (0.0, options.T), p,
                                           t_eval=np.linspace(0.0, options.T, 201), tol=options.tol)
    except IntegrationError:
        return None
    d = torus_distance(model, tr.x, eq.x)
    env = np.array([np.max(w) for w in np.array_split(d, 10)])  # the largest distance in each tenth
    d0, d1 = float(env[0]), float(env[-1])
    if not (np.all(np.diff(env) < 0) and d1 < 0.9 * d0):  # shrinking all along (not by chance, as chaos may)
        return None
    eq.evidence["message"] += (f"; slowly attracting: the distance to it falls from {d0:.3g} to {d1:.3g} over "
                               f"t = {options.T:g} (max Re(eigenvalue) = {re:.3g})")
    return eq


def _same(model, a: Attractor, b: Attractor) -> bool:
    if a.kind != b.kind:
        return False
    fa, fb = a.evidence.get("frequencies", {}), b.evidence.get("frequencies", {})
    if a.evidence.get("ratio") != b.evidence.get("ratio") or a.evidence.get("winding") != b.evidence.get("winding"):
        return False
    for k in set(fa) & set(fb):
        ea = a.evidence.get("errors", {}).get(k, 0.0) + b.evidence.get("errors", {}).get(k, 0.0)
        if abs(fa[k] - fb[k]) > 10 * ea + 1e-6 * max(1.0, abs(fa[k])):
            return False
    if a.kind == "equilibrium":
        return same_point(model, a.x, b.x)
    if a.kind == "periodic" and "period" in a.evidence:
        return abs(a.evidence["period"] - b.evidence["period"]) < 1e-6 * a.evidence["period"]
    return True


def classify(model, params=None, starts=None, *, sections=(), options: ClassifyOptions = ClassifyOptions()):
    """The attractors reached from several initial states at one parameter point.

    Parameters
    ----------
    model : Model or str
    params : dict or array, optional
    starts : array_like, shape (k, n), optional
        Initial states (default: the model's initial state alone).
    sections : sequence of str
    options : ClassifyOptions

    Returns
    -------
    Classification
        ``label`` is the kind of the one attractor, or the distinct kinds
        joined by ``" + "``.
    """
    model = load_model(model)
    p = model.param_vector(params)
    X = np.atleast_2d(np.asarray(model.x0 if starts is None else starts, float))
    if X.shape[1] != model.n_states:
        raise ValueError(f"starts have {X.shape[1]} columns; expected {model.n_states} ({model.state_names})")
    found = []
    for i, x0 in enumerate(X):
        x, a = _transient(model, p, x0, options)
        known = next((b for b in found if options.reuse and a is None and _on_orbit(model, p, x, b, options)), None)
        if known is not None:
            known.evidence["starts"].append(i)
            continue
        if a is None:
            a = _settled(model, p, x, sections, options)
        for b in found:
            if _same(model, a, b):
                b.evidence["starts"].append(i)
                break
        else:
            a.evidence["starts"] = [i]
            found.append(a)
    label = " + ".join(dict.fromkeys(a.kind for a in found))
    return Classification(model.param_dict(p), found, label)
