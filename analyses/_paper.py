"""Shared helpers of the paper's figure scripts (analyses/fig*.py): output folder, timing, the record
of paper values against computed ones (collected by analyses/paper.py into results.json)."""
from __future__ import annotations

import json
import os
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))  # run from a checkout without installing

OUT = Path(os.environ.get("BIFURC_PAPER_OUT", HERE / "out"))
QUICK = "--quick" in sys.argv or os.environ.get("BIFURC_PAPER_QUICK") == "1"


class Figure:
    """One figure's run: ``rec(...)`` records a paper value next to the computed one; ``done()`` writes
    ``out/figNN.json`` and prints the time."""

    def __init__(self, name: str, title: str):
        self.name, self.title = name, title
        self.rows = []
        self.t0 = time.perf_counter()
        OUT.mkdir(parents=True, exist_ok=True)
        print(f"[{name}] {title}" + (" (quick)" if QUICK else ""), flush=True)

    def path(self, suffix: str) -> Path:
        return OUT / f"{self.name}{suffix}"

    def rec(self, quantity, paper, computed, method, note=""):
        diff = None
        if isinstance(paper, (int, float)) and isinstance(computed, (int, float)):
            diff = computed - paper
        row = {"figure": self.name, "quantity": quantity, "paper": paper, "computed": computed,
               "method": method, "difference": diff, "note": note}
        self.rows.append(row)
        c = f"{computed:.6g}" if isinstance(computed, float) else computed
        d = "" if diff is None else f"  (diff {diff:+.3g})"
        print(f"  {quantity}: paper {paper}, computed {c}{d}  [{method}]" + (f"  {note}" if note else ""),
              flush=True)
        return row

    def done(self):
        secs = time.perf_counter() - self.t0
        self.path(".json").write_text(json.dumps({"figure": self.name, "title": self.title, "seconds": secs,
                                                  "quick": QUICK, "rows": self.rows}, indent=1, default=str))
        print(f"[{self.name}] done in {secs:.1f} s", flush=True)
        return secs
