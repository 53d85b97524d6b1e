"""Safe parsing of model files (TOML) into :class:`~bifurc.model.model.Model`.

Expressions are parsed with :func:`ast.parse` and the syntax tree is walked
with a whitelist of node types, names and functions; sympy objects are built
directly from the nodes. No ``eval``, ``sympify`` or ``parse_expr`` ever sees
the file's text.

Grammar of an expression: numbers, names (states, parameters, constants,
definitions, ``pi``, ``E``), ``+ - * / **`` and unary ``+ -``, calls of the
functions in :data:`FUNCTIONS`, comparisons (only as conditions of
``piecewise``/``where``), and ``where(cond, a, b)`` / ``piecewise((a, cond),
..., (b, True))`` for piecewise expressions.

File format (``kind = "map"`` makes ``[equations]`` give the next value)::

    name = "brusselator"
    kind = "flow"
    description = "..."          # optional
    references = ["..."]         # optional
    [states]                     # in order; values are default initial states
    x = 1.0
    [parameters]                 # defaults; or a table {default=, min=, max=}
    A = 1.0
    [constants]                  # optional fixed numbers kept symbolic
    [angles]                     # optional: state = period ("pi", "2*pi", 1.0)
    [definitions]                # optional named subexpressions, in order
    [equations]                  # one per state
    x = "A - (B + 1)*x + x**2*y"
    [domain]                     # optional: "description" = "expression > 0"
    [outputs]                    # optional named auxiliary outputs
"""
from __future__ import annotations

import ast
import re
from pathlib import Path

import sympy as sp

from ..errors import ParseError
from .model import DomainConstraint, Model, Parameter

try:  # Python >= 3.11
    import tomllib as _toml
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    import tomli as _toml  # type: ignore[no-redef]

__all__ = ["parse_expression", "load_toml_model", "FUNCTIONS"]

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
    except RecursionError:  # issue 13: deep nesting is an error of the file, not of bifurc
        raise ParseError(f"expression nested too deeply ({len(text)} characters)", path=path, line=line,
                         token=text.strip()[:20]) from None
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
            a, b = walk(node.left), walk(node.right)
            if isinstance(node.op, ast.Pow) and a.is_number and b.is_number and _huge_power(a, b):
                # sympy would compute 9**9**9**9 exactly (a hang); no double holds it anyway
                bad(node, "a power too large for a double")
            return _BINOPS[type(node.op)](a, b)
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

    try:
        return walk(tree)
    except RecursionError:
        raise ParseError(f"expression nested too deeply ({len(text)} characters)", path=path, line=line,
                         token=text.strip()[:20]) from None
    except (OverflowError, MemoryError):  # e.g. exp(exp(1e300)), which sympy evaluates on sight
        raise ParseError(f"a number in expression {text!r} overflows", path=path, line=line,
                         token=text.strip()[:20]) from None
    except ParseError:
        raise
    except (TypeError, ValueError, ArithmeticError) as exc:  # sympy refusing: sin(x, y), x < 1/0, ...
        raise ParseError(f"invalid expression {text!r}: {exc}", path=path, line=line,
                         token=text.strip()[:20]) from None


def _huge_power(a, b) -> bool:
    """Whether ``|a ** b|`` has more than ~10^4 decimal digits (or fewer than -10^4) in exponent."""
    try:
        if a == 0 or abs(a) == 1:
            return False
        return abs(float(sp.re(b)) * float(sp.log(abs(a), 10).evalf(15))) > 1e4
    except (TypeError, ValueError, OverflowError):
        return True


def _line_of(text: str, section: str, key: str):
    """1-based line of ``key = ...`` inside ``[section]`` of a TOML text, if found."""
    current = None
    for i, raw in enumerate(text.splitlines(), 1):
        s = raw.strip()
        m = re.fullmatch(r"\[\s*([A-Za-z0-9_.\"-]+)\s*\]", s)
        if m:
            current = m.group(1).strip('"')
            continue
        if current == section and re.match(rf'"?{re.escape(key)}"?\s*=', s):
            return i
    return None


def _number(value, names, path, line, what):
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise ParseError(f"{what} must be a number or an expression string, got {value!r}",
                         path=path, line=line, token=str(value))
    if isinstance(value, str):
        e = parse_expression(value, names, path=path, line=line)
        if e.free_symbols:
            raise ParseError(f"{what} must be constant", path=path, line=line, token=value)
        return float(e)
    return float(value)


