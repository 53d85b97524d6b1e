"""``bifurc integrate``: integrate a model and print its rotation frequencies."""
from __future__ import annotations

from .. import run as runs
from .common import add_model_args, add_out_arg, format_state, nonnegative_float, parse_assignments, parse_floats, positive_float, print_json, \
    write_files, write_cut


def register(sub):
    p = sub.add_parser("integrate", help="integrate a flow; print final state and rotation frequencies")
    add_model_args(p)
    p.add_argument("--x0", default=None, metavar="X1,...,XN", help="initial state (default: the model's)")
    p.add_argument("--T", type=positive_float, default=4000.0, help="final time (default 4000)")
    p.add_argument("--transient", type=nonnegative_float, default=None,
                   help="time discarded before measuring frequencies (default T/4)")
    p.add_argument("--method", default="taylor", help="taylor (default), dop853 or another scipy method, rk4")
    p.add_argument("--tol", type=positive_float, default=None, help="Taylor tolerance (default 1e-15)")
    p.add_argument("--rtol", type=positive_float, default=None, help="scipy relative tolerance (default 1e-10)")
    p.add_argument("--atol", type=positive_float, default=None, help="scipy absolute tolerance (default 1e-12)")
    p.add_argument("--h", type=positive_float, default=None, help="rk4 step (required with --method rk4)")
    add_out_arg(p, "folder for integrate.json, integrate.npz (t, x) and integrate.png (the states against t)")
    p.add_argument("--json", action="store_true", help="print one JSON document")
    p.set_defaults(func=run)


def _interrupted(res, args) -> int:
    """0, or 130 after saying on stderr what an interrupted integration kept."""
    tr = res.trajectory
    if tr.status != "interrupted":
        return 0
    import sys
    kept = "printed" + (" and written" if args.out else "")
    none = ("; no frequencies: it ended before the transient t = "
            f"{res.transient:g}") if res.model.angles and not res.frequencies else ""
    print(f"bifurc: {tr.message}: the trajectory so far is {kept}{none}", file=sys.stderr)
    return 130


def run(args):
    if args.out:
        runs.check_out(args.out)
    from ..errors import IntegrationError
    try:
        res = runs.integrate_model(args.model, args.T, params=parse_assignments(args.set),
                                   x0=None if args.x0 is None else parse_floats(args.x0, "--x0"),
                                   transient=args.transient, method=args.method, tol=args.tol, rtol=args.rtol,
                                   atol=args.atol, h=args.h)
    except IntegrationError as exc:
        part = exc.run
        if part is None:
            raise
        # out of its step budget: the steps it took are printed and written, then the error (exit 2)
        import sys
        _report(part, args)
        kept = "printed" + (" and written" if args.out else "")
        print(f"bifurc: error: {exc}: the trajectory to t = {part.trajectory.t[-1]:.10g} is {kept}", file=sys.stderr)
        return 2
    return _report(res, args)


def _report(res, args) -> int:
    """Print (and with ``--out`` write) the run; its exit status (130 for an interrupted one)."""
    model, tr, params, freqs = res.model, res.trajectory, res.params, res.frequencies
    doc = runs.integration_doc(res)
    cut = None
    if args.out:
        doc["files"], cut = write_files(runs.save_integration, res, args.out, doc)
    # Ctrl-C during the integration: what was integrated is printed and written as usual, exit 130
    if args.json:
        print_json(doc)
        return write_cut(cut) or _interrupted(res, args)
    print(f"model {model.name}  " + "  ".join(f"{k}={v:g}" for k, v in params.items()))
    print(f"integrated to T = {tr.t[-1]:g} with {tr.method} in {res.wall_s:.3f} s ({tr.nsteps} steps)")
    print("final state: " + format_state(model, tr.x[-1], doc.get("final_state_reduced", tr.x[-1]), digits=12))
    if freqs:
        print(f"rotation frequencies (rotations per unit time, after t = {res.transient:g}):")
        for k, v in freqs.items():
            print(f"  f_{k} = {abs(v):.8f}   ({'decreasing' if v < 0 else 'increasing'})")
    for f in doc.get("files", []):
        print(f"wrote {f}")
    return write_cut(cut) or _interrupted(res, args)
