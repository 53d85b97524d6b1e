"""Phase diagrams: the quadtree, executors giving the same result, kill-and-resume, traced boundaries."""
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from bifurc.scan.executors import DaskExecutor, SerialExecutor
from bifurc.scan.grid import lattice_for, refine
from bifurc.scan.phase_diagram import PhaseDiagramOptions, phase_diagram
from bifurc.scan.store import RunExists, RunMismatch, Store

sys.path.insert(0, str(Path(__file__).parent))
from diagram_case import CASE, options  # noqa: E402

WORKER = str(Path(__file__).parent / "scan_worker.py")


def test_quadtree_refines_only_where_corners_disagree():
    lat = lattice_for((0, 1), (0, 1), 17, coarse=3)
    assert lat.n == 16 and lat.levels == 3
    truth = lambda k: "a" if lat.value(k)[0] < 0.3 else "b"  # a vertical line x = 0.3
    labels = {}
    while True:
        need = refine(lat, labels)
        if not need:
            break
        labels.update({k: truth(k) for k in need})
    xs = sorted({lat.value(k)[0] for k in labels})
    # the line is bracketed to the finest spacing, 1/16: 0.25 < 0.3 < 0.3125
    assert 0.25 in xs and 0.3125 in xs
    assert len(labels) < 17 * 17 / 2  # far fewer than the uniform grid
    # columns away from the line are only at the coarse spacing
    assert not any(abs(lat.value(k)[0] - 0.875) < 1e-12 for k in labels)


@pytest.fixture(scope="module")
def reference():
    """The uninterrupted serial run every other run is compared with."""
    return phase_diagram(*CASE, options=options(), executor=SerialExecutor())


def _hopf_check(pd):
    hb = [b for b in pd.boundaries if b["type"] == "HB"]
    assert hb and hb[0]["between"] == ["equilibrium", "periodic"]
    P = np.array(hb[0]["points"])
    assert len(P) > 5
    assert np.max(np.abs(P[:, 1] - (1 + P[:, 0] ** 2))) < 1e-8  # the closed-form Hopf curve
    # the traced curve spans the box in A, not just the neighbourhood of its start
    assert P[:, 0].min() < 0.7 and P[:, 0].max() > 1.3


def _cells(pd):
    return [(tuple(c["key"]), c["params"], c["label"]) for c in pd.cells]


def test_serial_and_dask_local_cluster_give_the_same_diagram(tmp_path, reference):
    pytest.importorskip("distributed")  # the test extra installs it
    serial = reference
    _hopf_check(serial)
    labels = {c["label"] for c in serial.cells}
    assert {"equilibrium", "periodic"} <= labels
    with DaskExecutor(workers=1, processes=False) as ex:
        dask = phase_diagram(*CASE, options=options(), executor=ex, out=tmp_path / "d")
    assert _cells(dask) == _cells(serial)
    assert [(b["type"], b["between"]) for b in dask.boundaries] == [(b["type"], b["between"]) for b in serial.boundaries]
    doc = dask.to_dict()
    assert doc["x"] == "A" and doc["y"] == "B" and {"params", "label", "evidence"} <= set(doc["cells"][0])
    json.dumps(doc)


def _start(out, mode):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(Path(__file__).parents[2])] + env.get("PYTHONPATH", "").split(os.pathsep))
    return subprocess.Popen([sys.executable, WORKER, str(out), mode], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM])
def test_killed_run_resumes_to_the_uninterrupted_result(tmp_path, sig, reference):
    out = tmp_path / "run"
    proc = _start(out, "fresh")
    cells = out / "cells.jsonl"
    t0 = time.time()
    while time.time() - t0 < 120:
        if cells.exists() and len(cells.read_text().splitlines()) >= 8:
            break
        if proc.poll() is not None:
            pytest.fail(f"the run ended before it could be killed: {proc.communicate()[1][-2000:]}")
        time.sleep(0.05)
    proc.send_signal(sig)
    proc.communicate(timeout=60)
    kept = len(cells.read_text().splitlines())
    assert kept >= 8
    ref = reference
    assert kept < len(ref.cells)
    res = _start(out, "resume")
    stdout, err = res.communicate(timeout=180)
    assert res.returncode == 0, err[-2000:]
    info = json.loads(stdout.strip().splitlines()[-1])
    assert info["status"] == "complete" and info["computed"] <= len(ref.cells) - kept + 1
    again = phase_diagram(*CASE, options=options(), executor=SerialExecutor(), out=out, resume=True)
    assert again.computed == 0  # everything is on disk now
    assert _cells(again) == _cells(ref)


