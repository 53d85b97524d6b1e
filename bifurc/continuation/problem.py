"""The zero-problem contract that :func:`~bifurc.continuation.engine.continuation` follows.

A zero problem is ``F(u, lam) = 0`` with unknowns ``u`` (shape (n,)) and one
scalar continuation parameter ``lam``; its solutions form curves in
``z = (u, lam)`` (shape (n + 1,)). The engine only ever talks to a problem
through the methods of :class:`ZeroProblem`; equilibria, periodic orbits,
Poincaré fixed points and codimension-two curves are subclasses.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import math

import numpy as np

from ..errors import ParameterError

__all__ = ["ZeroProblem", "PointData", "basic_violation", "range_violation"]


@dataclass
class PointData:
    """What the engine knows about one corrected point (plain data).

    Attributes
    ----------
    u : ndarray, shape (n,)
        Unknowns.
    lam : float
        Continuation parameter.
    F : ndarray, shape (n,)
        Residual at the point (zeros where the corrector converged there and its
        Jacobian is reused: the residual is then below the Newton tolerance).
    Ju : ndarray, shape (n, n)
        ``dF/du``.
    Jlam : ndarray, shape (n,)
        ``dF/dlam``.
    tangent : ndarray, shape (n + 1,)
        Unit tangent of the branch, oriented along the direction of travel.
    eigenvalues : ndarray or None
        What :meth:`ZeroProblem.eigenvalues` returned (complex).
    extra : dict
        Scratch space a problem may fill in :meth:`ZeroProblem.eigenvalues`
        (eigenvectors, frequencies ...) for its test functions to reuse.
    """

    u: np.ndarray
    lam: float
    F: np.ndarray
    Ju: np.ndarray
    Jlam: np.ndarray
    tangent: np.ndarray
    eigenvalues: np.ndarray | None = None
    extra: dict = field(default_factory=dict)

    @property
    def z(self) -> np.ndarray:
        """``(u, lam)``, shape (n + 1,)."""
        return np.concatenate((self.u, (self.lam,)))  # np.append's numbers, without its ravel


class ZeroProblem:
    """Base class and contract of a problem ``F(u, lam) = 0`` for the engine.

    Subclasses must set :attr:`n` and implement :meth:`residual` and
    :meth:`jacobian` (analytic: from the model's generated derivatives, never
    finite differences where a symbolic derivative exists), or only
    :meth:`residual_jacobian` where both come from one evaluation (shooting):
    the other two then default to its parts. Everything else has a working
    default and is optional.

    Attributes
    ----------
    n : int
        Number of unknowns ``u`` (the number of equations too).
    param_name : str
        Name of ``lam`` (for records and messages).
    engine_tests : tuple of str
        Which of the engine's generic test functions to use: ``"LP"`` (limit
        point: the ``lam`` component of the tangent changes sign) and ``"BP"``
        (branch point: ``det [[F_u, F_lam], [tangent^T]]`` changes sign).
    test_names : tuple of str
        Names of the problem's own test functions (e.g. ``("HB",)``), in the
        order :meth:`test_functions` returns them.
    crossings : dict of str to int
        Number of eigenvalues (of :meth:`eigenvalues`) that cross the stability
        boundary at each kind of special point (``{"LP": 1, "BP": 1, "HB": 2}``
        for equilibria). A type not listed crosses none. The engine uses it to
        check that the change of :meth:`stability_counts` between two points is
        explained by the special points located between them, and refines the
        step until it is (so that no special point is stepped over).
    rows_corrector : bool
        The engine may run the corrector on Python floats
        (:func:`~bifurc.newton.newton_rows`) when the corrector system is small
        (``n + 1 <= 6``): for problems whose residual is cheap (a closed-form
        model's equilibria and their curves), where numpy's overhead on arrays of
        a few entries would be most of an iteration; it then calls
        :meth:`residual_jacobian_rows`. Default False.

    Methods a subclass may override
    -------------------------------
    residual(u, lam) -> (n,)
    jacobian(u, lam) -> (Ju (n, n), Jlam (n,))
    residual_jacobian(u, lam) -> (F, Ju, Jlam)
        Both at once (override when that is cheaper, e.g. shooting).
    residual_jacobian_rows(u, lam) -> (F list, rows of [Ju, Jlam] as lists)
        The same as Python lists, for ``rows_corrector`` (default: converted).
    eigenvalues(point) -> complex array or None
        Stability information (eigenvalues, Floquet multipliers); may store
        eigenvectors in ``point.extra``.
    stable(point) -> bool or None
    stability_counts(point, exclude=0) -> (n_unstable, n_stable) or None
        Counts on each side of the stability boundary, leaving out the
        ``exclude`` eigenvalues nearest to it (those that are critical at a
        located special point), and any eigenvalue that is always critical
        (a trivial Floquet multiplier).
    test_functions(point) -> array of len(test_names)
        Values whose sign changes mark special points.
    accept_special(kind, point) -> (bool, dict)
        Confirm a located candidate and return its data (e.g. reject a neutral
        saddle as a Hopf point; give the Hopf frequency and the first Lyapunov
        coefficient). The engine calls it for the generic points too.
    refine_special(kind, point) -> (u, lam) or None
        Optional Newton solve of an extended system after location by secant.
    may_cross(kind, previous, point) -> bool
        Whether the sign change of the test ``kind`` between two points can be a
        special point that :meth:`accept_special` would confirm (default True):
        False where the two points already show it cannot (equilibria: a Hopf
        test that changes sign between two points whose eigenvalues are all real,
        with the same stability counts, is a neutral saddle), so that it is not
        located only to be rejected.
    update(point) -> bool or None
        Called by the engine after each accepted point (and the start), for
        problems that adapt auxiliary data between points (e.g. the border
        vectors of minimally augmented systems, the phase section of periodic
        orbits). Must not change the solution set, only how it is computed;
        the point itself must stay a solution. Return True where the update
        changed the equations at the point and refreshed ``point.F``,
        ``point.Ju``, ``point.Jlam`` and ``point.tangent`` (a null vector of
        the new ``[Ju, Jlam]``, oriented as before) in place accordingly:
        the engine then renormalises the tangent and recomputes the test
        functions on the new footing.
    reset() -> None
        Called by the engine before each walk (each direction of a two-way
        run, each half of a branch switch), so that an adaptive problem
        starts every walk from the footing it was built with, not from where
        the previous walk left it.
    get_state() -> dict
        The adaptive data that :meth:`update` moves (border vectors, the
        phase section), as plain data: numpy arrays, floats, ints, str,
        None, and lists, tuples and str-keyed dicts of these (default ``{}``).
        The engine records it after every step, and a checkpoint stores it.
        Derived caches that the problem can recompute need not be included;
        everything :meth:`update` changed and the equations depend on must.
    set_state(state) -> None
        Put the problem back on the footing ``state`` (from
        :meth:`get_state` of a problem built the same way, possibly in
        another process) describes: the equations must then be those the
        problem had when it returned ``state`` (default: no-op). The engine
        calls it before every step, so it should be cheap.
    closes(previous, point, start, step) -> bool
        Whether the step ``previous -> point`` (arclength ``step``) has come
        back to ``start``, the first point of the walk, in a way the engine's
        own loop test does not see. That test compares ``(u, lam)`` directly
        (within half a step, moving the same way); a problem with symmetries
        (angles defined modulo their periods, a free phase of a periodic
        orbit) says here when two different ``u`` describe the same solution.
        Default False (only the engine's test).
    ends(previous, point) -> (Status, str, SpecialPoint or None) or None
        Whether the branch ends inside the step ``previous -> point`` in a way
        that is no failure (a family of cycles that shrinks onto an
        equilibrium at a Hopf point): the status, the message and an end
        point to record; the engine keeps ``previous`` as the last point.
        Default None.
    domain_violation(u, lam) -> str or None
        Message when ``(u, lam)`` is outside where the problem is defined.
    unknown_bounds() -> sequence of (index, lo, hi, name)
        Bounds of unknowns that end the branch like ``lam``'s bounds do: the
        engine locates the crossing, adds an ``EP`` point on the bound and ends
        with ``BOUNDARY`` (a two-parameter curve's first parameter, ``u[-1]``).
        Default: none. Such a bound must not also be a domain violation.
    state(u) -> array
        The model state of a point (default: ``u``).
    params(u, lam) -> array
        Full parameter vector of a point (default: ``[lam]``).
    """

    n: int = 0
    param_name: str = "lam"
    engine_tests: tuple = ("LP", "BP")
    test_names: tuple = ()
    crossings: dict = {}
    rows_corrector: bool = False
    #: names of the entries of :meth:`params`
    param_names: tuple = ("lam",)

    # -- required: residual and jacobian, or residual_jacobian -------------
    def residual(self, u, lam) -> np.ndarray:
        if type(self).residual_jacobian is ZeroProblem.residual_jacobian:
            raise NotImplementedError(f"{type(self).__name__} defines neither residual nor residual_jacobian")
        return self.residual_jacobian(u, lam)[0]

    def jacobian(self, u, lam):
        if type(self).residual_jacobian is ZeroProblem.residual_jacobian:
            raise NotImplementedError(f"{type(self).__name__} defines neither jacobian nor residual_jacobian")
        _, Ju, Jl = self.residual_jacobian(u, lam)
        return Ju, Jl

    # -- optional ---------------------------------------------------------
    def residual_jacobian(self, u, lam):
        Ju, Jl = self.jacobian(u, lam)
        return np.asarray(self.residual(u, lam), float), np.asarray(Ju, float), np.asarray(Jl, float)

    def residual_jacobian_rows(self, u, lam):
        """``F`` and the rows of ``[F_u, F_lam]`` as Python lists (``u`` a list of floats): what the
        corrector on Python floats needs (``rows_corrector``); default: :meth:`residual_jacobian`'s
        arrays converted (a problem may build the lists directly)."""
        F, Ju, Jl = self.residual_jacobian(np.asarray(u, float), lam)
        rows = np.asarray(Ju, float).reshape(self.n, self.n).tolist()
        for row, jl in zip(rows, np.asarray(Jl, float).reshape(-1).tolist()):
            row.append(jl)
        return np.asarray(F, float).reshape(-1).tolist(), rows

    def eigenvalues(self, point: PointData):
        return None

    def stable(self, point: PointData):
        return None

    def stability_counts(self, point: PointData, exclude: int = 0):
        return None

    def test_functions(self, point: PointData) -> np.ndarray:
        return np.zeros(0)

    def accept_special(self, kind: str, point: PointData):
        return True, {}

    def refine_special(self, kind: str, point: PointData):
        return None

    def may_cross(self, kind: str, previous: PointData, point: PointData) -> bool:
        return True

    def update(self, point: PointData):
        return None

    def reset(self) -> None:
        return None

    def get_state(self) -> dict:
        return {}

    def set_state(self, state: dict) -> None:
        return None

    def closes(self, previous: PointData, point: PointData, start: PointData, step: float) -> bool:
        return False

    def ends(self, previous: PointData, point: PointData):
        return None

    def unknown_bounds(self):
        return ()

    def domain_violation(self, u, lam):
        if not (np.all(np.isfinite(u)) and np.isfinite(lam)):
            return "not finite"
        return None

    def state(self, u) -> np.ndarray:
        return np.asarray(u, float)

    def params(self, u, lam) -> np.ndarray:
        return np.array([float(lam)])


def _all_finite(u) -> bool:
    """``np.all(np.isfinite(u))``; the few floats of a small problem's point checked in Python."""
    if type(u) is np.ndarray and u.dtype.kind == "f" and u.size <= 64:
        return all(map(math.isfinite, u.ravel().tolist()))
    return bool(np.all(np.isfinite(u)))


def basic_violation(u, lam, values=()):
    """What every problem's :meth:`~ZeroProblem.domain_violation` checks first.

    Parameters
    ----------
    u : array_like, shape (n,)
    lam : float
    values : iterable of (Parameter, float)
        Parameter values of the point and the model parameters they belong to
        (their declared bounds are checked, ``Parameter.check``).

    Returns
    -------
    str or None
        ``"not finite"`` when ``u`` or ``lam`` is not finite, the parameter's
        message when a value is outside its bounds, else None.
    """
    if not (_all_finite(u) and math.isfinite(float(lam))):
        return "not finite"
    for par, val in values:
        try:
            par.check(float(val))
        except ParameterError as exc:
            return str(exc)
    return None


def range_violation(name, value, bounds):
    """Message when ``value`` of the unknown parameter ``name`` left ``bounds`` (lo, hi) (None: no bounds)."""
    if bounds is not None and not (bounds[0] <= value <= bounds[1]):
        return f"{name} = {value:.10g} left its range [{bounds[0]:g}, {bounds[1]:g}]"
    return None
