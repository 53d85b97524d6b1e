"""What a fresh CLI process sets up before its numerics load (issue 14: the cost of a fresh process).

Truth: ``import bifurc`` must load no numpy and still give the same public objects as their
submodules (identity); the CLI's process runs OpenBLAS single-threaded unless the user chose
otherwise (read back from the environment and the process's threads, Linux); the printed values
of a cycle continuation are the same, bit for bit, as those of the same run with OpenBLAS's own
threading (the settings are about start-up cost, not about the answer); ``python -m bifurc``
prints what main prints and ends with its status (atexit handlers run, threads waited for).
"""
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from bifurc.cli import main as cli_main

ROOT = Path(__file__).resolve().parents[2]
LINUX = sys.platform.startswith("linux")


def _py(code, **env_extra):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    env.pop("OPENBLAS_NUM_THREADS", None)
    env.update(env_extra)
    r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr[-3000:]
    return r.stdout


def _bifurc(*argv, **env_extra):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    env.update(env_extra)
    return subprocess.run([sys.executable, "-m", "bifurc", *argv], env=env, capture_output=True, text=True, cwd=ROOT)


def test_import_bifurc_loads_no_numpy_and_keeps_the_public_names():
    out = _py("import sys, bifurc; print('numpy' in sys.modules); "
              "from bifurc.model import Model, load_model, available_models, Parameter, DomainConstraint; "
              "from bifurc.integrate import integrate; "
              "print(bifurc.Model is Model, bifurc.load_model is load_model, bifurc.Parameter is Parameter, "
              "bifurc.available_models is available_models, bifurc.DomainConstraint is DomainConstraint, "
              "bifurc.integrate is integrate, callable(bifurc.integrate))").split()
    assert out == ["False"] + ["True"] * 7


@pytest.mark.skipif(not LINUX, reason="threads counted in /proc/self/task")
def test_cli_process_runs_openblas_single_threaded_unless_the_user_chose():
    code = ("import os, sys, io, contextlib\nfrom bifurc.cli.main import main\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n    rc = main(['models'])\nimport numpy\n"
            "print(rc, os.environ.get('OPENBLAS_NUM_THREADS'), len(os.listdir('/proc/self/task')), "
            "'numpy' in sys.modules)")
    rc, value, threads, loaded = _py(code).split()
    assert (rc, value, threads, loaded) == ("0", "1", "1", "True")
    _, value, _, _ = _py(code, OPENBLAS_NUM_THREADS="2").split()
    assert value == "2"  # the user's setting wins


def test_setup_process_leaves_a_loaded_numpy_alone(monkeypatch):
    import numpy  # noqa: F401  (loaded, as in any Python session that calls the CLI's main)
    monkeypatch.delenv("OPENBLAS_NUM_THREADS", raising=False)
    assert cli_main.setup_process() is False
    assert "OPENBLAS_NUM_THREADS" not in os.environ


def _values(doc):
    if isinstance(doc, dict):
        return {k: _values(v) for k, v in doc.items() if k not in ("wall_s", "timings", "time_s", "cpu_s")}
    if isinstance(doc, list):
        return [_values(v) for v in doc]
    return doc


def test_cycle_continuation_prints_the_same_values_with_openblas_threads():
    """``python -m bifurc`` (OpenBLAS on one thread, the process ended by end_process) prints the
    values of the same run with OpenBLAS's own threads, ended by the interpreter."""
    argv = ("continue capsule --cycle --set eta_in=5.5,gamma=1.2,k_e=1 --vary eta_in --range 5.5:5.6 "
            "--from-integration 500 --json").split()
    r = _bifurc(*argv)
    assert r.returncode == 0, r.stderr
    single = json.loads(r.stdout)
    threaded = json.loads(_py(f"import sys; from bifurc.cli.main import main; sys.exit(main({argv!r}))",
                              OPENBLAS_NUM_THREADS="4"))
    assert len(single["branches"][0]["points"]) > 3
    assert _values(single) == _values(threaded)


def test_cycle_json_without_out_is_that_of_the_run_that_saves_the_orbit_profiles(tmp_path, capsys):
    """Without --out the orbit profiles (drawn and saved only) are not computed: the printed document is
    the same as that of the run with --out, whose saved branch holds a profile for every point."""
    from bifurc.cli.main import main
    from bifurc.io import load_diagram
    argv = ["continue", "brusselator", "--cycle", "--set", "A=1,B=2.1", "--vary", "B", "--range", "2.1:2.3",
            "--from-integration", "200", "--json"]
    assert main(argv) == 0
    plain = json.loads(capsys.readouterr().out)
    assert main(argv + ["--out", str(tmp_path / "o")]) == 0
    saved = json.loads(capsys.readouterr().out)
    saved.pop("files")
    assert len(plain["branches"][0]["points"]) > 3
    assert _values(plain) == _values(saved)
    cyc = load_diagram(tmp_path / "o").branches[0]
    assert cyc.meta["profile_x"].shape == (len(cyc), len(cyc.meta["profile_phase"]), 2)
    assert np.all(np.isfinite(cyc.meta["profile_x"]))


def test_python_m_bifurc_ends_with_main_s_status_and_its_whole_output(capsys):
    """``python -m bifurc`` ends the process without the interpreter's teardown (cli.main.end_process):
    its stdout is the whole of what main prints in process, its status main's."""
    from bifurc.cli.main import main
    assert main(["models"]) == 0
    want = capsys.readouterr().out
    r = _bifurc("models")
    assert (r.returncode, r.stdout) == (0, want)
    r = _bifurc("continue", "nosuchmodel", "--vary", "x", "--range", "0:1")
    assert r.returncode == 2 and "unknown model 'nosuchmodel'" in r.stderr
    r = _bifurc("--version")
    assert r.returncode == 0 and r.stdout.startswith("bifurc ")


def test_end_process_runs_atexit_handlers_and_waits_for_threads():
    code = ("import atexit, sys, threading, time\n"
            "atexit.register(lambda: print('atexit ran', flush=True))\n"
            "if sys.argv[1] == 'thread':\n"
            "    threading.Thread(target=lambda: (time.sleep(0.2), print('thread done', flush=True))).start()\n"
            "from bifurc.cli.main import end_process\n"
            "print('before', end='')\n"  # unflushed: end_process must flush it
            "end_process(3)\n")
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    for mode, want in (("plain", "beforeatexit ran\n"), ("thread", "beforethread done\natexit ran\n")):
        r = subprocess.run([sys.executable, "-c", code, mode], env=env, capture_output=True, text=True, cwd=ROOT)
        assert (r.returncode, r.stdout) == (3, want), r.stderr


def test_the_program_raises_the_gc_threshold_and_main_leaves_it():
    """``run`` (the program) raises the collector's first threshold; ``main`` (Python callers) does not."""
    import gc
    code = ("import atexit, gc, sys\nfrom bifurc.cli import main as m\n"
            "atexit.register(lambda: print(gc.get_threshold()[0], gc.isenabled()))\n"
            "sys.argv = ['bifurc', 'models']\nm.run()\n")
    threshold, enabled = _py(code).split()[-2:]
    assert (int(threshold), enabled) == (cli_main.GC_THRESHOLD0, "True")
    before = gc.get_threshold()
    import contextlib, io
    with contextlib.redirect_stdout(io.StringIO()):
        assert cli_main.main(["models"]) == 0
    assert gc.get_threshold() == before
