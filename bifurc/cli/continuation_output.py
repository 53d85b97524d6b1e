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

from .. import run as runs
from ..run.result import PROFILES_INTERRUPTED
from .common import print_json, write_cut, write_files

__all__ = ["split_ranges", "prepare", "run_doc", "finish", "special_point_doc", "branch_doc", "complex_pairs",
           "cycle_special_point_doc", "cycle_branch_doc", "print_special_points", "print_branches", "emit"]

CYCLE_KINDS = ("LPC", "PD", "NS")

#: data printed in the table, under names no model parameter or state can have ("nf.a": the fold's
#: normal-form coefficient, which a model with a parameter ``a`` would read as its own; "ns.theta": the
#: rotation angle of the NS multipliers exp(+-i theta), "ns.turns" = theta / 2 pi)
PRINTED_DATA = (("omega", "omega"), ("omega2", "omega2"), ("l1", "l1"), ("l2", "l2"), ("criticality", "criticality"), ("a", "nf.a"),
                ("fold", "pitchfork"), ("fold_a", "nf.a"), ("l1_curve", "l1_curve"),
                ("theta", "ns.theta"), ("angle", "ns.theta"), ("rotation_number", "ns.turns"))


def refuse(args, flags, why):
    """A ``ValueError`` for the first of ``flags`` (dest names) given in ``args``: it would be ignored."""
    for dest in flags:
        v = getattr(args, dest)
        if v not in (None, False):
            raise ValueError(f"--{dest.replace('_', '-')} {why}")


def steps_of(args):
    flat = lambda lists: tuple(pair for lst in (lists or ()) for pair in lst)  # noqa: E731
    for flag, dest in (("--at", "at"), ("--stop-at", "stop_at")):
        for name, v in flat(getattr(args, dest, None)):
            if name == "period" and not getattr(args, "cycle", False):  # equilibria have none
                raise ValueError(f"{flag} {name}={v:g}: a branch of equilibria has no period; expected the "
                                 f"varied parameter {args.vary!r} (or 'period', with --cycle)")
            if name not in (args.vary, "period"):  # any other parameter is constant along the branch
                raise ValueError(f"{flag} {name}={v:g}: {name!r} does not change along the branch; expected the "
                                 f"varied parameter {args.vary!r} (or 'period', with --cycle)")
    return runs.Steps(ds=args.ds, ds_max=args.ds_max, max_points=args.max_points,
                      at=flat(getattr(args, "at", None)), stop_at=flat(getattr(args, "stop_at", None)))


def second_of(args, second_range, model):
    if args.second is None:
        if args.curve is not None:  # a bad kind is named first, then the missing --second
            runs.check_curve(model, args.curve, args.cycle)
        refuse(args, ["curve"], "needs --second NAME --range C:D (the curve follows a point in two parameters)")
        return None
    return runs.SecondParameter(args.second, second_range, args.curve)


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


def prepare(args):
    """What is checked before computing: the model, the ranges, --plot-state and --out.

    Returns ``(model, (lo, hi), second_range or None)``.
    """
    model = runs.load_model(args.model)
    first, second = split_ranges(args)
    if getattr(args, "plot_state", None) is not None:  # (run.save, its module, imports tempfile: ~10 M instructions)
        runs.check_plot_state(model, args.plot_state)
    if getattr(args, "plot_state", None) == "period" and not getattr(args, "cycle", False) \
            and getattr(args, "from_dir", None) is None:  # (a restart from HB may give cycles)
        raise ValueError("--plot-state period: equilibria have no period; it plots cycle branches (--cycle)")
    src = getattr(args, "from_dir", None)
    if src is not None and not (Path(src) / "diagram.json").is_file() and not (Path(src).suffix == ".json"
                                                                           and Path(src).is_file()):
        raise ValueError(f"--from {src}: no diagram.json there; expected a folder written by "
                         "'bifurc continue --out DIR'")
    if args.out:
        runs.check_out(args.out)
    return model, first, second


def run_doc(result):
    """The JSON document of a :class:`~bifurc.run.ContinuationRun` (see the module docstring)."""
    d = result.diagram
    sps, branches = [], []
    for bid, (b, lab, col) in enumerate(zip(d.branches, d.labels, result.period_columns)):
        if col is None:
            branches.append(branch_doc(b, bid, lab))
            sps += [special_point_doc(sp, b.param_names, bid) for sp in b.special_points]
        else:
            branches.append(cycle_branch_doc(b, bid, lab, col))
            sps += [cycle_special_point_doc(sp, b.param_names, bid) for sp in b.special_points]
    if result.model.angles:  # the angles of every special point reduced into [-P/2, P/2), beside the lifts
        for sp in sps:
            sp["state_reduced"] = runs.reduced_state(result.model, sp["state"]).tolist()
    doc = {"model": result.model.name, "vary": result.vary,
           "second": result.second.name if result.second else None}
    if result.start_orbit is not None:
        doc.update({"cycle": True, "winding": dict(result.winding)})
    elif result.winding:
        doc["winding"] = dict(result.winding)
    doc.update({"branches": branches, "special_points": sps, "wall_s": result.wall_s,
                "failures": [{"branch": i, "message": m} for i, m in result.failures()]})
    return doc


