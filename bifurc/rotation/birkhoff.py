"""Frequencies of angles and oscillations: plain and weighted Birkhoff averages, with error bars.

The frequency of an angle ``x_k`` of period ``P_k`` is the mean rate of its
lift in turns per unit time (flows) or per iteration (maps),

    f_k = lim_{T -> oo} (x_k(t0 + T) - x_k(t0)) / (P_k T),

signed (the sense of rotation). Two estimators over a window of length ``T``
after a transient:

- ``plain``: the difference quotient above. Its error on quasi-periodic
  motion decays like ``1/T`` (amplitude of the oscillation / (P T)).
- ``weighted``: the weighted Birkhoff average of the rate ``x_k'`` (flows) or
  of the increments ``x_{k,j+1} - x_{k,j}`` (maps),

      WB_T = int_0^1 w(s) x_k'(t0 + s T) ds / int_0^1 w(s) ds,
      w(s) = exp(-1 / (s (1 - s))),

  which converges faster than any power of ``T`` on quasi-periodic (and
  periodic) motion with smooth dynamics (Das, Sander, Saiki, Yorke 2017).
  For flows the weighted sums are integrated as extra quadrature states of
  an augmented heyoka system ``q_k' = w((t - t0)/T) f_k(x)`` (built from the
  model's expressions, the lifts' rates being the angle components of the
  right-hand side), not by post-processing samples, so the quadrature is as
  accurate as the Taylor integration itself.

Every number comes with an error estimate: the difference between the
estimate over the window ``T`` and over its first half ``T/2`` (for the
weighted average the half-window sum is a second quadrature state of the
same run). On quasi-periodic motion that difference is dominated by the
worse (half-window) estimate, so it bounds the error of the reported one.
The plain average's error oscillates in ``T`` (it can vanish at ``T/2`` by
chance), so its error bar is the largest difference from the estimates over
``T/2, 5T/8, 3T/4, 7T/8`` (maps: the same, in iterations).

Defined oscillations (a Poincaré section such as the capsule's swing section
``theta = 0, alpha < 0.2``, grammar of :func:`bifurc.maps.sections.parse_section`)
get the frequency of their counted crossings: plain ``(N - 1)/(t_N - t_1)``,
weighted ``1 / WB(t_{j+1} - t_j)`` (the return times form a sequence of the
induced map, to which the weighted average applies as well).

References
----------
S. Das, Y. Saiki, E. Sander, J. A. Yorke, Quantitative quasiperiodicity,
Nonlinearity 30, 4111 (2017); S. Das, J. A. Yorke, Super convergence of
ergodic averages for quasiperiodic orbits, Nonlinearity 31, 491 (2018).
"""
from __future__ import annotations

import functools
import time as _time
from dataclasses import dataclass, field

import numpy as np

from ..angles import expected_angle
from ..errors import IntegrationError
from ..model import load_model
from ..results import Status
from .._checks import is_integer

__all__ = ["AverageOptions", "Frequencies", "frequencies", "weight", "weight_integral",
           "weighted_average", "mean_frequencies", "section_name", "crossing_times", "ESTIMATORS",
           "check_map_window"]

ESTIMATORS = ("weighted", "plain")

#: The weight's argument is clamped to [EPS, 1 - EPS], where exp(-1/(s(1-s))) < 1.6e-18: the
#: quadrature's right-hand side stays finite at the window's ends and beyond it, and the flat weight
#: there (relative to its integral 0.00703: < 6e-18 of the average) is far below a double's
#: resolution of the sums. A smaller EPS costs steps for nothing: the bump's Taylor radius near the
#: clamp is ~T EPS^2, so heyoka steps finely there (EPS = 1/740, where the weight is below 1e-320,
#: took 51 ms instead of 40 ms for T = 6000 on the capsule, with the same sums to every printed digit).
_EPS = 1.0 / 40.0


def weight(s):
    """The bump ``w(s) = exp(-1/(s(1-s)))`` on (0, 1), 0 outside (array in, array out)."""
    s = np.asarray(s, float)
    out = np.zeros_like(s)
    inside = (s > 0) & (s < 1)
    out[inside] = np.exp(-1.0 / (s[inside] * (1.0 - s[inside])))
    return out


