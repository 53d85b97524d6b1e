"""``bifurc rotation``: frequencies with error bars, the locking ratio p:q, and the locked orbit."""
from __future__ import annotations

import argparse

from ..run import load_model
from ..run.common import state_vector
from ..rotation.birkhoff import ESTIMATORS, AverageOptions, check_map_window
from ..rotation.locking import RotationOptions, rotation
from .common import add_model_args, nonnegative_float, parse_assignments, parse_floats, positive_float, \
    print_json


def add_rotation_args(p: argparse.ArgumentParser, sections: bool = True):
    """Arguments shared by ``rotation``, ``staircase`` and ``tongues``: what to average and how."""
    p.add_argument("--angles", default=None, metavar="A[,B]",
                   help="the angle(s) compared, first:second (default: the model's first two, or its one)")
    if sections:
        p.add_argument("--section", action="append", default=[], metavar="SECTION",
                       help='also the frequency of an oscillation: counted crossings of a section, e.g. '
                            '"theta = 0, alpha < 0.2" (grammar of return-map); repeatable. With one angle '
                            '(a flow), the first section is the second frequency of the ratio angle:section')
    p.add_argument("--T", dest="T", type=positive_float, default=4000.0,
                   help="averaging window (time, or iterations for maps; default 4000)")
    p.add_argument("--transient", type=nonnegative_float, default=1000.0,
                   help="discarded before the window (default 1000)")
    p.add_argument("--estimator", choices=ESTIMATORS, default="weighted",
                   help="weighted Birkhoff average (default) or plain average")
    p.add_argument("--max-q", dest="max_q", type=int, default=None,
                   help="largest p and q named as a locking ratio (default 50; staircase and tongues: 8)")
    p.add_argument("--x0", default=None, help="initial state x1,x2,... (default: the model's)")


def parse_angles(model, text):
    """``"theta,phi"`` -> ("theta", "phi"); an unknown name is an error naming the angles."""
    if text is None:
        return None
    names = tuple(s.strip() for s in text.split(","))
    for a in names:
        if a not in model.angles:
            raise argparse.ArgumentTypeError(f"--angles: {a!r} is not an angle state of {model.name!r}; "
                                             f"expected some of {', '.join(model.angles) or '(none)'}")
    if not 1 <= len(names) <= 2:
        raise argparse.ArgumentTypeError(f"--angles {text!r}: expected one or two angle names")
    return names


def against_section(model, angles, sections):
    """The section whose crossings are the second frequency: the first --section when one angle of a flow is
    compared (a flow's single frequency has units; against a section it has a ratio), else None."""
    n = len(angles) if angles is not None else min(2, len(model.angles))
    return sections[0] if sections and n == 1 and model.kind != "map" else None


def rotation_options(args, model, default_max_q=50) -> RotationOptions:
    """The averaging and naming options of the flags; a map's window and transient must be counts."""
    max_q = default_max_q if args.max_q is None else args.max_q
    if max_q < 1:
        raise argparse.ArgumentTypeError(f"--max-q {max_q}: expected an integer >= 1")
    if model.kind == "map":
        # a map's T and transient are iterations: 10.5 would be averaged over 10 and a transient of 0.5
        # printed as such but discard nothing
        for flag, v, low in (("--T", args.T, 2), ("--transient", args.transient, 0)):
            if v != int(v) or v < low:
                raise argparse.ArgumentTypeError(f"{flag} {v:g}: model {model.name!r} is a map, whose {flag[2:]} "
                                                 f"is a number of iterations; expected an integer >= {low}")
        check_map_window(args.T, args.transient, ("--T", "--transient"))
    return RotationOptions(average=AverageOptions(T=args.T, transient=args.transient, estimator=args.estimator),
                           max_q=max_q)


def register(sub):
    p = sub.add_parser("rotation", help="frequencies with error bars, the locking ratio p:q and the locked orbit",
                       description="Frequencies of the angles (turns per unit time, signed) by weighted "
                                   "Birkhoff or plain averages with T vs T/2 error bars; the ratio p:q named "
                                   "within the error bar and confirmed by converging the p:q orbit.")
    add_model_args(p)
    add_rotation_args(p)
    p.add_argument("--json", action="store_true", help="print one JSON document")
    p.set_defaults(func=run)


def run(args):
    model = load_model(args.model)
    params = model.param_dict(parse_assignments(args.set))
    angles = parse_angles(model, args.angles)
    if not model.angles:
        raise ValueError(f"model {model.name!r} has no angle states; rotation numbers need one")
    if args.section and model.kind == "map":
        raise ValueError("--section is for flows; a map's oscillations are its iterates")
    x0 = None if args.x0 is None else state_vector(model, parse_floats(args.x0, "--x0"), "--x0")
    res = rotation(model, params, x0, angles=angles, sections=tuple(args.section),
                   against=against_section(model, angles, args.section), options=rotation_options(args, model))
    doc = res.to_dict(model)
    doc["model"] = model.name
    if args.json:
        print_json(doc)
        return 0 if res.status != "failed" else 1
    print(f"model {model.name}  " + "  ".join(f"{k}={v:g}" for k, v in params.items()))
    unit = "per iteration" if model.kind == "map" else "per unit time"
    print(f"{res.averages.estimator} average over T = {res.averages.T:g} after {res.averages.transient:g} "
          f"(turns {unit}):")
    for k, v in res.frequencies.items():
        print(f"  f[{k}] = {v: .15g}  +- {res.errors[k]:.2e}")
    print(f"estimate = {res.estimate:.15g}  +- {res.error:.2e}")
    print(f"{res.status}: {res.message}")
    if res.ratio is not None:
        per = "" if res.crossings is None else f"  crossings of {res.angles[1]!r} {res.crossings}"
        print(f"ratio {res.ratio[0]}:{res.ratio[1]}  winding {res.winding}{per}  senses {res.senses}")
    return 0 if res.status != "failed" else 1
