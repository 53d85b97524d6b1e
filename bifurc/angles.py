"""Angles: windings, reduction modulo the periods, differences and distances on the torus.

States listed in a model's ``angles`` are integrated as lifts (never
wrapped); the facts about them live here, once:

- :class:`Winding`: how many periods each angle turns by (over a period of
  an orbit, or from ``x`` to ``f^k(x) - w`` for a periodic point of a map),
  with its forms ``{angle: m}`` (the CLI and JSON), one integer per state
  (arrays) and the lift shift ``sum_i m_i P_i e_i``;
- :func:`modulo`: a value modulo a period into ``[lo, lo + P)``
  (``lo = -P/2`` by default);
- :func:`reduce_angles`: the angle states of a state (or many) reduced;
- :func:`lift_difference`: ``X - x`` with angle parts reduced to ``[-P/2, P/2)``;
- :func:`torus_distance`: the Euclidean norm of that difference;
- :func:`same_point`: two states equal modulo the periods.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np

__all__ = ["Winding", "winding_dict", "winding_shift", "modulo", "reduce_angles", "lift_difference",
           "torus_distance", "same_point", "angle_periods"]


def angle_periods(model) -> np.ndarray:
    """Period of each state, 0 on states that are not angles, shape (n_states,)."""
    return np.where(model.angle_mask, model.periods, 0.0)


def expected_angle(model) -> str:
    """What an error about a name that is no angle state expected: ``"one of the angle states ['phi',
    'theta'] of model 'capsule'"``, or ``"an angle state, and model 'vanderpol' has none"``."""
    if not model.angles:
        return f"an angle state, and model {model.name!r} has none"
    return f"one of the angle states {sorted(model.angles)} of model {model.name!r}"


def _as_int(m, name):
    try:
        mf = float(m)
    except (TypeError, ValueError):
        raise ValueError(f"winding of {name!r} = {m!r}; expected an integer") from None
    if not (np.isfinite(mf) and mf == round(mf)):
        raise ValueError(f"winding of {name!r} = {m!r}; expected an integer")
    return int(round(mf))


@dataclass(frozen=True)
class Winding:
    """Whole turns of each angle of a model (plain data, hashable).

    Build one with :meth:`of` (from any accepted form) or :meth:`from_lift`
    (from a lift difference).

    Attributes
    ----------
    counts : tuple of (str, int)
        ``(angle, m)`` for every angle of the model, in state order.
    index : tuple of int
        State index of each angle.
    periods : tuple of float
        Period of each angle.
    n_states : int
    """

    counts: tuple
    index: tuple
    periods: tuple
    n_states: int

    @classmethod
    def of(cls, model, winding=None) -> "Winding":
        """A winding from ``{angle: m}``, one integer per state (zero on non-angles), a Winding or None (zero).

        Raises
        ------
        ValueError
            A name that is not an angle state of ``model``, a non-integer
            count, the wrong length, or a nonzero count on a state that is not
            an angle.
        """
        if isinstance(winding, Winding):
            winding = winding.as_dict()
        names = [s for s in model.state_names if s in model.angles]
        out = {name: 0 for name in names}
        if winding is None:
            pass
        elif isinstance(winding, Mapping):
            for name, m in winding.items():
                if name not in model.angles:
                    raise ValueError(f"winding names {name!r}; expected {expected_angle(model)}")
                out[name] = _as_int(m, name)
        else:
            w = list(np.ravel(np.asarray(winding, dtype=object))) if not isinstance(winding, (list, tuple)) \
                else list(winding)
            if len(w) != model.n_states:
                raise ValueError(f"winding = {winding!r}; expected {model.n_states} integers (one per state) "
                                 "or a mapping angle name -> int")
            for name, m in zip(model.state_names, w):
                mi = _as_int(m, name)
                if name in model.angles:
                    out[name] = mi
                elif mi != 0:
                    raise ValueError(f"winding {mi} on state {name!r}, which is not an angle; expected 0 "
                                     f"(only the angle states {list(model.angles)} can wind)")
        return cls(tuple((n, out[n]) for n in names), tuple(model.state_index(n) for n in names),
                   tuple(float(model.angles[n]) for n in names), model.n_states)

    @classmethod
    def from_lift(cls, model, dx) -> "Winding":
        """The winding nearest to a lift difference ``dx`` (n,): ``round(dx_i / P_i)`` on the angles.

        Non-finite components count as zero turns.
        """
        dx = np.asarray(dx, float)
        per = np.where(model.angle_mask, model.periods, 1.0)
        m = np.where(model.angle_mask & np.isfinite(dx), np.round(np.where(np.isfinite(dx), dx, 0.0) / per), 0.0)
        return cls.of(model, m.astype(int).tolist())

    def as_dict(self) -> dict:
        """``{angle: m}`` for every angle (the form of the CLI and JSON files)."""
        return dict(self.counts)

    def vector(self) -> np.ndarray:
        """One integer per state (zero on non-angles), shape (n_states,)."""
        v = np.zeros(self.n_states, int)
        for (_, m), i in zip(self.counts, self.index):
            v[i] = m
        return v

    @property
    def shift(self) -> np.ndarray:
        """``sum_i m_i P_i e_i``, shape (n_states,): what the winding adds to the lift."""
        s = np.zeros(self.n_states)
        for (_, m), i, P in zip(self.counts, self.index, self.periods):
            s[i] = m * P
        return s

    def __bool__(self):
        return any(m for _, m in self.counts)