@functools.lru_cache(maxsize=1)
def weight_integral() -> float:
    """``int_0^1 exp(-1/(s(1-s))) ds`` (= 0.00702985840661...), by mpmath's tanh-sinh quadrature."""
    import mpmath
    with mpmath.workdps(30):
        val = mpmath.quad(lambda s: mpmath.exp(-1 / (s * (1 - s))), [0, 0.25, 0.5, 0.75, 1])
    return float(val)


def weighted_average(values) -> float:
    """Discrete weighted Birkhoff average of ``values`` (shape (N,)): ``sum w_j v_j / sum w_j``,
    ``w_j = w((j + 1/2)/N)``."""
    v = np.asarray(values, float)
    if v.size == 0:
        return float("nan")
    w = weight((np.arange(v.size) + 0.5) / v.size)
    return float(np.dot(w, v) / np.sum(w))


@dataclass(frozen=True)
class AverageOptions:
    """How to average (validated).

    Parameters
    ----------
    T : float
        Window length: time units for flows, iterations for maps (rounded
        down to an even integer there).
    transient : float
        Discarded before the window (time or iterations).
    estimator : {"weighted", "plain"}
    tol : float
        Integrator tolerance (flows).
    max_steps : int
        Step budget of one integration (flows).
    """

    T: float = 4000.0
    transient: float = 1000.0
    estimator: str = "weighted"
    tol: float = 1e-15
    max_steps: int = 10**8

    def __post_init__(self):
        if not (np.isfinite(self.T) and self.T > 0):
            raise ValueError(f"AverageOptions.T = {self.T!r}; expected a positive finite number")
        if not (np.isfinite(self.transient) and self.transient >= 0):
            raise ValueError(f"AverageOptions.transient = {self.transient!r}; expected a finite number >= 0")
        if self.estimator not in ESTIMATORS:
            raise ValueError(f"AverageOptions.estimator = {self.estimator!r}; expected one of {ESTIMATORS}")
        if not (np.isfinite(self.tol) and self.tol > 0):
            raise ValueError(f"AverageOptions.tol = {self.tol!r}; expected a positive finite number")
        if not (is_integer(self.max_steps) and self.max_steps >= 1):
            raise ValueError(f"AverageOptions.max_steps = {self.max_steps!r}; expected an integer >= 1")

    @classmethod
    def from_dict(cls, d: dict) -> "AverageOptions":
        """Build from a mapping; an unknown key is an error naming the valid ones."""
        from ..run.options import options_from
        return options_from(cls, d)


@dataclass
class Frequencies:
    """Frequencies of angles and oscillations with their error estimates (plain data).

    Attributes
    ----------
    frequencies : dict of str to float
        Turns per unit time (flows) or per iteration (maps), signed for angles
        (the sense of rotation), positive for sections.
    errors : dict of str to float
        ``|estimate over T - estimate over T/2|`` of each.
    estimator : str
    T, transient : float
    x_end : numpy.ndarray, shape (n,)
        State at the end of the window (lifts).
    t_end : float
    status : str
        ``"ok"``, or ``"failed"`` (the run left the domain or blew up; no numbers then).
    message : str
    seconds : float
        Wall time of the window's integration (the transient excluded).
    """

    frequencies: dict
    errors: dict
    estimator: str
    T: float
    transient: float
    x_end: np.ndarray
    t_end: float
    status: str = "ok"
    message: str = ""
    seconds: float = 0.0
    extra: dict = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.status == "ok"


def _check_angles(model, angles):
    if angles is None:
        return tuple(model.angles)
    angles = tuple(angles)
    for a in angles:
        if a not in model.angles:
            raise ValueError(f"angle {a!r} is not an angle state of model {model.name!r}; expected "
                             f"{expected_angle(model)}")
    if not angles:
        raise ValueError(f"no angles given; expected {expected_angle(model)}")
    return angles


