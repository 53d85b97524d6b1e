"""A phase diagram run in its own process (killed midway by test_phase_diagram, then resumed)."""
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from bifurc.scan.executors import SerialExecutor
from bifurc.scan.phase_diagram import phase_diagram

from diagram_case import CASE, options  # noqa: E402

def _slow_curves():
    """Every step of a two-parameter curve takes 0.2 s more (so that the test can kill the run mid-curve)."""
    import time

    import bifurc.continuation.engine as engine
    from bifurc.continuation.curves import CurveProblem
    advance = engine._Walker.advance

    def slow(self, walk, counters):
        if isinstance(self.p, CurveProblem):
            time.sleep(0.2)
        return advance(self, walk, counters)

    engine._Walker.advance = slow


if __name__ == "__main__":
    out, resume = sys.argv[1], sys.argv[2] == "resume"
    if sys.argv[2] == "slow-curves":
        _slow_curves()
    pd = phase_diagram(*CASE, options=options(), executor=SerialExecutor(), out=out, resume=resume)
    print(json.dumps({"status": pd.status, "computed": pd.computed, "cells": len(pd.cells)}))
