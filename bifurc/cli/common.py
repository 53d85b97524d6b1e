"""Argument helpers shared by the subcommands (parsing only, no numerics)."""
from __future__ import annotations

import argparse
import json
import math

import numpy as np

__all__ = ["parse_assignments", "parse_floats", "parse_range", "parse_winding", "parse_user_points", "add_model_args", "add_out_arg",
           "format_state",
           "print_json", "write_files", "write_cut",
           "finite_float", "positive_float", "nonnegative_float", "positive_int", "nonnegative_int"]


def _number(text: str, what: str) -> float:
    """``text`` as a finite float, else an error naming it and ``what`` it should be."""
    try:
        v = float(text)
    except (TypeError, ValueError):
        raise argparse.ArgumentTypeError(f"{text!r}: expected {what}") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"{text!r}: expected {what}")
    return v


def finite_float(text: str) -> float:
    """argparse type: a finite number (``nan`` and ``inf`` are refused)."""
    return _number(text, "a finite number")


def positive_float(text: str) -> float:
    """argparse type: a finite number > 0."""
    v = _number(text, "a finite number > 0")
    if not v > 0:
        raise argparse.ArgumentTypeError(f"{text!r}: expected a finite number > 0")
    return v


def nonnegative_float(text: str) -> float:
    """argparse type: a finite number >= 0."""
    v = _number(text, "a finite number >= 0")
    if not v >= 0:
        raise argparse.ArgumentTypeError(f"{text!r}: expected a finite number >= 0")
    return v


def _integer(text: str, low: int) -> int:
    try:
        v = int(text)
    except (TypeError, ValueError):
        raise argparse.ArgumentTypeError(f"{text!r}: expected an integer >= {low}") from None
    if v < low:
        raise argparse.ArgumentTypeError(f"{text!r}: expected an integer >= {low}")
    return v


def positive_int(text: str) -> int:
    """argparse type: an integer >= 1."""
    return _integer(text, 1)


def nonnegative_int(text: str) -> int:
    """argparse type: an integer >= 0."""
    return _integer(text, 0)


def parse_assignments(text: str | None, flag: str = "--set") -> dict:
    """``"a=1,b=2.5"`` -> ``{"a": 1.0, "b": 2.5}``; a bad item names itself and ``flag``.

    Values must be finite numbers; an empty item (``"a=1,,b=2"``) is an error.
    """
    out = {}
    if not text or not text.strip():
        return out
    for item in text.split(","):
        item = item.strip()
        if not item:
            raise argparse.ArgumentTypeError(f"{flag} {text!r}: empty item; expected NAME=VALUE,...")
        if "=" not in item:
            raise argparse.ArgumentTypeError(f"{flag} item {item!r}: expected NAME=VALUE")
        k, v = (s.strip() for s in item.split("=", 1))
        if not k:
            raise argparse.ArgumentTypeError(f"{flag} item {item!r}: expected NAME=VALUE (no name)")
        if k in out:
            raise argparse.ArgumentTypeError(f"{flag} {text!r}: {k!r} is given twice; expected each name once")
        try:
            out[k] = float(v)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{flag} item {item!r}: value {v!r} is not a number") from None
        if not math.isfinite(out[k]):
            raise argparse.ArgumentTypeError(f"{flag} item {item!r}: value {v!r} is not a finite number")
    return out


def parse_floats(text: str, what="value") -> np.ndarray:
    """``"0.3,0,0"`` -> array; a bad, empty or non-finite item names itself."""
    items = [s.strip() for s in text.split(",")]
    out = []
    for i, s in enumerate(items):
        if not s:
            raise argparse.ArgumentTypeError(f"{what} {text!r}: item {i + 1} is empty; expected "
                                             "comma-separated numbers")
        try:
            v = float(s)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{what} {text!r}: item {s!r} is not a number; expected "
                                             "comma-separated numbers") from None
        if not math.isfinite(v):
            raise argparse.ArgumentTypeError(f"{what} {text!r}: item {s!r} is not a finite number")
        out.append(v)
    return np.array(out)


def parse_range(text: str) -> tuple:
    """``"A:B"`` -> (A, B) with finite A < B (write ``--range=-0.6:0.6`` when A is negative)."""
    try:
        a, b = (float(s) for s in text.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"range {text!r}: expected A:B with numbers A < B") from None
    if not (math.isfinite(a) and math.isfinite(b)):
        raise argparse.ArgumentTypeError(f"range {text!r}: expected finite numbers A < B")
    if not a < b:
        raise argparse.ArgumentTypeError(f"range {text!r}: expected A < B")
    return a, b