def frequencies(model, params=None, x0=None, *, angles=None, sections=(),
                options: AverageOptions = AverageOptions()) -> Frequencies:
    """Frequencies of the angle states (and of section crossings) after a transient.

    Parameters
    ----------
    model : Model or str
        A flow or a map.
    params : dict or array, optional
    x0 : array_like, shape (n,), optional
        Initial state (default: the model's).
    angles : sequence of str, optional
        Angle states to report (default: all of the model's).
    sections : sequence of str or Section, optional
        Oscillations defined by crossings of a section (flows only); reported
        under the section's text.
    options : AverageOptions

    Returns
    -------
    Frequencies

    Raises
    ------
    KeyboardInterrupt
        Ctrl-C during a map's iterations (which :func:`~bifurc.maps.iterate_map` reports as a status
        instead of raising): no average is taken from part of the window.
    """
    model = load_model(model)
    angles = _check_angles(model, angles)
    p = model.param_vector(params)
    x = np.array(model.x0 if x0 is None else x0, float)
    if x.shape != (model.n_states,):
        raise ValueError(f"x0 has shape {x.shape}; expected ({model.n_states},)")
    if model.kind == "map":
        if sections:
            raise ValueError("sections are for flows; a map's oscillations are its iterates")
        return _map_frequencies(model, p, x, angles, options)
    return _flow_frequencies(model, p, x, angles, tuple(sections), options)


# ---------------------------------------------------------------------------- maps
def check_map_window(T, transient, names=("AverageOptions.T", "AverageOptions.transient")):
    """Refuse a map's window ``T`` and ``transient`` (iterations) beyond :data:`bifurc.maps.options.MAX_COUNT`
    iterations in all (every iterate is kept in memory): a ``ValueError`` naming them as ``names``."""
    from ..maps.options import MAX_COUNT
    if T + transient > MAX_COUNT:
        raise ValueError(f"{names[0]} {T:g} with {names[1]} {transient:g}: a map's window and transient are "
                         f"iterations; expected at most {MAX_COUNT} in all (maps.options.MAX_COUNT)")


