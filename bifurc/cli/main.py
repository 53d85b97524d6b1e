"""``bifurc`` command line: one module per subcommand, registered here.

Each subcommand module defines ``register(subparsers)`` that adds its parser
and sets ``func`` (taking the parsed namespace, returning an exit code).
"""
from __future__ import annotations

import argparse
import importlib
import os
import re
import sys

from ..errors import BifurcError, StartFailed

#: Subcommand modules, in help order. Each must define register(subparsers).
SUBCOMMANDS = ["models", "integrate", "continue_", "cycle", "return_map"]
SUBCOMMANDS.append("rotation")
SUBCOMMANDS.append("staircase")
SUBCOMMANDS.append("tongues")
SUBCOMMANDS.append("bench")
SUBCOMMANDS.append("phase_diagram")
#: Command names that differ from their module's (``continue_`` registers ``continue``).
_MODULE_OF = {"continue": "continue_", "return-map": "return_map", "phase-diagram": "phase_diagram"}


def _command_module(argv):
    """The module of the subcommand ``argv`` names (its first word that is not an option), or None."""
    for a in argv:
        if not a.startswith("-"):
            name = _MODULE_OF.get(a, a)
            return name if name in SUBCOMMANDS and "_" not in a else None  # a command, not a module name
        if a in ("-h", "--help", "--version"):
            return None
    return None


class HelpFormatter(argparse.HelpFormatter):
    """argparse's help formatter, sized to the terminal when it first formats.

    argparse makes a formatter for every argument added (to check its metavar), and its own
    formatter asks the terminal's size when made: ``shutil`` is imported at the start of every run
    (~9 M instructions, ~1% of a fresh ``continue --cycle``; callgrind), though a run prints no help.
    Here the size is asked, with the same rule, when the help is formatted.
    """

    def __init__(self, prog, indent_increment=2, max_help_position=24, width=None, **kwargs):
        super().__init__(prog, indent_increment, max_help_position, 80 if width is None else width, **kwargs)
        if width is None:
            del self._width, self._max_help_position  # made by __getattr__ when first asked for
            self._max_help_asked = max_help_position

    def __getattr__(self, name):
        if name in ("_width", "_max_help_position") and "_max_help_asked" in self.__dict__:
            import shutil
            width = shutil.get_terminal_size().columns - 2  # as argparse.HelpFormatter.__init__
            self._width = width
            self._max_help_position = min(self._max_help_asked, max(width - 20, self._indent_increment * 2))
            return self.__dict__[name]
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")


