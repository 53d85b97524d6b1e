"""The CLI meets a closed stdout pipe (``bifurc ... | head``) and ``bifurc models --json``.

Truth: a pipe whose read end is closed before the child starts (so every write into it fails,
deterministically) must end ``python -m bifurc`` with CPython's status for an unflushable stdout,
120, and no traceback, whether stdout is buffered or not (``PYTHONUNBUFFERED`` makes the first
print raise); ``models --json`` must be a JSON document listing the same models, kinds, states and
parameters as the loaded models themselves.
"""
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import bifurc
from bifurc.run import available_models

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("unbuffered", ["1", ""])
def test_closed_stdout_pipe_ends_with_status_120_and_no_traceback(unbuffered):
    r, w = os.pipe()
    os.close(r)  # no reader: every write into w fails with EPIPE
    env = dict(os.environ, PYTHONPATH=str(ROOT), PYTHONUNBUFFERED=unbuffered)
    try:
        p = subprocess.run([sys.executable, "-m", "bifurc", "models"], stdout=w, stderr=subprocess.PIPE,
                           env=env, cwd=ROOT, text=True, timeout=120)
    finally:
        os.close(w)
    assert "Traceback" not in p.stderr and "BrokenPipe" not in p.stderr, p.stderr
    assert p.returncode == 120, (p.returncode, p.stderr)


def test_models_json_lists_every_model_as_loaded(capsys):
    from bifurc.cli.main import main
    assert main(["models", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert [d["name"] for d in doc] == list(available_models())
    for d in doc:
        m = bifurc.load_model(d["name"])
        assert (d["kind"], d["states"], d["params"]) == (m.kind, list(m.state_names), list(m.param_names))
        assert d["description"] == m.description
