"""Pseudo-arclength continuation of a :class:`~bifurc.continuation.problem.ZeroProblem`.

``continuation(problem, method=PALC(), options=ContinuationOptions())``
follows the solution curve of ``F(u, lam) = 0`` through ``problem.u0``,
``problem.lam0``:

1. predictor ``z + h t`` along the unit tangent ``t``;
2. Newton corrector (:func:`bifurc.newton.newton`) on
   ``[F(z); t . (z - z_pred)] = 0`` with the problem's analytic Jacobian;
3. new tangent from ``[[F_u, F_lam], [t^T]] t' = [0, 1]`` (bordered system,
   keeps the orientation), step length adapted to the Newton iterations;
4. test functions (engine: LP, BP; problem: e.g. HB) compared with the
   previous point: each sign change is located by Illinois regula falsi on
   the step's arclength and confirmed by ``problem.accept_special``;
5. eigenvalue counts compared with the previous point: a change that the
   located special points do not explain rejects the step, which is retried
   at half the length (so that no special point is stepped over);
6. loop test: back at the start (in ``(u, lam)``, or where the problem's
   ``closes`` sees the same solution modulo a symmetry) and moving the way it
   left it (a branch that retraces itself is no loop) ends the branch as
   ``CLOSED``; then ``problem.update(point)`` lets an adaptive problem move
   its auxiliary data (borders, phase section) to the accepted point, and
   ``problem.reset()`` before each walk puts it back to its initial footing.

The engine knows nothing about equilibria or cycles. Failures end the branch
with a :class:`~bifurc.continuation.branch.BranchStatus` and keep every point
computed so far (also on KeyboardInterrupt); a walk that ends at the minimum
step keeps one point of the run of ever shorter steps that crowds towards
where it failed.

Step by step
------------
:func:`continuation` is a loop over a step function on an explicit state
(:class:`~bifurc.continuation.state.ContinuationState`: the walks so far with
their points, special points, step sizes and ends, the plan of the walks of a
two-way run, counters, and the problem's ``get_state()``)::

    state = start(problem, method, options)   # the first walk's starting point
    while not state.done:
        step(problem, state)                  # one accepted point (or an end)
    branch = result(problem, state)

Nothing else carries over between steps, so the state can be written to disk
and the run resumed in another process with the same points
(``ContinuationOptions(checkpoint=CheckpointOptions(path, every=N))``,
``continuation(..., resume=path)``; :mod:`bifurc.continuation.checkpoint`).

References: E. Allgower and K. Georg, *Numerical Continuation Methods* (1990);
H. B. Keller, *Lectures on Numerical Methods in Bifurcation Problems* (1987);
E. Doedel et al., AUTO-07p manual.
"""
from __future__ import annotations

import math
import os
from operator import mul, sub
from dataclasses import dataclass, field, replace

import numpy as np

from .. import small_linalg
from ..errors import BifurcError, IntegrationError
from ..newton import NewtonOptions, newton, newton_rows
from .branch import Branch, BranchStatus, SpecialPoint
from .checkpoint import CheckpointOptions, load_checkpoint, save_checkpoint
from .problem import PointData, ZeroProblem
from .range_end import point_on_range_end
from .state import ContinuationState, Walk
from .tests import bp_test, counts_explained, locate_zero, lp_test
from .._checks import is_integer, is_real

__all__ = ["continuation", "start", "step", "result", "PALC", "ContinuationOptions", "CheckpointOptions", "UserPoint",
           "correct", "branch_point_directions", "switch_branch", "start_walk", "merge_branches"]


@dataclass(frozen=True)
class PALC:
    """Pseudo-arclength continuation (the method object; validated).

    Parameters
    ----------
    lam_weight : float
        Weight of ``lam`` relative to ``u`` in the arclength norm and the
        pseudo-arclength constraint (1: plain Euclidean length in ``(u, lam)``).
    """

    lam_weight: float = 1.0

    def __post_init__(self):
        if not (self.lam_weight > 0 and np.isfinite(self.lam_weight)):
            raise ValueError(f"PALC.lam_weight = {self.lam_weight!r}; expected a positive finite number")


@dataclass(frozen=True)
class UserPoint:
    """A point wanted on the branch where a quantity takes a value (AUTO's UZR; UZSTOP with ``stop``).

    Parameters
    ----------
    name : str
        The continuation parameter, any other parameter of the problem
        (``problem.param_names``; on a two-parameter curve the second one), or
        ``"period"`` (problems with a ``period(u)`` method: cycles).
    value : float
    stop : bool
        End the branch there (status ``USER_STOP``) instead of only recording
        a ``UZ`` point.
    """

    name: str
    value: float
    stop: bool = False

    def __post_init__(self):
        if not (isinstance(self.name, str) and self.name):
            raise ValueError(f"UserPoint.name = {self.name!r}; expected a parameter name or 'period'")
        if not (isinstance(self.value, (int, float, np.floating, np.integer)) and np.isfinite(self.value)):
            raise ValueError(f"UserPoint.value = {self.value!r}; expected a finite number")


def user_value(problem: ZeroProblem, name: str):
    """A function ``point -> float`` giving ``name`` (see :class:`UserPoint`) on ``problem``'s points."""
    if name == problem.param_name:
        return _lam_of
    names = tuple(getattr(problem, "param_names", ()) or ())
    if name in names:
        i = names.index(name)
        return lambda pt: float(np.asarray(problem.params(pt.u, pt.lam), float)[i])
    if name == "period" and callable(getattr(problem, "period", None)):
        return lambda pt: float(problem.period(pt.u))
    valid = [problem.param_name] + [n for n in names if n != problem.param_name]
    if callable(getattr(problem, "period", None)):
        valid.append("period")
    raise ValueError(f"user point name {name!r}: expected one of {', '.join(valid)}")


