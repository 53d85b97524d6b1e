"""A run interrupted while tracing a boundary curve resumes that curve from its last point.

Truth: the uninterrupted run (its curve points, to the last digit), and the
engine's step count, which shows the resumed curve was not traced again from
its start.
"""
import sys
from pathlib import Path

import pytest

import bifurc.continuation.engine as engine
from bifurc.continuation.curves import CurveProblem
from bifurc.scan.executors import SerialExecutor
from bifurc.scan.phase_diagram import phase_diagram

sys.path.insert(0, str(Path(__file__).parent))
from diagram_case import CASE, options  # noqa: E402


def _counting(monkeypatch, stop_after=None):
    """Count the curve continuation's steps; raise KeyboardInterrupt at step ``stop_after`` (Ctrl-C)."""
    calls = []
    advance = engine._Walker.advance

    def wrapped(self, walk, counters):
        if isinstance(self.p, CurveProblem):
            calls.append(1)
            if stop_after is not None and len(calls) == stop_after:
                raise KeyboardInterrupt("test")
        return advance(self, walk, counters)

    monkeypatch.setattr(engine._Walker, "advance", wrapped)
    return calls


def _curves(pd):
    return [(b["type"], b["between"], b["points"]) for b in pd.boundaries]


def test_interrupted_trace_resumes_its_curve(tmp_path, monkeypatch):
    ref_calls = _counting(monkeypatch)
    ref = phase_diagram(*CASE, options=options(), executor=SerialExecutor(), out=tmp_path / "ref")
    assert ref.status == "complete" and any(b["type"] == "HB" for b in ref.boundaries)
    n_ref = len(ref_calls)
    assert n_ref > 12
    monkeypatch.undo()
    _counting(monkeypatch, stop_after=n_ref // 2)
    cut = phase_diagram(*CASE, options=options(), executor=SerialExecutor(), out=tmp_path / "run")
    assert cut.status == "interrupted" and "tracing" in cut.message
    assert list((tmp_path / "run" / "curves").glob("*.ckpt")), "no curve checkpoint was written"
    monkeypatch.undo()
    res_calls = _counting(monkeypatch)
    again = phase_diagram(*CASE, options=options(), executor=SerialExecutor(), out=tmp_path / "run", resume=True)
    assert again.status == "complete" and again.computed == 0
    assert _curves(again) == _curves(ref)
    # the resumed curve went on from its checkpoint: about half the steps, not all of them again
    assert len(res_calls) <= n_ref - n_ref // 2 + 2
    # and a second resume takes everything from the store
    monkeypatch.undo()
    none = _counting(monkeypatch)
    final = phase_diagram(*CASE, options=options(), executor=SerialExecutor(), out=tmp_path / "run", resume=True)
    assert _curves(final) == _curves(ref) and not none


def test_a_run_without_a_store_traces_the_same_curves(tmp_path):
    with_store = phase_diagram(*CASE, options=options(), executor=SerialExecutor(), out=tmp_path / "s")
    without = phase_diagram(*CASE, options=options(), executor=SerialExecutor())
    assert _curves(with_store) == _curves(without)
