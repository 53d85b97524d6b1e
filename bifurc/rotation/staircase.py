"""The Devil's staircase over one parameter: sampled ratios, plateaus whose edges are located folds.

Steps (:func:`staircase`):

1. *Sampling.* :func:`~bifurc.rotation.locking.rotation` at a uniform grid
   of the parameter, from every initial state of ``starts`` and (``follow``)
   from the end states of the nearest computed samples below and above, so
   that attractors which coexist near an edge are met. Then adaptively:
   an interval whose ends differ (another ratio, locked vs not, or unlocked
   estimates further apart than ``refine_tol`` in ``rho = |f_a|/(|f_a| + |f_b|)``)
   gets its midpoint, until ``max_samples`` or ``min_width``. Between two
   plateaus ``a/b`` and ``c/d`` the Farey mediant ``(a + c)/(b + d)`` (the
   next tongue of the Stern-Brocot tree, ``q <= max_q``) is searched by
   bisection on the estimate.
2. *Plateaus.* Runs of consecutive samples locked at one ratio. Each edge is
   bracketed by ``bisections`` bisection steps on locked / not locked, then
   located exactly as a fold of the locked orbit continued to its ends from
   the run's middle sample: flows with two angles, the LPC of the ``p:q``
   cycle (:func:`bifurc.periodic.continue_cycle`, whose branch is the
   tongue's loop of node and saddle orbits, closed at two LPCs); maps, the
   LP of the period-``q`` point (:class:`bifurc.maps.MapFixedPointProblem`);
   one-angle flows, the LP of the equilibrium
   (:func:`bifurc.continuation.continue_equilibrium`). Where a cycle's
   family has no fold on one side, the edge there is its torus bifurcation
   (NS, ``*_end`` ``"torus (NS)"``): the strongly forced oscillator's 1:1
   tongue ends so. One angle of a flow against a section (``against``) is
   staircased like two angles. A plateau that runs
   past the range has that edge at the bound (``*_point`` None, ``*_end``
   ``"bound"``). A fold outside the bisection bracket is reported
   (``*_in_bracket`` False): the locked orbit then coexists with another
   attractor beyond where the samples saw it.
3. *Gaps* between plateaus and *coexistence* (samples whose starts reached
   different ratios) are reported.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..model import load_model
from ..results import Status
from .locking import RotationOptions, RotationResult, rotation
from .._checks import is_integer

__all__ = ["StaircaseOptions", "Staircase", "Sample", "Plateau", "staircase", "rho_of", "locate_edges"]


@dataclass(frozen=True)
class StaircaseOptions:
    """Options of :func:`staircase` (validated).

    Parameters
    ----------
    rotation : RotationOptions
    samples : int
        Initial uniform samples (>= 2).
    max_samples : int
        Budget of samples, bisections and Farey searches included.
    min_width : float
        Smallest interval refined, as a fraction of the range.
    refine_tol : float
        Unlocked neighbours further apart than this in ``rho`` are refined.
    bisections : int
        Bisection steps bracketing each edge before it is located as a fold.
    farey : bool
        Search the Farey mediants between neighbouring plateaus.
    follow : bool
        Also start each sample from the end states of its computed neighbours.
    continuation : dict
        Keyword options for the fold-locating continuations (``ds``, ``ds_max``, ``max_points``).
    """

    rotation: RotationOptions = field(default_factory=RotationOptions)
    samples: int = 12
    max_samples: int = 60
    min_width: float = 1e-3
    refine_tol: float = 0.02
    bisections: int = 3
    farey: bool = True
    follow: bool = True
    continuation: dict = field(default_factory=dict)

    def __post_init__(self):
        if not isinstance(self.rotation, RotationOptions):
            raise ValueError(f"StaircaseOptions.rotation = {self.rotation!r}; expected a RotationOptions")
        for name, low in (("samples", 2), ("max_samples", 2), ("bisections", 0)):
            v = getattr(self, name)
            if not (is_integer(v) and v >= low):
                raise ValueError(f"StaircaseOptions.{name} = {v!r}; expected an integer >= {low}")
        for name in ("min_width", "refine_tol"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise ValueError(f"StaircaseOptions.{name} = {v!r}; expected a positive finite number")
        bad = set(self.continuation) - {"ds", "ds_max", "ds_min", "max_points"}
        if bad:
            raise ValueError(f"StaircaseOptions.continuation: unknown key(s) {sorted(bad)}; valid: "
                             "ds, ds_max, ds_min, max_points")

    @classmethod
    def from_dict(cls, d: dict) -> "StaircaseOptions":
        """Build from a mapping; an unknown key is an error naming the valid ones."""
        from ..run.options import options_from
        return options_from(cls, d)


def rho_of(res: RotationResult) -> float:
    """``|f_a| / (|f_a| + |f_b|)`` in [0, 1] (two angles; ``p/(p+q)`` when locked), else the estimate."""
    if len(res.angles) == 2 and res.frequencies:
        A, B = (abs(res.frequencies[a]) for a in res.angles)
        return A / (A + B) if A + B > 0 else math.nan
    return res.estimate


@dataclass
class Sample:
    """One parameter value: the result from each start (the first is the reported one)."""

    value: float
    results: list
    evidence: str = ""

    @property
    def main(self) -> RotationResult:
        locked = [r for r in self.results if r.locked]
        return locked[0] if locked else self.results[0]

    @property
    def ratio(self):
        return self.main.ratio

    @property
    def ratios(self) -> set:
        return {r.ratio for r in self.results if r.status != "failed"}

    def to_dict(self) -> dict:
        m = self.main
        return {"value": self.value, "frequencies": dict(m.frequencies), "errors": dict(m.errors),
                "ratio": None if m.ratio is None else list(m.ratio), "estimate": m.estimate, "error": m.error,
                "rho": rho_of(m), "status": m.status, "evidence": self.evidence,
                "attractors": [{"ratio": None if r.ratio is None else list(r.ratio), "status": r.status,
                                "estimate": r.estimate} for r in self.results]}


@dataclass
class Plateau:
    """A locked interval ``p:q`` with its edges (plain data)."""

    p: int
    q: int
    lo: float
    hi: float
    lo_point: dict | None
    hi_point: dict | None
    lo_end: str
    hi_end: str
    lo_bracket: tuple
    hi_bracket: tuple
    winding: dict
    samples: int
    locked: RotationResult | None = field(default=None, repr=False)
    lo_sp: object = field(default=None, repr=False)
    hi_sp: object = field(default=None, repr=False)

    def to_dict(self) -> dict:
        return {"p": self.p, "q": self.q, "lo": self.lo, "hi": self.hi, "lo_point": self.lo_point,
                "hi_point": self.hi_point, "lo_end": self.lo_end, "hi_end": self.hi_end,
                "lo_bracket": list(self.lo_bracket), "hi_bracket": list(self.hi_bracket),
                "width": self.hi - self.lo, "winding": dict(self.winding), "samples": self.samples}


@dataclass
class Staircase:
    """Result of :func:`staircase` (plain data). ``kind``: the model's, ``"flow"`` or ``"map"``."""

    parameter: str
    range: tuple
    angles: tuple
    samples: list
    plateaus: list
    gaps: list
    coexistence: list
    params: dict
    status: str = "ok"
    message: str = ""
    seconds: float = 0.0
    kind: str = "flow"

    def to_dict(self) -> dict:
        """The JSON document of ``bifurc staircase --json``."""
        return {"parameter": self.parameter, "range": list(self.range), "angles": list(self.angles),
                "samples": [s.to_dict() for s in self.samples], "plateaus": [p.to_dict() for p in self.plateaus],
                "gaps": list(self.gaps), "coexistence": list(self.coexistence), "params": dict(self.params),
                "status": self.status, "message": self.message, "seconds": self.seconds}


