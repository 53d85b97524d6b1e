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

import argparse
from pathlib import Path

import numpy as np

from .. import run as runs
from ..run.return_map import minimal_period
from .common import (add_model_args, add_out_arg, finite_float, nonnegative_float, nonnegative_int, parse_assignments,
                     parse_floats, positive_float, positive_int, print_json, write_cut, write_files)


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
    p.add_argument("--rtol", type=positive_float, default=None, help="scipy relative tolerance (default 1e-10)")
    p.add_argument("--atol", type=positive_float, default=None, help="scipy absolute tolerance (default 1e-12)")
    p.add_argument("--fixed-points", type=nonnegative_int, default=3, metavar="K",
                   help="Newton refinements of fixed points tried from the return map (default 3; 0: none)")
    p.add_argument("--period", type=positive_int, default=1, metavar="K",
                   help="fixed points of the K-th iterate of the (Poincaré) map (default 1)")
    add_out_arg(p, "folder for return_map.csv, .npz and .png")
    p.add_argument("--json", action="store_true", help="print one JSON document")
    p.add_argument("--progress", dest="progress", action=argparse.BooleanOptionalAction, default=True,
                   help="a progress bar of the crossings on stderr for runs over ~2 s (default on)")
    p.set_defaults(func=run)


def _mult(mu):
    return [[float(np.real(m)), float(np.imag(m))] for m in np.atleast_1d(mu)]


def run(args):
    if args.out:
        runs.check_out(args.out)
    integ = {"method": args.method, "tol": args.tol, "rtol": args.rtol, "atol": args.atol}
    with runs.ProgressBar("crossings", unit="crossing", enabled=args.progress) as bar:
        res = runs.compute_return_map(args.model, args.coord, params=parse_assignments(args.set),
                                      section=args.section,
                                      x0=None if args.x0 is None else parse_floats(args.x0, "--x0"), n=args.n,
                                      transient=args.transient, trajectories=args.trajectories,
                                      workers=args.workers, lo=args.lo, integrator=integ,
                                      fixed_points=args.fixed_points, period=args.period, progress=bar.advance)
    doc = _doc(res, args)
    cut = None
    if args.out:
        files, cut = write_files(runs.save_return_map, res, args.out)
        doc["files"] = files if isinstance(files, dict) else {Path(f).suffix[1:]: f for f in files}
    if args.json:
        print_json(doc)
    else:
        _print_text(doc)
    if cut:  # Ctrl-C while the files were written
        return write_cut(cut)
    # interrupted (Ctrl-C): the crossings so far are printed and written, exit 130 as the other subcommands
    return 0 if doc["status"] == "success" else 130 if doc["status"] == "interrupted" else 1


def _fp_doc(model, fp, u):
    doc = {"coord": float(u), "state": dict(zip(model.state_names, fp.x.tolist())), "period": fp.period,
           "minimal_period": minimal_period(model, fp)}
    if hasattr(fp, "return_time"):
        doc["return_time"] = fp.return_time
    doc.update({"winding": {k: int(w) for k, w in zip(model.state_names, fp.winding) if k in model.angles},
                "multipliers": _mult(fp.multipliers), "stable": fp.stable})
    return doc


def _doc(res, args):
    rm, model = res.return_map, res.model
    cr = rm.crossings
    return {"model": model.name, "params": res.params, "section": args.section or None,
            "section_parsed": cr.section.describe() if cr.section is not None else None,
            "coord": args.coord, "period": rm.period, "n_crossings": len(rm.values),
            "trajectories": int(args.trajectories), "time": cr.t_end, "status": rm.status,
            "message": rm.message, "pairs": rm.pairs, "wall_s": res.wall_s,
            "fixed_points": [dict(_fp_doc(model, fp, u), orbit=g)
                             for fp, u, g in zip(res.fixed_points, res.fixed_values, res.orbits)],
            "fixed_points_tried": int(args.fixed_points), "fixed_point_period": int(args.period)}


def _print_text(doc):
    print(f"model {doc['model']}  " + "  ".join(f"{k}={v:g}" for k, v in doc["params"].items()))
    if doc["section"]:
        print(f"section: {doc['section_parsed']}")
    print(f"{doc['n_crossings']} values of {doc['coord']}"
          + (f" (mod {doc['period']:g})" if doc["period"] else "") + f": {doc['status']} ({doc['message']})")
    print(f"{len(doc['pairs'])} pairs in {doc['wall_s']:.2f} s")
    if doc["fixed_points_tried"] and not doc["fixed_points"]:
        print(f"no fixed point found (period {doc['fixed_point_period']}; Newton from the "
              f"{doc['fixed_points_tried']} crossings nearest the diagonal did not converge)")
    for g in sorted({fp["orbit"] for fp in doc["fixed_points"]}):
        pts = [fp for fp in doc["fixed_points"] if fp["orbit"] == g]
        fp = pts[0]
        mu = ", ".join(f"{re:.6g}{im:+.3g}j" if im else f"{re:.6g}" for re, im in fp["multipliers"])
        extra = f"  T = {fp['return_time']:.10g}" if "return_time" in fp else ""
        w = ",".join(f"{k}={v}" for k, v in fp["winding"].items())
        what = ("fixed point" + (f" (found as one of the {fp['period']}-fold iterate)" if fp["period"] > 1 else "")
                if fp["minimal_period"] == 1 else f"orbit {g} (period {fp['minimal_period']})")
        where = ", ".join(f"{p['coord']:.10g}" for p in pts)
        print(f"{what}: {doc['coord']} = {where}{extra}" + (f"  winding {w}" if w else "")
              + f"  multipliers [{mu}]  {'stable' if fp['stable'] else 'unstable'}")
    for k, v in doc.get("files", {}).items():
        print(f"wrote {v}")
