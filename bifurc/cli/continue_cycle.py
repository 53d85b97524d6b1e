"""``bifurc continue MODEL --cycle ...``: continue periodic orbits; LPC, PD, NS; their curves.

    bifurc continue MODEL --cycle --set ... --vary NAME --range A:B [--winding ANGLE=INT,...]
        (--from-integration T | --guess X1,...,XN,T | --from-hopf) [--segments N] [--through-graze]
        [--second NAME --range C:D --curve LPC|PD|NS|GR] [--out DIR] [--json]

Called by :mod:`bifurc.cli.continue_` (which parses the arguments) when
``--cycle`` is given; calls :func:`bifurc.run.continue_cycles`. The JSON
document is the equilibria document of ``bifurc continue`` with point types
``LPC``, ``PD``, ``NS``; every special point's ``data`` holds ``period`` and
``multipliers`` (``[[re, im], ...]``, the nontrivial ones), and every branch
point its ``period``.
"""
from __future__ import annotations

from .. import run as runs
from .common import parse_assignments, parse_floats, parse_winding
from .continuation_output import finish, prepare, refuse, second_of, steps_of


def run(args):
    refuse(args, ["period"], "is a map's iterate count; a cycle guess takes its period as the last item of --guess")
    model, (lo, hi), second_range = prepare(args)
    eq = runs.EquilibriumStart(None if args.start is None else parse_floats(args.start, "--start"),
                               args.start_from_integration)
    start = runs.CycleStart(guess=None if args.guess is None else parse_floats(args.guess, "--guess"),
                            from_integration=args.from_integration, from_hopf=args.from_hopf,
                            x0=None if args.x0 is None else parse_floats(args.x0, "--x0"),
                            winding=parse_winding(args.winding), segments=args.segments, equilibrium=eq)
    with runs.ProgressBar(args.vary, enabled=args.progress) as bar:
        result = runs.continue_cycles(model, args.vary, (lo, hi), params=parse_assignments(args.set), start=start,
                                      second=second_of(args, second_range, model), steps=steps_of(args), progress=bar,
                                      through_graze=args.through_graze,
                                      orbit_profiles=bool(args.out))  # drawn and saved only with --out
    return finish(result, args)