class _Sampler:
    """Computes and keeps the samples (sorted by value), with the budget."""

    def __init__(self, model, params, name, angles, starts, options, progress, against=None):
        self.model, self.name, self.angles, self.against = model, name, angles, against
        self.base = model.param_vector(params)
        self.ip = model.param_index(name)
        self.starts = starts
        self.opt = options
        self.samples: dict = {}
        self.progress = progress

    def params_at(self, v):
        p = self.base.copy()
        p[self.ip] = v
        return p

    @property
    def left(self) -> int:
        return self.opt.max_samples - len(self.samples)

    def at(self, v) -> Sample:
        v = float(v)
        if v in self.samples:
            return self.samples[v]
        p = self.params_at(v)
        starts = list(self.starts)
        if self.opt.follow and self.samples:
            keys = np.array(sorted(self.samples))
            for nb in (keys[keys < v][-1:], keys[keys > v][:1]):
                for k in nb:  # the neighbour's reported attractor only (not all its starts: no blow-up)
                    if self.samples[k].main.status != "failed":
                        starts.append(self.samples[k].main.averages.x_end)
        results = []
        for x0 in _distinct(self.model, starts):
            results.append(rotation(self.model, p, x0, angles=self.angles, against=self.against,
                                    options=self.opt.rotation))
        s = Sample(v, results)
        self.samples[v] = s
        if self.progress is not None:
            self.progress.update(1)
        return s

    def sorted(self) -> list:
        return [self.samples[k] for k in sorted(self.samples)]


