"""Translation of sympy expressions into heyoka expressions.

Written here rather than using :func:`heyoka.from_sympy` so that the
non-smooth functions models need (``Abs``, ``sign``, ``Piecewise``, ``Min``,
``Max``) become heyoka ``select`` expressions, model constants become numbers
and parameters become runtime parameters (``par[i]``, so one compiled
integrator serves every parameter value).
"""
from __future__ import annotations

import functools
import operator

import sympy as sp

__all__ = ["to_heyoka", "model_symbol_map"]

_FUNCS = {sp.exp: "exp", sp.log: "log", sp.sin: "sin", sp.cos: "cos", sp.tan: "tan",
          sp.asin: "asin", sp.acos: "acos", sp.atan: "atan", sp.sinh: "sinh", sp.cosh: "cosh",
          sp.tanh: "tanh", sp.asinh: "asinh", sp.acosh: "acosh", sp.atanh: "atanh", sp.erf: "erf"}


def _int_power(b, k):
    """``b**k`` (``k >= 1``) by squaring: heyoka's Taylor recursion of ``pow(b, k)`` divides by
    ``b`` and is NaN where ``b`` is exactly 0 (a cubic of a state that starts at 0); its
    ``b**2`` is a square, exact there."""
    if k == 1:
        return b
    half = _int_power(b, k // 2)
    return half ** 2 * b if k % 2 else half ** 2


def model_symbol_map(model, hy, state_vars=None):
    """Map the model's sympy symbols to heyoka variables, parameters and numbers."""
    if state_vars is None:
        state_vars = hy.make_vars(*[f"x{i}" for i in range(model.n_states)])
        if model.n_states == 1:
            state_vars = [state_vars]
    m = dict(zip(model.state_symbols, state_vars))
    m.update({s: hy.par[i] for i, s in enumerate(model.param_symbols)})
    m.update({s: hy.expression(model.constants[s.name]) for s in model.constant_symbols})
    return m


def to_heyoka(expr, symmap, hy):
    """Convert a sympy expression to a heyoka expression.

    Parameters
    ----------
    expr : sympy.Basic
    symmap : dict of sympy.Symbol to heyoka.expression
    hy : module
        The imported heyoka module.

    Raises
    ------
    NotImplementedError
        For a sympy construct with no heyoka counterpart, naming it.
    """
    cache = {}

    def num(v):
        return hy.expression(float(v))

    def conv(e):
        if e in cache:
            return cache[e]
        r = _conv(e)
        cache[e] = r
        return r

    def cond(c):
        if c is sp.true or c == True:  # noqa: E712 - sympy's true
            return None
        if isinstance(c, sp.StrictGreaterThan):
            return hy.gt(conv(c.lhs), conv(c.rhs))
        if isinstance(c, sp.GreaterThan):
            return hy.gte(conv(c.lhs), conv(c.rhs))
        if isinstance(c, sp.StrictLessThan):
            return hy.lt(conv(c.lhs), conv(c.rhs))
        if isinstance(c, sp.LessThan):
            return hy.lte(conv(c.lhs), conv(c.rhs))
        if isinstance(c, sp.And):
            return hy.logical_and([cond(a) for a in c.args])
        if isinstance(c, sp.Or):
            return hy.logical_or([cond(a) for a in c.args])
        raise NotImplementedError(f"condition {c} has no heyoka translation")

    def _conv(e):
        if e.is_Symbol:
            try:
                return symmap[e]
            except KeyError:
                raise NotImplementedError(f"symbol {e} is not a state, parameter or constant") from None
        if e.is_Number or e is sp.pi or e is sp.E or e.is_NumberSymbol:
            return num(e)
        if e.is_Add:
            return hy.sum([conv(a) for a in e.args])
        if e.is_Mul:
            return functools.reduce(operator.mul, [conv(a) for a in e.args])
        if e.is_Pow:
            b, x = e.args
            if x == sp.S.Half:
                return hy.sqrt(conv(b))
            if x == -sp.S.Half:
                return 1.0 / hy.sqrt(conv(b))
            if x.is_Integer and 3 <= int(x) <= 64:
                return _int_power(conv(b), int(x))  # heyoka's b**3.0: NaN where b = 0 exactly
            if x.is_Integer:
                return conv(b) ** int(x)
            return conv(b) ** conv(x)
        if isinstance(e, sp.Abs):
            a = conv(e.args[0])
            return hy.select(hy.gt(a, 0.0), a, -a)
        if isinstance(e, sp.sign):
            a = conv(e.args[0])
            return hy.select(hy.gt(a, 0.0), num(1), hy.select(hy.lt(a, 0.0), num(-1), num(0)))
        if isinstance(e, sp.Piecewise):
            pieces = list(e.args)
            val, c = pieces[-1]
            out = conv(val) if cond(c) is None else hy.select(cond(c), conv(val), num(float("nan")))
            for val, c in reversed(pieces[:-1]):
                out = hy.select(cond(c), conv(val), out)
            return out
        if isinstance(e, (sp.Min, sp.Max)):
            args = [conv(a) for a in e.args]
            pick = hy.lt if isinstance(e, sp.Min) else hy.gt
            return functools.reduce(lambda a, b: hy.select(pick(a, b), a, b), args)
        if isinstance(e, sp.atan2):
            return hy.atan2(conv(e.args[0]), conv(e.args[1]))
        for f, name in _FUNCS.items():
            if isinstance(e, f):
                return getattr(hy, name)(conv(e.args[0]))
        raise NotImplementedError(f"sympy construct {type(e).__name__} ({e}) has no heyoka translation")

    return conv(sp.sympify(expr))
