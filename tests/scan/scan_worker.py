"""A phase diagram run in its own process (killed midway by test_phase_diagram, then resumed)."""
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from bifurc.scan.executors import SerialExecutor
from bifurc.scan.phase_diagram import phase_diagram

from diagram_case import CASE, options  # noqa: E402

if __name__ == "__main__":
    out, resume = sys.argv[1], sys.argv[2] == "resume"
    pd = phase_diagram(*CASE, options=options(), executor=SerialExecutor(), out=out, resume=resume)
    print(json.dumps({"status": pd.status, "computed": pd.computed, "cells": len(pd.cells)}))
