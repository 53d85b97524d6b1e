"""Find the benchmark scripts, run them as report sections, and the scripts' own ``main``.

A script joins by defining ``run(quick: bool) -> Section`` (see
:mod:`bifurc.bench`); this module imports it from its file (the scripts live
in ``analyses/bench/``, outside the package) and runs it, timing wall and CPU
time, printing progress, and turning an exception into a failed section so
that one broken benchmark does not lose the others.
"""
from __future__ import annotations

import argparse
import importlib.util
import sys
import time
import traceback
from dataclasses import dataclass
from pathlib import Path

from ..errors import BifurcError
from .section import Section

#: Where the scripts live in a checkout (the package's parent folder holds analyses/).
DEFAULT_DIR = Path(__file__).resolve().parents[2] / "analyses" / "bench"


@dataclass(frozen=True)
class BenchScript:
    """A discovered benchmark script.

    Attributes
    ----------
    name : str
        What ``--only`` selects (the script's ``SECTION_NAME``, else its file stem).
    path : pathlib.Path
    in_default : bool
        Whether a run without ``--only`` includes it (the script's ``IN_DEFAULT``).
    order : float
        Position in the report (the script's ``ORDER``, default 100; ties by name).
    module : object
        The imported module (its ``run`` makes the section).
    """

    name: str
    path: Path
    in_default: bool
    order: float
    module: object


def _load(path: Path):
    spec = importlib.util.spec_from_file_location(f"bifurc_bench_{path.stem}", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def discover(directory=None) -> list:
    """Benchmark scripts in ``directory`` that define ``run(quick)``, in report order.

    Parameters
    ----------
    directory : path-like, optional
        Default: ``analyses/bench`` of the checkout bifurc is imported from.

    Returns
    -------
    list of BenchScript

    Raises
    ------
    BifurcError
        When the folder does not exist.
    """
    d = Path(directory) if directory is not None else DEFAULT_DIR
    if not d.is_dir():
        raise BifurcError(f"benchmark folder {str(d)!r} does not exist; expected the analyses/bench "
                          f"folder of a bifurc checkout (give it with --scripts)")
    found = []
    for path in sorted(d.glob("*.py")):
        if path.name.startswith("_"):
            continue
        text = path.read_text(encoding="utf-8", errors="replace")
        if "def run(" not in text:  # not a section script: do not import (and run) it
            continue
        mod = _load(path)
        if not callable(getattr(mod, "run", None)):
            continue
        found.append(BenchScript(str(getattr(mod, "SECTION_NAME", path.stem)), path,
                                 bool(getattr(mod, "IN_DEFAULT", True)), float(getattr(mod, "ORDER", 100)), mod))
    return sorted(found, key=lambda s: (s.order, s.name))


def select(scripts, only=None) -> list:
    """The scripts named in ``only`` (a list of names), else those in the default run.

    Raises
    ------
    BifurcError
        Naming an unknown section (the message lists the known ones).
    """
    if not only:
        return [s for s in scripts if s.in_default]
    names = {s.name: s for s in scripts}
    bad = [n for n in only if n not in names]
    if bad:
        raise BifurcError(f"unknown benchmark section(s) {', '.join(map(repr, bad))}; expected some of: "
                          f"{', '.join(sorted(names))}")
    return [names[n] for n in dict.fromkeys(only)]


def run_sections(scripts, quick: bool, log=None) -> list:
    """Run each script's ``run(quick)``; returns the sections with times and status filled in.

    Parameters
    ----------
    scripts : list of BenchScript
    quick : bool
    log : file-like, optional
        Progress lines go here (default: stderr).
    """
    log = log or sys.stderr
    out = []
    for i, s in enumerate(scripts, 1):
        print(f"[{i}/{len(scripts)}] {s.name} ({s.path.name}) ...", file=log, flush=True)
        t0, c0 = time.perf_counter(), time.process_time()
        try:
            sec = s.module.run(quick=quick)
            if not isinstance(sec, Section):
                raise TypeError(f"{s.path.name}: run() returned {type(sec).__name__}; expected a Section")
        except Exception as exc:  # one failed benchmark must not lose the report
            tb = traceback.format_exc(limit=4)
            sec = Section(title=s.name, status=f"failed: {type(exc).__name__}: {exc}",
                          notes=["```\n" + tb.strip() + "\n```"])
        sec.wall_s, sec.cpu_s = time.perf_counter() - t0, time.process_time() - c0
        sec.name = s.name
        print(f"[{i}/{len(scripts)}] {s.name}: {sec.status}, {sec.wall_s:.1f} s wall, {sec.cpu_s:.1f} s CPU",
              file=log, flush=True)
        out.append(sec)
    return out


def script_main(run, name: str, argv=None, description: str | None = None) -> int:
    """``main`` of a benchmark script: ``[--quick] [--out DIR]``, one section to ``DIR/report.md``.

    Parameters
    ----------
    run : callable
        The script's ``run(quick) -> Section``.
    name : str
        Section name (file names of its figures).
    argv : list of str, optional
    description : str, optional
    """
    from .report import write_report
    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("--quick", action="store_true", help="a smoke run (seconds; noisy ratios)")
    ap.add_argument("--out", default=str(Path(sys.argv[0]).resolve().parent / "out" / name),
                    help="output folder (default analyses/bench/out/NAME)")
    a = ap.parse_args(argv)
    s = BenchScript(name, Path(sys.argv[0]), True, 0, type("M", (), {"run": staticmethod(run)}))
    secs = run_sections([s], a.quick, log=sys.stdout)
    path = write_report(secs, a.out, quick=a.quick)
    print(path.read_text())
    print(f"wrote {path}")
    return 0 if all(x.status == "ok" for x in secs) else 1