def _distinct(model, states):
    """Drop starts equal (angles modulo their periods) to an earlier one, to 1e-3."""
    out = []
    mask = model.angle_mask
    per = np.where(mask, model.periods, 1.0)
    for x in states:
        x = np.asarray(x, float)
        for y in out:
            d = x - y
            d = np.where(mask, (d + per / 2) % per - per / 2, d)
            if np.max(np.abs(d)) < 1e-3:
                break
        else:
            out.append(x)
    return out


def _key(s: Sample):
    m = s.main
    return ("L", m.ratio) if m.locked else ("U", m.status)


def _differ(a: Sample, b: Sample, tol: float) -> bool:
    if _key(a) != _key(b) or a.ratios != b.ratios:
        return True
    if a.main.locked:
        return False
    ra, rb = rho_of(a.main), rho_of(b.main)
    return not (np.isfinite(ra) and np.isfinite(rb)) or abs(ra - rb) > tol


def _refine(sm: _Sampler, lo, hi):
    width = sm.opt.min_width * (hi - lo)
    while sm.left > 0:
        ss = sm.sorted()
        todo = [(b.value - a.value, a, b) for a, b in zip(ss, ss[1:])
                if b.value - a.value > width and _differ(a, b, sm.opt.refine_tol)]
        if not todo:
            return
        todo.sort(key=lambda t: -t[0])
        for _, a, b in todo[:max(1, sm.left)]:
            if sm.left <= 0:
                return
            sm.at(0.5 * (a.value + b.value))


def _cmp(frac, r):
    """sign(p/q - r) without dividing (q may be 0: 1/0 is +inf)."""
    p, q = frac
    if math.isinf(r):
        return -1 if q > 0 else 0
    d = p - r * q
    return 0 if d == 0 else (1 if d > 0 else -1)


def _farey(sm: _Sampler, max_q: int, lo, hi):
    """Search the Farey mediant between neighbouring plateaus by bisection on the estimate."""
    width = sm.opt.min_width * (hi - lo)
    tried = set()
    while sm.left > 0:
        ss = sm.sorted()
        runs = [(r, ss[i].value, ss[j].value) for r, i, j in _runs(ss)]  # values: indices move as samples come
        found = False
        for (r1, _, x1), (r2, x2, _) in zip(runs, runs[1:]):
            (a, b), (c, d) = r1, r2
            med = (a + c, b + d)
            if med[1] > max_q or med[0] > max_q or (r1, r2) in tried or abs(a * d - b * c) != 1:
                continue
            tried.add((r1, r2))
            x_lo, x_hi = x1, x2
            # which way the estimate moves across the gap: from r1 to r2
            up = _cmp(r2, (a / b) if b else math.inf) > 0
            for _ in range(16):
                if sm.left <= 0 or x_hi - x_lo < width * 1e-3:
                    break
                s = sm.at(0.5 * (x_lo + x_hi))
                if s.main.locked and s.ratio == med:
                    found = True
                    break
                if s.main.locked and s.ratio not in (r1, r2):
                    found = True  # another tongue in the gap: a new pair of neighbours to search
                    break
                r = s.main.estimate
                if s.ratio == r1:
                    x_lo = s.value
                elif s.ratio == r2:
                    x_hi = s.value
                elif not np.isfinite(s.main.error) or s.main.status == "failed":
                    break
                else:
                    c0 = _cmp(med, r)
                    if (c0 > 0) == up:  # the mediant lies further on: move the low end
                        x_lo = s.value
                    else:
                        x_hi = s.value
        if not found:
            return


def _runs(ss):
    """Maximal runs of consecutive samples locked at one ratio: [(ratio, first index, last index)]."""
    out = []
    for i, s in enumerate(ss):
        r = s.ratio if s.main.locked else None
        if r is not None and out and out[-1][0] == r and out[-1][2] == i - 1:
            out[-1] = (r, out[-1][1], i)
        elif r is not None:
            out.append((r, i, i))
    return out


