"""The phase condition of periodic orbits: a fixed section for a family, and the moving section.

A periodic orbit is a solution up to a shift of time; shooting pins it by a
section ``c . (x_0 - x_ref) = 0``. :func:`phase_functional` gives the fixed
section a family starts from (the winding direction for orbits that turn
around angles, the Hopf eigenvector's imaginary part at a Hopf point, else the
flow at ``x_ref``); :func:`move_section` moves it through each accepted orbit,
normal to the flow there (Doedel's integral phase condition in its shooting
form), so that families that change shape keep a valid phase condition.
"""
from __future__ import annotations

import numpy as np

from ..continuation.problem import PointData
from .cycles import CycleProblem
from .shooting import ShootingSystem

__all__ = ["phase_functional", "move_section", "MovingSectionState"]


def phase_functional(problem: CycleProblem, x_ref, hopf_q=None):
    """The fixed phase condition ``(c, x_ref)`` for a family (see module docstring)."""
    x_ref = np.asarray(x_ref, float)
    if np.any(problem.shift != 0):
        # The direction of the winding: the orbit advances along it by |shift|^2
        # per period, and a combination of the rotating angles is more often
        # monotone along the orbit than a single one (a section that the orbit
        # touches tangentially makes the shooting Jacobian singular).
        c = problem.shift / np.linalg.norm(problem.shift)
        return c, x_ref.copy()
    if hopf_q is not None:
        c = np.imag(hopf_q)
        return c / np.linalg.norm(c), x_ref.copy()
    c = problem.model.rhs(x_ref, problem.p)
    return c / np.linalg.norm(c), x_ref.copy()


def move_section(sys: ShootingSystem, point: PointData, p, row: int, fs=None):
    """The phase section through ``x_0`` of ``point``, normal to the flow there; ``point`` refreshed.

    Parameters
    ----------
    sys : ShootingSystem
        The shooting system whose mesh starts ``point.u``.
    point : PointData
        An accepted point; its unknowns start with ``x_0 .. x_{N-1}, T``.
    p : ndarray
        Its parameters.
    row : int
        The phase condition's row in ``point.F`` / ``point.Ju``.
    fs : sequence of ndarray (n,), optional
        ``f(x_k)`` at the point's mesh at ``p``, where the caller has them (else evaluated).

    Returns
    -------
    (c, x_ref) or None
        The new phase condition (None, point untouched, where ``f(x_0)`` vanishes).
        ``point.F[row]`` becomes 0 (the point lies on its own section), the
        row of ``point.Ju`` becomes ``c`` in the ``x_0`` columns, and the
        tangent gets the phase shift along the orbit, ``(f(x_0) .. f(x_{N-1}), 0 ..)``,
        which leaves the matching rows unchanged to first order, so that
        ``c . t_{x_0} = 0`` on the new section.
    """
    n = sys.n
    X, _ = sys.unpack(np.asarray(point.u[:sys.size], float))
    fs = [sys.f(x, p) for x in X] if fs is None else fs
    nf = float(np.linalg.norm(fs[0]))
    if not (np.isfinite(nf) and nf > 0):
        return None
    c = fs[0] / nf
    t = np.array(point.tangent, float)
    shift = np.zeros_like(t)
    shift[:sys.N * n] = np.concatenate(fs)
    point.tangent = t - (c @ t[:n]) / nf * shift
    point.F = np.array(point.F, float)
    point.F[row] = 0.0
    point.Ju[row, :] = 0.0
    point.Ju[row, :n] = c
    point.Jlam[row] = 0.0
    return c, X[0].copy()


class MovingSectionState:
    """``get_state`` / ``set_state`` of a zero problem whose phase section ``self.phase`` moves.

    The state is ``{"phase_normal": c, "phase_point": x_ref}`` (plain arrays), so
    a checkpointed branch resumes on the section it had reached.
    """

    def get_state(self) -> dict:
        """The phase section now: ``{"phase_normal": c, "phase_point": x_ref}`` (plain arrays)."""
        return {"phase_normal": np.array(self.phase[0], float), "phase_point": np.array(self.phase[1], float)}

    def set_state(self, state: dict) -> None:
        """Put the phase section where :meth:`get_state` found it."""
        if state:
            self.phase = (np.array(state["phase_normal"], float), np.array(state["phase_point"], float))
