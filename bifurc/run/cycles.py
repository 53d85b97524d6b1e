"""Run: find one periodic orbit; continue cycles in one parameter, then a special point in two."""
from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass

import numpy as np

from ..diagram import BifurcationDiagram
from ..errors import StartFailed
from .common import check_choices, model_of, params_of, ranges_within_bounds, reduced_state, state_vector
from .curves import follow_point
from .equilibria import continue_equilibria
from .options import CYCLE_CURVES, CycleStart, Steps, check_range
from .progress import watch
from .result import PROFILES_INTERRUPTED, ContinuationRun

__all__ = ["CycleRun", "find_cycle", "continue_cycles", "shooting_method", "orbit_profile", "add_orbit_profiles", "save_cycle"]


@dataclass
class CycleRun:
    """One periodic orbit and how it was found.

    Attributes
    ----------
    model : Model
    params : dict
    problem : CycleProblem
        Model, parameters and winding of the orbit.
    orbit : PeriodicOrbit
        Converged or not (``orbit.converged``, ``orbit.status``, ``orbit.message``).
    detected_winding : dict or None
        The winding read off the integration (``from_integration`` starts).
    wall_s : float
    """

    model: object
    params: dict
    problem: object
    orbit: object
    detected_winding: dict | None = None
    wall_s: float = 0.0


def shooting_method(segments: int):
    """Single shooting for 1 segment, multiple shooting otherwise."""
    from ..periodic import MultipleShooting, SingleShooting
    return SingleShooting() if segments == 1 else MultipleShooting(segments)


def _guess(model, start):
    g = np.asarray(start.guess, float).reshape(-1)
    n = model.n_states
    if len(g) != n + 1:
        raise ValueError(f"--guess {','.join(f'{v:g}' for v in g)}: expected {n} states "
                         f"({', '.join(model.state_names)}) followed by the period")
    if not g[n] > 0:
        raise ValueError(f"--guess: the period (its last item) is {g[n]:g}; expected a time > 0")
    return g[:n], float(g[n])


def find_cycle(model, params=None, start: CycleStart = CycleStart(), *, floquet_segments: int = 8) -> CycleRun:
    """Find one periodic orbit of a flow: from ``start.guess`` (states and period) by shooting, else
    from an integration of ``start.from_integration`` (default 1000) time units.

    ``floquet_segments`` is :class:`~bifurc.periodic.shooting.ShootingOptions`'s: with single shooting
    the orbit's multipliers come from a periodic QR on that many slices of it (8 variational flows
    more), with 1 from the monodromy of the solve's last Newton iteration (no flow more).

    Returns a :class:`CycleRun`; a solve that did not converge is reported in ``orbit.status``.
    """
    from ..periodic import CycleGuess, CycleProblem, cycle_from_integration, solve_cycle
    from ..periodic.shooting import ShootingOptions
    model = model_of(model)
    params = params_of(model, params)
    if model.kind != "flow":
        raise ValueError(f"model {model.name!r} is a {model.kind}; periodic orbits need a flow "
                         "(a map's periodic points: --period K)")
    if start.from_hopf:
        raise ValueError("from_hopf starts a cycle branch (continue_cycles), not one cycle")
    winding = dict(start.winding) if start.winding else None
    method = shooting_method(start.segments)
    options = ShootingOptions(floquet_segments=floquet_segments)
    t0 = time.perf_counter()
    if start.guess is not None:
        x0, T = _guess(model, start)
        problem = CycleProblem(model, params, winding)
        orbit = solve_cycle(problem, CycleGuess(x0, T), method, options)
        problem, orbit = _once_round(problem, orbit, method, options)
        return CycleRun(model, params, problem, _winding_hint(problem, orbit, x0, T), None, time.perf_counter() - t0)
    T_tr = 1000.0 if start.from_integration is None else float(start.from_integration)
    x_start = None if start.x0 is None else state_vector(model, start.x0, "--x0")
    probe = CycleProblem(model, params, None)
    orbit, guess = cycle_from_integration(probe, x_start, T_tr, method, options, winding=winding)
    orbit = _slowly_attracting(probe, orbit, guess)
    problem, orbit = _once_round(CycleProblem(model, params, guess.winding), orbit, method, options)
    return CycleRun(model, params, problem, orbit, dict(problem.winding_map) if guess.winding is not None else None,
                    time.perf_counter() - t0)