def _bisect(sm: _Sampler, inner, outer, ratio, steps):
    """Shrink [inner (locked at ratio), outer (not)] by bisection; returns (inner, outer)."""
    for _ in range(steps):
        if sm.left <= 0:
            break
        s = sm.at(0.5 * (inner + outer))
        if s.main.locked and s.ratio == ratio:
            inner = s.value
        else:
            outer = s.value
    return inner, outer


def staircase(model, params, name: str, value_range, *, angles=None, starts=None, against=None,
              options: StaircaseOptions = StaircaseOptions(), progress=None) -> Staircase:
    """The staircase of the frequency ratio over ``name`` in ``value_range``; plateau edges as folds.

    Parameters
    ----------
    model : Model or str
    params : dict, optional
        The other parameters.
    name : str
        The parameter varied.
    value_range : (float, float)
    angles : sequence of str, optional
        As for :func:`~bifurc.rotation.locking.rotation`.
    starts : sequence of array_like, optional
        Initial states tried at every sample (default: the model's).
    against : str, optional
        A section whose crossings are the second frequency of one angle of a
        flow (:func:`~bifurc.rotation.locking.rotation`): the plateaus are
        ``p`` turns of the angle per ``q`` crossings.
    options : StaircaseOptions
    progress : tqdm-like, optional
        Gets ``update(1)`` per sample.

    Returns
    -------
    Staircase
        ``status`` ``"ok"``, or ``"interrupted"`` after a KeyboardInterrupt
        (Ctrl-C): then the samples finished so far and the plateaus whose
        edges were located.
    """
    import time
    t0 = time.perf_counter()
    model = load_model(model)
    if name not in model.param_names:
        raise ValueError(f"parameter {name!r} is not one of {list(model.param_names)}")
    lo, hi = (float(v) for v in value_range)
    if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
        raise ValueError(f"range {value_range!r}; expected finite A < B")
    if angles is None:
        angles = tuple(model.angles)[:2]
    starts = [model.x0] if starts is None else [np.asarray(x, float) for x in starts]
    sm = _Sampler(model, params, name, tuple(angles), starts, options, progress, against)
    if against is not None:
        from .birkhoff import section_name
        if model.kind == "map" or len(angles) != 1:
            raise ValueError(f"against = {against!r}: a section is the second frequency of one angle of a flow; "
                             f"got angles {list(angles)} of a {model.kind}")
        angles = tuple(angles) + (section_name(model, against),)
    plateaus, interrupted = [], False
    try:
        for v in np.linspace(lo, hi, options.samples):
            sm.at(v)
        if options.farey:  # the tree's tongues first, then the budget left for refinement
            _farey(sm, options.rotation.max_q, lo, hi)
        _refine(sm, lo, hi)
        ss = sm.sorted()
        for ratio, i, j in _runs(ss):
            plateaus.append(_plateau(sm, ss, ratio, i, j, lo, hi))
    except KeyboardInterrupt:
        # Ctrl-C: keep what finished (every sample computed, every plateau whose edges were located);
        # the sample or plateau in progress is dropped
        interrupted = True
    plateaus = _merge(sorted(plateaus, key=lambda p: p.lo))
    gaps = [{"lo": a.hi, "hi": b.lo, "between": [[a.p, a.q], [b.p, b.q]],
             "statuses": sorted({s.main.status for s in sm.sorted() if a.hi < s.value < b.lo}),
             "intermittent": _intermittent(sm, a, b)}
            for a, b in zip(plateaus, plateaus[1:]) if b.lo > a.hi]
    coex = [{"value": s.value, "ratios": [None if r is None else list(r) for r in sorted(s.ratios, key=str)]}
            for s in sm.sorted() if len(s.ratios) > 1]
    msg = f"{len(sm.samples)} samples, {len(plateaus)} plateaus"
    if interrupted:
        msg = (f"interrupted (KeyboardInterrupt) with {msg} finished: the samples so far, and only the plateaus "
               "whose edges were located (gaps between them unchecked)")
    return Staircase(name, (lo, hi), tuple(angles), sm.sorted(), plateaus, gaps, coex,
                     model.param_dict(sm.base), Status.INTERRUPTED.value if interrupted else "ok", msg,
                     time.perf_counter() - t0, model.kind)