def _map_frequencies(model, p, x, angles, opt):
    from ..maps.iterate import iterate_map
    check_map_window(opt.T, opt.transient)
    N = max(2, int(opt.T) // 2 * 2)
    t0 = _time.perf_counter()
    orb = iterate_map(model, x, N, p, transient=int(opt.transient))
    secs = _time.perf_counter() - t0
    if orb.status == Status.INTERRUPTED:
        # iterate_map keeps a Ctrl-C's iterates and says so; an average needs the whole window, and the
        # caller (a staircase, a tongue map) must stop rather than take the next sample
        raise KeyboardInterrupt(orb.message)
    if not orb.ok or len(orb.x) < N + 1:
        return Frequencies({}, {}, opt.estimator, N, opt.transient, orb.x[-1], float("nan"), "failed",
                           orb.message, secs)
    fr, er = {}, {}
    for a in angles:
        k = model.state_index(a)
        P = model.angles[a]
        d = np.diff(orb.x[:, k]) / P
        if opt.estimator == "weighted":
            full, half = weighted_average(d), weighted_average(d[:N // 2])
        else:
            full = float(np.mean(d))
            half = full + max(abs(float(np.mean(d[:int(f * N)])) - full) for f in (0.5, 0.625, 0.75, 0.875))
        fr[a], er[a] = full, abs(full - half)
    return Frequencies(fr, er, opt.estimator, N, opt.transient, orb.x[-1].copy(), float(N), "ok", "", secs)


# ---------------------------------------------------------------------------- flows
def _augmented_integrator(model, angle_idx, tol):
    """heyoka integrator of the model plus the weighted quadratures of the angles' rates.

    States: the model's, then ``q_full[k]`` and ``q_half[k]`` for each angle
    index. Parameters: the model's, then ``t0`` (window start) and ``b = 1/T``.
    ``q_full' = w(clamp((t - t0) b)) f_k``, ``q_half' = w(clamp(2 (t - t0) b)) f_k``.
    """
    from ..backends.heyoka_backend import _import_heyoka, cached_integrator
    from ..backends.heyoka_expr import model_symbol_map, to_heyoka
    hy = _import_heyoka()
    n, m = model.n_states, model.n_params

    def build():
        sm = model_symbol_map(model, hy)
        xs = [sm[s] for s in model.state_symbols]
        rhs = [to_heyoka(e, sm, hy) for e in model.equations]
        nq = 2 * len(angle_idx)
        qs = hy.make_vars(*[f"q{i}" for i in range(nq)])
        qs = [qs] if nq == 1 else list(qs)
        t0, b = hy.par[m], hy.par[m + 1]

        def w(scale):
            s = scale * (hy.time - t0) * b
            s = hy.select(hy.lt(s, _EPS), hy.expression(_EPS), s)
            s = hy.select(hy.gt(s, 1.0 - _EPS), hy.expression(1.0 - _EPS), s)
            return hy.exp(-1.0 / (s * (1.0 - s)))

        w1, w2 = w(1.0), w(2.0)
        sys_ = list(zip(xs, rhs))
        sys_ += [(qs[2 * j], w1 * rhs[k]) for j, k in enumerate(angle_idx)]
        sys_ += [(qs[2 * j + 1], w2 * rhs[k]) for j, k in enumerate(angle_idx)]
        sys_.sort(key=lambda vr: (xs + qs).index(vr[0]))
        t_events = [hy.t_event(to_heyoka(d.expr, sm, hy), direction=hy.event_direction.negative)
                    for d in model.domain]
        return hy.taylor_adaptive(sys_, [0.0] * (n + nq), pars=[0.0] * (m + 2), tol=tol, t_events=t_events)

    return cached_integrator(model, "hyrot", (float(tol), tuple(angle_idx), _EPS, "v1"), build), hy


def _propagate(ta, hy, t1, max_steps, what, max_dt):
    # max_dt: where the weight is clamped (flat) and the model's field is polynomial along the motion
    # (a uniform rotation), every Taylor coefficient past the first vanishes and the step control
    # would jump over the whole window; steps of at most the clamped stretch keep the bump resolved.
    res = ta.propagate_until(float(t1), max_steps=max_steps, max_delta_t=float(max_dt))
    oc = res[0]
    if oc != hy.taylor_outcome.time_limit:
        raise IntegrationError(f"{what}: heyoka stopped at t = {ta.time:.6g} with outcome {oc} "
                               "(left the domain, non-finite state or step limit)")


def _flow_frequencies(model, p, x, angles, sections, opt):
    from ..backends import get_backend
    be = get_backend(model)
    T = float(opt.T)
    idx = [model.state_index(a) for a in angles]
    per = np.array([model.angles[a] for a in angles])
    try:
        if opt.transient > 0:
            x = be.flow(x, (0.0, opt.transient), p, tol=opt.tol, max_steps=opt.max_steps)
    except IntegrationError as exc:
        return Frequencies({}, {}, opt.estimator, T, opt.transient, x, float("nan"), "failed",
                           f"transient: {exc}")
    t0 = float(opt.transient)
    tic = _time.perf_counter()
    fr, er = {}, {}
    try:
        if opt.estimator == "weighted":
            if be.name != "heyoka":
                raise ValueError("the weighted estimator for flows integrates its sums with heyoka, which "
                                 "is not installed; use estimator='plain'")
            ta, hy = _augmented_integrator(model, idx, opt.tol)
            n = model.n_states
            ta.time = t0
            ta.state[:] = 0.0
            ta.state[:n] = x
            ta.pars[:] = np.concatenate([p, [t0, 1.0 / T]])
            _propagate(ta, hy, t0 + T, opt.max_steps, "weighted average", _EPS * T)
            C = weight_integral()
            q = np.array(ta.state[n:], float)
            x_end = np.array(ta.state[:n], float)
            # state order: x, then the quadratures in make_vars order q0, q1, ...: q_{2j} full, q_{2j+1} half
            full = q[0::2] / (C * T) / per
            half = q[1::2] / (C * T / 2) / per
        else:
            # checkpoints at T/2, 5T/8, 3T/4, 7T/8: the plain error oscillates in T, so one comparison
            # (T vs T/2) can vanish by chance; the error bar is the largest difference seen
            fracs = (0.5, 0.625, 0.75, 0.875, 1.0)
            xs, xk, tk = [], x, t0
            for fr_ in fracs:
                xk = be.flow(xk, (tk, t0 + fr_ * T), p, tol=opt.tol, max_steps=opt.max_steps)
                tk = t0 + fr_ * T
                xs.append(xk)
            x_end = xs[-1]
            full = (x_end[idx] - x[idx]) / (per * T)
            parts = np.array([(xc[idx] - x[idx]) / (per * fr_ * T) for xc, fr_ in zip(xs[:-1], fracs[:-1])])
            half = full + np.max(np.abs(parts - full), axis=0)
    except IntegrationError as exc:
        return Frequencies({}, {}, opt.estimator, T, opt.transient, x, float("nan"), "failed", str(exc),
                           _time.perf_counter() - tic)
    secs = _time.perf_counter() - tic
    for a, f1, f2 in zip(angles, full, half):
        fr[a], er[a] = float(f1), float(abs(f1 - f2))
    extra = {}
    for sec in sections:
        name, f, e, note = _section_frequency(model, be, sec, x, t0, T, p, opt)
        fr[name], er[name] = f, e
        if note:
            extra[name] = note
    if not all(np.isfinite(v) for v in fr.values() if v is not None):
        return Frequencies({}, {}, opt.estimator, T, opt.transient, x_end, t0 + T, "failed",
                           "a frequency came out non-finite", secs)
    return Frequencies(fr, er, opt.estimator, T, opt.transient, x_end, t0 + T, "ok", "", secs, extra)


def _section_frequency(model, be, section, x, t0, T, p, opt):
    """(name, frequency, error, note) of the counted crossings of ``section`` in [t0, t0 + T]."""
    name = section_name(model, section)
    tc = crossing_times(model, be, section, x, t0, T, p, opt.tol, opt.max_steps)
    if len(tc) < 5:
        return name, 0.0 if len(tc) <= 1 else float("nan"), float("nan"), (
            f"{len(tc)} counted crossings in the window: no oscillation (frequency 0)" if len(tc) <= 1
            else f"only {len(tc)} counted crossings in the window: frequency not estimated")
    dt = np.diff(tc)
    h = len(dt) // 2
    if opt.estimator == "weighted":
        full, half = 1.0 / weighted_average(dt), 1.0 / weighted_average(dt[:h])
    else:
        full, half = len(dt) / (tc[-1] - tc[0]), h / (tc[h] - tc[0])
    return name, float(full), float(abs(full - half)), ""


def section_name(model, section) -> str:
    """The key under which :func:`frequencies` reports ``section`` (its text)."""
    from ..maps.sections import parse_section
    sec = parse_section(section, model) if isinstance(section, str) else section
    return sec.text or str(section)


def crossing_times(model, be, section, x, t0, T, p, tol=1e-15, max_steps=10**8) -> np.ndarray:
    """Times of the counted crossings of ``section`` (str or Section) from ``x`` at ``t0`` over ``[t0, t0 + T]``."""
    from ..maps.sections import SectionFunctions, parse_section
    sec = parse_section(section, model) if isinstance(section, str) else section
    fns = SectionFunctions(model, sec)
    tr = be.trajectory(np.asarray(x, float), (t0, t0 + T), p, t_eval=np.array([t0, t0 + T]), events=(sec.event(),),
                       tol=tol, max_steps=max_steps)
    rec = tr.events[0]
    keep = fns.accept(rec.x, p) if len(rec.t) else np.zeros(0, bool)
    return np.asarray(rec.t)[keep]


def mean_frequencies(model, traj, transient: float = 0.0) -> dict:
    """Signed mean rotation frequency of each angle state of a trajectory, by name (plain average).

    Parameters
    ----------
    model : Model
    traj : Trajectory
    transient : float
        Time discarded at the start.

    Returns
    -------
    dict of str to float
        Rotations (turns) per unit time, for each angle of ``model``, measured on
        the lift between the first sample at or after ``transient`` and the end.
    """
    t, x = traj.t, traj.x
    i0 = int(np.searchsorted(t, t[0] + transient))
    if i0 >= len(t) - 1:
        raise ValueError(f"transient = {transient} leaves fewer than 2 samples of the trajectory "
                         f"(it spans {t[0]}..{t[-1]})")
    dt = t[-1] - t[i0]
    return {name: float((x[-1, model.state_index(name)] - x[i0, model.state_index(name)]) / (period * dt))
            for name, period in model.angles.items()}