@dataclass(frozen=True)
class ContinuationOptions:
    """Options of :func:`continuation` (validated when built).

    Parameters
    ----------
    ds : float
        Initial step length (arclength in ``(u, lam)``).
    ds_min, ds_max : float
        Step length limits; the branch ends when the corrector fails at ``ds_min``.
    max_points : int
        Maximum number of points per direction (the start counts).
    direction : {1, -1, 0}
        Initial direction of ``lam`` (0: both ways, merged into one branch).
    lam_min, lam_max : float
        Bounds of ``lam``; the branch ends at the bound with an ``EP`` point.
    newton : NewtonOptions
        Corrector options.
    grow, shrink : float
        Step factors after an easy correction (<= ``easy_iterations``) and
        after a failure.
    easy_iterations : int
    detect : bool
        Detect and locate special points.
    locate_tol : float
        Arclength bracket at which a special point counts as located.
    check_counts : bool
        Refine steps whose eigenvalue counts change without an explanation.
    max_angle : float
        Largest angle (radians) allowed between the secant of a step and the
        tangents at its two ends; a sharper step is retried at half the
        length. It keeps the step short where the branch turns (an S-shaped
        pair of folds inside one step leaves no sign change and no count
        change behind).
    detect_loops : bool
        End the branch when it returns to its start (closed curves): within
        half a step of it in ``(u, lam)`` and moving the same way, or where
        the problem's :meth:`~bifurc.continuation.problem.ZeroProblem.closes`
        says so (the same solution modulo a symmetry: angle periods, phase).
    user_points : tuple of UserPoint
        Points located where a parameter or the period takes a value
        (special points ``UZ``, data ``name``, ``value``); one with ``stop``
        ends the branch there (``USER_STOP``).
    checkpoint : CheckpointOptions or None
        Write the engine's state to a file every N points and at the end, so
        that the run can be resumed (:mod:`bifurc.continuation.checkpoint`).
    hold_after_retry : bool
        After a step that had to be retried shorter (the corrector failed,
        the turn was too sharp, the eigenvalue counts or the range end asked
        for it), the next step keeps the length that worked instead of
        growing: near a fold, where the step length the branch allows shrinks,
        a step that grows straight back to the length that just failed fails
        again (False: grow after every easy correction).
    corrector_halvings : int or None
        Line-search halvings of the corrector (None: ``newton.max_halvings``;
        the start's solve at fixed ``lam`` always uses ``newton``). 0 is
        AUTO's undamped corrector: a Newton step that does not reduce the
        residual fails the correction at once and the step is retried at
        half the length, where the damped corrector would first crawl
        through up to ``max_halvings`` more residuals per iteration.
    interpolate_inside : bool
        Newton's start at arclength ``sigma`` inside an accepted step (the
        evaluations that locate a special point or the end on a bound) is
        the cubic Hermite interpolant of the step's two ends and their
        tangents (error O(h^4)), not the line ``z_P + sigma t_P`` (error
        O(h^2)): fewer iterations per evaluation, and evaluations that
        converge inside a long step (False: the line). Problems with their
        own ``newton_start`` keep it.
    polish_located : bool
        A point corrected inside a step (the evaluations that locate special
        points and ends on a bound) whose residual is above ``1e-3`` of the
        corrector's tolerance is corrected again from itself to that (its
        round-off counting as converged), so that what is printed does not
        depend on how close to ``newton.tol`` an evaluation happened to stop
        (a prediction next to the step's start can be taken as it is): at a
        fold the parameter moves with the residual (a fold of the vesicle
        moved by 8e-10 between two step controls at the residual 1e-10).
        Most corrections end far below that (Newton's last step squares the
        residual) and cost nothing more.
    correct_on_bound : bool
        A step that leaves the bounds ends on the bound it crosses first at
        the point corrected with that quantity held on the bound, from the
        step's Hermite interpolant where it meets the bound: one correction,
        and exactly on the bound, where the root finder on the step's
        arclength takes several and stops within ``1e-6`` of it (False, or
        where that correction fails or lands far from its start: the root
        finder).
    """

    ds: float = 0.01
    ds_min: float = 1e-7
    ds_max: float = 0.1
    max_points: int = 500
    direction: int = 1
    lam_min: float = -np.inf
    lam_max: float = np.inf
    newton: NewtonOptions = field(default_factory=lambda: NewtonOptions(tol=1e-10, step_tol=1e-7, max_iter=10))
    grow: float = 1.5
    shrink: float = 0.5
    easy_iterations: int = 3
    detect: bool = True
    locate_tol: float = 1e-11
    check_counts: bool = True
    max_angle: float = 0.3
    detect_loops: bool = True
    checkpoint: CheckpointOptions | None = None
    user_points: tuple = ()
    corrector_halvings: int | None = None
    hold_after_retry: bool = False
    interpolate_inside: bool = False
    polish_located: bool = False
    correct_on_bound: bool = False
    target_turn: float | None = None
    bound_overshoot: float | None = None

    def __post_init__(self):
        for name in ("interpolate_inside", "polish_located", "correct_on_bound"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"ContinuationOptions.{name} = {getattr(self, name)!r}; expected True or False")
        if not isinstance(self.hold_after_retry, bool):
            raise ValueError(f"ContinuationOptions.hold_after_retry = {self.hold_after_retry!r}; expected True or False")
        if not (self.corrector_halvings is None or (is_integer(self.corrector_halvings)
                                                    and self.corrector_halvings >= 0)):
            raise ValueError(f"ContinuationOptions.corrector_halvings = {self.corrector_halvings!r}; "
                             "expected None or an integer >= 0")
        if not (isinstance(self.user_points, tuple) and all(isinstance(u, UserPoint) for u in self.user_points)):
            raise ValueError(f"ContinuationOptions.user_points = {self.user_points!r}; expected a tuple of UserPoint")
        for name in ("ds", "ds_min", "ds_max", "locate_tol", "max_angle"):
            v = getattr(self, name)
            if not (is_real(v) and v > 0 and np.isfinite(v)):
                raise ValueError(f"ContinuationOptions.{name} = {v!r}; expected a positive finite number")
        if not self.ds_min <= self.ds <= self.ds_max:
            raise ValueError(f"ContinuationOptions: ds = {self.ds!r} must lie in "
                             f"[ds_min, ds_max] = [{self.ds_min!r}, {self.ds_max!r}]")
        if not (is_integer(self.max_points) and self.max_points >= 1):
            raise ValueError(f"ContinuationOptions.max_points = {self.max_points!r}; expected an integer >= 1")
        if self.direction not in (1, -1, 0):
            raise ValueError(f"ContinuationOptions.direction = {self.direction!r}; expected 1, -1 or 0 (both)")
        if not (self.lam_min < self.lam_max) or np.isnan(self.lam_min) or np.isnan(self.lam_max):
            raise ValueError(f"ContinuationOptions: lam_min = {self.lam_min!r}, lam_max = {self.lam_max!r}; "
                             "expected lam_min < lam_max")
        if self.target_turn is not None and not (is_real(self.target_turn) and 0 < self.target_turn <= math.pi):
            raise ValueError(f"ContinuationOptions.target_turn = {self.target_turn!r}; expected None or an "
                             "angle in (0, pi] (radians)")
        if self.bound_overshoot is not None and not (is_real(self.bound_overshoot) and 1 < self.bound_overshoot < np.inf):
            raise ValueError(f"ContinuationOptions.bound_overshoot = {self.bound_overshoot!r}; expected None "
                             "or a finite number > 1")
        if not (self.grow >= 1 and np.isfinite(self.grow)):
            raise ValueError(f"ContinuationOptions.grow = {self.grow!r}; expected a finite number >= 1")
        if not (0 < self.shrink < 1):
            raise ValueError(f"ContinuationOptions.shrink = {self.shrink!r}; expected a number in (0, 1)")
        if not (is_integer(self.easy_iterations) and self.easy_iterations >= 1):
            raise ValueError(f"ContinuationOptions.easy_iterations = {self.easy_iterations!r}; "
                             "expected an integer >= 1")
        if not isinstance(self.newton, NewtonOptions):
            raise ValueError(f"ContinuationOptions.newton = {self.newton!r}; expected a NewtonOptions")
        if self.checkpoint is not None and not isinstance(self.checkpoint, CheckpointOptions):
            raise ValueError(f"ContinuationOptions.checkpoint = {self.checkpoint!r}; "
                             "expected a CheckpointOptions or None")


# ---------------------------------------------------------------------------
_CORRECTOR: dict = {}
#: Largest corrector system (n + 1 unknowns) that :meth:`_Walker.correct_rows` solves on Python floats.
_ROWS_MAX = 6


#: Key of a point's ``extra`` under which :meth:`_Walker.make_point` keeps the BP test that the
#: tangent's solve gave (:meth:`_Walker.tangent_rows`).
_BP_KEY = "engine_bp_test"


def _corrector_options(o: ContinuationOptions) -> NewtonOptions:
    """The corrector's NewtonOptions: ``o.newton`` with ``o.corrector_halvings`` (built once per pair)."""
    k = o.corrector_halvings
    newton_options = o.newton
    if k is None or k == newton_options.max_halvings:
        return newton_options
    last = _LAST_CORRECTOR
    if last and last[0] is newton_options and last[1] == k:  # the run's own options again
        return last[2]
    key = (newton_options, k)  # hashes every field of the frozen dataclass: once per run, not per correction
    if key not in _CORRECTOR:
        _CORRECTOR[key] = replace(newton_options, max_halvings=k)
    last[:] = newton_options, k, _CORRECTOR[key]
    return last[2]


#: The last (``o.newton``, halvings, options) of :func:`_corrector_options`, by identity: every
#: correction of a run asks for the same, and the dictionary's key hashes all of NewtonOptions' fields.
_LAST_CORRECTOR: list = []


#: A located point is polished (``ContinuationOptions.polish_located``) to this fraction of the corrector's tolerance.
_POLISH = 1e-3


def _polish_options(o: ContinuationOptions) -> NewtonOptions:
    """The corrector's options for polishing a located point: ``_POLISH`` of its tolerance, its
    tolerance as the round-off level (a residual there that a full step cannot improve is converged)."""
    c = _corrector_options(o)
    key = ("polish", c)
    if key not in _CORRECTOR:
        _CORRECTOR[key] = replace(c, tol=c.tol * _POLISH, noise=max(c.noise, c.tol))
    return _CORRECTOR[key]


def _lam_of(pt) -> float:
    return pt.lam


def _unknown_of(i: int):
    def value(pt) -> float:
        return float(pt.u[i])
    return value


def _bounds(o, p):
    """``[(k, lo, hi, name)]``: the bounded entries ``k`` of ``z = (u, lam)``, their bounds and names:
    ``lam``'s range and the unknowns the problem bounds (:meth:`ZeroProblem.unknown_bounds`: a
    curve's first parameter)."""
    return [(p.n, o.lam_min, o.lam_max, p.param_name)] + [(i, lo, hi, name) for i, lo, hi, name in p.unknown_bounds()]


def _first_bound_crossed(P, Q, o, p):
    """``(value, bound, name, k)`` of the bound that the step from ``P`` to ``Q`` crosses first, or None
    where ``Q`` is inside them all: ``lam``'s bounds and the problem's :meth:`unknown_bounds`
    (``k``: the bounded entry of ``z = (u, lam)``).

    A step may leave through two bounds at once (a long step of a curve near the corner of its
    two ranges); its end is on the one the line ``P -> Q`` meets first, not on whichever is
    checked first: past the other the curve is already outside its range.
    """
    crossed = []  # (the fraction of the step where the line P -> Q meets the bound, value, bound, name, k)
    for k, lo, hi, name in _bounds(o, p):
        value = _lam_of if k == p.n else _unknown_of(k)
        q = value(Q)
        if lo <= q <= hi:
            continue
        bound = hi if q > hi else lo
        a = value(P)
        crossed.append(((bound - a) / (q - a) if q != a else 0.0, value, bound, name, k))
    if not crossed:
        return None
    _, value, bound, name, k = min(crossed, key=lambda c: c[0])
    return value, bound, name, k