class ArgumentParser(argparse.ArgumentParser):
    """:class:`argparse.ArgumentParser` with :class:`HelpFormatter` by default (the CLI's parsers).

    Options may be abbreviated (``--sec`` for ``--second``), except ``--help``: ``--h`` is ``bifurc
    integrate``'s RK4 step, and given to a subcommand without it (``return-map --method rk4 --h 0.01``)
    it printed the help and exited 0 without running anything; it is an unrecognized argument (exit 2).
    """

    def __init__(self, *args, formatter_class=HelpFormatter, **kwargs):
        super().__init__(*args, formatter_class=formatter_class, **kwargs)

    def _get_option_tuples(self, option_string):
        return [t for t in super()._get_option_tuples(option_string) if t[0].dest != "help"]


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The parser of every subcommand; with ``only`` (a module of :data:`SUBCOMMANDS`), of that one alone.

    A run registers only the subcommand it runs: importing every subcommand's module costs
    ~0.1 s at start-up (the rotation commands import their numerics to build their choices).
    """
    from .. import __version__
    parser = ArgumentParser(prog="bifurc", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"bifurc {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=ArgumentParser)
    for name in SUBCOMMANDS if only is None else [only]:
        try:
            mod = importlib.import_module(f".{name}", __package__)
        except ModuleNotFoundError as exc:
            if exc.name == f"{__package__}.{name}":
                continue  # subcommand not built yet
            raise
        mod.register(sub)
    return parser


_NEGATIVE = re.compile(r"^-(\d|\.\d|inf|nan)", re.I)


def _valued_options(parser) -> set:
    """Option strings (of every subcommand) that take a value."""
    out = set()
    for action in parser._actions:
        if action.option_strings and action.nargs != 0:
            out.update(action.option_strings)
        for sub in getattr(action, "choices", None) or {}:
            if isinstance(action.choices, dict) and isinstance(action.choices[sub], argparse.ArgumentParser):
                out |= _valued_options(action.choices[sub])
    return out


def join_negative_values(argv, valued):
    """``--start -1.2,-0.6`` -> ``--start=-1.2,-0.6`` for the options in ``valued``: argparse reads a value
    that starts with '-' and is not a plain number as an option ("expected one argument")."""
    out, i = [], 0
    while i < len(argv):
        a = argv[i]
        if a in valued and i + 1 < len(argv) and _NEGATIVE.match(argv[i + 1]):
            out.append(f"{a}={argv[i + 1]}")
            i += 2
            continue
        out.append(a)
        i += 1
    return out


#: Environment the CLI's process sets before numpy loads, unless the user set it: OpenBLAS's thread
#: pool (one thread per core, started when numpy loads) costs ~0.03 s of wall and ~0.06 s of CPU at
#: every start on 2 cores and speeds up nothing here: the CLI's matrices are those of small ODE
#: systems (tens of rows), far below the size where OpenBLAS starts to use threads.
PROCESS_ENV = {"OPENBLAS_NUM_THREADS": "1"}


def setup_process():
    """Set :data:`PROCESS_ENV` (where unset) if numpy is not loaded yet; return whether it was set.

    Only the CLI calls this: a library must not change the threading of the program that imports
    it, but a command-line run is its own program. A numpy loaded already (the CLI called in a
    Python session) keeps its settings.
    """
    if "numpy" in sys.modules:
        return False
    for k, v in PROCESS_ENV.items():
        os.environ.setdefault(k, v)
    return True


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    setup_process()
    parser = build_parser(_command_module(argv))
    argv = join_negative_values(argv, _valued_options(parser))
    args = None
    try:
        args = parser.parse_args(argv)
        return int(args.func(args) or 0)
    except StartFailed as exc:  # a numerical failure, not bad input
        print(f"bifurc: error: {exc}", file=sys.stderr)
        if getattr(args, "json", False):  # --json's reader gets the document with the failure, not nothing
            import json
            print(json.dumps({"model": getattr(args, "model", None), "status": "start_failed", "message": str(exc),
                              "branches": [], "special_points": [],
                              "failures": [{"branch": 0, "message": str(exc)}]}, indent=1))
        return 1
    except (BifurcError, ValueError, argparse.ArgumentTypeError) as exc:
        print(f"bifurc: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("bifurc: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # stdout's reader left (``bifurc ... | head``): not an error of the run
        return _stdout_gone()


def _stdout_gone() -> int:
    """Point stdout at the null device once its pipe has closed; return the exit status 120.

    A write into a pipe whose reader has left raises :class:`BrokenPipeError` at once where stdout
    is unbuffered (``PYTHONUNBUFFERED``, ``python -u``) and only at the final flush where it is
    buffered; both end with CPython's status for an unflushable stdout, 120, and no traceback.
    The null device takes what is still buffered, so the final flush cannot fail again (the
    ``signal`` module's note on SIGPIPE recommends the same).
    """
    try:
        fd = sys.stdout.fileno()
    except (AttributeError, OSError, ValueError):  # a stdout without a file (an in-process caller)
        return 120
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, fd)
    os.close(devnull)
    return 120


def end_process(rc: int):
    """End the process with exit status ``rc`` the way the interpreter would, less its teardown.

    At exit CPython destroys every module and object (numpy's, heyoka's compiled integrators) and
    runs a last garbage collection: 20-30 ms of a 0.3 s run, for memory the system takes back
    anyway. Here the ``atexit`` handlers run (what libraries register to finish their work:
    logging's flush, multiprocessing's workers, ``weakref.finalize`` and temporary folders,
    coverage), stdout and stderr are flushed, and the process ends with :func:`os._exit`. Every
    file the CLI writes is closed by then (written in ``with`` blocks). Where another Python
    thread is still running, the ordinary exit (which waits for it) is taken instead. As in
    CPython, a stdout that cannot be flushed (a closed pipe) ends the process with status 120.
    """
    import atexit
    import threading
    if threading.active_count() > 1:  # non-daemon threads are waited for by the ordinary exit only
        sys.exit(rc)
    atexit._run_exitfuncs()
    status = rc
    for stream in (sys.stdout, sys.stderr):
        try:
            if stream is not None:
                stream.flush()
        except (OSError, ValueError):  # a closed pipe or file
            status = 120 if stream is sys.stdout else status
    os._exit(status)


def run():
    """The ``bifurc`` program (``python -m bifurc``, the console script): :func:`main` on
    ``sys.argv``, then :func:`end_process` with its exit status. Python callers use :func:`main`,
    which returns the status.

    Before :func:`main`, the process is set up (:func:`setup_process`), the cyclic garbage
    collector's first threshold raised to :data:`GC_THRESHOLD0` and its dataclasses take their
    compiled methods from the disk cache (:mod:`bifurc.cli.dataclass_code`): settings of a
    program, not of a library a Python session imports.
    """
    import gc
    setup_process()
    t0, t1, t2 = gc.get_threshold()
    gc.set_threshold(max(t0, GC_THRESHOLD0), t1, t2)
    from .dataclass_code import install
    install()
    end_process(main())


#: The CLI process's first threshold of the cyclic garbage collector (Python's default: 700). A
#: start imports numpy, heyoka and bifurc: ~10^5 objects that live as long as the process, which
#: the default traverses in ~45 young and again in the older generations' collections, ~2.4% of
#: the instructions of a ``continue --cycle`` run (callgrind: 943 M -> 921 M; 20000 saves 9 M,
#: 50000 and 100000 the same 22 M). Garbage cycles are still collected, every 50000 container
#: objects allocated and not freed; the peak memory of that run does not change (119 MB).
GC_THRESHOLD0 = 50_000


if __name__ == "__main__":  # pragma: no cover
    run()
