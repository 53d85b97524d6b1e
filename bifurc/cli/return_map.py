"""``bifurc return-map``: a return map at a Poincaré section, its files and its fixed points.

For a flow: the counted crossings of ``--section`` (grammar in
:mod:`bifurc.maps.sections`) along one trajectory and the pairs
``(u_n, u_{n+1})`` of ``--coord``; fixed points of the Poincaré map refined by
Newton from the crossings nearest the diagonal. For a map
(``kind = "map"``): the pairs of successive iterates of ``--coord``.

Files written to ``--out DIR``: ``return_map.csv`` (``n, trajectory, t_n, u_n,
u_n1``), ``return_map.npz`` (arrays ``pairs``, ``values``, ``lifts``, ``t``, ``x``, ``trajectory``,
``state_names``, and the section/coord strings) and ``return_map.png`` (the
pairs and the diagonal ``u_{n+1} = u_n``).
"""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from ..model import load_model
from .common import (add_model_args, finite_float, nonnegative_float, nonnegative_int, parse_assignments,
                     parse_floats, positive_float, positive_int, print_json)


def register(sub):
    p = sub.add_parser("return-map", help="return map of a coordinate at a Poincaré section (CSV, NPZ, PNG)",
                       description="Return map u_n -> u_n+1 of a coordinate at a Poincaré section (or of a "
                                   "map's iterates): pairs as CSV and NPZ, a PNG with the diagonal, and "
                                   "fixed points refined by Newton. Section grammar: EXPR = VALUE [mod P]"
                                   " {, guard} [, up|down|either], e.g. \"theta=0,alpha>0.2\".")
    add_model_args(p)
    p.add_argument("--section", default=None,
                   help='section, e.g. "theta=0,alpha>0.2" or "psi=0,down" (EXPR=VALUE[ mod P]'
                        '[,guard...][,up|down|either]); not for maps')
    p.add_argument("--coord", required=True, help="state, output or expression whose return map is taken")
    p.add_argument("--n", type=int, default=2000, help="number of crossings (default 2000)")
    p.add_argument("--transient", type=nonnegative_float, default=0.0,
                   help="time (flows) or iterations (maps) discarded first (default 0)")
    p.add_argument("--x0", default=None, help="initial state x1,x2,... (default: the model's)")
    p.add_argument("--trajectories", type=positive_int, default=1, metavar="B",
                   help="collect the crossings from B trajectories started along the first one after the "
                        "transient, integrated together (heyoka SIMD batch; B = 8 is ~4x faster); "
                        "default 1")
    p.add_argument("--workers", type=positive_int, default=1,
                   help="processes the B trajectories are split over (heyoka; default 1)")
    p.add_argument("--lo", type=finite_float, default=None,
                   help="angles are reduced into [LO, LO + period) (default -period/2)")
    p.add_argument("--method", default="taylor", help="taylor (default) or a scipy method such as dop853")
    p.add_argument("--tol", type=positive_float, default=None, help="Taylor tolerance (default 1e-15)")
    p.add_argument("--rtol", type=positive_float, default=None)
    p.add_argument("--atol", type=positive_float, default=None)
    p.add_argument("--fixed-points", type=nonnegative_int, default=3, metavar="K",
                   help="Newton refinements of fixed points tried from the return map (default 3; 0: none)")
    p.add_argument("--period", type=positive_int, default=1, help="look for points of this period (default 1)")
    p.add_argument("--out", default=None, help="folder for return_map.csv, .npz and .png")
    p.add_argument("--json", action="store_true", help="print one JSON document")
    p.set_defaults(func=run)


def _mult(mu):
    return [[float(np.real(m)), float(np.imag(m))] for m in np.atleast_1d(mu)]


def run(args):
    model = load_model(args.model)
    params = model.param_dict(parse_assignments(args.set))
    x0 = None if args.x0 is None else parse_floats(args.x0, "--x0")
    if args.n < 2:
        raise ValueError(f"--n {args.n}: expected at least 2 crossings (one pair)")
    if args.period < 1:
        raise ValueError(f"--period {args.period}: expected an integer >= 1")
    t0 = time.perf_counter()
    if model.kind == "map":
        doc, data = _map_case(model, params, x0, args)
    else:
        doc, data = _flow_case(model, params, x0, args)
    doc["wall_s"] = time.perf_counter() - t0
    if args.out:
        doc["files"] = _write(Path(args.out), doc, data)
    if args.json:
        print_json(doc)
        return 0 if doc["status"] == "success" else 1
    _print_text(doc)
    return 0 if doc["status"] == "success" else 1


def _fp_doc(model, fp, u):
    doc = {"coord": float(u), "state": dict(zip(model.state_names, fp.x.tolist())), "period": fp.period}
    if hasattr(fp, "return_time"):
        doc["return_time"] = fp.return_time
    doc.update({"winding": {k: int(w) for k, w in zip(model.state_names, fp.winding) if k in model.angles},
                "multipliers": _mult(fp.multipliers), "stable": fp.stable})
    return doc


def _doc(model, params, args, rm, fps):
    from ..maps import coordinate_values  # bifurc.maps (and sympy) only when this subcommand runs
    cr = rm.crossings
    us = coordinate_values(model, args.coord, [fp.x for fp in fps], params, rm.lo)[0] if fps else []
    doc = {"model": model.name, "params": params, "section": args.section or None,
           "section_parsed": cr.section.describe() if cr.section is not None else None,
           "coord": args.coord, "period": rm.period, "n_crossings": len(rm.values),
           "trajectories": int(args.trajectories), "time": cr.t_end, "status": rm.status,
           "message": rm.message, "pairs": rm.pairs,
           "fixed_points": [_fp_doc(model, fp, u) for fp, u in zip(fps, us)]}
    data = {"pairs": rm.pairs, "values": rm.values, "lifts": rm.lifts, "t": cr.t, "x": cr.x,
            "trajectory": cr.trajectory, "state_names": list(model.state_names)}
    return doc, data


