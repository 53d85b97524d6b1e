"""The whitelisting expression parser of model files and the command line.

Expressions are parsed with :func:`ast.parse` and the syntax tree is walked
with a whitelist of node types, names and functions; sympy objects are built
directly from the nodes. No ``eval``, ``sympify`` or ``parse_expr`` ever sees
the text.

Grammar of an expression: numbers, names (states, parameters, constants,
definitions, ``pi``, ``E``), ``+ - * / **`` and unary ``+ -``, calls of the
functions in :data:`FUNCTIONS`, comparisons (only as conditions of
``piecewise``/``where``), and ``where(cond, a, b)`` / ``piecewise((a, cond),
..., (b, True))`` for piecewise expressions.

Every number, and every constant subexpression (``10**400``, ``1/0``), must
be finite as a double: an overflow is refused where it is written, not
discovered later as an infinite right-hand side. ``x^2`` is refused with
"use ** for powers"; a syntax error names the column and the token where the
parser stopped.
"""
from __future__ import annotations

import ast
import cmath
import keyword
import re

import sympy as sp

from ..errors import ParseError

__all__ = ["parse_expression", "without_dirac", "FUNCTIONS"]

#: Whitelisted functions available in model expressions.
FUNCTIONS = {
    "sin": sp.sin, "cos": sp.cos, "tan": sp.tan, "asin": sp.asin, "acos": sp.acos,
    "atan": sp.atan, "atan2": sp.atan2, "sinh": sp.sinh, "cosh": sp.cosh, "tanh": sp.tanh,
    "exp": sp.exp, "log": sp.log, "sqrt": sp.sqrt, "abs": sp.Abs, "Abs": sp.Abs,
    "sign": sp.sign, "min": sp.Min, "max": sp.Max,
}
_CONSTANTS = {"pi": sp.pi, "E": sp.E}
_BINOPS = {ast.Add: lambda a, b: a + b, ast.Sub: lambda a, b: a - b,
           ast.Mult: lambda a, b: a * b, ast.Div: lambda a, b: a / b,
           ast.Pow: lambda a, b: a ** b}
_CMPOPS = {ast.Lt: sp.Lt, ast.LtE: sp.Le, ast.Gt: sp.Gt, ast.GtE: sp.Ge}