class _Walker:
    """One direction of one continuation (internal state machine)."""

    def __init__(self, problem: ZeroProblem, method: PALC, options: ContinuationOptions, warnings=None):
        self.p = problem
        self.m = method
        self.o = options
        # the weights [1, ..., 1, lam_weight] as floats first (np.ones, a store and tolist cost more)
        self.wl = [1.0] * problem.n + [float(method.lam_weight)]
        self.w = np.array(self.wl)
        self.cos_max_angle = math.cos(options.max_angle)
        self.names = ("LP", "BP")
        self.engine_tests = tuple(t for t in self.names if t in problem.engine_tests)
        self.has_bp = "BP" in self.engine_tests
        self.n_builtin = len(self.engine_tests) + len(tuple(problem.test_names))
        self.user = tuple(options.user_points)
        self.user_fns = tuple(user_value(problem, up.name) for up in self.user)
        self.test_names = self.engine_tests + tuple(problem.test_names) + ("UZ",) * len(self.user)
        self.warnings = [] if warnings is None else warnings  # the walk's list: appended to
        self.adaptive = type(problem).update is not ZeroProblem.update
        self.own_loops = type(problem).closes is not ZeroProblem.closes
        self.own_ends = type(problem).ends is not ZeroProblem.ends
        self.start_hook = getattr(problem, "newton_start", None)  # see correct()
        # the corrector on Python floats (correct_rows) where the problem asks for it and is small
        self.rows = bool(getattr(problem, "rows_corrector", False)) and problem.n + 1 <= _ROWS_MAX
        self.own_corrector = getattr(problem, "corrector", None)  # see correct()
        self.walk_now = self.step_end = None  # the walk stepped now, the end of its step (for start_hook)

    # -- points ------------------------------------------------------------
    def fj(self, z):
        F, Ju, Jl = self.p.residual_jacobian(z[:-1], z[-1])
        return np.asarray(F, float), np.asarray(Ju, float), np.asarray(Jl, float).reshape(-1)

    def correct(self, z_pred, t, z_start=None, newton_options=None):
        """Newton on [F; w t . (z - z_pred)] = 0 from ``z_start`` (default ``z_pred``); returns (z, NewtonResult).

        ``newton_options``: the corrector's options (default :func:`_corrector_options`).

        ``z_start`` comes from the problem's ``newton_start(points, s, sigma, w, end)`` hook where it has one
        (cycles, whose evaluations integrate the orbit; ``end``: ``(Q, h)`` inside the step to ``Q``).
        """
        wt = self.w * t
        n = self.p.n
        no = _corrector_options(self.o) if newton_options is None else newton_options
        if self.rows:
            return self.correct_rows(z_pred, wt, z_start, no)

        def fun_jac(z):  # [F; wt.(z - z_pred)] and its Jacobian, filled in place of stacking
            F, Ju, Jl = self.p.residual_jacobian(z[:-1], z[-1])
            G = np.empty(n + 1)
            G[:n] = F
            G[n] = wt @ (z - z_pred)
            J = np.empty((n + 1, n + 1))
            J[:n, :n] = Ju
            J[:n, n] = np.asarray(Jl, float).reshape(-1)
            J[n] = wt
            return G, J

        z0 = z_pred if z_start is None else z_start
        if self.own_corrector is not None:  # the problem's own (cycles: steps on flows without variational equations)
            res = self.own_corrector(fun_jac, z0, z_pred, wt, no,
                                     self.walk_now.points if self.walk_now is not None else (), self.step_end)
        else:
            res = newton(None, None, z0, no, fun_jac=fun_jac)
        if not res.converged and res.status.name == "SINGULAR" and res.residual <= self.o.newton.tol:
            # the prediction already solves the system (exactly at a singular point)
            res = replace(res, status=type(res.status).CONVERGED)
        return res.x, res

    def correct_rows(self, z_pred, wt, z_start=None, newton_options=None):
        """:meth:`correct` on Python floats (:func:`~bifurc.newton.newton_rows`): the same corrector for
        a problem with a few unknowns and a cheap residual (``problem.rows_corrector``), whose
        iterations would otherwise be mostly numpy's overhead on arrays of three or four entries."""
        rj = self.p.residual_jacobian_rows
        zp, wl = z_pred.tolist(), wt.tolist()

        def fun_jac(z):  # [F; wt.(z - z_pred)] and its rows
            G, rows = rj(z[:-1], z[-1])
            G.append(sum(map(mul, wl, map(sub, z, zp))))  # the list comprehension's products, no frame
            rows.append(wl)
            return G, rows

        res = newton_rows(fun_jac, zp if z_start is None else np.asarray(z_start, float).tolist(),
                          _corrector_options(self.o) if newton_options is None else newton_options)
        if not res.converged and res.status.name == "SINGULAR" and res.residual <= self.o.newton.tol:
            res = replace(res, status=type(res.status).CONVERGED)  # as in correct()
        return res.x, res

    def tangent(self, Ju, Jl, t_prev):
        """Unit tangent (in the weighted norm) oriented like ``t_prev``."""
        n = self.p.n
        A = np.empty((n + 1, n + 1))
        A[:n, :n] = Ju
        A[:n, n] = np.asarray(Jl, float).reshape(-1)
        A[n] = self.w * t_prev
        rhs = np.zeros(n + 1)
        rhs[-1] = 1.0
        try:
            t = small_linalg.solve(A, rhs)
        except np.linalg.LinAlgError:
            t = _null_vector(np.column_stack([Ju, Jl]))
            if (self.w * t) @ t_prev < 0:
                t = -t
        return t / np.sqrt(((self.w * t) ** 2).sum())

    def tangent_rows(self, rows, t_prev):
        """:meth:`tangent` on Python floats from the corrector's rows ``[F_u, F_lam]`` (and a last row
        that is replaced), with the BP test ``det [[F_u, F_lam], [t^T]]`` from the same elimination:
        ``(t (n + 1,) ndarray, bp)``, or None where the bordered system is singular.

        The solve is ``A t' = e`` with ``A = [[F_u, F_lam], [(w t_prev)^T]]``; the rows of ``A`` above
        the last give its last row's cofactors ``C``, so ``t' = C / det A`` and, for ``t = t' / |t'|_w``,
        ``det [[F_u, F_lam], [t^T]] = t . C = det A (t . t')``: the determinant the elimination
        already has (:func:`~bifurc.small_linalg.solve_det_rows`), not a second factorisation.
        """
        n = self.p.n
        wl = self.wl
        rows = rows[:n]
        rows.append(list(map(mul, wl, t_prev.tolist())))
        e = [0.0] * (n + 1)
        e[n] = 1.0
        t, det = small_linalg.solve_det_rows(rows, e)
        if t is None:
            return None
        c = 1.0 / math.sqrt(sum([(a * b) ** 2 for a, b in zip(wl, t)]))
        tn = [v * c for v in t]
        return np.array(tn), det * sum(map(mul, tn, t))

    def make_point(self, z, t_prev, res=None):
        n = self.p.n
        bp = None
        if res is not None and res.jacobian is not None and res.converged and res.jacobian.shape == (n + 1, n + 1):
            # the corrector's last Jacobian was evaluated at z: reuse it (F is below tolerance there)
            J = res.jacobian
            Ju, Jl, F = J[:n, :n].copy(), J[:n, n].copy(), np.zeros(n)
            tb = self.tangent_rows(J.tolist(), t_prev) if self.rows else None
            if tb is None:
                t = self.tangent(Ju, Jl, t_prev)
            else:
                t, bp = tb
        else:
            F, Ju, Jl = self.fj(z)
            t = self.tangent(Ju, Jl, t_prev)
        pt = PointData(z[:-1].copy(), float(z[-1]), F, Ju, Jl, t)
        if bp is not None and self.has_bp:
            pt.extra[_BP_KEY] = bp  # tests() reads it (adapt() drops it where the problem moves Ju)
        pt.eigenvalues = self.p.eigenvalues(pt)
        return pt

    def bp_value(self, pt) -> float:
        """The BP test at ``pt``: the tangent solve's where :meth:`make_point` kept it, else :func:`bp_test`."""
        v = pt.extra.get(_BP_KEY)
        return float(bp_test(pt.Ju, pt.Jlam, pt.tangent)) if v is None else v

    def tests(self, pt):
        vals = [float(pt.tangent[-1]) if name == "LP" else self.bp_value(pt) for name in self.engine_tests]
        if self.p.test_names:
            vals += np.asarray(self.p.test_functions(pt), float).reshape(-1).tolist()
        for fn, up in zip(self.user_fns, self.user):
            vals.append(fn(pt) - up.value)
        return np.array(vals, float)

    def test_value(self, pt, i) -> float:
        """``tests(pt)[i]`` alone (what locating test ``i`` needs): the engine's test, the problem's
        (its ``test_functions``, all of them: they come together) or the user point's value."""
        k = len(self.engine_tests)
        if i < k:
            return float(lp_test(pt.Ju, pt.Jlam, pt.tangent)) if self.engine_tests[i] == "LP" else self.bp_value(pt)
        if i < self.n_builtin:
            return float(np.asarray(self.p.test_functions(pt), float).reshape(-1)[i - k])
        j = i - self.n_builtin
        return float(self.user_fns[j](pt) - self.user[j].value)

    def too_sharp(self, P, Q):
        """Whether the secant P -> Q makes an angle above ``max_angle`` with a tangent at either end
        (on Python floats: a few entries, where numpy's per-call overhead was most of the cost)."""
        wl = self.wl
        zP, zQ = P.u.tolist(), Q.u.tolist()
        zP.append(P.lam)
        zQ.append(Q.lam)
        d = [a * (q - p) for a, q, p in zip(wl, zQ, zP)]
        nd = math.sqrt(sum([v * v for v in d]))
        if nd == 0:
            return False
        cP = sum([a * b * v for a, b, v in zip(wl, P.tangent.tolist(), d)])
        cQ = sum([a * b * v for a, b, v in zip(wl, Q.tangent.tolist(), d)])
        return min(cP, cQ) / nd < self.cos_max_angle

    def short_of_bound(self, lam, t_lam, h):
        """``h``, at most ``bound_overshoot`` times the arclength to the bound of ``lam`` that the
        tangent's ``t_lam`` (per unit arclength) heads for (and at least ``ds_min``)."""
        o = self.o
        bound = o.lam_max if t_lam > 0 else o.lam_min if t_lam < 0 else None
        if bound is None or not np.isfinite(bound):
            return h
        to_bound = (bound - lam) / t_lam
        if not to_bound >= 0:  # outside already (a start on the bound's far side): the step ends it
            return h
        return max(min(h, o.bound_overshoot * to_bound), o.ds_min)

    def turn(self, P, Q):
        """The angle (radians) between the unit tangents (weighted norm) at P and Q."""
        wl = self.wl
        c = sum([a * a * b * v for a, b, v in zip(wl, P.tangent.tolist(), Q.tangent.tolist())])
        return math.acos(max(-1.0, min(1.0, c)))

    def valid(self, z):
        return self.p.domain_violation(z[:-1], z[-1])

    def adapt(self, pt):
        """Let the problem adapt to the accepted point ``pt``; True when its footing changed."""
        if self.p.update(pt):
            # the problem refreshed pt's Jacobian and tangent on its new footing; the tangent is
            # renormalised here (in the weighted norm), not recomputed: at a branch point the
            # bordered solve is singular and would lose the chosen direction
            t = np.asarray(pt.tangent, float)
            pt.tangent = t / np.sqrt(((self.w * t) ** 2).sum())
            pt.extra.pop(_BP_KEY, None)  # the tangent solve's BP test was for the old footing
        return self.adaptive

    def closed(self, P, Q, start, h):
        """The step P -> Q (length h) came back to the start: the engine's test, then the problem's.

        Both require the branch to move the way it left the start: a branch
        that comes back along itself (tangent reversed) is not a loop. The
        problem's ``closes`` compares points modulo its symmetries, under
        which ``u``'s tangent need not match; there the engine compares the
        ``lam`` component (the parameter is what no symmetry moves) at both
        ends of the step: a step that passes the start and then a fold moves
        the other way at its end only.
        """
        wl = self.wl
        zQ, z0 = Q.u.tolist(), start.u.tolist()
        zQ.append(Q.lam)
        z0.append(start.lam)
        d = math.sqrt(sum([(a * (q - p)) ** 2 for a, q, p in zip(wl, zQ, z0)]))  # Python floats: a few entries
        if d < 0.5 * h and sum([a * a * b * c for a, b, c in zip(wl, Q.tangent.tolist(), start.tangent.tolist())]) > 0.9:
            return True
        if not (self.own_loops and self.p.closes(P, Q, start, h)):
            return False
        return not (Q.tangent[-1] * start.tangent[-1] < 0 and P.tangent[-1] * start.tangent[-1] < 0)

    # -- special points ----------------------------------------------------
    def point_on_step(self, zP, tP, sigma):
        """Corrected point at arclength ``sigma`` from zP along tP, or None."""
        z0 = self.start_of(sigma, self.step_end)
        if z0 is None and self.o.interpolate_inside and self.start_hook is None:
            z0 = self.inside_start(zP, tP, sigma)
        z, res = self.correct(zP + sigma * tP, tP, z0)
        if res.converged and self.o.polish_located and res.residual > _POLISH * _corrector_options(self.o).tol:
            z, res = self.polish(zP + sigma * tP, tP, z, res)
        if not res.converged or self.valid(z):
            return None
        return self.make_point(z, tP, res)

    def hermite(self, zP, tP):
        """The cubic Hermite interpolant of the step from ``(zP, tP)`` to ``self.step_end = (Q, h)``: a
        function ``tau -> (z(tau), z'(tau))`` (lists) on [0, 1] with end slopes ``L t`` (``L`` the step's
        weighted chord; the tangents are unit in the weighted norm), or None where there is no step end.
        On Python floats: a few entries."""
        if self.step_end is None:
            return None
        Q = self.step_end[0]
        a, b = zP.tolist(), Q.u.tolist()
        b.append(Q.lam)
        ta, tb = tP.tolist(), Q.tangent.tolist()
        L = math.sqrt(sum([(w * (y - x)) ** 2 for w, x, y in zip(self.wl, a, b)]))
        if L == 0:
            return None

        def at(tau):
            t2, t3 = tau * tau, tau * tau * tau
            c = (2 * t3 - 3 * t2 + 1, (t3 - 2 * t2 + tau) * L, -2 * t3 + 3 * t2, (t3 - t2) * L)
            d = (6 * t2 - 6 * tau, (3 * t2 - 4 * tau + 1) * L, -6 * t2 + 6 * tau, (3 * t2 - 2 * tau) * L)
            return ([c[0] * x + c[1] * s + c[2] * y + c[3] * r for x, s, y, r in zip(a, ta, b, tb)],
                    [d[0] * x + d[1] * s + d[2] * y + d[3] * r for x, s, y, r in zip(a, ta, b, tb)])
        return at

    @staticmethod
    def _tau_where(at, f, target, tau):
        """``tau`` in [0, 1] where ``f(z(tau)) = target`` for a linear ``f`` (a list of coefficients) on the
        cubic ``at``: two Newton steps from ``tau``."""
        for _ in range(2):
            z, dz = at(tau)
            c = sum([a * b for a, b in zip(f, z)])
            dc = sum([a * b for a, b in zip(f, dz)])
            if dc == 0:
                break
            tau = min(max(tau - (c - target) / dc, 0.0), 1.0)
        return tau

    def inside_start(self, zP, tP, sigma):
        """The step's Hermite interpolant (:meth:`hermite`) where it crosses the border
        ``w t_P . (z - z_P - sigma t_P) = 0`` (None where there is no step end); ``tau`` from the
        linear guess ``sigma / c_Q`` (``c`` the border's coordinate ``w t_P . (z - z_P)``)."""
        at = self.hermite(zP, tP)
        if at is None:
            return None
        wt = (self.w * tP).tolist()
        cQ = sum([c * (y - x) for c, x, y in zip(wt, zP.tolist(), at(1.0)[0])])
        if cQ <= 0:
            return None
        target = sigma * sum([c * t for c, t in zip(wt, tP.tolist())])
        zl = zP.tolist()
        f = wt  # c(z) = wt . z - wt . zP: the target shifted by wt . zP
        shift = sum([c * x for c, x in zip(wt, zl)])
        tau = self._tau_where(at, f, target + shift, min(max(target / cQ, 0.0), 1.0))
        return np.array(at(tau)[0])

    def end_on_bound(self, zP, tP, k, bound):
        """``(sigma, E, True)``: the branch's point E with ``z[k]`` on ``bound`` inside the step to
        ``self.step_end``, corrected with ``z[k]`` held there from the step's Hermite interpolant
        where it meets the bound (:attr:`ContinuationOptions.correct_on_bound`); ``sigma`` is E's
        arclength along the step (its border coordinate). None where that correction does not
        converge inside the domain, lands farther than a quarter of the step from its start, or
        outside the step, and where P is on the bound: the root finder locates it then.
        """
        at = self.hermite(zP, tP)
        if at is None:
            return None
        zQ = self.step_end[0].z
        vP, vQ = float(zP[k]), float(zQ[k])
        if vQ == vP or vP == bound:  # P on the bound (a walk that starts there): the root finder's zero end
            return None
        f = [0.0] * len(zP)
        f[k] = 1.0
        tau = self._tau_where(at, f, bound, min(max((bound - vP) / (vQ - vP), 0.0), 1.0))
        z0 = np.array(at(tau)[0])
        z0[k] = bound
        e = np.zeros_like(zP)
        e[k] = 1.0 / self.w[k]  # the border w e . (z - z0) = 0 holds z[k] on the bound
        z, res = self.correct(z0, e)
        if not res.converged or self.valid(z) or abs(z[k] - bound) > 1e-12 * (1.0 + abs(bound)):
            return None  # the border holds z[k] there (to the elimination's rounding)
        wt = self.w * tP
        sig = float(wt @ (z - zP)) / float(wt @ tP)
        chord = math.sqrt(float(((self.w * (zQ - zP)) ** 2).sum()))
        if not (0.0 < sig <= self.step_end[1] * (1 + 1e-12)) or \
                math.sqrt(float(((self.w * (z - z0)) ** 2).sum())) > 0.25 * chord:
            return None
        return sig, self.make_point(z, tP, res), True

    def outside_bounds(self, pt) -> bool:
        """Whether the point ``pt`` lies outside a bound (:func:`_bounds`)."""
        z = pt.z
        return any(not lo <= float(z[k]) <= hi for k, lo, hi, _ in _bounds(self.o, self.p))

    def turns_outside_bounds(self, zP, tP, Q):
        """Whether the step from ``(zP, tP)`` to ``Q`` (both inside the bounds) leaves them and comes
        back: a bounded quantity (``lam``, or an unknown the problem bounds) whose tangent component
        changes sign between P and Q, and whose extremum on the step's Hermite interpolant
        (:meth:`hermite`) lies outside its bounds (a fold just past the bound: the step would turn
        back inside and the fold be located outside the range)."""
        tQ = Q.tangent
        at = None
        for k, lo, hi, _ in _bounds(self.o, self.p):
            if not float(tP[k]) * float(tQ[k]) < 0:
                continue
            at = at or self.hermite(zP, tP)
            if at is None:
                return False
            a, b = 0.0, 1.0  # the extremum: where the interpolant's derivative in z[k] changes sign
            da = at(a)[1][k]
            for _ in range(40):
                m = 0.5 * (a + b)
                dm = at(m)[1][k]
                if (dm > 0) == (da > 0):
                    a, da = m, dm
                else:
                    b = m
            v = at(0.5 * (a + b))[0][k]
            if not lo <= v <= hi:
                return True
        return False

    def polish(self, z_pred, tP, z, res):
        """``(z, res)``, a converged correction of ``z_pred`` with border ``tP``, corrected again from ``z``
        with :func:`_polish_options`; as it was where that does not converge."""
        z2, res2 = self.correct(z_pred, tP, z, _polish_options(self.o))
        return (z2, res2) if res2.converged else (z, res)

    def start_of(self, sigma, end=None):
        """Newton's start at arclength ``sigma`` from the walk's last point (``end``: inside the step to it)."""
        if self.start_hook is None or self.walk_now is None or sigma == 0:
            return None
        return self.start_hook(self.walk_now.points, self.walk_now.s, sigma, self.w, end)

    def locate(self, zP, tP, h, g_of_point, gP, gQ):
        def g(sig):
            pt = self.point_on_step(zP, tP, sig)
            if pt is None:
                return None, None
            return g_of_point(pt), pt
        find = getattr(self.p, "locate_zero", locate_zero)  # a problem's own root finder (cycles: fewer calls)
        sig, val, pt, ok = find(g, 0.0, h, gP, gQ, xtol=self.o.locate_tol)
        return sig, pt, ok

    def special(self, kind, pt, index, extra=None):
        p = self.p
        data = {"tangent": pt.tangent.copy()}
        if pt.eigenvalues is not None:
            data["eigenvalues"] = np.asarray(pt.eigenvalues).copy()
        if extra:
            data.update(extra)
        return SpecialPoint(kind, pt.u.copy(), pt.lam, np.asarray(p.state(pt.u), float).copy(),
                            np.asarray(p.params(pt.u, pt.lam), float).copy(), index, data)

    def find_specials(self, zP, tP, h, TP, TQ, lams, before=None, ends=None):
        """Locate every sign change between P and Q: list of (sigma, kind, point, data).

        ``lams`` is ``(P.lam, Q.lam)``: a warning names the step by its parameter values, which
        stay right when the two directions' walks are merged into one branch (their point
        numbers do not: the backward walk is reversed and renumbered). ``before``: the walk's
        point before P, where a test is exactly 0 at P (a point that landed on the special point
        to rounding: van der Pol's eigenvalues +-i at mu = -6e-17, whose Hopf test is 0.0) and
        changes sign between ``before`` and Q: the zero at P is that crossing (located at P).
        ``ends``: the points ``(P, Q)``, where the problem's :meth:`~ZeroProblem.may_cross` can
        tell that a sign change is no special point (it is then not located).
        """
        found = []
        signs = zip(np.asarray(TP, float).tolist(), np.asarray(TQ, float).tolist())
        for i, (name, (a, b)) in enumerate(zip(self.test_names, signs)):
            if a == 0.0 and b != 0.0 and before is not None:
                c = self.test_value(before, i)
                if not (c > 0 > b or c < 0 < b):
                    continue
            elif not (a > 0 > b or a < 0 < b):  # signs, not the product of two values (it may overflow)
                continue
            if ends is not None and i < self.n_builtin and not self.p.may_cross(name, *ends):
                continue
            g = (lambda pt, i=i: self.test_value(pt, i))
            hit = None
            if i >= self.n_builtin and self.o.correct_on_bound and self.user[i - self.n_builtin].name == self.p.param_name:
                # a value of lam (AUTO's UZR): the point corrected with lam held there, as an end on a
                # bound (exactly on it; the root finder stopped within its tolerance, ~1e-12 off)
                hit = self.end_on_bound(zP, tP, self.p.n, float(self.user[i - self.n_builtin].value))
                if hit is not None and not hit[0] <= h * (1 + 1e-12):
                    hit = None  # past the part of the step searched (a step that ends on a bound)
            sig, pt, ok = hit if hit is not None else self.locate(zP, tP, h, g, TP[i], TQ[i])
            if pt is None:
                self.warnings.append(f"{name} between {self.p.param_name} = {lams[0]:.10g} and {lams[1]:.10g} "
                                     "could not be located")
                continue
            if i >= self.n_builtin:  # a user point: no refinement or confirmation by the problem
                up = self.user[i - self.n_builtin]
                found.append((sig, name, pt, {"name": up.name, "value": float(up.value), "stop": up.stop,
                                              "located": bool(ok)}))
                continue
            refined = self.p.refine_special(name, pt)
            if refined is not None:
                u_r, lam_r = refined
                z_r = np.append(u_r, lam_r)
                if not self.valid(z_r):
                    pt = self.make_point(z_r, pt.tangent)
            accept, data = self.p.accept_special(name, pt)
            if not accept:
                continue
            data = dict(data)
            data.setdefault("located", bool(ok))
            found.append((sig, name, pt, data))
        found.sort(key=lambda e: e[0])
        return found

    def explained(self, P, Q, found):
        cP = self.p.stability_counts(P)
        cQ = self.p.stability_counts(Q)
        if cP is None or cQ is None:
            return True
        events = []
        for _, name, pt, _ in found:
            c = int(self.p.crossings.get(name, 0))
            if c > 0:
                events.append((c, self.p.stability_counts(pt, exclude=c)))
        return counts_explained(cP, cQ, events)

    # -- one walk, one step at a time ---------------------------------------
    def begin(self, walk, u0, lam0, direction, corrected=False, t_start=None):
        """Start ``walk`` at ``(u0, lam0)`` (corrected at fixed ``lam0`` unless ``corrected``)."""
        o, p = self.o, self.p
        p.reset()  # every walk starts on the problem's initial footing
        z0 = np.append(np.asarray(u0, float), float(lam0))
        if corrected:
            z = z0
        else:
            # start: solve in u at fixed lam
            res = newton(None, None, z0[:-1], o.newton,
                         fun_jac=lambda u: self.fj(np.append(u, lam0))[:2])
            if not res.converged:
                return walk.end(BranchStatus.START_FAILED, f"starting point: {res.message}")
            z = np.append(res.x, lam0)
        bad = self.valid(z)
        if bad:
            return walk.end(BranchStatus.START_FAILED, f"starting point: {bad}")
        if not (o.lam_min <= lam0 <= o.lam_max):
            return walk.end(BranchStatus.START_FAILED,
                            f"starting value {p.param_name} = {lam0!r} outside [{o.lam_min}, {o.lam_max}]")
        F, Ju, Jl = self.fj(z)
        t = _null_vector(np.column_stack([Ju, Jl])) if t_start is None else np.asarray(t_start, float)
        if t_start is None and (t[-1] * direction < 0 or (t[-1] == 0 and direction < 0)):
            t = -t
        t = t / np.sqrt(((self.w * t) ** 2).sum())
        P = PointData(z[:-1].copy(), float(z[-1]), F, Ju, Jl, t)
        P.eigenvalues = p.eigenvalues(P)
        self.adapt(P)
        walk.TP = self.tests(P) if o.detect else None
        walk.points.append(P)
        walk.s.append(0.0)
        walk.recovered.append(False)
        walk.h = o.ds
        # A walk that leaves a branch point along a given tangent starts on a critical
        # eigenvalue (and a zero BP test of either sign): the counts at the start say
        # nothing, so the first step is not refined for them.
        walk.counts_ok = t_start is not None
        self.check_length(walk)

    @staticmethod
    def drop_crowded_tail(walk):
        """Before a walk ends at the minimum step: keep one point of the run that crowds towards the end.

        Each point of that run was reached only after a longer step had
        failed, each step shorter than the one before (down to ``ds_min``): the
        points pile up where the branch cannot go on, and the output would
        show its last point many times over. The last point (the nearest to
        the end) is kept, and the last point reached by an ordinary step.
        """
        k = len(walk.points) - 1
        j = k - 1
        while j >= 1 and walk.recovered[j]:
            j -= 1
        if j >= k - 1:
            return
        keep = list(range(j + 1)) + [k]
        for name in ("points", "s", "recovered"):
            seq = getattr(walk, name)
            seq[:] = [seq[i] for i in keep]
        for sp in walk.specials:  # located inside the dropped steps: now between point j and the last
            sp.index = min(sp.index, j)

    def check_length(self, walk):
        if len(walk.points) >= self.o.max_points:
            walk.end(BranchStatus.MAX_POINTS, f"{BranchStatus.MAX_POINTS.message} ({self.o.max_points}) at "
                                              f"{self.p.param_name} = {walk.points[-1].lam:.10g}")

    def advance(self, walk, counters):
        """Take one step of ``walk``: one accepted point (retrying shorter steps), or its end.

        The walk changes only once a point is accepted (or the walk ends), so
        that a KeyboardInterrupt in a correction leaves it as it was.
        """
        o, p = self.o, self.p
        P, TP, h, counts_ok = walk.points[-1], walk.TP, walk.h, walk.counts_ok
        before = walk.points[-2] if len(walk.points) > 1 else None  # see find_specials
        zP, tP = P.z, P.tangent
        if o.bound_overshoot is not None:
            h = self.short_of_bound(P.lam, float(tP[-1]), h)
        n_rec = len(walk.points)
        s = walk.s[-1]
        failed = False
        retried = False  # any rejection of this step: with hold_after_retry the next one does not grow
        self.walk_now = walk
        while True:
            counters["corrections"] += 1
            self.step_end = None
            z_new, res = self.correct(zP + h * tP, tP, self.start_of(h))
            bad = None if not res.converged else self.valid(z_new)
            if not res.converged or bad:
                if h <= o.ds_min * (1 + 1e-12):
                    end = point_on_range_end(self, zP, tP, h)  # a range ending on a model's bound
                    if end is not None:
                        self.drop_crowded_tail(walk)
                        walk.points.append(end[1]), walk.s.append(s + end[0]), walk.recovered.append(failed)
                        walk.specials.append(self.special("EP", end[1], n_rec, {"reason": "parameter bound"}))
                        return walk.end(BranchStatus.BOUNDARY, f"{BranchStatus.BOUNDARY.message} "
                                                               f"{p.param_name} = {end[1].lam:.10g}")
                    status = BranchStatus.DOMAIN if bad or res.status.name == "DOMAIN" else BranchStatus.MIN_STEP
                    self.drop_crowded_tail(walk)
                    return walk.end(status, f"{status.message} at {p.param_name} = {walk.points[-1].lam:.10g}: "
                                            f"{bad or res.message}")
                counters["rejected"] += 1
                failed = retried = True
                h = max(h * o.shrink, o.ds_min)
                continue
            Q = self.make_point(z_new, tP, res)
            self.step_end = (Q, h)
            if h > o.ds_min * (1 + 1e-12) and self.too_sharp(P, Q):
                counters["rejected"] += 1
                retried = True
                f = 0.5
                if o.target_turn is not None:  # the length this step's own turning allows
                    turn = self.turn(P, Q)
                    if turn > 0:
                        f = min(0.5, max(0.125, o.target_turn / turn))
                h = max(h * f, o.ds_min)
                continue
            if self.own_ends:
                end = p.ends(P, Q)
                if end is not None:  # the branch ends inside this step (not a failure): P is its last point
                    status, msg, sp = end
                    if sp is not None:
                        sp.index = n_rec - 1
                        walk.specials.append(sp)
                    return walk.end(status, msg)
            TQ = self.tests(Q) if o.detect else None
            # outside the bounds: end at the bound
            # out: (value of a point, the bound it crossed, its name): lam's bounds, or the
            # bounds of an unknown that the problem declares (a curve's first parameter)
            out = _first_bound_crossed(P, Q, o, p)
            if out is None and h > o.ds_min * (1 + 1e-12) and self.turns_outside_bounds(zP, tP, Q):
                # out past a bound and back inside within the step (a fold beyond the bound): a
                # shorter step ends outside, on the bound, or turns inside the range
                counters["rejected"] += 1
                retried = True
                h = max(h * 0.5, o.ds_min)
                continue
            found = []
            n_warned = len(self.warnings)  # a rejected step takes back its warnings (it is tried again shorter)
            # a step that leaves the bounds: its special points are looked for once the end on the
            # bound is known, between P and that end (below); those past the bound are not wanted
            if o.detect and out is None:
                found = self.find_specials(zP, tP, h, TP, TQ, (P.lam, Q.lam), before, (P, Q))
                if h > o.ds_min * (1 + 1e-12) and any(self.outside_bounds(f[2]) for f in found):
                    # a point located past a bound (a fold just beyond it, closer than the
                    # interpolant's extremum tells): the branch left the range inside this step
                    counters["rejected"] += 1
                    retried = True
                    h = max(h * 0.5, o.ds_min)
                    del self.warnings[n_warned:]
                    continue
                if o.check_counts and not counts_ok and not self.explained(P, Q, found):
                    if h > o.ds_min * (1 + 1e-12):
                        counters["rejected"] += 1
                        retried = True
                        h = max(h * 0.5, o.ds_min)
                        del self.warnings[n_warned:]
                        continue
                    self.warnings.append(
                        f"eigenvalue counts change between {p.param_name} = {P.lam:.10g} and "
                        f"{Q.lam:.10g} without a located special point (at the minimum step)")
            if out is not None:
                value, bound = out[:2]
                end = self.end_on_bound(zP, tP, out[3], bound) if o.correct_on_bound else None
                if end is not None:
                    sig, E, ok = end
                else:
                    sig, E, ok = self.locate(zP, tP, h, lambda pt: value(pt) - bound, value(P) - bound,
                                             value(Q) - bound)
                # The end point counts only where it was located on the bound: near a
                # degenerate point the corrector can land anywhere on a long step (a
                # circle map's tongue edge near K = 0); a shorter step approaches it.
                at_bound = E is not None and ok and abs(value(E) - bound) <= 1e-6 * (1.0 + abs(bound))
                if not at_bound and h > o.ds_min * (1 + 1e-12):
                    counters["rejected"] += 1
                    retried = True
                    h = max(h * o.shrink, o.ds_min)
                    del self.warnings[n_warned:]
                    continue
            break
        if out is not None:
            value, bound = out[:2]
            inside = np.sign(value(P) - bound)
            if o.detect:  # between P and the end on the bound (the whole step where there is none)
                found = (self.find_specials(zP, tP, sig, TP, self.tests(E), (P.lam, E.lam), before, (P, E))
                         if at_bound else self.find_specials(zP, tP, h, TP, TQ, (P.lam, Q.lam), before, (P, Q)))
            # before the bound along the step, and on the branch's side of it (a point located
            # near a degenerate end can land a little past the bound: it is not on the branch)
            before_bound = sig if E is not None else h
            found = [f for f in found if f[0] < before_bound and np.sign(value(f[2]) - bound) != -inside]
        stops = [f for f in found if f[1] == "UZ" and f[3].get("stop")]
        if out is not None and not stops:  # a stop value before the bound ends the branch there (below)
            for sg, name, pt, data in found:
                walk.specials.append(self.special(name, pt, n_rec - 1, data))
            if at_bound:
                walk.points.append(E)
                walk.s.append(s + sig)
                walk.recovered.append(failed)
                walk.specials.append(self.special("EP", E, n_rec, {"reason": "parameter bound"}))
            # the bound to 15 digits: at 10, a range ending 1e-11 short of a fold at -0.25 'reached the
            # parameter bound mu = -0.25' (-0.24999999999), where the fold lies and no LPC was reported
            msg = f"{BranchStatus.BOUNDARY.message} {out[2]} = {out[1]:.15g}"
            if not at_bound:
                msg += f" (the point on the bound did not converge; last point at {P.lam:.10g})"
            return walk.end(BranchStatus.BOUNDARY, msg)
        if stops:  # the branch ends at the first stop value inside the step (AUTO's UZSTOP)
            sg0, _, E, d0 = stops[0]
            for sg, name, pt, data in found:
                if sg <= sg0:
                    walk.specials.append(self.special(name, pt, n_rec - 1, data))
            walk.points.append(E)
            walk.s.append(s + sg0)
            walk.recovered.append(failed)
            return walk.end(BranchStatus.USER_STOP, f"{BranchStatus.USER_STOP.message} {d0['name']} = {d0['value']:.10g}")
        for sg, name, pt, data in found:
            walk.specials.append(self.special(name, pt, n_rec - 1, data))
        s += h
        walk.points.append(Q)
        walk.s.append(s)
        walk.recovered.append(failed)
        walk.counts_ok = False
        # closed curve: back at the start, moving the same way
        if o.detect_loops and len(walk.points) > 5 and self.closed(P, Q, walk.points[0], h):
            # a special point of the closing step past the start is one of the loop's found already
            first = [sp for sp in walk.specials if sp.index < n_rec - 1]
            walk.specials[:] = first + [sp for sp in walk.specials if sp.index >= n_rec - 1 and not any(
                sp.kind == f.kind and abs(sp.lam - f.lam) <= 1e-8 * (1 + abs(f.lam)) for f in first)]
            return walk.end(BranchStatus.CLOSED, BranchStatus.CLOSED.message + f" after arclength {s:.6g}")
        # the step's turning, on the footing both tangents were computed on (before adapt moves it)
        turn = self.turn(P, Q) if o.target_turn is not None else 0.0
        if self.adapt(Q) and o.detect:
            TQ = self.tests(Q)  # borders/sections changed: test values on the new footing
        walk.TP = TQ
        h_done = h
        if res.iterations <= o.easy_iterations and not (retried and o.hold_after_retry):
            h = min(h * o.grow, o.ds_max)
        elif res.iterations >= o.newton.max_iter - 2:
            h = max(h * o.shrink, o.ds_min)
        if turn > 0:  # (target_turn) at most the length over which the branch turns by target_turn
            h = max(min(h, max(o.target_turn / turn, 0.125) * h_done), o.ds_min)
        walk.h = h
        self.check_length(walk)