def finish(result, args):
    """Write the files (--out), print the document (--json) or the text; the exit status: 1 when a
    branch ended by failure (the corrector at its minimum step, a start that did not converge), 130 when one
    was interrupted (Ctrl-C), else 0."""
    doc = run_doc(result)
    cut = None
    if args.out:
        doc["files"], cut = write_files(runs.save_continuation, result, args.out, getattr(args, "plot_state", None))
    params = result.params
    header = [f"model {result.model.name}  " + "  ".join(f"{k}={v:g}" for k, v in params.items())]
    details = []
    if result.start_orbit is not None:
        w = ", ".join(f"{k}={v}" for k, v in result.winding.items()) or "none (closed orbit)"
        header.append(f"cycles with winding {w}; start: period {result.start_orbit.period:.12g}")
        for sp in doc["special_points"]:
            if sp["type"] in CYCLE_KINDS:
                mods = ", ".join(f"{np.hypot(*m):.8f}" for m in sp["data"].get("multipliers", []))
                details.append(f"  {sp['type']} at {result.vary} = {sp['params'][result.vary]:.10g}: period "
                               f"{sp['data']['period']:.10g}, |multipliers| {mods}")
    emit(doc, args, header, result.diagram, result.wall_s, details)
    for f in doc["failures"]:
        print(f"bifurc: branch {f['branch']} ended by failure: {f['message']}", file=sys.stderr)
    if cut:  # Ctrl-C while the files were written: the points are all computed and printed
        return write_cut(cut)
    if any("interrupted" in (b.status, b.status_backward) or b.meta.get(PROFILES_INTERRUPTED)
           for b in result.diagram.branches):  # a str Status; Ctrl-C while the cycles' profiles were computed
        # Ctrl-C: the points so far are printed and written, but the run is not complete (as main's 130)
        print("bifurc: interrupted; the points computed so far are kept", file=sys.stderr)
        return 130
    return 1 if doc["failures"] else 0


def special_point_doc(sp, names, branch_id):
    """JSON of a special point: type, params (by name), state, data, branch."""
    from ..io import to_jsonable
    data = {k: v for k, v in sp.data.items() if k not in ("tangent", "located", "switched_from")}
    if "located" in sp.data and not sp.data["located"]:  # only the exception is printed: a bracket, not a root
        data["located"] = False
    if "label" in sp.data:
        data.pop("label")
    return {"type": sp.kind, "label": sp.data.get("label"), "params": dict(zip(names, np.asarray(sp.params, float).tolist())),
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
        if isinstance(b.meta.get("windings"), list):  # a branch continued through a graze
            pt["winding"] = b.meta["windings"][i]
    return d


def print_special_points(sps, vary, second, out=None, winding=None):
    """The text table of special points (documents of :func:`special_point_doc`; EP left out).

    Angles are printed reduced (``state_reduced``), with the ``winding`` (turns per period) beside them.
    """
    out = sys.stdout if out is None else out
    cols = [vary] + ([second] if second else [])
    print(f"{'type':<5} {'branch':>6} " + " ".join(f"{c:>16}" for c in cols) + "  state / data", file=out)
    for sp in sps:
        if sp["type"] == "EP":
            continue
        vals = " ".join(f"{sp['params'][c]:16.10g}" for c in cols)
        st = ", ".join(f"{v:.6g}" for v in sp.get("state_reduced", sp["state"]))
        extra = []
        if winding:
            extra.append("winding " + ",".join(f"{k}={v}" for k, v in winding.items()))
        for k, name in PRINTED_DATA:
            if k in sp["data"]:
                v = sp["data"][k]
                extra.append(name if v is True else f"{name}={v:.6g}" if isinstance(v, float) else f"{name}={v}")
        if sp["data"].get("located") is False:  # the root finder stopped short of its tolerance
            extra.append("(not located: approximate)")
        if sp.get("label") is not None:  # for --from DIR --label N
            extra.append(f"label {sp['label']}")
        print(f"{sp['type']:<5} {sp['branch']:>6} {vals}  ({st}) {' '.join(extra)}", file=out)


def print_branches(diagram, out=None):
    """One line per branch (points, how it ended), then its warnings."""
    out = sys.stdout if out is None else out
    for i, (b, lab) in enumerate(zip(diagram.branches, diagram.labels)):
        ends = b.message if not b.status_backward else f"{b.message_backward} / {b.message}"
        print(f"branch {i} ({lab}): {len(b)} points; ends: {ends}", file=out)
        for w in b.warnings:
            print(f"  warning: {w}", file=out)


def emit(doc, args, header, diagram, wall, details=None):
    """Print ``doc`` as JSON (``--json``) or as text: header lines, branches, table, ``details`` lines."""
    if args.json:
        print_json(doc)
        return
    for line in header:
        print(line)
    print_branches(diagram)
    print_special_points(doc["special_points"], args.vary, args.second, winding=doc.get("winding"))
    for line in details or ():
        print(line)
    print(f"wall time {wall:.3f} s" + (f"; files in {args.out}" if args.out else ""))
