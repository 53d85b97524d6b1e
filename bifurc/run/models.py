"""Run: the built-in models and a description of one (equations, parameters, angles, domain)."""
from __future__ import annotations

from ..model import available_models, load_model

__all__ = ["available_models", "load_model", "describe_model"]


def describe_model(model) -> dict:
    """What a user needs to know of a model, as plain data.

    Returns
    -------
    dict
        ``name, kind, description, states {name: initial value}, parameters [{name, default, min, max}],
        angles {name: period}, constants {name: value}, equations {state: text}, domain [text], outputs {name: text}``.
    """
    m = load_model(model) if isinstance(model, str) else model
    params = []
    for p in m.parameters:
        lo, hi = p.bounds
        params.append({"name": p.name, "default": _num(p.default), "min": _num(lo), "max": _num(hi),
                       "strict": list(p.strict), "description": p.description})
    eqs = {s: str(e) for s, e in zip(m.state_names, m.equations)}
    angles = {a: float(per) for a, per in m.angles.items()}
    domain = [d.description or f"{d.expr} > 0" for d in m.domain]
    outputs = {k: str(v) for k, v in m.outputs.items()}
    return {"name": m.name, "kind": m.kind, "description": m.description,
            "states": dict(zip(m.state_names, [float(v) for v in m.x0])), "parameters": params,
            "angles": angles, "constants": dict(m.constants), "equations": eqs, "domain": domain, "outputs": outputs}


def _num(v):
    try:
        return float(v)
    except (TypeError, ValueError):
        return None