def _null_vector(A):
    """Unit vector spanning (approximately) the null space of ``A`` (m, m+1)."""
    _, _, Vt = np.linalg.svd(A)
    return Vt[-1]


def _merge(back: Branch, fwd: Branch, shared_start: bool = True) -> Branch:
    """Two halves from one start into one branch ordered by arclength.

    With ``shared_start=False`` the halves start at different points (the two
    sides of a branch point) and no point is dropped.
    """
    nb = len(back)
    if nb <= 1:
        fwd.status_backward, fwd.message_backward = back.status, back.message
        fwd.warnings = back.warnings + fwd.warnings
        # the point a backward walk ended at in its first step (a family shrinking onto its Hopf
        # point just behind the start): at the start, before the forward walk's points
        for sp in back.special_points:
            sp.index = 0
        fwd.special_points = list(back.special_points) + list(fwd.special_points)
        return fwd
    if len(fwd) == 0:
        return back
    rb = slice(nb - 1, 0, -1) if shared_start else slice(None, None, -1)  # reversed (minus the shared start)
    off = nb - 1 if shared_start else nb

    def cat(a, b):
        if a is None or b is None:
            return None
        return np.concatenate([a[rb], b])

    sps = []
    for sp in back.special_points:
        sp.index = max(off - 1 - sp.index, 0)
        sps.append(sp)
    sps.reverse()
    for sp in fwd.special_points:
        sp.index += off
        sps.append(sp)
    meta = {"tangent": np.concatenate([-back.meta["tangent"][rb], fwd.meta["tangent"]])}
    gap = 0.0 if shared_start else float(np.linalg.norm(np.append(back.u[0], back.lam[0])
                                                        - np.append(fwd.u[0], fwd.lam[0])))
    s_back = -back.s[rb] - gap
    return Branch(cat(back.u, fwd.u), cat(back.lam, fwd.lam), np.concatenate([s_back, fwd.s]),
                  cat(back.state, fwd.state), cat(back.params, fwd.params), fwd.param_names, fwd.param_name,
                  cat(back.eigenvalues, fwd.eigenvalues), cat(back.stable, fwd.stable), sps,
                  fwd.status, fwd.message, back.status, back.message, back.warnings + fwd.warnings,
                  fwd.kind, meta)


