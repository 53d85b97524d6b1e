"""The benchmark report: one Markdown file (``report.md``) and its PNG figures in one folder."""
from __future__ import annotations

import math
import os
import platform
import time
from pathlib import Path

from .plots import work_precision_plot


def _cell(v) -> str:
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        if math.isnan(v):
            return "-"
        if v == 0 or 1e-3 <= abs(v) < 1e5:
            return f"{v:.4g}"
        return f"{v:.3e}"
    return str(v).replace("|", "\\|").replace("\n", " ")


def machine() -> str:
    """CPU model and core count, Python and library versions (one line)."""
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as fh:
            cpu = next(ln.split(":", 1)[1].strip() for ln in fh if ln.startswith("model name"))
    except (OSError, StopIteration):
        pass
    vers = [f"Python {platform.python_version()}"]
    for mod in ("numpy", "scipy", "heyoka"):
        try:
            vers.append(f"{mod} {__import__(mod).__version__}")
        except ImportError:
            vers.append(f"{mod} missing")
    return f"{cpu}, {os.cpu_count()} cores; " + ", ".join(vers)


def section_markdown(sec, out_dir: Path) -> str:
    """Markdown of one section; draws its figures into ``out_dir``."""
    L = [f"## {sec.title}", "",
         f"*{sec.name or 'section'}: {sec.wall_s:.1f} s wall, {sec.cpu_s:.1f} s CPU (this process); "
         f"status: {sec.status}*", ""]
    for n in sec.notes:
        L += [n, ""]
    for t in sec.tables:
        L += [f"**{t.title}**", "", "| " + " | ".join(_cell(c) for c in t.columns) + " |",
              "|" + "---|" * len(t.columns)]
        L += ["| " + " | ".join(_cell(c) for c in r) + " |" for r in t.rows]
        L.append("")
        if t.note:
            L += [t.note, ""]
    for f in sec.figures:
        fname = f"{sec.name or 'section'}_{f.name}.png"
        work_precision_plot(f, out_dir / fname)
        L += [f"![{f.title}]({fname})", ""]
    return "\n".join(L)


def write_report(sections, out_dir, quick: bool, started: float | None = None, load_start=None) -> Path:
    """Write ``report.md`` and the PNGs of ``sections`` into ``out_dir`` (created).

    Parameters
    ----------
    sections : list of Section
    out_dir : path-like
        Every file written goes into this folder (figure names are checked
        to be plain file names).
    quick : bool
        Whether the sections ran in quick mode (said in the header).
    started : float, optional
        ``time.time()`` when the run began (header).
    load_start : tuple, optional
        ``os.getloadavg()`` at the start.

    Returns
    -------
    pathlib.Path
        The report's path.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    wall = sum(s.wall_s for s in sections)
    cpu = sum(s.cpu_s for s in sections)
    when = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime(started or time.time()))
    try:
        load_end = os.getloadavg()
    except OSError:  # pragma: no cover - not on Linux
        load_end = None
    fmt = lambda la: "-" if la is None else ", ".join(f"{x:.1f}" for x in la)  # noqa: E731
    L = ["# bifurc benchmark report", "",
         f"{'`--quick` run (smoke test: short spans, few repeats; ratios are noisy)' if quick else 'Full run'}"
         f", {when}. Machine: {machine()}.", "",
         f"Load average at start {fmt(load_start)}, at end {fmt(load_end)}; total {wall:.1f} s wall, "
         f"{cpu:.1f} s CPU of this process. Every speed figure is a ratio against a baseline timed in "
         f"the same run (column *vs baseline*); absolute times are for orientation only.", "",
         "| section | status | wall [s] | CPU [s] |", "|---|---|---|---|"]
    L += [f"| [{s.title}](#{_anchor(s.title)}) | {_cell(s.status)} | {s.wall_s:.1f} | {s.cpu_s:.1f} |"
          for s in sections]
    L.append("")
    for s in sections:
        L.append(section_markdown(s, out))
    path = out / "report.md"
    path.write_text("\n".join(L) + "\n", encoding="utf-8")
    return path


def _anchor(title: str) -> str:
    """GitHub's heading anchor: lower case, punctuation dropped, spaces to '-'."""
    return "".join(c for c in title.lower() if c.isalnum() or c in " -_").replace(" ", "-")
