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


def test_a_foreign_curve_checkpoint_is_replaced(tmp_path):
    """A checkpoint that belongs to another computation is discarded and the curve traced afresh."""
    ref = phase_diagram(*CASE, options=options(), executor=SerialExecutor(), out=tmp_path / "a")
    folder = tmp_path / "a" / "curves"
    cks = sorted(folder.glob("*.ckpt"))
    assert cks
    for f in cks:
        f.write_bytes(b"not a checkpoint")
    # drop the finished boundaries so that they are traced again over the spoiled checkpoints
    (tmp_path / "a" / "boundaries.jsonl").unlink()
    again = phase_diagram(*CASE, options=options(), executor=SerialExecutor(), out=tmp_path / "a", resume=True)
    assert _curves(again) == _curves(ref)


def test_sigkill_while_tracing_resumes_the_curve(tmp_path):
    """The process is SIGKILLed while it traces a curve (after its checkpoint holds some points)."""
    import os
    import pickle
    import signal
    import subprocess
    import time
    worker = str(Path(__file__).parent / "scan_worker.py")
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(Path(__file__).parents[2])] + env.get("PYTHONPATH", "").split(os.pathsep))
    out = tmp_path / "run"
    proc = subprocess.Popen([sys.executable, worker, str(out), "slow-curves"], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    t0 = time.time()
    held = 0
    while time.time() - t0 < 240 and held < 5:
        for f in (out / "curves").glob("*.ckpt") if (out / "curves").exists() else ():
            try:
                with open(f, "rb") as fh:
                    held = max(held, sum(len(w["points"]) for w in pickle.load(fh)["state"]["walks"]))
            except Exception:  # being replaced at this moment
                pass
        if proc.poll() is not None:
            pytest.fail(f"the run ended before it could be killed: {proc.communicate()[1][-2000:]}")
        time.sleep(0.1)
    proc.send_signal(signal.SIGKILL)
    proc.communicate(timeout=60)
    assert held >= 5
    assert not (out / "boundaries.jsonl").exists() or "HB" not in (out / "boundaries.jsonl").read_text()
    ref = phase_diagram(*CASE, options=options(), executor=SerialExecutor())
    again = phase_diagram(*CASE, options=options(), executor=SerialExecutor(), out=out, resume=True)
    assert again.status == "complete" and again.computed == 0
    assert _curves(again) == _curves(ref)


def test_ctrl_c_while_tracing_names_it(tmp_path, monkeypatch):
    """Ctrl-C raises ``KeyboardInterrupt()`` with no text: the message said 'interrupted () while tracing
    the boundaries'; it says what stopped the run, as the sampling's message does."""
    import bifurc.scan.boundaries as boundaries

    def ctrl_c(*args, **kwargs):
        raise KeyboardInterrupt()

    monkeypatch.setattr(boundaries, "boundaries", ctrl_c)
    cut = phase_diagram(*CASE, options=options(resolution=3), executor=SerialExecutor(), out=tmp_path / "run")
    assert cut.status == "interrupted"
    assert cut.message.startswith("interrupted (Ctrl-C) while tracing the boundaries; ")
    assert "()" not in cut.message