def test_store_refuses_a_different_run_and_an_overwrite(tmp_path):
    phase_diagram(*CASE, options=options(resolution=3), executor=SerialExecutor(), out=tmp_path / "r")
    with pytest.raises(RunExists, match="resume"):
        phase_diagram(*CASE, options=options(resolution=3), executor=SerialExecutor(), out=tmp_path / "r")
    with pytest.raises(RunMismatch, match="levels"):
        phase_diagram(*CASE, options=options(resolution=5), executor=SerialExecutor(), out=tmp_path / "r",
                      resume=True)


def test_truncated_last_line_is_computed_again(tmp_path):
    s = Store(tmp_path, {"a": 1})
    s.add({"key": [0, 0], "label": "x"})
    with open(tmp_path / "cells.jsonl", "a") as fh:
        fh.write('{"key": [1, 0], "lab')
    assert list(Store(tmp_path, {"a": 1}, resume=True).load()) == [(0, 0)]


def test_bad_axes_are_refused():
    with pytest.raises(ValueError, match="not a parameter"):
        phase_diagram("brusselator", None, "A", (0, 1), "C", (0, 1), executor=SerialExecutor())
    with pytest.raises(ValueError, match="x_range"):
        phase_diagram("brusselator", None, "A", (1, 0), "B", (0, 1), executor=SerialExecutor())
    with pytest.raises(ValueError, match="names"):
        PhaseDiagramOptions(names="fancy")


def test_a_killed_dask_worker_loses_nothing(tmp_path, reference):
    """One of two LocalCluster workers is SIGKILLed midway: dask reruns its tasks elsewhere."""
    pytest.importorskip("distributed")
    import threading
    out = tmp_path / "k"
    killed = []
    with DaskExecutor(workers=2) as ex:
        pids = ex.client.run(os.getpid)

        def killer():
            cells = out / "cells.jsonl"
            t0 = time.time()
            while time.time() - t0 < 120:
                if cells.exists() and len(cells.read_text().splitlines()) >= 5:
                    pid = sorted(pids.values())[0]
                    os.kill(pid, signal.SIGKILL)
                    killed.append(pid)
                    return
                time.sleep(0.02)

        th = threading.Thread(target=killer)
        th.start()
        pd = phase_diagram(*CASE, options=options(), executor=ex, out=out)
        th.join()
    assert killed, "the run finished before a worker could be killed"
    assert pd.status == "complete"
    assert _cells(pd) == _cells(reference)


def test_resume_with_another_resolution_names_the_resolutions(tmp_path):
    """``bifurc phase-diagram vesicle ... --resolution 17 --out DIR --resume`` on a run made with
    ``--resolution 9`` said only 'differences: levels: saved 1, asked 2' (``levels``: no flag, no option
    of PhaseDiagramOptions); the message now gives both lattices as resolution and coarse. Truth: the
    saved run's lattice, 3 x 3 points (every one computed: its cells file holds 9)."""
    out = tmp_path / "run"
    first = phase_diagram(*CASE, options=options(resolution=3), executor=SerialExecutor(), out=out)
    assert first.status == "complete" and len((out / "cells.jsonl").read_text().splitlines()) == 3 * 3
    with pytest.raises(RunMismatch) as exc:
        phase_diagram(*CASE, options=options(resolution=5), executor=SerialExecutor(), out=out, resume=True)
    msg = str(exc.value)
    assert "levels: saved 0, asked 1" in msg
    assert "(the lattice: saved resolution 3, coarse 3 (--resolution, --coarse); asked resolution 5, coarse 3)" in msg