def _intermittent(sm, a, b, near: float = 0.25):
    """Undecided samples of the gap between plateaus ``a`` and ``b`` that lie near a located fold edge.

    Just past a saddle-node of cycles the motion is intermittent (type I, Pomeau-Manneville):
    long laminar stretches near the ghost of the vanished ``p:q`` orbit, of mean length
    ~ (distance to the fold)^(-1/2), interrupted by slips, so that averages over a window of
    fixed length do not settle. Each such sample (within ``near`` of the gap's width from the
    fold) gets that evidence; returns the notes.
    """
    notes = []
    width = b.lo - a.hi
    for s in sm.sorted():
        if not (a.hi < s.value < b.lo) or s.main.status != "chaotic or undecided":
            continue
        cands = [(d, pl) for d, pl, end in ((s.value - a.hi, a, a.hi_end), (b.lo - s.value, b, b.lo_end))
                 if end == "fold"]
        if not cands:
            continue
        d, pl = min(cands, key=lambda c: c[0])
        if d <= near * width:
            s.evidence = (f"intermittent near the {pl.p}:{pl.q} fold at {sm.name} = "
                          f"{pl.hi if pl is a else pl.lo:.8g} (distance {d:.2e}): laminar stretches near the "
                          f"ghost of the {pl.p}:{pl.q} orbit keep the averages over T = "
                          f"{sm.opt.rotation.average.T:g} from settling")
            notes.append({"value": s.value, "evidence": s.evidence})
    return notes


def _merge(plateaus):
    """One plateau per ratio and interval: runs split by an undecided sample but with the same located
    folds (or overlapping intervals) are one plateau."""
    out = []
    for pl in plateaus:
        prev = out[-1] if out else None
        if prev is not None and (prev.p, prev.q) == (pl.p, pl.q) and pl.lo <= prev.hi + 1e-9 * (1 + abs(prev.hi)):
            prev.hi, prev.hi_point, prev.hi_end, prev.hi_bracket, prev.hi_sp = (
                max(prev.hi, pl.hi), pl.hi_point if pl.hi >= prev.hi else prev.hi_point,
                pl.hi_end if pl.hi >= prev.hi else prev.hi_end, pl.hi_bracket if pl.hi >= prev.hi else prev.hi_bracket,
                pl.hi_sp if pl.hi >= prev.hi else prev.hi_sp)
            prev.samples += pl.samples
            continue
        out.append(pl)
    return out


