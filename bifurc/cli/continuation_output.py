"""What ``bifurc continue`` and ``bifurc continue --cycle`` share: argument checks, engine options, JSON, text, files.

Used by :mod:`bifurc.cli.continue_` (equilibria, fixed points of maps) and
:mod:`bifurc.cli.continue_cycle` (periodic orbits). No numerics here: the
functions turn parsed arguments into engine options and branches into JSON
documents, text and files.

JSON document of a run (``--json``)::

    {"model", "vary", "second", "branches": [branch_doc ...],
     "special_points": [special_point_doc ...], "wall_s", ["files"]}

with, for cycles, ``"cycle": true``, ``"winding"``, and per point ``period``
and ``multipliers`` (``[[re, im], ...]``).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from .common import parse_floats, print_json

__all__ = ["split_ranges", "check_parameters", "equilibrium_guess", "second_start", "engine_options",
           "special_point_doc", "branch_doc", "complex_pairs", "cycle_special_point_doc", "cycle_branch_doc",
           "print_special_points", "print_branches", "write_files", "emit"]


def split_ranges(args):
    """``(lo, hi), second_range or None`` from the repeated ``--range`` (one per parameter)."""
    rs = list(args.range)
    if args.second is None and len(rs) > 1:
        raise argparse.ArgumentTypeError("--range given twice but no --second")
    if args.second is not None and len(rs) != 2:
        raise argparse.ArgumentTypeError("--second needs a second --range C:D")
    if len(rs) > 2:
        raise argparse.ArgumentTypeError("--range given more than twice")
    return rs[0], (rs[1] if len(rs) > 1 else None)


def check_parameters(model, args, params, lo, hi, curves, hint=""):
    """Check --vary, --second, --curve (one of ``curves``), --plot-state and the starting value against
    --range, before anything is computed.

    Raises ``argparse.ArgumentTypeError`` (the CLI's exit status 2) with what was expected.
    """
    model.param_index(args.vary)
    if args.second is not None:
        model.param_index(args.second)
        if args.second == args.vary:
            raise argparse.ArgumentTypeError("--second must differ from --vary")
    ps = getattr(args, "plot_state", None)
    if ps is not None and ps not in model.state_names and ps not in model.param_names:
        raise argparse.ArgumentTypeError(f"--plot-state {ps!r}: expected a state ({', '.join(model.state_names)}) "
                                         f"or a parameter ({', '.join(model.param_names)})")
    if args.curve is not None and args.curve not in curves:
        raise argparse.ArgumentTypeError(f"--curve {args.curve!r}: expected {hint or ' or '.join(curves)}")
    if not lo <= params[args.vary] <= hi:
        raise argparse.ArgumentTypeError(f"starting value {args.vary} = {params[args.vary]:g} (from --set or the "
                                         f"default) is outside --range {lo:g}:{hi:g}")


def equilibrium_guess(model, params, args):
    """The starting guess of an equilibrium: --start, the end of --start-from-integration T, or ``model.x0``."""
    if args.start is not None:
        x0 = parse_floats(args.start, "--start")
        if x0.shape != (model.n_states,):
            raise argparse.ArgumentTypeError(f"--start {args.start!r}: expected {model.n_states} numbers "
                                             f"({', '.join(model.state_names)})")
        return x0
    if args.start_from_integration is not None:
        from ..continuation.equilibria import guess_from_integration
        return guess_from_integration(model, params, args.start_from_integration)
    return model.x0


def second_start(model, args, branch, second_range, kinds, where="branch"):
    """The first special point of ``kinds`` on ``branch`` to follow in --second (checked against its range)."""
    start = next((sp for sp in branch.special_points if sp.kind in kinds), None)
    if start is None:
        raise argparse.ArgumentTypeError(
            f"no {' or '.join(kinds)} point on the {where} in {args.vary} to follow in {args.second}")
    lo2, hi2 = second_range
    value = float(start.params[model.param_index(args.second)])
    if not lo2 <= value <= hi2:
        raise argparse.ArgumentTypeError(f"{args.second} = {value:g} at the {start.kind} point is outside "
                                         f"--range {lo2:g}:{hi2:g}")
    return start


def engine_options(args, lo, hi, **kw):
    """Engine options over ``[lo, hi]``: ``ds`` range/200 and ``ds_max`` range/25 unless given."""
    from ..continuation import ContinuationOptions
    width = hi - lo
    ds_max = args.ds_max if args.ds_max is not None else max(width / 25, 1e-6)
    ds = args.ds if args.ds is not None else min(width / 200, ds_max)
    return ContinuationOptions(ds=ds, ds_max=max(ds_max, ds), ds_min=min(1e-8, ds), lam_min=lo, lam_max=hi,
                               max_points=args.max_points, **kw)


def special_point_doc(sp, names, branch_id):
    """JSON of a special point: type, params (by name), state, data, branch."""
    from ..io import to_jsonable
    data = {k: v for k, v in sp.data.items() if k not in ("tangent", "located", "switched_from")}
    return {"type": sp.kind, "params": dict(zip(names, np.asarray(sp.params, float).tolist())),
            "state": np.asarray(sp.state, float).tolist(), "data": to_jsonable(data), "branch": branch_id}


def branch_doc(b, bid, label):
    """JSON of a branch: its ends and every point (params, state, stable; l1 and kappa on Hopf curves)."""
    pts = []
    for i in range(len(b)):
        d = {"params": dict(zip(b.param_names, b.params[i].tolist())), "state": b.state[i].tolist()}
        d["stable"] = None if b.stable is None else bool(b.stable[i])
        if "l1" in b.meta:  # Hopf curves: first Lyapunov coefficient, and kappa = omega^2 (< 0: neutral saddle)
            d["l1"], d["kappa"] = float(b.meta["l1"][i]), float(b.meta["kappa"][i])
        pts.append(d)
    return {"id": bid, "label": label, "kind": b.kind, "vary": b.param_name, "status": b.status.name,
            "message": b.message, "status_backward": b.status_backward.name if b.status_backward else None,
            "message_backward": b.message_backward, "warnings": b.warnings, "points": pts}


def complex_pairs(z):
    """``[[re, im], ...]`` of complex numbers (JSON has no complex type)."""
    return [[float(np.real(m)), float(np.imag(m))] for m in np.atleast_1d(np.asarray(z, complex))]


def cycle_special_point_doc(sp, names, bid):
    """:func:`special_point_doc` of a cycle's point: multipliers instead of eigenvalues, as pairs."""
    d = special_point_doc(sp, names, bid)
    data = d["data"]
    data.pop("eigenvalues", None)
    if sp.data.get("multipliers") is not None:
        data["multipliers"] = complex_pairs(sp.data["multipliers"])
    if sp.data.get("trivial_multiplier") is not None:
        data["trivial_multiplier"] = complex_pairs(sp.data["trivial_multiplier"])[0]
    if "multiplier" in sp.data:
        data["multiplier"] = complex_pairs(sp.data["multiplier"])[0]
    return d


def cycle_branch_doc(b, bid, label, period_col):
    """:func:`branch_doc` of a cycle branch: each point's period (``u[:, period_col]``) and multipliers."""
    d = branch_doc(b, bid, label)
    for i, pt in enumerate(d["points"]):
        pt["period"] = float(b.u[i, period_col])
        if b.eigenvalues is not None:
            pt["multipliers"] = complex_pairs(b.eigenvalues[i])
    return d


def print_special_points(sps, vary, second, out=None):
    """The text table of special points (documents of :func:`special_point_doc`; EP left out)."""
    out = sys.stdout if out is None else out
    cols = [vary] + ([second] if second else [])
    print(f"{'type':<5} {'branch':>6} " + " ".join(f"{c:>16}" for c in cols) + "  state / data", file=out)
    for sp in sps:
        if sp["type"] == "EP":
            continue
        vals = " ".join(f"{sp['params'][c]:16.10g}" for c in cols)
        st = ", ".join(f"{v:.6g}" for v in sp["state"])
        extra = []
        for k in ("omega", "l1", "criticality", "a", "l1_curve"):
            if k in sp["data"]:
                v = sp["data"][k]
                extra.append(f"{k}={v:.6g}" if isinstance(v, float) else f"{k}={v}")
        print(f"{sp['type']:<5} {sp['branch']:>6} {vals}  ({st}) {' '.join(extra)}", file=out)


def print_branches(diagram, out=None):
    """One line per branch (points, how it ended), then its warnings."""
    out = sys.stdout if out is None else out
    for i, (b, lab) in enumerate(zip(diagram.branches, diagram.labels)):
        ends = b.message if not b.status_backward else f"{b.message_backward} / {b.message}"
        print(f"branch {i} ({lab}): {len(b)} points; ends: {ends}", file=out)
        for w in b.warnings:
            print(f"  warning: {w}", file=out)


def write_files(diagram, model, args, doc):
    """With ``--out DIR``: the diagram (JSON + NPZ, :func:`bifurc.io.save_diagram`), branch.png and
    (with curves) curve.png; their paths go into ``doc["files"]``."""
    if not args.out:
        return
    out = Path(args.out)
    from ..io import save_diagram
    save_diagram(diagram, out)
    _png(diagram, model, args, out)
    doc["files"] = sorted(str(p) for p in out.iterdir())


def emit(doc, args, header, diagram, wall, details=None):
    """Print ``doc`` as JSON (``--json``) or as text: header lines, branches, table, ``details`` lines."""
    if args.json:
        print_json(doc)
        return
    for line in header:
        print(line)
    print_branches(diagram)
    print_special_points(doc["special_points"], args.vary, args.second)
    for line in details or ():
        print(line)
    print(f"wall time {wall:.3f} s" + (f"; files in {args.out}" if args.out else ""))


def _png(diagram, model, args, out):
    """branch.png: the one-parameter branches (state against --vary); curve.png: the two-parameter curves."""
    from ..plot import plot_branch, plot_diagram, save_figure
    y = args.plot_state or model.state_names[0]
    one = type(diagram)()
    curves = []
    for b, lab in zip(diagram.branches, diagram.labels):
        if b.kind.endswith("curve"):
            curves.append((b, lab))
        else:
            one.branches.append(b)
            one.labels.append(lab)
    save_figure(plot_diagram(one, x=args.vary, y=y, state_names=model.state_names), out / "branch.png")
    if curves:
        import matplotlib.pyplot as plt
        _, ax = plt.subplots(figsize=(6, 4))
        for b, lab in curves:
            plot_branch(b, x=args.vary, y=args.second, ax=ax, label=lab)
        ax.legend(fontsize=7)
        save_figure(ax, out / "curve.png")