def _slowly_attracting(problem, orbit, guess):
    """``orbit``, status ``equilibrium`` naming the equilibrium, where no close return converged (``aperiodic``)
    because the integration spirals onto a stable equilibrium too slowly to have reached it (a weakly stable
    focus next to a Hopf point: the close returns are turns of the spiral); the test is
    :func:`bifurc.scan.classify`'s, from the state after the transient."""
    from ..results import Status
    if orbit.status != Status.APERIODIC:
        return orbit
    from ..scan.classify import ClassifyOptions, _slow_equilibrium
    eq = _slow_equilibrium(problem.model, problem.p, guess.x0, ClassifyOptions())
    if eq is None:
        return orbit
    model = problem.model
    at = ", ".join(f"{k} = {v:.10g}" for k, v in zip(model.state_names, eq.x))
    return dataclasses.replace(orbit, status=Status.EQUILIBRIUM, message=(
        f"the integration approaches a slowly attracting equilibrium at {at}, not a periodic orbit "
        f"({eq.evidence['message']}); a cycle, if any, is elsewhere: try another --x0 or a --guess"))


def _winding_hint(problem, orbit, x0, T):
    """``orbit`` with a hint in its message where a solve from a guess failed on a model with angles and
    no winding was given: the turns of each angle over ``T`` along the guess's own flow (a rotation
    sought as an orbit that does not wind collapses onto an equilibrium or does not converge)."""
    model = problem.model
    if orbit.converged or not model.angles or any(problem.winding_map.values()):
        return orbit
    from ..errors import IntegrationError
    from ..integrate import integrate
    names = list(model.angles)
    hint = (f"; model {model.name!r} has the angle state{'s' * (len(names) > 1)} {', '.join(names)} and no "
            "winding was given")
    try:
        xT = np.asarray(integrate(model, x0, T, problem.p).x[-1], float)
    except (IntegrationError, ValueError):
        xT = None
    if xT is not None and np.all(np.isfinite(xT)):
        turns = {a: (xT[model.state_index(a)] - x0[model.state_index(a)]) / model.angles[a] for a in names}
        wind = {a: int(round(t)) for a, t in turns.items() if round(t) != 0}
        if wind:
            told = ", ".join(f"{a} {t:.3g} times" for a, t in turns.items())
            try_ = ",".join(f"{a}={k}" for a, k in wind.items())
            return dataclasses.replace(orbit, message=orbit.message + hint + f": over T = {T:g} the guess's flow "
                                       f"turns {told}; try the winding {try_} (--winding {try_})")
    return dataclasses.replace(orbit, message=orbit.message + hint + f": an orbit that winds round "
                               f"{'them' if len(names) > 1 else 'it'} needs one (--winding NAME=K; "
                               "--from-integration detects it)")


#: The most times round one orbit that :func:`find_cycle` looks for in a converged solution.
MAX_TRAVERSALS = 12


def traversals(model, orbit, max_k: int = MAX_TRAVERSALS) -> int:
    """How many times the converged ``orbit`` goes round one closed orbit: the largest ``k <= max_k`` with
    ``x(T / k) = x(0)`` (modulo the angles' periods, :func:`~bifurc.angles.same_point`), else 1.

    Shooting converges from a guess of twice the period (or a winding that is a multiple of the
    orbit's own) onto the orbit traversed twice: a solution of the same equations, with the period
    and winding doubled and the multipliers squared. No other orbit comes back to its start before
    its period (the flow is unique), so a return at ``T / k`` is the orbit's own period.
    """
    from ..angles import same_point
    from ..errors import IntegrationError
    from ..integrate import integrate
    T, x0 = float(orbit.period), np.asarray(orbit.x0, float)
    ks = list(range(max_k, 1, -1))
    try:
        tr = integrate(model, x0, T / 2, orbit.params, t_eval=np.array([T / k for k in ks]))
    except (IntegrationError, ValueError):
        return 1
    return next((k for k, x in zip(ks, tr.x) if same_point(model, x, x0)), 1)