def _branch_of(problem: ZeroProblem, walk: Walk, interrupted: bool = False) -> Branch:
    """The Branch of one walk (copies: the walk is left as it was)."""
    p = problem
    n = p.n
    pts = walk.points
    k = len(pts)
    status, message = walk.status, walk.message
    if interrupted:
        status, message = BranchStatus.INTERRUPTED, "interrupted; points so far kept"
    u = np.array([q.u for q in pts]).reshape(k, n)
    lam = np.array([q.lam for q in pts], float)
    st = np.array([p.state(q.u) for q in pts], float) if k else np.zeros((0, 0))
    pr = np.array([p.params(q.u, q.lam) for q in pts], float) if k else np.zeros((0, len(p.param_names)))
    ev = None
    if k and pts[0].eigenvalues is not None:
        ev = np.array([np.asarray(q.eigenvalues, complex) for q in pts])
    stable = None
    if k:
        sv = [p.stable(q) for q in pts]
        if any(v is not None for v in sv):
            stable = np.array([bool(v) if v is not None else False for v in sv])
    tangents = np.array([q.tangent for q in pts]).reshape(k, n + 1)
    sps = [replace(sp, data=dict(sp.data)) for sp in walk.specials]  # _merge renumbers its copies
    return Branch(u, lam, np.array(walk.s, float), st, pr, tuple(p.param_names), p.param_name, ev, stable,
                  sps, status, message, warnings=list(walk.warnings),
                  kind=getattr(p, "kind", ""), meta={"tangent": tangents})


