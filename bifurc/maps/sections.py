"""Poincaré sections: a level set of a function of the state, a crossing direction, guards.

A :class:`Section` is the hypersurface ``h(x, p) = c`` (taken modulo a
period ``P`` when ``h`` is an angle, or an integer combination of angles of one
period), crossed in one direction or either, and counted only where every
guard holds (e.g. ``alpha > 0.2``). Trajectories keep their lifts; only the
section test reduces angles.

How a crossing is located
-------------------------
For a periodic section ``h = c (mod P)`` crossed in one direction the event
function is ``g = sin(2 pi (h - c) / P)``, whose zeros are ``h = c`` and
``h = c + P/2`` (mod P); a zero is kept only where
``cos(2 pi (h - c) / P) > 0``, which leaves ``h = c (mod P)``. There ``dg/dt``
has the sign of ``dh/dt``, so the event's direction is the crossing direction
of ``h``. When either direction counts, ``g = sin(pi (h - c) / P)`` is used:
its zeros are exactly ``h = c (mod P)`` (its slope alternates in sign from
one branch to the next, which does not matter then), so no spurious zero
costs an event call. For a non-periodic section, ``g = h - c``. The zeros
are located by the backend's event machinery on the
integrator's dense output (heyoka: Taylor-polynomial roots; scipy: brentq on
the step's interpolant), to about 1e-12 in time.

Grammar (:func:`parse_section`)
-------------------------------
::

    section   := equation { "," clause }
    equation  := expr "=" expr [ "mod" expr ]
    clause    := expr ("<" | "<=" | ">" | ">=") expr     # a guard; all must hold
               | "up" | "down" | "either"               # crossing direction (default either)

``expr`` is a model expression (:func:`bifurc.model.expr.parse_expression`):
numbers, ``pi``, ``E``, the model's states, parameters, constants and
auxiliary outputs (``psi`` of the capsule is ``theta + phi``), ``+ - * / **``
and whitelisted functions. Examples: ``"theta=0,alpha>0.2"`` (the capsule's
Fig. 6e section), ``"psi=0,down"``, ``"y=0,x>0,up"``, ``"phi=pi/2 mod pi"``.
Guards see angle states wrapped into ``[-P/2, P/2)``. "up" means ``h``
increasing through ``c``.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import numpy as np
import sympy as sp

from ..angles import angle_periods, modulo
from ..backends import Event
from ..errors import ParseError
from ..model.expr import parse_expression

__all__ = ["Section", "parse_section", "SectionFunctions", "infer_period", "DIRECTIONS"]

#: Direction words of the grammar and their event direction.
DIRECTIONS = {"up": 1, "down": -1, "either": 0}
_CMP = (sp.StrictGreaterThan, sp.GreaterThan, sp.StrictLessThan, sp.LessThan)


@dataclass(frozen=True)
class Section:
    """The section ``expr = level (mod period)`` with a direction and guards (plain data).

    Parameters
    ----------
    expr : sympy.Expr
        ``h(x, p)`` in the model's state, parameter and constant symbols.
    level : float
        ``c``.
    direction : {-1, 0, 1}
        Count crossings with ``h`` decreasing (-1), increasing (+1) or both (0).
    guards : tuple of sympy relationals
        Conditions (``<, <=, >, >=``) that must hold at a counted crossing;
        angle states in them are wrapped into ``[-P/2, P/2)``.
    period : float or None
        ``P`` when the section is taken modulo a period, else None.
    text : str
        The source string (for reports).
    """

    expr: sp.Expr
    level: float = 0.0
    direction: int = 0
    guards: tuple = ()
    period: float | None = None
    text: str = ""

    def __post_init__(self):
        if self.direction not in (-1, 0, 1):
            raise ValueError(f"Section direction = {self.direction!r}; expected -1, 0 or 1")
        if not math.isfinite(self.level):
            raise ValueError(f"Section level = {self.level!r}; expected a finite number")
        if self.period is not None and not (self.period > 0 and math.isfinite(self.period)):
            raise ValueError(f"Section period = {self.period!r}; expected a positive finite number or None")
        for g in self.guards:
            if not isinstance(g, _CMP):
                raise ValueError(f"Section guard {g!r} is not a comparison <, <=, >, >=")

    @property
    def phase(self) -> sp.Expr:
        """``2 pi (h - c) / P`` (periodic sections only)."""
        return 2 * sp.pi * (self.expr - sp.Float(self.level, 17)) / sp.Float(self.period, 17)

    @property
    def event_expr(self) -> sp.Expr:
        """The event function ``g`` (see the module docstring)."""
        if self.period is None:
            return self.expr - sp.Float(self.level, 17)
        if self.direction == 0:
            return sp.sin(self.phase / 2)
        return sp.sin(self.phase)

    def event(self) -> Event:
        """The backend :class:`~bifurc.backends.Event` (non-terminal) of this section.

        Two equal sections give equal events, so the heyoka backend compiles
        one integrator per section and reuses it from its caches.
        """
        return Event(self.event_expr, direction=self.direction, terminal=False, name="section")

    def describe(self) -> str:
        d = {1: "up", -1: "down", 0: "either"}[self.direction]
        s = f"{self.expr} = {self.level:g}"
        if self.period is not None:
            s += f" (mod {self.period:g})"
        if self.guards:
            s += " where " + " and ".join(str(g) for g in self.guards)
        return s + f", direction {d}"


# ---------------------------------------------------------------------------- periods
def infer_period(model, expr) -> float | None:
    """Period of ``expr`` as a function of the model's angles, if it is an integer combination.

    ``expr = sum_i a_i s_i + const`` with angle states ``s_i`` of one common
    period ``P0`` and integer ``a_i`` is periodic with period
    ``P0 * gcd(a_i)``. Anything else (non-angle states, non-linear
    dependence, mixed periods) gives None.
    """
    if isinstance(expr, str):  # parsed safely, never sympify'd (sympify evaluates Python code)
        from ..model.expr import parse_expression
        names = {s.name: s for s in model.state_symbols + model.param_symbols + model.constant_symbols}
        expr = parse_expression(expr, names)
    elif not isinstance(expr, sp.Basic):
        raise TypeError(f"expr = {expr!r}; expected a sympy expression or an expression string")
    syms = set(expr.free_symbols) & set(model.state_symbols)
    if not syms:
        return None
    names = {s: s.name for s in syms}
    if any(n not in model.angles for n in names.values()):
        return None
    periods = {model.angles[n] for n in names.values()}
    if len(periods) != 1:
        return None
    P0 = periods.pop()
    try:
        poly = sp.Poly(expr, *sorted(syms, key=lambda s: s.name))
    except sp.PolynomialError:
        return None
    if poly.total_degree() != 1:
        return None
    coeffs = []
    for s in syms:
        a = poly.coeff_monomial(s)
        if not (a.is_number and float(a) == round(float(a)) and float(a) != 0):
            return None
        coeffs.append(abs(int(round(float(a)))))
    return P0 * math.gcd(*coeffs)


# ---------------------------------------------------------------------------- parsing
def _split_top(text, sep=","):
    """Split at ``sep`` outside parentheses; yield (piece, offset of piece in text)."""
    depth, start = 0, 0
    for i, ch in enumerate(text):
        if ch in "([":
            depth += 1
        elif ch in ")]":
            depth -= 1
            if depth < 0:
                raise _err(text, i, "unbalanced ')'")
        elif ch == sep and depth == 0:
            yield text[start:i], start
            start = i + 1
    if depth != 0:
        raise _err(text, len(text), "unbalanced '('")
    yield text[start:], start


def _err(text, pos, why):
    """A ParseError that shows the string with a caret under position ``pos``."""
    pos = max(0, min(pos, len(text)))
    tok = text[pos:].strip().split(",")[0][:20] or "<end>"
    return ParseError(f"section {text!r}: {why} at column {pos + 1}\n  {text}\n  {' ' * pos}^", token=tok)


def _names(model):
    names = {s.name: s for s in model.state_symbols + model.param_symbols + model.constant_symbols}
    for k, v in model.outputs.items():
        names.setdefault(k, v)
    return names


def _parse(text, piece, offset, names):
    """parse_expression on one piece, re-raising with the position in the whole string."""
    lead = len(piece) - len(piece.lstrip())
    try:
        return parse_expression(piece, names)
    except ParseError as exc:
        pos = offset + lead
        if exc.token:
            j = piece.find(exc.token.strip()[:10]) if exc.token.strip() else -1
            if j >= 0:
                pos = offset + j
        raise _err(text, pos, str(exc).split(" (offending token")[0]) from None


def _constant(text, piece, offset, what, names=None):
    e = _parse(text, piece, offset, names or {})
    if not e.is_number:
        raise _err(text, offset + len(piece) - len(piece.lstrip()),
                   f"{what} must be a constant number (not {piece.strip()!r})")
    try:
        v = float(e)
    except TypeError:  # a complex number or zoo (1/0): issue 13
        v = math.nan
    if not math.isfinite(v):
        raise _err(text, offset, f"{what} is not a finite real number")
    return v


def parse_section(text: str, model) -> Section:
    """Parse a section string (grammar in the module docstring) for ``model``.

    Parameters
    ----------
    text : str
        E.g. ``"theta=0,alpha>0.2"``.
    model : Model
        Gives the names (states, parameters, constants, outputs) and the
        angles' periods.

    Returns
    -------
    Section

    Raises
    ------
    ParseError
        With the string and a caret under the place where it fails.
    """
    if not isinstance(text, str) or not text.strip():
        raise ParseError(f"section {text!r}: expected 'EXPR = VALUE[, guard][, up|down|either]'")
    names = _names(model)
    pieces = list(_split_top(text))
    eq, eq_off = pieces[0]
    # the '=' of the equation: not part of <=, >=, ==
    m = [i for i, ch in enumerate(eq) if ch == "=" and (i == 0 or eq[i - 1] not in "<>=!")
         and (i + 1 >= len(eq) or eq[i + 1] != "=")]
    if len(m) != 1:
        where = eq_off + (m[1] if len(m) > 1 else len(eq))
        raise _err(text, where, "expected exactly one '=' in the first item (the section "
                                "'EXPR = VALUE', e.g. theta=0)" if m else
                   "the first item must be the section equation 'EXPR = VALUE', e.g. theta=0")
    i_eq = m[0]
    lhs, rhs = eq[:i_eq], eq[i_eq + 1:]
    if not lhs.strip():
        raise _err(text, eq_off + i_eq, "missing expression before '='")
    expr = _parse(text, lhs, eq_off, names)
    mod = re.search(r"\bmod\b", rhs)
    period = None
    if mod:
        per_txt = rhs[mod.end():]
        if not per_txt.strip():
            raise _err(text, eq_off + i_eq + 1 + mod.end(), "expected a period after 'mod'")
        period = _constant(text, per_txt, eq_off + i_eq + 1 + mod.end(), "the period after 'mod'", names)
        if not period > 0:
            raise _err(text, eq_off + i_eq + 1 + mod.end(), f"the period must be > 0, got {period:g}")
        rhs = rhs[:mod.start()]
    if not rhs.strip():
        raise _err(text, eq_off + i_eq + 1, "missing value after '='")
    level = _constant(text, rhs, eq_off + i_eq + 1, "the section value", names)
    if period is None:
        period = infer_period(model, expr)
    direction, guards = 0, []
    seen_dir = False
    for piece, off in pieces[1:]:
        word = piece.strip().lower()
        if not word:
            raise _err(text, off, "empty item")
        if word in DIRECTIONS:
            if seen_dir:
                raise _err(text, off + piece.find(piece.strip()), "the direction is given twice")
            direction, seen_dir = DIRECTIONS[word], True
            continue
        g = _parse(text, piece, off, names)
        if not isinstance(g, _CMP):
            if g is sp.true or g is sp.false:
                raise _err(text, off, "a guard that is always true or false")
            raise _err(text, off + len(piece) - len(piece.lstrip()),
                       "expected a guard 'EXPR < VALUE' (<, <=, >, >=) or a direction up/down/either")
        guards.append(g)
    if expr.is_number:
        raise _err(text, eq_off, "the section expression does not depend on the state")
    return Section(expr, level, direction, tuple(guards), period, text)


# ---------------------------------------------------------------------------- numerics
@dataclass
class SectionFunctions:
    """A section compiled for one model: values, gradients and the crossing filter.

    Parameters
    ----------
    model : Model
    section : Section

    Notes
    -----
    Built from the model's code generator (:meth:`NumericModel.function`),
    so compiled once per (model, section) and cached on disk.
    """

    model: object
    section: Section
    _fns: dict = field(default_factory=dict, repr=False)

    def __post_init__(self):
        m, s = self.model, self.section
        self._h = m.numeric.function([s.expr])
        self._grad = m.numeric.function([sp.diff(s.expr, x) for x in m.state_symbols])
        # a guard a < b (or a > b ...) as the margin that must be > 0 (or >= 0)
        margins, strict = [], []
        for g in s.guards:
            if isinstance(g, (sp.StrictGreaterThan, sp.GreaterThan)):
                margins.append(g.lhs - g.rhs)
            else:
                margins.append(g.rhs - g.lhs)
            strict.append(isinstance(g, (sp.StrictGreaterThan, sp.StrictLessThan)))
        self._strict = np.array(strict, bool)
        # The filter runs on every zero of a long series (1e5 and more): vectorised
        # numpy functions of the state columns rather than one generated call per row.
        consts = {c: sp.Float(m.constants[c.name], 17) for c in m.constant_symbols}
        args = list(m.state_symbols) + list(m.param_symbols)
        vec = lambda exprs: sp.lambdify(args, [sp.sympify(e).xreplace(consts) for e in exprs], modules="numpy")
        self._guard = vec(margins) if margins else None
        self._cos = vec([sp.cos(s.phase)]) if s.period and s.direction else None
        self._angle_periods = angle_periods(m)

    def value(self, x, p) -> float:
        """``h(x, p)`` (on the lift)."""
        return float(self._h(np.asarray(x, float).tolist(), np.asarray(p, float).tolist())[0])

    def gradient(self, x, p) -> np.ndarray:
        """``grad_x h`` at ``x``, shape (n,)."""
        return self._grad(np.asarray(x, float).tolist(), np.asarray(p, float).tolist())

    def wrap_angles(self, X) -> np.ndarray:
        """Angle states of ``X`` (..., n) wrapped into ``[-P/2, P/2)`` (other states unchanged)."""
        return modulo(X, self._angle_periods)

    def accept(self, X, p) -> np.ndarray:
        """Which crossing states ``X`` (k, n) are on the section proper and pass the guards.

        Returns
        -------
        numpy.ndarray of bool, shape (k,)
            False for the spurious zeros ``h = c + P/2`` of one-way periodic sections,
            for failed guards and for non-finite states.
        """
        X = np.atleast_2d(np.asarray(X, float))
        k = len(X)
        ok = np.all(np.isfinite(X), axis=1)
        if k == 0:
            return ok
        pl = np.asarray(p, float).tolist()
        with np.errstate(all="ignore"):
            if self._cos is not None:
                c = np.broadcast_to(np.asarray(self._cos(*X.T, *pl)[0], float), (k,))
                ok &= c > 0
            if self._guard is not None:
                Xw = self.wrap_angles(X)
                for g, strict in zip(self._guard(*Xw.T, *pl), self._strict):
                    g = np.broadcast_to(np.asarray(g, float), (k,))
                    ok &= (g > 0) if strict else (g >= 0)
        return ok

    def level_of(self, x, p) -> float:
        """The level ``c + k P`` of the lift branch nearest ``h(x)`` (``c`` if not periodic)."""
        s = self.section
        if s.period is None:
            return s.level
        return s.level + s.period * round((self.value(x, p) - s.level) / s.period)