def _flow_case(model, params, x0, args):
    from ..maps import IntegratorOptions, PoincareMap, PoincareOptions, ReturnMapOptions, return_map, return_map_fixed_points
    if not args.section:
        raise ValueError(f"model {model.name!r} is a flow: --section is required "
                         "(e.g. --section \"theta=0,alpha>0.2\")")
    integ = IntegratorOptions(method=args.method, tol=args.tol, rtol=args.rtol, atol=args.atol)
    opts = ReturnMapOptions(n=args.n, transient=args.transient, integrator=integ, trajectories=args.trajectories,
                            workers=args.workers)
    rm = return_map(model, args.section, args.coord, x0, params, opts, lo=args.lo)
    fps = []
    if args.fixed_points > 0:
        pmap = PoincareMap(model, rm.crossings.section, params, PoincareOptions(integrator=integ))
        fps = return_map_fixed_points(rm, pmap, args.period, args.fixed_points)
    return _doc(model, params, args, rm, fps)


def _map_case(model, params, x0, args):
    from ..maps import map_return_map, map_return_map_fixed_points
    if args.section:
        raise ValueError(f"model {model.name!r} is a map: it is its own return map; drop --section")
    if args.transient != int(args.transient) or args.transient < 0:
        raise ValueError(f"--transient {args.transient}: a map's transient is a number of iterations")
    rm = map_return_map(model, args.coord, x0, args.n, params, transient=int(args.transient), lo=args.lo)
    fps = map_return_map_fixed_points(rm, model, params, args.period, args.fixed_points) if args.fixed_points else []
    return _doc(model, params, args, rm, fps)


def _write(out: Path, doc, data):
    out.mkdir(parents=True, exist_ok=True)
    csv, npz, png = out / "return_map.csv", out / "return_map.npz", out / "return_map.png"
    pairs, t = data["pairs"], data["t"]
    traj = data.get("trajectory", np.zeros(len(t), int))
    first = np.nonzero(traj[1:] == traj[:-1])[0]  # index of u_n of each pair
    c = doc["coord"]
    table = (np.column_stack([first, traj[first], t[first], pairs]) if len(pairs) else np.zeros((0, 5)))
    np.savetxt(csv, table, delimiter=",", header=f"n,trajectory,t_n,{c}_n,{c}_n1", comments="",
               fmt=["%d", "%d", "%.17g", "%.17g", "%.17g"])
    np.savez(npz, pairs=pairs, values=data["values"], lifts=data["lifts"], t=t, x=data["x"], trajectory=traj,
             state_names=np.array(data["state_names"]),
             section=np.array(doc["section"] or ""), coord=np.array(c))
    _plot(png, doc, pairs)
    return {"csv": str(csv), "npz": str(npz), "png": str(png)}


def _plot(path, doc, pairs):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(4.5, 4.5), dpi=120)
    c = doc["coord"]
    if len(pairs):
        ax.plot(pairs[:, 0], pairs[:, 1], ".", ms=2, color="C0", label=f"{c}_n -> {c}_(n+1)")
        lo = float(np.min(pairs))
        hi = float(np.max(pairs))
        if doc["period"]:
            lo = min(lo, float(np.floor(lo / doc["period"] * 2) * doc["period"] / 2))
            hi = lo + doc["period"] if hi - lo <= doc["period"] else hi
        ax.plot([lo, hi], [lo, hi], "k--", lw=0.8, label="diagonal")
        ax.set_xlim(lo, hi)
        ax.set_ylim(lo, hi)
    for fp in doc["fixed_points"]:
        ax.plot([fp["coord"]], [fp["coord"]], "o", mfc="none", color="C3" if fp["stable"] else "C1")
    ax.set_xlabel(f"{c}_n")
    ax.set_ylabel(f"{c}_(n+1)")
    title = f"{doc['model']}: " + ", ".join(f"{k}={v:g}" for k, v in doc["params"].items()
                                            if np.isfinite(v))
    ax.set_title(title, fontsize=7)
    if doc["section"]:
        ax.text(0.02, 0.98, f"section {doc['section']}", transform=ax.transAxes, va="top", fontsize=7)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def _print_text(doc):
    print(f"model {doc['model']}  " + "  ".join(f"{k}={v:g}" for k, v in doc["params"].items()))
    if doc["section"]:
        print(f"section: {doc['section_parsed']}")
    print(f"{doc['n_crossings']} values of {doc['coord']}"
          + (f" (mod {doc['period']:g})" if doc["period"] else "") + f": {doc['status']} ({doc['message']})")
    print(f"{len(doc['pairs'])} pairs in {doc['wall_s']:.2f} s")
    for fp in doc["fixed_points"]:
        mu = ", ".join(f"{re:.6g}{im:+.3g}j" if im else f"{re:.6g}" for re, im in fp["multipliers"])
        extra = f"  T = {fp['return_time']:.10g}" if "return_time" in fp else ""
        print(f"fixed point (period {fp['period']}): {doc['coord']} = {fp['coord']:.10g}{extra}  "
              f"multipliers [{mu}]  {'stable' if fp['stable'] else 'unstable'}")
    for k, v in doc.get("files", {}).items():
        print(f"wrote {v}")