def _once_round(problem, orbit, method, options):
    """``(problem, orbit)`` of the orbit once round, where the converged ``orbit`` is one traversed ``k > 1``
    times (:func:`traversals`): solved again from its own point with the period ``T / k`` and the winding
    divided by ``k``, and the message saying so; else as they are."""
    from ..periodic import CycleGuess, CycleProblem, solve_cycle
    if not orbit.converged:
        return problem, orbit
    k = traversals(problem.model, orbit)
    winding = dict(problem.winding_map)
    if k == 1 or any(w % k for w in winding.values()):
        return problem, orbit
    once = CycleProblem(problem.model, problem.p, {a: w // k for a, w in winding.items()}, problem.backend)
    single = solve_cycle(once, CycleGuess(orbit.x0, orbit.period / k), method, options)
    if not single.converged:
        return problem, orbit
    w = ", ".join(f"{a}={v}" for a, v in winding.items())
    note = (f"; the solution found (period {orbit.period:.10g}" + (f", winding {w}" if w else "")
            + f") is this orbit traversed {k} times")
    return once, dataclasses.replace(single, message=single.message + note)


#: A step of a cycle branch or curve over its range's bound ends on it at the orbit corrected with
#: the bounded quantity held there (:class:`~bifurc.continuation.ContinuationOptions`
#: ``correct_on_bound``, as for equilibria), from the step's Hermite interpolant, instead of the
#: root finder's evaluations on the step's arclength: issue 14's T2 / T3 76 + 47 -> 72 + 45 and
#: 136 + 49 -> 130 + 46 plain + variational flows, their ends exactly on the bound (T2's EP at
#: eta_in = 6.000000000000085 before), the other printed values the same to 1e-10.
CORRECT_ON_BOUND = True


#: The step control of a branch of cycles (not of their curves in two parameters): the first step
#: is :data:`CYCLE_FIRST_STEP` of ``ds_max`` (before: a 200th of the range, and eleven steps growing
#: by 1.5 to reach ``ds_max`` on T2), steps grow by :data:`CYCLE_GROW` after an easy correction but
#: at most to the length over which the last step's tangents turned by :data:`CYCLE_TARGET_TURN`
#: radians (:class:`~bifurc.continuation.ContinuationOptions` ``target_turn``: near T3's fold the
#: walk alternated between a step rejected as too sharp and the half that passed), and a step
#: heading out of the range is at most :data:`CYCLE_BOUND_OVERSHOOT` of the arclength the tangent
#: predicts to the bound (``bound_overshoot``: a long step out of T3's range converged to an orbit
#: at gamma = 3.6, rejected only by the turning test). Measured on the ten branches of
#: ``analyses/bench/cycle_steps.py --control default,previous`` at ``ds_max`` 0.2 (points, plain +
#: variational flows; at 0.4, :data:`~bifurc.run.options.CYCLE_DS_MAX_MIN`, fewer): T2 17 -> 9 (60 + 32 ->
#: 44 + 24), T3 24 -> 19 (128 + 45 -> 83 + 51), capsule k_e 22 -> 11, the 1:1 locked family 61 ->
#: 52, tor 42 -> 24 (200 + 207 -> 151 + 169), Brusselator, Rossler, plp, FitzHugh-Nagumo's canard
#: and van der Pol's centre within a few points of before; every special point the same to 1e-10.
CYCLE_FIRST_STEP = 0.5
CYCLE_GROW = 2.0
CYCLE_TARGET_TURN = 0.2
CYCLE_BOUND_OVERSHOOT = 1.25


def cycle_engine_options(steps: Steps, lo, hi, *, curve: bool = False, **kw):
    """``steps.engine_options(lo, hi, cycle=True, **kw)`` with the step control of cycles: a step over
    the range's bound ends on it (:data:`CORRECT_ON_BOUND`); a branch's steps start at
    :data:`CYCLE_FIRST_STEP` of ``ds_max`` unless ``steps.ds`` is given, and grow and shrink with the
    branch's turning (:data:`CYCLE_GROW`, :data:`CYCLE_TARGET_TURN`, :data:`CYCLE_BOUND_OVERSHOOT`);
    ``curve``: a curve of cycles in two parameters (its own default steps, no user points, no
    eigenvalue-count check)."""
    kw.setdefault("correct_on_bound", CORRECT_ON_BOUND)
    if curve:
        kw.setdefault("user", False)
        kw.setdefault("check_counts", False)
        return steps.engine_options(lo, hi, cycle=True, curve=curve, **kw)
    if CYCLE_GROW is not None:  # (None, here and below: the engine's or Steps' own default)
        kw.setdefault("grow", CYCLE_GROW)
    kw.setdefault("target_turn", CYCLE_TARGET_TURN)
    kw.setdefault("bound_overshoot", CYCLE_BOUND_OVERSHOOT)
    o = steps.engine_options(lo, hi, cycle=True, **kw)
    if steps.ds is not None or CYCLE_FIRST_STEP is None:
        return o
    return dataclasses.replace(o, ds=max(o.ds_max * CYCLE_FIRST_STEP, o.ds_min))


def continue_cycles(model, vary: str, lam_range, *, params=None, start: CycleStart = CycleStart(),
                    second=None, steps: Steps = Steps(), progress=None, through_graze: bool = False,
                    orbit_profiles: bool = True) -> ContinuationRun:
    """Continue periodic orbits in ``vary`` inside ``lam_range``, started from an integration, a guess or
    (``start.from_hopf``) the first Hopf point of the equilibrium branch; with ``second``, follow the
    branch's first LPC, PD, NS or GR point (``second.curve``) in two parameters. With ``through_graze``, a
    forward end that grazes the chart boundary (``GR``) goes on past it with the new winding, as one branch
    (:func:`~bifurc.periodic.grazing.continue_through_graze`; ``meta["windings"]`` one dict per row).
    With ``orbit_profiles`` (default), the cycle branch gets each point's orbit over one period
    (:func:`add_orbit_profiles`: one integration a point), which plots and saved diagrams draw; a run
    that only prints its points (the CLI without ``--out``) leaves them out.

    Returns
    -------
    ContinuationRun
        Branches in order: [the equilibrium branch (Hopf starts)], the cycles, [the curve];
        ``period_columns`` marks the cycle branches.

    Raises
    ------
    ValueError
        A bad choice or no Hopf point to start at; a starting cycle that did not converge raises
        its subclass :class:`~bifurc.errors.StartFailed`.
    """
    from ..periodic.continuation import CycleContinuationProblem, start_at_hopf
    from ..periodic.segments import continue_cycle_adaptive
    model = model_of(model)
    params = params_of(model, params)
    lam_range = check_range("--range", lam_range)
    if model.kind != "flow":
        raise ValueError(f"model {model.name!r} is a {model.kind}; --cycle needs a flow")
    check_choices(model, params, vary, lam_range, second, cycle=True)
    lam_range, second = ranges_within_bounds(model, vary, lam_range, second)
    lo, hi = lam_range
    t0 = time.perf_counter()
    diagram, cols = BifurcationDiagram(), []
    # every variational flow up to the cycle branch's end differentiates in `vary` only: one compiled
    # integrator (heyoka; 15 instead of 30 equations on the capsule) for the start, the branch and its
    # special points; the curve in two parameters asks for its own
    with _variational_set(model, vary):
        if start.from_hopf:
            # the step control is the cycles' (--ds, --ds-max, --max-points, --at, --stop-at): the equilibrium
            # branch takes its own defaults (a --max-points 10 for the cycles cut it short of its Hopf
            # point, 'no Hopf point on the equilibrium branch'; a stop value ended it before that point)
            eq = continue_equilibria(model, vary, lam_range, params=params, start=start.equilibrium,
                                     steps=Steps(), progress=progress)
            branch = eq.diagram.branches[0]
            hb = branch.points_of("HB")
            if not hb:
                raise ValueError(f"no Hopf point on the equilibrium branch in {vary} over {lo:g}:{hi:g}; nothing to "
                                 "start the cycles from")
            problem, orbit, phase, direction = start_at_hopf(model, hb[0].params, vary, hb[0].state,
                                                             segments=start.segments)
            diagram.add_branch(branch, f"equilibrium in {vary}")
            cols.append(None)
        else:
            # The starting orbit's multipliers only tell an attracting return from the others in
            # cycle_from_integration: the continuation computes every point's own (the first included),
            # so the monodromy of the solve serves (8 variational flows fewer; issue 14).
            found = find_cycle(model, params, start, floquet_segments=1)
            problem, orbit, phase, direction = found.problem, found.orbit, None, 0
            if not orbit.converged:
                raise StartFailed(f"the starting cycle did not converge: {orbit.status}: {orbit.message}")
        prob = CycleContinuationProblem(problem, vary, orbit, phase)
        label = f"periodic orbit in {vary}"
        opts = cycle_engine_options(steps, lo, hi, direction=direction)
        with watch(prob, progress, label):  # the shooting segments adapt along the branch (issue 11)
            branch, prob = continue_cycle_adaptive(prob, options=opts)
            if through_graze and branch.status.name == "GRAZING":
                from ..periodic.grazing import continue_through_graze
                branch = continue_through_graze(prob, branch, opts)
                if "winding" in branch.meta:
                    branch.meta["windings"] = branch.meta.pop("winding")
                if branch.u.shape[1] != prob.n:  # the rows were re-meshed to the most segments of either side
                    from ..periodic.segments import _problem_with
                    prob = _problem_with(prob, prob.u0, prob.lam0, (branch.u.shape[1] - 1) // model.n_states, None)
        # the period is u's last column: through a graze the rows are on the most segments of either side
        if orbit_profiles:
            add_orbit_profiles(model, branch, branch.u.shape[1] - 1)
        branch.meta["winding"] = dict(problem.winding_map)  # for a restart from its points (run.continue_from)
        diagram.add_branch(branch, label)
        cols.append(branch.u.shape[1] - 1)
    if second is not None and not branch.meta.get(PROFILES_INTERRUPTED):  # (Ctrl-C: no curve after it)
        lo2, hi2 = second.range
        sp, curve = follow_point(prob, branch, second, lam_range,
                                 cycle_engine_options(steps, lo2, hi2, curve=True, direction=0),
                                 CYCLE_CURVES, where="cycle branch")
        diagram.add_branch(curve, f"{sp.kind} curve in ({vary}, {second.name})")
        cols.append(curve.u.shape[1] - 2)  # (x.., T, p1): the curve may have fewer segments than prob
    return ContinuationRun(diagram, model, params, vary, lam_range, second, cols, dict(problem.winding_map),
                           orbit, time.perf_counter() - t0)


def _variational_set(model, vary):
    """The context of :meth:`~bifurc.backends.base.Backend.variational_set` for ``vary`` on the
    backend of the run's cycle problems (a no-op context where there is none)."""
    import contextlib
    from ..periodic import CycleProblem
    if model.kind != "flow" or vary not in model.param_names:
        return contextlib.nullcontext()
    return CycleProblem(model, None).get_backend().variational_set((vary,))


def add_orbit_profiles(model, branch, period_col: int, samples: int = 100):
    """Each point's orbit over one period, in ``branch.meta``: ``profile_phase (samples+1,)`` (t / T in
    [0, 1]) and ``profile_x (k, samples+1, n_states)`` (NaN where an integration failed). Angles are
    lifts shifted by whole turns: the first orbit starts reduced into ``[-P/2, P/2)`` (as the printed
    state and :func:`orbit_profile`), each next one within half a turn of the one before.

    What AUTO and MatCont plot (max and min of a state over the orbit, its norm) is drawn from these;
    the state at the phase-section point moves with the section and says little. Ctrl-C stops the
    integrations: the profiles so far are kept (the others NaN), with a warning and
    ``meta[PROFILES_INTERRUPTED]``.
    """
    from ..angles import angle_periods, reduce_angles
    from ..errors import IntegrationError
    from ..integrate import integrate
    n = model.n_states
    phase = np.linspace(0.0, 1.0, samples + 1)
    X = np.full((len(branch), samples + 1, n), np.nan)
    done = 0  # the points whose integration finished
    try:
        for i in range(len(branch)):
            done = i
            T = float(branch.u[i, period_col])
            try:
                tr = integrate(model, branch.u[i, :n], T, model.param_dict(branch.params[i]), t_eval=phase * T)
            except (IntegrationError, ValueError):
                continue
            if len(tr.x) == samples + 1:
                X[i] = tr.x
    except KeyboardInterrupt:  # Ctrl-C after the branch was computed: it is kept, with the profiles so far
        branch.meta[PROFILES_INTERRUPTED] = True
        branch.warnings.append(f"interrupted (Ctrl-C) while computing the orbits' profiles: {done} of "
                               f"{len(branch)} computed (the plots draw those)")
    # the branch's own lifts carry the turns of the integration it started from (the torqued
    # pendulum's th ~ 395) and change by a turn where the shooting mesh is re-lifted: the plotted max
    # and min of th jumped by 2 pi along a smooth family
    P = angle_periods(model)
    rows = np.flatnonzero(np.all(np.isfinite(X[:, 0]), axis=1))
    if np.any(P > 0) and len(rows):
        angle = P > 0
        prev = reduce_angles(model, X[rows[0], 0])
        for i in rows:
            s = X[i, 0]
            start = np.where(angle, s - P * np.round((s - prev) / np.where(angle, P, 1.0)), s)
            X[i] -= s - start
            prev = start
    branch.meta["profile_phase"] = phase
    branch.meta["profile_x"] = X
    return branch


def orbit_profile(model, params, orbit, n: int = 400):
    """The orbit over one period on ``n`` equal time steps: ``(t (n+1,), x (n+1, n_states))`` (angles as lifts,
    shifted by whole turns so that they start reduced into ``[-P/2, P/2)``, as the printed state).

    Integrated from ``orbit.x0`` with the default (Taylor) integrator.
    """
    from ..angles import reduce_angles
    from ..integrate import integrate
    T = float(orbit.period)
    t = np.linspace(0.0, T, n + 1)
    x0 = np.asarray(orbit.x0, float)
    tr = integrate(model, x0, T, params, t_eval=t)
    return np.asarray(tr.t, float), np.asarray(tr.x, float) - (x0 - reduce_angles(model, x0))


def cycle_doc(found: CycleRun) -> dict:
    """The JSON document of ``found`` (``bifurc cycle --json``, ``cycle.json``): the orbit's
    ``to_dict`` with ``model``, ``state_reduced`` (angles reduced into [-P/2, P/2); ``state`` keeps the
    lifts) and ``detected_winding`` (integration starts)."""
    model, orbit = found.model, found.orbit
    doc = orbit.to_dict(model)
    doc["model"] = model.name
    if model.angles and orbit.x0 is not None:
        doc["state_reduced"] = reduced_state(model, orbit.x0).tolist()
    if found.detected_winding is not None:
        doc["detected_winding"] = found.detected_winding
    return doc


def save_cycle(found: CycleRun, folder, doc=None) -> list:
    """``cycle.json`` (``doc``, default :func:`cycle_doc`), ``cycle.npz`` (``t``, ``x`` over one period,
    ``state_names``, ``period``, ``multipliers``) and ``cycle.png`` (each state against t) in ``folder``;
    returns the paths written. A cycle that did not converge gets only its JSON."""
    import json

    from ..io import to_jsonable
    from ..plot import plot_orbit_profile
    from .save import OutputFolder
    doc = cycle_doc(found) if doc is None else doc
    with OutputFolder(folder) as out:
        if found.orbit.converged:
            t, x = orbit_profile(found.model, found.params, found.orbit)
            np.savez(out.path("cycle.npz"), t=t, x=x, state_names=np.array(list(found.model.state_names)),
                     period=float(found.orbit.period), multipliers=np.asarray(found.orbit.multipliers, complex))
            plot_orbit_profile(found.model, t, x, out.path("cycle.png"),
                               title=f"{found.model.name}: period {found.orbit.period:.10g}")
        p = out.path("cycle.json")
        p.write_text(json.dumps(to_jsonable({**doc, "files": [str(out.folder / f) for f in sorted(out.files)]}),
                                indent=1))
    return out.paths()
