"""What a benchmark returns: a :class:`Section` of tables, work-precision figures and notes.

Plain data, so that a script builds it without knowing how the report is
written. Speed figures in tables are meant as ratios against a baseline timed
in the same run (the column ``vs baseline``); absolute times are given too,
wall and CPU, since the machine may be shared.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Table:
    """A table of the report.

    Attributes
    ----------
    title : str
    columns : tuple of str
    rows : tuple of tuple
        Cells: str, int or float (floats are formatted with 4 significant digits).
    note : str
        Shown under the table.
    """

    title: str
    columns: tuple
    rows: tuple
    note: str = ""

    def __post_init__(self):
        object.__setattr__(self, "columns", tuple(self.columns))
        object.__setattr__(self, "rows", tuple(tuple(r) for r in self.rows))
        for r in self.rows:
            if len(r) != len(self.columns):
                raise ValueError(f"table {self.title!r}: row {r!r} has {len(r)} cells; expected "
                                 f"{len(self.columns)} ({', '.join(self.columns)})")


@dataclass(frozen=True)
class WorkPrecision:
    """A work-precision diagram: run time against error, log-log, one series per method.

    Attributes
    ----------
    name : str
        File stem of the PNG (letters, digits, ``_`` and ``-``).
    title : str
    series : dict of str to list of (float, float)
        ``{label: [(time_s, error), ...]}``; points with a non-positive or
        non-finite time or error are drawn at the plot's floor / left out.
    xlabel, ylabel : str
    """

    name: str
    title: str
    series: dict
    xlabel: str = "run time [s] (median, wall)"
    ylabel: str = "error against the reference"

    def __post_init__(self):
        if not self.name or not all(c.isalnum() or c in "_-" for c in self.name):
            raise ValueError(f"figure name {self.name!r}: expected letters, digits, '_' and '-'")


@dataclass
class Section:
    """One section of the benchmark report.

    Attributes
    ----------
    title : str
    tables : list of Table
    figures : list of WorkPrecision
    notes : list of str
        Markdown paragraphs (setup, references, verdicts).
    wall_s, cpu_s : float
        Filled in by the runner: the section's own wall time and the CPU time
        of this process (child processes not included).
    status : str
        ``"ok"`` or, filled in by the runner, the error that stopped the section.
    name : str
        Filled in by the runner: the script's section name (prefix of its PNG files).
    """

    title: str
    tables: list = field(default_factory=list)
    figures: list = field(default_factory=list)
    notes: list = field(default_factory=list)
    wall_s: float = float("nan")
    cpu_s: float = float("nan")
    status: str = "ok"
    name: str = ""


def timed(fn):
    """``(wall s, CPU s of this process, fn())``."""
    t0, c0 = time.perf_counter(), time.process_time()
    out = fn()
    return time.perf_counter() - t0, time.process_time() - c0, out


def median_time(fn, repeat: int = 3, warmup: bool = True, budget_s: float | None = None):
    """Median wall and CPU time of ``repeat`` calls after an optional warm-up call.

    Parameters
    ----------
    fn : callable
    repeat : int
        Timed calls (at least 1).
    warmup : bool
        Call once untimed first (code generation, caches).
    budget_s : float, optional
        Stop repeating once this much wall time has been spent (at least one timed call).

    Returns
    -------
    (float, float, object)
        Median wall s, median CPU s, the last result.
    """
    if warmup:
        fn()
    walls, cpus, out = [], [], None
    spent = 0.0
    for _ in range(max(1, int(repeat))):
        w, c, out = timed(fn)
        walls.append(w)
        cpus.append(c)
        spent += w
        if budget_s is not None and spent > budget_s:
            break
    return float(np.median(walls)), float(np.median(cpus)), out