def _check_run(problem, method, options, u0, lam0):
    if not isinstance(method, PALC):
        raise ValueError(f"method = {method!r}; expected a PALC instance")
    if not isinstance(options, ContinuationOptions):
        raise ValueError(f"options = {options!r}; expected a ContinuationOptions instance")
    u0 = problem.u0 if u0 is None else u0
    lam0 = problem.lam0 if lam0 is None else lam0
    u0 = np.asarray(u0, float).reshape(-1)
    if u0.shape != (problem.n,):
        raise ValueError(f"u0 has shape {u0.shape}; expected ({problem.n},)")
    for up in options.user_points:
        user_value(problem, up.name)  # an unknown name is refused before computing
    if not options.lam_min <= float(lam0) <= options.lam_max:  # bad input, not a branch that failed
        raise ValueError(f"the starting value {problem.param_name} = {float(lam0)!r} lies outside lam_range "
                         f"[{options.lam_min!r}, {options.lam_max!r}]; start inside the range or widen it")
    return u0, float(lam0)


def _begin_next(problem: ZeroProblem, state: ContinuationState) -> None:
    """Start the next walk of the plan, or mark the state done."""
    k = len(state.walks)
    prev = state.current
    if k == len(state.starts) or (state.plan == "both" and prev is not None
                                  and prev.status in (BranchStatus.INTERRUPTED, BranchStatus.CLOSED)):
        # both ways: a loop closed by the backward walk is complete already
        state.done = True
        return
    spec = state.starts[k]
    walk = Walk(spec["direction"])
    state.walks.append(walk)
    _Walker(problem, state.method, state.options, walk.warnings).begin(
        walk, spec["u0"], spec["lam0"], spec["direction"], spec["corrected"], spec["t_start"])
    if not walk.ended:
        state.accepted += 1  # the start
    state.problem_state = dict(problem.get_state())


