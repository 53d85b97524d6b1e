"""Ctrl-C at a terminal signals the whole process group: the local pool's and the local dask cluster's
workers too. ``timeout -s INT 7 bifurc phase-diagram vesicle ... --out DIR`` (the default pool; the
signal while the boundaries were traced, the workers idle) printed a 'Traceback ... KeyboardInterrupt'
per worker on stderr, and with ``--workers 2`` every dask worker died with two tracebacks and dask's
'Worker process died unexpectedly'. Truth: what the process group's stderr holds after SIGINT, and
the time a task interrupted in a pool worker takes to end (the sleep it was asked for, 60 s, is not
waited out)."""
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

SCRIPT = r"""
import sys, time
from bifurc.scan.executors import make_executor
kind, busy = sys.argv[1], sys.argv[2] == "busy"
ex = make_executor(kind, workers=2)
try:
    print(sorted(r for _, r in ex.run(abs, [-1, -2, -3])), flush=True)
    if busy:
        print("ready", flush=True)
        list(ex.run(time.sleep, [60.0, 60.0]))
    else:
        print("ready", flush=True)
        time.sleep(60)
except KeyboardInterrupt:
    print("interrupted", flush=True)
finally:
    ex.close()
"""


def _ctrl_c(kind, busy, tmp_path):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(Path(__file__).parents[2])] + env.get("PYTHONPATH", "").split(os.pathsep))
    proc = subprocess.Popen([sys.executable, "-c", SCRIPT, kind, "busy" if busy else "idle"], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
                            cwd=tmp_path)
    lines = []
    for line in proc.stdout:
        lines.append(line)
        if line.strip() == "ready":
            break
    time.sleep(1.0)  # the workers idle (or inside their tasks)
    t0 = time.time()
    os.killpg(proc.pid, signal.SIGINT)  # what a terminal's Ctrl-C does
    out, err = proc.communicate(timeout=120)
    return "".join(lines) + out, err, proc.returncode, time.time() - t0


@pytest.mark.parametrize("busy", [False, True])
def test_ctrl_c_reaches_the_pool_workers_quietly(busy, tmp_path):
    out, err, rc, dt = _ctrl_c("process", busy, tmp_path)
    assert "[1, 2, 3]" in out and "interrupted" in out and rc == 0, (out, err)
    assert "Traceback" not in err and "KeyboardInterrupt" not in err, err
    assert dt < 30  # a task inside a worker is still stopped by Ctrl-C


def test_ctrl_c_leaves_the_local_dask_workers_alive_and_quiet(tmp_path):
    pytest.importorskip("distributed")
    out, err, rc, dt = _ctrl_c("dask", False, tmp_path)
    assert "[1, 2, 3]" in out and "interrupted" in out and rc == 0, (out, err)
    assert "Traceback" not in err and "died unexpectedly" not in err, err
