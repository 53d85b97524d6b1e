"""Work-precision diagrams (run time against error, log-log) as PNG files."""
from __future__ import annotations

import math
from pathlib import Path

#: Errors below this are drawn at it (an exact match would not show on a log axis).
ERROR_FLOOR = 1e-22


def work_precision_plot(fig_data, path) -> Path:
    """Draw a :class:`~bifurc.bench.section.WorkPrecision` to ``path`` (PNG).

    Each series is one marker style, its points joined in the order given
    (e.g. tightening tolerance). Points with a non-finite or non-positive
    time are left out; errors below :data:`ERROR_FLOOR` are drawn at it.
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    markers = "osD^v<>phX*"
    fig, ax = plt.subplots(figsize=(7.5, 5))
    drawn = 0
    for i, (label, pts) in enumerate(fig_data.series.items()):
        xs, ys = [], []
        for t, e in pts:
            if not (math.isfinite(t) and t > 0 and math.isfinite(e)):
                continue
            xs.append(t)
            ys.append(max(e, ERROR_FLOOR))
        if not xs:
            continue
        ax.loglog(xs, ys, "-" + markers[i % len(markers)], color=f"C{i % 10}", ms=6, lw=1, label=label)
        drawn += 1
    ax.set_xlabel(fig_data.xlabel)
    ax.set_ylabel(fig_data.ylabel)
    ax.set_title(fig_data.title, fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    if drawn:
        ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