def _new_state(problem, method, options, u0, lam0, plan, starts) -> ContinuationState:
    state = ContinuationState(method, options, u0, lam0, plan, starts)
    _begin_next(problem, state)
    while not state.done and state.current.ended:
        _begin_next(problem, state)
    return state


def start(problem: ZeroProblem, method: PALC = PALC(), options: ContinuationOptions = ContinuationOptions(),
          *, u0=None, lam0=None) -> ContinuationState:
    """The state of a continuation of ``problem`` that has computed its starting point.

    Arguments as for :func:`continuation`. Advance it with :func:`step` until
    ``state.done``; :func:`result` gives the Branch.
    """
    u0, lam0 = _check_run(problem, method, options, u0, lam0)
    dirs = (-1, 1) if options.direction == 0 else (options.direction,)
    starts = [{"direction": d, "u0": u0.copy(), "lam0": lam0, "corrected": False, "t_start": None} for d in dirs]
    return _new_state(problem, method, options, u0, lam0, "both" if options.direction == 0 else "one", starts)


def start_walk(problem: ZeroProblem, method: PALC, options: ContinuationOptions, u0, lam0, *,
               corrected: bool = False, tangent=None) -> ContinuationState:
    """The state of a one-way continuation (``options.direction`` is +1 or -1) from ``(u0, lam0)``.

    With ``corrected`` the start is taken as a solution; with ``tangent`` (n + 1,) the walk leaves
    along it (a walk that goes on from a point of another problem, as the adaptive shooting
    segments do). Advance it with :func:`step`; checkpoints as for :func:`start`'s states.
    """
    u0, lam0 = _check_run(problem, method, options, u0, lam0)
    if options.direction not in (-1, 1):
        raise ValueError(f"options.direction = {options.direction!r}; expected -1 or 1 for one walk")
    spec = {"direction": options.direction, "u0": u0.copy(), "lam0": lam0, "corrected": bool(corrected),
            "t_start": None if tangent is None else np.asarray(tangent, float).copy()}
    return _new_state(problem, method, options, u0, lam0, "one", [spec])


