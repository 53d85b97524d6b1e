"""``bifurc models [NAME]``: list the built-in models, or describe one."""
from __future__ import annotations

from .. import run as runs
from .common import print_json


def register(sub):
    p = sub.add_parser("models", help="list built-in models; with NAME, its equations, parameters, angles, domain")
    p.add_argument("name", nargs="?", default=None, metavar="NAME",
                   help="a built-in model or a .toml/.py file to describe")
    p.add_argument("--json", action="store_true",
                   help="print one JSON document (without NAME: a list of name, kind, states, params, description)")
    p.set_defaults(func=run)


def run(args):
    if args.name is None:
        models = [(name, runs.load_model(name)) for name in runs.available_models()]
        if args.json:  # the same fields as the text lines, one object per model
            print_json([{"name": name, "kind": m.kind, "states": list(m.state_names),
                         "params": list(m.param_names), "description": m.description}
                        for name, m in models])
            return 0
        for name, m in models:
            print(f"{name:16s} {m.kind:5s} states={','.join(m.state_names)} "
                  f"params={','.join(m.param_names)}  {m.description}")
        return 0
    d = runs.describe_model(args.name)
    if args.json:
        print_json(d)
        return 0
    print(f"{d['name']} ({d['kind']}): {d['description']}")
    print("equations:" if d["kind"] == "flow" else "equations (next value of each state):")
    for s, e in d["equations"].items():
        print(f"  {s}' = {e}" if d["kind"] == "flow" else f"  {s} -> {e}")
    print("states (initial values): " + ", ".join(f"{k} = {v:g}" for k, v in d["states"].items()))
    print("parameters (default, bounds):")
    for p in d["parameters"]:
        lo = "(-inf" if p["min"] is None else ("(" if p["strict"][0] else "[") + f"{p['min']:g}"
        hi = "inf)" if p["max"] is None else f"{p['max']:g}" + (")" if p["strict"][1] else "]")
        desc = f"  {p['description']}" if p["description"] else ""
        default = "(none: set it)" if p["default"] is None or p["default"] != p["default"] else f"{p['default']:g}"
        print(f"  {p['name']:12s} {default:<14s} {lo}, {hi}{desc}")
    if d["constants"]:
        print("constants: " + ", ".join(f"{k} = {v:.10g}" for k, v in d["constants"].items()))
    print("angles (period): " + (", ".join(f"{k} mod {v:.10g}" for k, v in d["angles"].items()) or "none"))
    print("domain: " + ("; ".join(d["domain"]) or "all states"))
    if d["outputs"]:
        print("outputs: " + "; ".join(f"{k} = {v}" for k, v in d["outputs"].items()))
    return 0