def _plateau(sm, ss, ratio, i, j, lo, hi) -> Plateau:
    steps = sm.opt.bisections
    lo_in, lo_out = ss[i].value, (ss[i - 1].value if i > 0 else None)
    hi_in, hi_out = ss[j].value, (ss[j + 1].value if j + 1 < len(ss) else None)
    if lo_out is not None:
        lo_in, lo_out = _bisect(sm, lo_in, lo_out, ratio, steps)
    if hi_out is not None:
        hi_in, hi_out = _bisect(sm, hi_in, hi_out, ratio, steps)
    mid = ss[(i + j) // 2].main
    lo_pt, hi_pt, lo_sp, hi_sp = locate_edges(sm.model, mid, sm.name, (lo, hi), sm.opt.continuation)
    lo_br = (lo_out if lo_out is not None else lo, lo_in)
    hi_br = (hi_in, hi_out if hi_out is not None else hi)
    for pt, br in ((lo_pt, lo_br), (hi_pt, hi_br)):
        if pt is not None:
            pt["in_bracket"] = bool(min(br) - 1e-12 <= pt["value"] <= max(br) + 1e-12)
    return Plateau(int(ratio[0]), int(ratio[1]),
                   lo_pt["value"] if lo_pt else (lo if lo_out is None else 0.5 * sum(lo_br)),
                   hi_pt["value"] if hi_pt else (hi if hi_out is None else 0.5 * sum(hi_br)),
                   lo_pt, hi_pt,
                   _end_name(lo_pt, lo_out), _end_name(hi_pt, hi_out),
                   lo_br, hi_br, dict(mid.winding or {}), j - i + 1, mid, lo_sp, hi_sp)


def _end_name(pt, out) -> str:
    """How a plateau's edge was found: ``"fold"`` (LP / LPC), ``"torus (NS)"``, ``"bound"`` or a bracket only."""
    if pt is not None:
        return "torus (NS)" if pt["kind"] == "NS" else "fold"
    return "bound" if out is None else "bracket only (no fold located)"


def locate_edges(model, res: RotationResult, name: str, value_range, cont: dict | None = None):
    """The folds below and above a locked result's parameter value, by continuing its orbit.

    Returns
    -------
    (dict or None, dict or None, SpecialPoint or None, SpecialPoint or None)
        ``{"value", "kind", "state", "multipliers", "period", ...}`` of the nearest
        fold below and above (None where the continuation reached the bound first),
        then the special points themselves (for two-parameter continuation). For a
        flow's cycle, a side with no fold gets its nearest torus bifurcation
        (``kind`` ``"NS"``): there the locked orbit loses stability to a torus.

    Raises
    ------
    KeyboardInterrupt
        When Ctrl-C stopped one of the continuations (the engine ends the walk
        instead of raising): a fold missing from half a branch is no edge.
    """
    from ..continuation.branch import not_interrupted
    cont = dict(cont or {})
    v0 = float(res.params[name])
    lo, hi = value_range
    kinds_lp = "LP"
    if model.kind == "map":
        branch = not_interrupted(_map_branch(model, res, name, lo, hi, cont))
    elif len(res.angles) == 1:
        from ..continuation import continue_equilibrium
        branch = not_interrupted(continue_equilibrium(model, name, res.params, np.asarray(res.orbit["state"], float),
                                                      lam_range=(lo, hi), **{"max_points": 300, **cont}))
    else:
        from ..periodic import CycleProblem, continue_cycle
        kinds_lp = "LPC"
        pr = CycleProblem(model, res.orbit.p, res.winding)
        kw = {"ds_max": 0.5, "max_points": 200, **cont}
        # Up first: a tongue's family is a loop (node orbits, a fold, saddle orbits, the other fold) that
        # the walk closes, finding both edges; down only for the fold it did not reach.
        branch = not_interrupted(continue_cycle(pr, res.orbit, name, lam_range=(lo, hi), direction=1, **kw))
        sps = list(branch.points_of(kinds_lp))
        ns = list(branch.points_of("NS"))
        if not [sp for sp in sps if sp.lam < v0]:
            down = not_interrupted(continue_cycle(pr, res.orbit, name, lam_range=(lo, hi), direction=-1, **kw))
            sps += down.points_of(kinds_lp)
            ns += down.points_of("NS")
        b = _nearest(sps, v0, kinds_lp)
        # A side with no fold: the locked orbit may lose its stability in a torus bifurcation instead (a
        # forced oscillator's strongly forced 1:1 tongue: the response's free oscillation comes back with
        # a complex pair of multipliers crossing the unit circle). With no fold on that side, the nearest
        # NS is the first change of stability met from the stable start: that edge.
        lo_doc, hi_doc, lo_sp, hi_sp = b
        if lo_sp is None or hi_sp is None:
            nlo, nhi, nlo_sp, nhi_sp = _nearest(ns, v0, "NS")
            if lo_sp is None:
                lo_doc, lo_sp = nlo, nlo_sp
            if hi_sp is None:
                hi_doc, hi_sp = nhi, nhi_sp
        return lo_doc, hi_doc, lo_sp, hi_sp
    return _nearest(branch.points_of(kinds_lp), v0, kinds_lp)


def _nearest(sps, v0, kinds_lp):
    below = [sp for sp in sps if sp.lam < v0]
    above = [sp for sp in sps if sp.lam > v0]
    b = max(below, key=lambda sp: sp.lam) if below else None
    a = min(above, key=lambda sp: sp.lam) if above else None
    return _fold_doc(b, kinds_lp), _fold_doc(a, kinds_lp), b, a


def _map_branch(model, res, name, lo, hi, cont):
    from ..continuation import PALC, ContinuationOptions, continuation
    from ..maps import MapFixedPointProblem
    fp = res.orbit
    prob = MapFixedPointProblem(model, name, res.params, fp.x, period=int(fp.period), winding=fp.winding)
    # Each direction reaches its fold within a few steps and then turns back along the unstable
    # points (the family is a loop through the q points of the orbit): a short walk is enough.
    opts = ContinuationOptions(**{"direction": 0, "ds": 1e-3, "ds_max": 0.02, "max_points": 60,
                                  "lam_min": lo, "lam_max": hi, **cont})
    return continuation(prob, PALC(), opts)


def _fold_doc(sp, kind):
    if sp is None:
        return None
    mu = np.atleast_1d(sp.data.get("multipliers", sp.data.get("eigenvalues", [])))
    doc = {"value": float(sp.lam), "kind": kind, "state": [float(v) for v in np.atleast_1d(sp.state)],
           "multipliers": [[float(np.real(m)), float(np.imag(m))] for m in mu],
           "params": [float(v) for v in sp.params]}
    if "period" in sp.data:
        doc["period"] = float(sp.data["period"])
    return doc