def merge_branches(back: Branch, fwd: Branch, shared_start: bool = True) -> Branch:
    """One branch from a backward and a forward half from one start (the backward half reversed first);
    with ``shared_start=False`` from two starts (no point dropped). As :func:`continuation` joins its walks."""
    return _merge(back, fwd, shared_start)


def step(problem: ZeroProblem, state: ContinuationState) -> ContinuationState:
    """Advance ``state`` by one accepted point (or end the current walk; start the next one).

    The problem is first put on the footing recorded in the state
    (``problem.set_state(state.problem_state)``), so any instance of the
    problem built the same way continues it identically. Returns ``state``
    (the same object, advanced). A KeyboardInterrupt sets ``state.interrupted``
    and ``state.done`` (the walk keeps its points; :func:`result` ends it as
    ``INTERRUPTED``).
    """
    if state.done:
        return state
    walk = state.current
    if not walk.ended:
        problem.set_state(state.problem_state)
        walker = _Walker(problem, state.method, state.options, walk.warnings)
        counters = {"corrections": 0, "rejected": 0}
        n_before = len(walk.points)
        try:
            walker.advance(walk, counters)
        except KeyboardInterrupt:
            state.interrupted = state.done = True
            return state
        except (BifurcError, IntegrationError, np.linalg.LinAlgError) as exc:
            walk.end(BranchStatus.MIN_STEP, f"stopped by error: {exc}")
        finally:
            state.corrections += counters["corrections"]
            state.rejected += counters["rejected"]
        state.accepted += len(walk.points) - n_before
        state.problem_state = dict(problem.get_state())
    while not state.done and state.current.ended:
        _begin_next(problem, state)
    return state


def result(problem: ZeroProblem, state: ContinuationState) -> Branch:
    """The Branch of a state (done or not: the points so far; the state is not changed).

    With two walks from one start (``direction == 0``) the backward walk
    comes first (negative ``s``); a branch switch's halves are merged the same
    way, without a shared start.
    """
    walks = state.walks
    last = len(walks) - 1
    branches = [_branch_of(problem, w, state.interrupted and i == last) for i, w in enumerate(walks)]
    if state.plan == "one" or len(branches) == 1:
        return branches[0]
    return _merge(branches[0], branches[1])


def continuation(problem: ZeroProblem, method: PALC = PALC(), options: ContinuationOptions = ContinuationOptions(),
                 *, u0=None, lam0=None, resume=None) -> Branch:
    """Follow the solution curve of ``problem`` from ``(u0, lam0)``.

    Parameters
    ----------
    problem : ZeroProblem
        The zero problem (see :class:`~bifurc.continuation.problem.ZeroProblem`).
    method : PALC
    options : ContinuationOptions
        With ``options.checkpoint`` the state is written to its path every
        ``checkpoint.every`` accepted points and at the end
        (:mod:`bifurc.continuation.checkpoint`).
    u0 : array_like, shape (n,), optional
        Starting guess of the unknowns (default ``problem.u0``); it is first
        corrected at fixed ``lam0``.
    lam0 : float, optional
        Starting parameter (default ``problem.lam0``).
    resume : str or os.PathLike, optional
        A checkpoint of this same run (same problem, start, method and
        options) to continue from; refused with
        :class:`~bifurc.continuation.checkpoint.CheckpointMismatch` otherwise.

    Returns
    -------
    Branch
        Points in arclength order; with ``options.direction == 0`` the backward
        half comes first (negative ``s``) and ``status_backward`` tells how it ended.
    """
    u0, lam0 = _check_run(problem, method, options, u0, lam0)
    ck = options.checkpoint
    if resume is None and ck is not None and ck.resume and os.path.exists(ck.path):
        resume = ck.path
    if resume is not None:
        state = load_checkpoint(resume, problem, method, options, u0, lam0)
    else:
        state = start(problem, method, options, u0=u0, lam0=lam0)
    last = state.accepted
    while not state.done:
        step(problem, state)
        if ck is not None and not state.interrupted and state.accepted - last >= ck.every:
            save_checkpoint(ck.path, problem, state)
            last = state.accepted
    if ck is not None and not state.interrupted:
        save_checkpoint(ck.path, problem, state)
    return result(problem, state)


def correct(problem: ZeroProblem, z_pred, tangent, newton_options: NewtonOptions = NewtonOptions()):
    """One pseudo-arclength correction of ``z_pred`` (shape (n+1,)) with border ``tangent``.

    Returns the :class:`~bifurc.newton.NewtonResult` (``.x`` is ``(u, lam)``).
    """
    w = _Walker(problem, PALC(), ContinuationOptions(newton=newton_options))
    return w.correct(np.asarray(z_pred, float), np.asarray(tangent, float))[1]


def branch_point_directions(problem: ZeroProblem, sp: SpecialPoint):
    """Tangents of the two branches through a branch point.

    Parameters
    ----------
    problem : ZeroProblem
    sp : SpecialPoint
        A ``BP`` from a branch of ``problem`` (its ``data["tangent"]`` is the
        tangent of the branch it was found on).

    Returns
    -------
    t_old, t_new : ndarray, shape (n+1,)
        ``t_new`` spans, with ``t_old``, the two-dimensional null space of
        ``[F_u, F_lam]`` at the point and is orthogonal to ``t_old``.
    """
    F, Ju, Jl = problem.residual_jacobian(sp.u, sp.lam)
    A = np.column_stack([Ju, np.asarray(Jl).reshape(-1)])
    _, sv, Vt = np.linalg.svd(A)
    N = Vt[-2:].T  # two smallest right singular vectors: the null space at a simple BP
    t_old = np.asarray(sp.data["tangent"], float)
    t_old = t_old / np.linalg.norm(t_old)
    c = N.T @ t_old
    # the null-space vector orthogonal to the projection of t_old
    t_new = N @ np.array([-c[1], c[0]])
    t_new /= np.linalg.norm(t_new)
    return t_old, t_new


def switch_branch(problem: ZeroProblem, sp: SpecialPoint, method: PALC = PALC(),
                  options: ContinuationOptions = ContinuationOptions(), *, h: float | None = None,
                  one_side: bool = False) -> Branch:
    """Continue the other branch through a branch point ``sp`` (both ways).

    The first point of each half is the correction of ``z_BP +- h t_new``
    (``t_new`` from :func:`branch_point_directions`), with ``h = options.ds``
    by default; the halves are then continued as usual and merged, so the
    result starts near the BP on one side and passes through it. With
    ``one_side`` only the ``+t_new`` half is walked (where the two halves are
    the same solutions, e.g. the doubled family at a period doubling, whose
    halves differ by a shift of time).
    """
    _, t_new = branch_point_directions(problem, sp)
    if h is not None:
        options = replace(options, ds=float(h), ds_min=min(options.ds_min, float(h)),
                          ds_max=max(options.ds_max, float(h)))
    # both halves start at the branch point itself, leaving it along -+t_new
    starts = [{"direction": 1 if sgn * t_new[-1] >= 0 else -1, "u0": np.asarray(sp.u, float).copy(),
               "lam0": float(sp.lam), "corrected": True, "t_start": sgn * t_new} for sgn in (-1.0, 1.0)]
    if one_side:
        starts = starts[1:]
    options = replace(options, checkpoint=None)
    state = _new_state(problem, method, options, starts[0]["u0"], starts[0]["lam0"], "switch", starts)
    while not state.done:
        step(problem, state)
    halves = [_branch_of(problem, w, state.interrupted and i == len(state.walks) - 1)
              for i, w in enumerate(state.walks)]
    if len(halves) < 2:  # one side only, or interrupted in the first half
        return halves[0]
    back, fwd = halves
    merged = _merge(back, fwd)
    if len(back) >= 1 and len(fwd) >= 1:
        k = max(len(back) - 1, 0)  # the BP is the shared start
        bp = SpecialPoint("BP", sp.u.copy(), sp.lam, sp.state.copy(), sp.params.copy(), max(k - 1, 0),
                          dict(sp.data, tangent=merged.meta["tangent"][k].copy(), switched_from=True))
        merged.special_points.append(bp)
        merged.special_points.sort(key=lambda q: q.index)
    return merged