def parse_user_points(text: str) -> list:
    """``"NAME=V1,V2,..."`` -> [(NAME, V1), (NAME, V2), ...] (``--at``, ``--stop-at``)."""
    name, eq, values = str(text).partition("=")
    name = name.strip()
    if not eq or not name or not values.strip():
        raise argparse.ArgumentTypeError(f"{text!r}: expected NAME=V1,V2,... (a parameter or 'period')")
    return [(name, float(v)) for v in parse_floats(values, f"value of {name}")]


def parse_winding(text: str | None) -> dict | None:
    """``"theta=1,phi=0"`` -> ``{"theta": 1, "phi": 0}`` (integers); None when empty."""
    if not text:
        return None
    out = {}
    for k, v in parse_assignments(text, "--winding").items():
        if v != round(v):
            raise argparse.ArgumentTypeError(f"--winding {k}={v:g}: expected an integer number of rotations")
        out[k] = int(round(v))
    return out


def format_state(model, x, reduced, winding=None, digits=15):
    """``"alpha = 0.31  theta = -0.05  phi = 1.11 (mod 3.14159, winding -1)"``: angles reduced (``reduced``,
    from :func:`bifurc.run.reduced_state`), with the winding (turns per period) or the turns of the lift."""
    out = []
    for i, name in enumerate(model.state_names):
        v = f"{name} = {reduced[i]:.{digits}g}"
        if name in model.angles:
            per = model.angles[name]
            turns = winding.get(name) if winding else round((x[i] - reduced[i]) / per)
            what = "winding" if winding else "lift at turn"
            v += f" (mod {per:.6g}, {what} {turns})"
        out.append(v)
    return "  ".join(out)


def check_param(model, flag: str, name: str) -> None:
    """Bad input (exit 2) unless ``name``, given with ``flag``, is a parameter of ``model``."""
    if name not in model.param_names:
        raise argparse.ArgumentTypeError(f"{flag} {name!r}: not a parameter of {model.name!r}; expected one of "
                                         f"{', '.join(model.param_names)}")


def add_out_arg(p: argparse.ArgumentParser, what: str):
    """``--out DIR``: checked before computing; the files of the last run there are replaced as a set."""
    p.add_argument("--out", default=None, metavar="DIR",
                   help=f"{what}; a new folder or one bifurc wrote (the files of its last run there are "
                        "replaced as a set; others are left alone)")


class _JoinSet(argparse.Action):
    """A repeated ``--set`` adds its items to the earlier ones (argparse would keep only the last)."""

    def __call__(self, parser, namespace, values, option_string=None):
        prev = getattr(namespace, self.dest, "")
        setattr(namespace, self.dest, f"{prev},{values}" if prev else values)


def add_model_args(p: argparse.ArgumentParser):
    p.add_argument("model", help="built-in model name (see 'bifurc models') or a .toml/.py file")
    p.add_argument("--set", dest="set", default="", metavar="NAME=VALUE,...", action=_JoinSet,
                   help="parameter values, e.g. eta_in=5,gamma=0.05 (repeatable)")


def write_files(save, *args):
    """``(files, None)``: what ``save(*args)`` (a ``bifurc.run`` save function of a run and its folder)
    returns; ``(files written, message)`` where Ctrl-C came while it wrote them (:class:`~bifurc.run.save.WriteInterrupted`): the
    caller prints the run's results, then the message, and exits 130."""
    from ..run.save import WriteInterrupted
    try:
        return save(*args), None
    except WriteInterrupted as exc:
        kept = ", ".join(exc.written) or "none"
        return exc.written, (f"interrupted while writing the files in {exc.folder}; the results are printed; "
                             f"files written: {kept}; not written: {', '.join(exc.missing) or 'none'}")
    except KeyboardInterrupt:  # before the folder was opened (importing the plotting): nothing written there
        return [], f"interrupted before the files in {args[1]} were written; the results are printed; none written"


def write_cut(cut) -> int:
    """0, or 130 after printing ``cut`` (:func:`write_files`'s message) on stderr: Ctrl-C came while the
    files were written."""
    if cut:
        import sys
        print(f"bifurc: {cut}", file=sys.stderr)
        return 130
    return 0


def _clean(o):
    if isinstance(o, dict):
        return {k: _clean(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_clean(v) for v in o]
    if isinstance(o, np.ndarray):
        return _clean(o.tolist())
    if isinstance(o, (np.floating, float)):
        return float(o) if math.isfinite(o) else None
    if isinstance(o, np.integer):
        return int(o)
    if isinstance(o, np.bool_):
        return bool(o)
    return o


def print_json(doc):
    """Print one JSON document (NaN/inf become null)."""
    print(json.dumps(_clean(doc), indent=1))
