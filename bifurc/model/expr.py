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
"""
from __future__ import annotations

import ast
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
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as exc:
        tok = text[exc.offset - 1:] if exc.offset else text
        raise ParseError(f"syntax error in expression {text!r}", path=path, line=line,
                         token=tok.strip()[:20] or text) from None

    def seg(node):
        return ast.get_source_segment(text.strip(), node) or type(node).__name__

    def bad(node, why):
        raise ParseError(f"{why} in expression {text!r}", path=path, line=line, token=seg(node))

    def walk(node):
        if isinstance(node, ast.Expression):
            return walk(node.body)
        if isinstance(node, ast.Constant):
            if isinstance(node.value, bool):
                return sp.true if node.value else sp.false
            if isinstance(node.value, int):
                return sp.Integer(node.value)
            if isinstance(node.value, float):
                # Keep the decimal text: 0.39 stays exactly what the file says.
                return sp.Float(seg(node), 17) if re.fullmatch(r"[0-9.eE+-]+", seg(node)) else sp.Float(node.value)
            bad(node, "only numbers are allowed as literals")
        if isinstance(node, ast.Name):
            if node.id in names:
                return names[node.id]
            if node.id in _CONSTANTS:
                return _CONSTANTS[node.id]
            bad(node, f"unknown name {node.id!r} (known: {', '.join(sorted(names))})")
        if isinstance(node, ast.BinOp) and type(node.op) in _BINOPS:
            return _BINOPS[type(node.op)](walk(node.left), walk(node.right))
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
            return FUNCTIONS[fname](*[walk(a) for a in node.args])
        bad(node, f"construct {type(node).__name__} is not allowed")

    return walk(tree)




def without_dirac(expr):
    """Drop DiracDelta terms that differentiating Abs/sign produces.

    They vanish away from the (measure-zero) kinks; the models are only
    evaluated there where the domain or a symmetry excludes the kink.
    """
    if hasattr(expr, "applyfunc"):
        return expr.applyfunc(without_dirac)
    return expr.replace(sp.DiracDelta, lambda *a: sp.S.Zero) if expr.has(sp.DiracDelta) else expr
