"""Model files (TOML) into :class:`~bifurc.model.model.Model`.

Every expression in the file goes through the whitelisting parser
:func:`bifurc.model.expr.parse_expression`; errors name the file and line.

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

import math
import re
from pathlib import Path

import sympy as sp

from ..errors import ParseError
from .expr import parse_expression
from .model import DomainConstraint, Model, Parameter

try:  # Python >= 3.11
    import tomllib as _toml
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    import tomli as _toml  # type: ignore[no-redef]

__all__ = ["load_toml_model"]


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
        try:
            v = float(e)
        except (TypeError, ValueError):
            raise ParseError(f"{what} must be a real number, got {e}", path=path, line=line, token=value) from None
    else:
        v = float(value)
    if not math.isfinite(v):
        # TOML itself reads 1e999999 as inf, and has nan and inf literals
        raise ParseError(f"{what} = {value!r} is not a finite double", path=path, line=line, token=str(value))
    return v


def load_toml_model(path) -> Model:
    """Build a :class:`Model` from a TOML file (format in the module docstring)."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:  # a binary file is the file's error, not bifurc's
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
    for k in ("states", "equations", "parameters", "constants", "definitions", "angles", "outputs", "domain"):
        if k in data and not isinstance(data[k], dict):  # e.g. states = ["x"]: a list, not a table
            raise ParseError(f"{k} is a {type(data[k]).__name__}; expected a [{k}] table of name = value",
                             path=path, line=_line_of(text, None, k), token=k)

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
