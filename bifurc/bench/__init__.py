"""Benchmarks as report sections: the interface, the runner, the report writer and plots.

A benchmark script (in ``analyses/bench/``) joins the report by defining

``run(quick: bool) -> Section``

and, optionally, ``SECTION_NAME`` (the name ``--only`` selects; default the
file's stem) and ``IN_DEFAULT = False`` (run only when named by ``--only``).

- :mod:`.section`: :class:`Section`, :class:`Table`, :class:`WorkPrecision`, :func:`timed`
- :mod:`.runner`: :func:`discover`, :func:`run_sections`, :func:`script_main`
- :mod:`.report`: :func:`write_report`
- :mod:`.plots`: :func:`work_precision_plot`
"""
from .section import Section, Table, WorkPrecision, median_time, timed
from .runner import BenchScript, discover, run_sections, script_main
from .report import write_report

__all__ = ["Section", "Table", "WorkPrecision", "timed", "median_time", "BenchScript", "discover",
           "run_sections", "script_main", "write_report"]