def parse_expression(text: str, names: dict, *, path=None, line=None) -> sp.Expr:
    """Parse one expression string into a sympy expression, safely.

    Parameters
    ----------
    text : str
        The expression, e.g. ``"A - (B + 1)*x + x**2*y"``.
    names : dict of str to sympy.Basic
        Names the expression may use (symbols or already-parsed definitions).
    path, line : optional
        Where the text comes from, for error messages.

    Raises
    ------
    ParseError
        On a syntax error, a disallowed construct or an unknown name; the
        message names the file, the line and the offending token.
    """
    if not isinstance(text, str):
        raise ParseError(f"expected an expression string, got {type(text).__name__} {text!r}",
                         path=path, line=line, token=str(text))
    src = text.strip()
    # A name that is a Python keyword (a parameter called ``lambda``) is parsed under an alias of the same
    # length, so that columns and source segments of ``src`` stay right.
    alias = _keyword_aliases(names, set(re.findall(_IDENT, src)))
    psrc = re.sub(_IDENT, lambda m: alias.get(m.group(0), m.group(0)), src) if alias else src
    lookup = {**names, **{a: names[k] for k, a in alias.items()}}
    try:
        tree = ast.parse(psrc, mode="eval")
    except SyntaxError as exc:
        col, tok = _syntax_error_token(src, exc)
        raise ParseError(f"syntax error ({exc.msg}) at column {col} of expression {text!r}", path=path,
                         line=line, token=tok) from None
    except (RecursionError, MemoryError):
        raise ParseError(f"expression nested too deeply ({len(src)} characters)", path=path, line=line,
                         token=src[:20]) from None

    def seg(node):
        return ast.get_source_segment(src, node) or type(node).__name__

    def bad(node, why):
        raise ParseError(f"{why} in expression {text!r}", path=path, line=line, token=seg(node))

    def finite(value, node):
        """``value``, unless it is a constant that is not finite as a double (then a ParseError)."""
        if isinstance(value, sp.Basic) and value.is_number and not isinstance(value, (sp.logic.boolalg.Boolean,
                                                                                       sp.core.relational.Relational)):
            if value.has(sp.zoo, sp.oo, sp.nan):
                bad(node, "the constant is not finite (a division by zero or an infinity)")
            try:
                z = complex(value.evalf(17))
            except (TypeError, ValueError):  # not a plain number (e.g. a Piecewise of constants)
                return value
            if not (cmath.isfinite(z)):
                bad(node, "the constant overflows a double (its magnitude exceeds 1.8e308)")
        return value

    def walk(node):
        if isinstance(node, ast.Expression):
            return walk(node.body)
        if isinstance(node, ast.Constant):
            if isinstance(node.value, bool):
                return sp.true if node.value else sp.false
            if isinstance(node.value, int):
                return finite(sp.Integer(node.value), node)
            if isinstance(node.value, float):
                if not (node.value == node.value and abs(node.value) != float("inf")):
                    bad(node, "the number overflows a double (its magnitude exceeds 1.8e308)")
                # Keep the decimal text: 0.39 stays exactly what the file says.
                return sp.Float(seg(node), 17) if re.fullmatch(r"[0-9.eE+-]+", seg(node)) else sp.Float(node.value)
            if isinstance(node.value, complex):
                bad(node, "complex literals are not allowed")
            bad(node, "only numbers are allowed as literals")
        if isinstance(node, ast.Name):
            if node.id in lookup:
                return lookup[node.id]
            if node.id in _CONSTANTS:
                return _CONSTANTS[node.id]
            bad(node, f"unknown name {node.id!r} (known: {', '.join(sorted(names))})")
        if isinstance(node, ast.BinOp) and type(node.op) in _BINOPS:
            left, right = walk(node.left), walk(node.right)
            if isinstance(node.op, ast.Pow) and _too_big_power(left, right):
                bad(node, "the constant overflows a double (its magnitude exceeds 1.8e308)")
            return finite(_BINOPS[type(node.op)](left, right), node)
        if isinstance(node, ast.BinOp) and isinstance(node.op, ast.BitXor):
            bad(node, "'^' is not a power: use ** for powers (x**2)")
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
            v = walk(node.operand)
            return -v if isinstance(node.op, ast.USub) else v
        if isinstance(node, ast.Compare):
            if len(node.ops) != 1 or type(node.ops[0]) not in _CMPOPS:
                bad(node, "only single comparisons <, <=, >, >= are allowed")
            return _CMPOPS[type(node.ops[0])](walk(node.left), walk(node.comparators[0]))
        if isinstance(node, ast.BoolOp):
            vals = [walk(v) for v in node.values]
            return sp.And(*vals) if isinstance(node.op, ast.And) else sp.Or(*vals)
        if isinstance(node, ast.Call):
            if not isinstance(node.func, ast.Name) or node.keywords:
                bad(node, "only plain calls of whitelisted functions are allowed")
            fname = node.func.id
            if fname == "where":
                if len(node.args) != 3:
                    bad(node, "where(cond, a, b) takes 3 arguments")
                c, a, b = (walk(a) for a in node.args)
                return sp.Piecewise((a, c), (b, True))
            if fname == "piecewise":
                pieces = []
                for arg in node.args:
                    if not isinstance(arg, ast.Tuple) or len(arg.elts) != 2:
                        bad(arg, "piecewise takes (value, condition) pairs")
                    pieces.append((walk(arg.elts[0]), walk(arg.elts[1])))
                return sp.Piecewise(*pieces)
            if fname not in FUNCTIONS:
                bad(node.func, f"function {fname!r} is not allowed (allowed: "
                               f"{', '.join(sorted(FUNCTIONS))}, where, piecewise)")
            return finite(FUNCTIONS[fname](*[walk(a) for a in node.args]), node)
        bad(node, f"construct {type(node).__name__} is not allowed")

    try:
        return walk(tree)
    except RecursionError:
        raise ParseError(f"expression nested too deeply ({len(src)} characters)", path=path, line=line,
                         token=src[:20]) from None
    except ParseError:
        raise
    except (OverflowError, MemoryError):  # e.g. exp(exp(1e300)), which sympy evaluates on sight
        raise ParseError(f"a number in expression {src!r} overflows", path=path, line=line,
                         token=src[:20]) from None
    except (TypeError, ValueError, ArithmeticError) as exc:  # sympy refusing: sin(x, y), atan2(x), ...
        raise ParseError(f"invalid expression {src!r}: {exc}", path=path, line=line, token=src[:20]) from None


_IDENT = r"[A-Za-z_][A-Za-z_0-9]*"


def _keyword_aliases(names, used) -> dict:
    """``{keyword: alias}`` for the names that are Python keywords; each alias has the keyword's length and
    is no keyword, none of ``names`` and none of the identifiers ``used`` in the text."""
    out = {}
    for k in names:
        if isinstance(k, str) and keyword.iskeyword(k):
            out[k] = next(a for a in (k[:-1] + c + "_" * i for i in range(len(used) + 2)
                                      for c in "ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789")
                          if a not in names and a not in used and a not in out.values())
    return out


#: One token at a column: a name, a number, a two-character operator, or any other character.
_TOKEN = re.compile(r"[A-Za-z_][A-Za-z_0-9]*|(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?|\*\*|//|[<>=!]=|\S")


def _syntax_error_token(src: str, exc: SyntaxError):
    """``(1-based column, token)`` where the parser stopped (``"end of expression"`` past the end)."""
    col = exc.offset or 1
    if exc.lineno and exc.lineno > 1:  # a newline inside the text: count from the start of that line
        col += sum(len(s) + 1 for s in src.split("\n")[:exc.lineno - 1])
    rest = src[col - 1:]
    m = _TOKEN.match(rest.lstrip())
    return col, m.group(0) if m else "end of expression"


def _too_big_power(base, exp) -> bool:
    """Whether a constant ``base ** exp`` surely overflows (checked before sympy builds a huge integer)."""
    if not (isinstance(base, sp.Number) and isinstance(exp, sp.Number)) or base == 0:
        return False
    try:
        return float(exp) * cmath.log10(abs(complex(base))).real > 308.3
    except (TypeError, ValueError, OverflowError):
        return False




def without_dirac(expr):
    """Drop DiracDelta terms that differentiating Abs/sign produces.

    They vanish away from the (measure-zero) kinks; the models are only
    evaluated there where the domain or a symmetry excludes the kink.
    """
    if hasattr(expr, "applyfunc"):
        return expr.applyfunc(without_dirac)
    return expr.replace(sp.DiracDelta, lambda *a: sp.S.Zero) if expr.has(sp.DiracDelta) else expr