def load_toml_model(path) -> Model:
    """Build a :class:`Model` from a TOML file (format in the module docstring)."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:  # issue 13: a binary file is the file's error
        raise ParseError(f"not UTF-8 text ({exc.reason} at byte {exc.start})", path=path) from None
    try:
        data = _toml.loads(text)
    except _toml.TOMLDecodeError as exc:
        m = re.search(r"line (\d+)", str(exc))
        ln = int(m.group(1)) if m else None
        tok = text.splitlines()[ln - 1].strip() if ln and ln <= len(text.splitlines()) else None
        raise ParseError(f"malformed TOML: {exc}", path=path, line=ln, token=tok) from None

    allowed = {"name", "kind", "description", "references", "states", "parameters", "constants",
               "angles", "definitions", "equations", "domain", "outputs"}
    for k in data:
        if k not in allowed:
            raise ParseError(f"unknown top-level key {k!r} (expected one of {sorted(allowed)})",
                             path=path, line=_line_of(text, None, k), token=k)
    for req in ("states", "equations"):
        if req not in data:
            raise ParseError(f"missing [{req}] table", path=path)

    consts = {}
    for k, v in data.get("constants", {}).items():
        consts[k] = _number(v, {}, path, _line_of(text, "constants", k), f"constant {k}")
    symbols = {n: sp.Symbol(n, real=True) for n in
               list(data["states"]) + list(data.get("parameters", {})) + list(consts)}

    states = {}
    for k, v in data["states"].items():
        states[k] = _number(v, {}, path, _line_of(text, "states", k), f"initial value of {k}")
    params = {}
    for k, v in data.get("parameters", {}).items():
        ln = _line_of(text, "parameters", k)
        if isinstance(v, dict):
            extra = set(v) - {"default", "min", "max", "description"}
            if extra or "default" not in v:
                raise ParseError(f"parameter {k} table needs 'default' and may have min, max, "
                                 f"description; got {sorted(v)}", path=path, line=ln, token=k)
            lo = _number(v["min"], {}, path, ln, f"min of {k}") if "min" in v else None
            hi = _number(v["max"], {}, path, ln, f"max of {k}") if "max" in v else None
            params[k] = Parameter(k, _number(v["default"], {}, path, ln, f"default of {k}"),
                                  bounds=(lo, hi), description=v.get("description", ""))
        else:
            params[k] = _number(v, {}, path, ln, f"default of {k}")

    names = dict(symbols)
    for k, v in data.get("definitions", {}).items():
        if k in names:
            raise ParseError(f"definition {k!r} shadows an existing name", path=path,
                             line=_line_of(text, "definitions", k), token=k)
        names[k] = parse_expression(v, names, path=path, line=_line_of(text, "definitions", k))

    eqs = {}
    for k, v in data["equations"].items():
        ln = _line_of(text, "equations", k)
        if k not in states:
            raise ParseError(f"equation for {k!r}, which is not a state (states: {list(states)})",
                             path=path, line=ln, token=k)
        eqs[k] = parse_expression(v, names, path=path, line=ln)
    missing = [s for s in states if s not in eqs]
    if missing:
        raise ParseError(f"no equation for states {missing}", path=path)

    angles = {}
    for k, v in data.get("angles", {}).items():
        ln = _line_of(text, "angles", k)
        if k not in states:
            raise ParseError(f"angle {k!r} is not a state (states: {list(states)})",
                             path=path, line=ln, token=k)
        angles[k] = _number(v, {}, path, ln, f"period of {k}")

    domain = []
    for desc, v in data.get("domain", {}).items():
        ln = _line_of(text, "domain", desc)
        e = parse_expression(v, names, path=path, line=ln)
        if isinstance(e, (sp.StrictGreaterThan, sp.GreaterThan)):
            e = e.lhs - e.rhs
        elif isinstance(e, (sp.StrictLessThan, sp.LessThan)):
            e = e.rhs - e.lhs
        domain.append(DomainConstraint(e, desc))
    outputs = {k: parse_expression(v, names, path=path, line=_line_of(text, "outputs", k))
               for k, v in data.get("outputs", {}).items()}

    refs = data.get("references", [])
    if isinstance(refs, str):
        refs = [refs]
    try:
        return Model(data.get("name", path.stem), states, params, eqs, kind=data.get("kind", "flow"),
                     angles=angles, constants=consts, domain=domain, outputs=outputs,
                     description=data.get("description", ""), references=refs, source=str(path))
    except ParseError:
        raise
    except Exception as exc:
        raise ParseError(str(exc), path=path) from None
