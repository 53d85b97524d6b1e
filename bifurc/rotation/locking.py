"""Locked or not: the frequency ratio named exactly and the locked orbit converged.

Conventions
-----------
Two angles ``a, b`` (the capsule's ``theta, phi``): the ratio ``p:q`` counts
the *absolute* turns of ``a`` and of ``b`` per period of the locked orbit
(the capsule's tank-treading orbit, theta 0 turns and phi -1, is ``0:1``;
tumbling with no tank-treading ``1:0``; the paper's ``1:2`` is theta 1 turn,
phi 2 turns); the senses of rotation (signs of the frequencies) are reported
separately. The estimate is ``r = |f_a| / |f_b|`` (infinite for ``1:0``).
One angle (a circle map, the Adler equation): for maps the rotation number,
turns per iteration, ``p/q``. A flow's frequency has units (turns per unit
time), so one angle alone has no ratio: locking means an equilibrium (ratio
``0:1``, frequency 0), and a rotating angle is a *periodic rotation* when the
orbit with one turn in period ``1/|f|`` converges and is not unstable (for
the Adler equation outside its tongue, frequency ``sqrt(nu^2 - K^2)/(2 pi)``);
no ratio is claimed and nothing is called quasi-periodic. A rotation number
of a one-angle flow is relative to a second frequency of the motion: with
``against`` a section (the forcing's ``th`` against the response's crossings
of ``x = 0, up``), ``p:q`` counts ``p`` turns of the angle per ``q`` counted
crossings of the section in one period of the locked orbit, and ``r =
|f_a| / f_section``.

Naming (:func:`simplest_fraction`): the fraction with the smallest
denominator inside the error bar of ``r`` (``sigma`` error estimates, and a
relative floor), found by descending the Stern-Brocot tree, equivalently the
continued fraction's best approximations.

Deciding: a candidate ``p:q`` with ``q <= max_q`` (and ``p <= max_q``) is
*locked* only when the ``p:q`` orbit converges from the end of the averaging
run with no multiplier outside the unit circle: flows with two angles, the
cycle with winding ``(s_a p, s_b q)`` by :func:`bifurc.periodic.solve_cycle`
(period ``p/|f_a|`` or ``q/|f_b|``); maps, the period-``q`` point with
winding ``p`` by :func:`bifurc.maps.map_fixed_point`; one-angle flows, the
equilibrium by Newton; one angle against a section, the cycle with winding
``s_a p`` in the angle and ``q`` counted crossings of the section per period.
No candidate and a relative error bar below
``qp_tol``: *quasi-periodic* (the irrational estimate with its error). A
candidate whose orbit converges but is neutral (every nontrivial multiplier on
the unit circle, a torus filled with periodic orbits): *resonant*. Else
*chaotic or undecided* (the averages do not settle, or a candidate has no
converging orbit).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..model import load_model
from .birkhoff import AverageOptions, Frequencies, crossing_times, frequencies, section_name
from .._checks import is_integer

__all__ = ["RotationOptions", "RotationResult", "rotation", "simplest_fraction", "name_ratio",
           "locked_orbit", "STATUSES"]

STATUSES = ("locked", "resonant", "quasi-periodic", "periodic rotation", "chaotic or undecided", "no rotation",
            "failed")


def simplest_fraction(lo: float, hi: float, max_q: int | None = None, max_p: int | None = None):
    """The fraction ``p/q >= 0`` with the smallest ``q`` (then ``p``) in ``[lo, hi]``.

    Descends the Stern-Brocot tree from ``0/1`` and ``1/0`` (``hi`` may be
    ``inf``: then ``1/0`` itself is inside when ``lo`` is beyond every bound).

    Parameters
    ----------
    lo, hi : float
        ``0 <= lo <= hi`` (``lo`` is clipped at 0).
    max_q, max_p : int, optional
        Give up (return None) once every remaining candidate has ``q > max_q``
        or ``p > max_p``.

    Returns
    -------
    (int, int) or None
    """
    if not (hi >= lo) or math.isnan(lo):
        raise ValueError(f"simplest_fraction: interval [{lo}, {hi}]; expected lo <= hi")
    lo = max(lo, 0.0)
    if lo == 0.0:
        return 0, 1
    a, b, c, d = 0, 1, 1, 0  # left a/b, right c/d
    while True:
        p, q = a + c, b + d
        if (max_q is not None and q > max_q) or (max_p is not None and p > max_p):
            if math.isinf(hi) and (max_p is None or lo > max_p):
                return 1, 0
            return None
        if p < lo * q:       # mediant left of the interval
            a, b = p, q
        elif p > hi * q:     # right of it
            c, d = p, q
        else:
            return p, q


def name_ratio(fa, ea, fb=None, eb=None, *, max_q=50, sigma=3.0, rel_floor=1e-11):
    """The simplest ``p:q`` within the error bar of ``|fa| : |fb|`` (or of ``|fa|`` alone).

    Returns
    -------
    ((int, int) or None, float, float)
        The ratio, the estimate ``r`` (``inf`` when ``fb`` is 0) and its error bar.
    """
    A, B = abs(fa), (None if fb is None else abs(fb))
    if B is None:
        h = sigma * ea + rel_floor * max(A, 1.0)  # one angle: turns per iteration or unit time, O(1)
        return simplest_fraction(A - h, A + h, max_q, max_q), A, ea
    ha = sigma * ea + rel_floor * max(A, B)
    hb = sigma * eb + rel_floor * max(A, B)
    # 1:0 (the second angle does not rotate within its error bar): the estimate is infinite
    r = A / B if B > sigma * eb else math.inf
    er = (r * (ea / A + eb / B)) if (A > 0 and math.isfinite(r)) else (math.inf if not math.isfinite(r) else ea / B)
    a_lo, a_hi = max(A - ha, 0.0), A + ha
    b_lo, b_hi = max(B - hb, 0.0), B + hb
    if a_lo == 0 and b_lo == 0:
        return None, r, er
    r_lo = a_lo / b_hi
    r_hi = math.inf if b_lo == 0 else a_hi / b_lo
    return simplest_fraction(r_lo, r_hi, max_q, max_q), r, er


@dataclass(frozen=True)
class RotationOptions:
    """Options of :func:`rotation` (validated).

    Parameters
    ----------
    average : AverageOptions
    max_q : int
        Largest ``p`` and ``q`` named as a locking ratio.
    sigma : float
        Error bars are ``sigma`` times the T vs T/2 estimate.
    qp_tol : float
        Largest relative error bar of an unlocked estimate called quasi-periodic.
    stable_tol : float
        ``|mu| <= 1 + stable_tol`` counts as not unstable.
    """

    average: AverageOptions = field(default_factory=AverageOptions)
    max_q: int = 50
    sigma: float = 3.0
    qp_tol: float = 1e-6
    stable_tol: float = 1e-6

    def __post_init__(self):
        if not isinstance(self.average, AverageOptions):
            raise ValueError(f"RotationOptions.average = {self.average!r}; expected an AverageOptions")
        if not (is_integer(self.max_q) and self.max_q >= 1):
            raise ValueError(f"RotationOptions.max_q = {self.max_q!r}; expected an integer >= 1")
        for name in ("sigma", "qp_tol", "stable_tol"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise ValueError(f"RotationOptions.{name} = {v!r}; expected a positive finite number")

    @classmethod
    def from_dict(cls, d: dict) -> "RotationOptions":
        """Build from a mapping; an unknown key is an error naming the valid ones."""
        from ..run.options import options_from
        return options_from(cls, d)


@dataclass
class RotationResult:
    """Frequencies, the named ratio and the locked orbit (plain data).

    Attributes
    ----------
    angles : tuple of str
        What is compared (first : second): one or two angle states, or an
        angle and a section's text (``against``).
    frequencies, errors : dict
        From :func:`~bifurc.rotation.birkhoff.frequencies` (turns per unit time or iteration).
    ratio : (int, int) or None
        ``p:q`` when locked.
    candidate : (int, int) or None
        The simplest ratio inside the error bar (whether or not its orbit converged).
    estimate, error : float
        ``r`` and its error bar (see the module docstring).
    locked : bool
    status : str
        One of :data:`STATUSES`.
    message : str
    senses : dict of str to int
        Sign of each angle's frequency (+1, -1, or 0 within the error bar).
    winding : dict or None
        Turns of each angle per period of the locked orbit (signed; angle states only).
    crossings : int or None
        Counted crossings of the ``against`` section per period of the locked orbit.
    orbit : object or None
        The converged locked orbit (:class:`~bifurc.periodic.PeriodicOrbit`,
        :class:`~bifurc.maps.MapFixedPoint`, or a dict for an equilibrium).
    multipliers : numpy.ndarray or None
        The locked orbit's nontrivial multipliers (eigenvalues for an equilibrium).
    averages : Frequencies
    params : dict
    """

    angles: tuple
    frequencies: dict
    errors: dict
    ratio: tuple | None
    candidate: tuple | None
    estimate: float
    error: float
    locked: bool
    status: str
    message: str
    senses: dict
    winding: dict | None
    orbit: object
    multipliers: np.ndarray | None
    averages: Frequencies
    params: dict
    crossings: int | None = None

    def orbit_dict(self, model=None) -> dict | None:
        """The locked orbit as JSON-ready data (None when not locked)."""
        o = self.orbit
        if o is None:
            return None
        if isinstance(o, dict):
            return dict(o)
        if hasattr(o, "to_dict"):
            return o.to_dict(model)
        return {"kind": "map periodic point", "state": [float(v) for v in o.x], "period": int(o.period),
                "winding": [int(v) for v in o.winding],
                "multipliers": [[float(np.real(m)), float(np.imag(m))] for m in np.atleast_1d(o.multipliers)],
                "stable": bool(o.stable), "status": o.status}

    def to_dict(self, model=None) -> dict:
        """The JSON document of ``bifurc rotation --json``."""
        return {"frequencies": dict(self.frequencies), "errors": dict(self.errors),
                "ratio": None if self.ratio is None else [int(self.ratio[0]), int(self.ratio[1])],
                "estimate": self.estimate, "error": self.error, "locked": bool(self.locked),
                "orbit": self.orbit_dict(model), "status": self.status, "message": self.message,
                "angles": list(self.angles), "senses": dict(self.senses),
                "winding": None if self.winding is None else dict(self.winding),
                "crossings": self.crossings,
                "estimator": self.averages.estimator, "T": self.averages.T,
                "transient": self.averages.transient, "params": dict(self.params)}


def rotation(model, params=None, x0=None, *, angles=None, sections=(), against=None,
             options: RotationOptions = RotationOptions()) -> RotationResult:
    """Frequencies of the motion from ``x0``, the named ratio, and the locked orbit if there is one.

    Parameters
    ----------
    model : Model or str
    params : dict or array, optional
    x0 : array_like, optional
    angles : sequence of str, optional
        One or two angle states (default: the model's first two, or its only one).
    sections : sequence of str, optional
        Oscillations also reported (flows; see :func:`~bifurc.rotation.birkhoff.frequencies`).
    against : str, optional
        A section (flows, one angle): its crossing frequency is the second
        frequency of the ratio ``|f_angle| : f_section`` (added to ``sections``
        if not there).
    options : RotationOptions

    Returns
    -------
    RotationResult
    """
    model = load_model(model)
    if not model.angles:
        raise ValueError(f"model {model.name!r} has no angle states; rotation numbers need one")
    if angles is None:
        angles = tuple(model.angles)[:2]
    angles = tuple(angles)
    if not 1 <= len(angles) <= 2 or len(set(angles)) != len(angles):
        raise ValueError(f"angles = {list(angles)}; expected one or two different angle states of "
                         f"{sorted(model.angles)}")
    sections = tuple(sections)
    second = None
    if against is not None:
        if model.kind == "map" or len(angles) != 1:
            raise ValueError(f"against = {against!r}: a section is the second frequency of one angle of a flow; "
                             f"got {len(angles)} angle(s) of a {model.kind}")
        second = section_name(model, against)
        if second not in [section_name(model, sc) for sc in sections]:
            sections += (against,)
    p = model.param_vector(params)
    pd = model.param_dict(p)
    av = frequencies(model, p, x0, angles=angles, sections=sections, options=options.average)
    if not av.ok:
        return RotationResult(angles, {}, {}, None, None, math.nan, math.nan, False, "failed", av.message,
                              {}, None, None, None, av, pd)
    f, e = av.frequencies, av.errors
    sig = options.sigma
    senses = {a: (0 if abs(f[a]) <= sig * e[a] + 1e-14 else int(np.sign(f[a]))) for a in angles}
    if second is not None:
        angles = angles + (second,)
        if not (np.isfinite(f[second]) and np.isfinite(e[second])):
            note = av.extra.get(second, "its frequency is not finite")
            return RotationResult(angles, f, e, None, None, math.nan, math.nan, False, "chaotic or undecided",
                                  f"section {second!r}: {note}", senses, None, None, None, av, pd)
        senses[second] = 1 if f[second] > sig * e[second] else 0
    if len(angles) == 2:
        cand, r, er = name_ratio(f[angles[0]], e[angles[0]], f[angles[1]], e[angles[1]],
                                 max_q=options.max_q, sigma=sig)
    else:
        cand, r, er = name_ratio(f[angles[0]], e[angles[0]], max_q=options.max_q, sigma=sig)
        if model.kind != "map" and cand not in (None, (0, 1)):
            # a flow's one frequency has units (turns per unit time): only 0:1 (an equilibrium) is a ratio
            cand = None
    if len(angles) == 2 and cand is None and senses[angles[0]] == 0 and senses[angles[1]] == 0:
        return RotationResult(angles, f, e, None, None, r, er, False, "no rotation",
                              "neither angle rotates within its error bar", senses, None, None, None, av, pd)
    rel = er / max(abs(r), 1e-300) if np.isfinite(r) else math.inf
    if cand is not None:
        orbit, winding, mult, why = locked_orbit(model, p, av, angles, cand, options)
        if orbit is not None:
            return RotationResult(angles, f, e, cand, cand, r, er, True, "locked",
                                  f"{cand[0]}:{cand[1]} orbit converged ({why})", senses, winding, orbit,
                                  mult, av, pd, cand[1] if second is not None else None)
        # a neutral p:q orbit: a resonant torus (rational ratio, nothing locks it); else undecided
        status = "resonant" if mult is not None and _neutral(mult, options.stable_tol) else "chaotic or undecided"
        return RotationResult(angles, f, e, None, cand, r, er, False, status,
                              f"the ratio is {cand[0]}:{cand[1]} within its error bar, but {why}", senses,
                              None, None, None, av, pd)
    if len(angles) == 1 and model.kind != "map":
        return _one_frequency(model, p, av, angles[0], senses, r, er, rel, options, pd)
    if rel <= options.qp_tol:
        return RotationResult(angles, f, e, None, None, r, er, False, "quasi-periodic",
                              f"no ratio with q <= {options.max_q} within the error bar "
                              f"{er:.2e} (relative {rel:.1e})", senses, None, None, None, av, pd)
    return RotationResult(angles, f, e, None, None, r, er, False, "chaotic or undecided",
                          f"the averages do not settle: relative error bar {rel:.1e} > {options.qp_tol:g}",
                          senses, None, None, None, av, pd)


def _one_frequency(model, p, av, a, senses, r, er, rel, options, pd) -> RotationResult:
    """One rotating angle of a flow and no second frequency: a periodic rotation when its orbit converges.

    The frequency has units, so no ratio is named; the motion is a periodic
    rotation when the orbit with one turn of ``a`` in ``1/|f_a|`` converges
    and is not unstable (on a circle, ``n = 1``, this is every orbit of a flow
    with no equilibrium). Else it is undecided: a second frequency (a section)
    would tell quasi-periodic from locked.
    """
    f, e = av.frequencies, av.errors
    args = ((a,), f, e, None, None, r, er, False)
    if rel > options.qp_tol:
        return RotationResult(*args, "chaotic or undecided",
                              f"the averages do not settle: relative error bar {rel:.1e} > {options.qp_tol:g}",
                              senses, None, None, None, av, pd)
    orbit, winding, mult, why = _cycle(model, p, np.asarray(av.x_end, float), {a: senses[a] or 1},
                                       1.0 / abs(f[a]), options.stable_tol, f"one-turn orbit of {a}")
    if orbit is None:
        return RotationResult(*args, "chaotic or undecided",
                              f"{a} turns {f[a]:.10g} times per unit time, but {why}; one frequency alone "
                              "cannot tell a quasi-periodic motion from a locked one: give a section for a "
                              "second frequency", senses, None, None, None, av, pd)
    return RotationResult(*args, "periodic rotation",
                          f"{a} rotates periodically, {f[a]:.12g} turns per unit time ({why}); one angle of a "
                          "flow has no second frequency, so no ratio", senses, winding, orbit, mult, av, pd)


def locked_orbit(model, p, av: Frequencies, angles, ratio, options: RotationOptions):
    """Converge the ``p:q`` orbit from the end of the averaging run.

    ``angles`` may be an angle and a section's text (the ratio against a
    section's crossings): the orbit then winds ``p`` times in the angle and
    must cross the section ``q`` times per period.

    Returns
    -------
    (orbit or None, winding dict or None, multipliers or None, str)
        The orbit when it converged with no multiplier outside the unit
        circle (+ ``stable_tol``), else None and why not; for a neutral
        orbit (a resonant torus) None with its multipliers.
    """
    pn, qn = ratio
    f = av.frequencies
    x = np.asarray(av.x_end, float)
    tol = options.stable_tol
    if model.kind == "map":
        from ..maps import map_fixed_point
        a = angles[0]
        s = int(np.sign(f[a])) or 1
        if len(angles) != 1 or qn == 0:
            return None, None, None, "map rotation ratios need one angle and q >= 1"
        w = np.zeros(model.n_states, int)
        w[model.state_index(a)] = s * pn
        fp = map_fixed_point(model, x, p, period=int(qn), winding=w)
        if not fp.converged:
            return None, None, None, f"the period-{qn} point with winding {s * pn} did not converge ({fp.message})"
        mu = np.atleast_1d(fp.multipliers)
        if np.max(np.abs(mu)) > 1 + tol:
            return None, None, None, f"the period-{qn} point found is unstable (|mu| = {np.max(np.abs(mu)):.6g})"
        if _neutral(mu, tol):
            return None, None, mu, _NEUTRAL.format(f"period-{qn} point", _fmt(mu))
        return fp, {a: s * pn}, mu, f"period {qn}, winding {s * pn}, multipliers {_fmt(mu)}"
    if len(angles) == 1:
        return _equilibrium(model, p, x, angles[0], tol) if pn == 0 else (
            None, None, None, "a one-angle flow locks only at an equilibrium (frequency 0)")
    a, b = angles
    section = b not in model.angles
    sa = int(np.sign(f[a])) or 1
    winding = {a: sa * pn}
    if not section:
        winding[b] = (int(np.sign(f[b])) or 1) * qn
    T = pn / abs(f[a]) if pn > 0 else qn / abs(f[b])
    for c in model.angles:  # any further angle: its turns per period from its frequency
        if c not in winding:
            winding[c] = int(round(f.get(c, 0.0) * T)) if c in f else 0
    orb, _, mu, why = _cycle(model, p, x, winding, T, tol, f"{pn}:{qn} orbit")
    if orb is None or not section:
        return orb, (winding if orb is not None else None), mu, why
    n = _crossings_per_period(model, orb, b, options)
    if n != qn:
        return None, None, None, (f"the orbit with winding {winding} converged but crosses {b!r} {n} times per "
                                  f"period, not {qn}")
    return orb, winding, mu, f"{why}, {qn} crossing(s) of {b!r} per period"


def _cycle(model, p, x, winding, T, tol, what):
    """Shoot for the cycle with ``winding`` and period about ``T`` from ``x``: (orbit, winding, mu, why)."""
    from ..periodic import CycleGuess, CycleProblem, solve_cycle
    try:
        orb = solve_cycle(CycleProblem(model, p, winding), CycleGuess(x, T))
    except ValueError as exc:
        return None, None, None, f"the {what} could not be started ({exc})"
    if not orb.converged:
        return None, None, None, f"the {what} with winding {winding} did not converge ({orb.message})"
    mu = np.asarray(orb.multipliers)
    if mu.size and np.max(np.abs(mu)) > 1 + tol:
        return None, None, None, (f"the {what} found is unstable (|mu| = {np.max(np.abs(mu)):.6g}): "
                                  "the motion is not on it")
    if _neutral(mu, tol):
        return None, None, mu, _NEUTRAL.format(what, _fmt(mu))
    return orb, winding, mu, f"period {orb.period:.10g}, multipliers {_fmt(mu)}"


def _crossings_per_period(model, orb, section, options) -> int:
    """Counted crossings of ``section`` in one period of ``orb``, over a window whose ends miss a crossing."""
    from ..backends import get_backend
    be = get_backend(model)
    T = float(orb.period)
    x0 = np.asarray(orb.x0, float)
    tol, steps = options.average.tol, options.average.max_steps
    # from x0 and from half a period on: one of the two windows has no crossing within 1e-6 T of its ends
    for shift in (0.0, 0.5):
        xs = x0 if shift == 0 else be.flow(x0, (0.0, shift * T), orb.p, tol=tol, max_steps=steps)
        tc = crossing_times(model, be, section, xs, 0.0, T, orb.p, tol, steps)
        if not len(tc) or (tc.min() > 1e-6 * T and tc.max() < T * (1 - 1e-6)):
            return len(tc)
    return len(tc)


#: A p:q orbit whose multipliers all lie on the unit circle is one of a family of periodic orbits
#: filling a resonant torus (e.g. uncoupled phase oscillators with commensurate frequencies), not
#: an isolated, attracting locked orbit: the ratio is rational there but nothing locks it.
_NEUTRAL = ("the {} found is neutral (multipliers {} on the unit circle): a resonant torus "
            "filled with periodic orbits, not an isolated locked orbit")


def _neutral(mu, tol) -> bool:
    """Whether every nontrivial multiplier is within ``tol`` of the unit circle (none attracts)."""
    mu = np.atleast_1d(np.asarray(mu))
    return bool(mu.size) and bool(np.all(np.abs(np.abs(mu) - 1.0) <= tol))


def _equilibrium(model, p, x, angle, tol):
    from ..newton import newton
    res = newton(lambda y: model.rhs(y, p), lambda y: model.jacobian(y, p), x)
    if not res.converged:
        return None, None, None, f"no equilibrium near the end state ({res.message})"
    ev = np.linalg.eigvals(model.jacobian(res.x, p))
    if np.max(ev.real) > tol:
        return None, None, None, f"the equilibrium found is unstable (max Re = {np.max(ev.real):.3g})"
    doc = {"kind": "equilibrium", "state": [float(v) for v in res.x],
           "eigenvalues": [[float(v.real), float(v.imag)] for v in ev], "stable": bool(np.all(ev.real < 0))}
    return doc, {angle: 0}, ev, f"equilibrium, eigenvalues {_fmt(ev)}"


def _fmt(mu):
    return "[" + ", ".join(f"{np.real(m):.6g}" if abs(np.imag(m)) < 1e-12 * (1 + abs(m)) else f"{complex(m):.4g}"
                           for m in np.atleast_1d(mu)) + "]"