def winding_dict(model, winding=None) -> dict:
    """Any accepted winding form as ``{angle name: int}`` (every angle named); see :meth:`Winding.of`."""
    return Winding.of(model, winding).as_dict()


def winding_shift(model, winding=None) -> np.ndarray:
    """The shift ``sum_i m_i P_i e_i`` (shape (n,)) that the winding adds to the lift."""
    return Winding.of(model, winding).shift


def modulo(u, period, lo=None):
    """``u`` modulo ``period`` into ``[lo, lo + period)`` (default ``lo = -period/2``).

    ``period`` may be None (``u`` unchanged), a number, or an array
    broadcasting against ``u`` whose zero or infinite entries leave those
    components unchanged.
    """
    u = np.asarray(u, float)
    if period is None:
        return u.copy()
    P = np.asarray(period, float)
    lo = -P / 2 if lo is None else np.asarray(lo, float)
    if P.ndim == 0:
        return (u - lo) % P + lo
    ok = np.isfinite(P) & (P > 0)
    Ps = np.where(ok, P, 1.0)
    return np.where(ok, (u - lo) % Ps + lo, u)


def reduce_angles(model, X) -> np.ndarray:
    """States ``X`` (..., n) with the angle states reduced into ``[-P/2, P/2)`` (a copy)."""
    return modulo(X, angle_periods(model))


def lift_difference(model, X, x_ref) -> np.ndarray:
    """``X - x_ref`` (k, n) with the angle components reduced to ``[-P/2, P/2)``."""
    d = np.atleast_2d(np.asarray(X, float)) - np.asarray(x_ref, float)
    return modulo(d, angle_periods(model))


def torus_distance(model, X, x_ref) -> np.ndarray:
    """Euclidean distance of the rows of ``X`` (k, n) to ``x_ref``, angles taken modulo their periods."""
    return np.linalg.norm(lift_difference(model, X, x_ref), axis=1)


def same_point(model, x, y, rtol=1e-6) -> bool:
    """Whether two states are the same point modulo the periods: ``max |x - y| <= rtol (1 + max |y|)``."""
    d = lift_difference(model, x, y)[0]
    return bool(np.max(np.abs(d)) <= rtol * (1 + np.max(np.abs(np.asarray(y, float)))))
