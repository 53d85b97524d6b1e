"""Property-based tests of the command line, in process: random and hostile argument lists end
with exit status 2 (a usage error or a refused value, with a one-line message), or a normal
exit; never a traceback, never a hang, never a file outside the output folder."""
import os

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bifurc.cli.main import main

from fuzz.hostile import HOSTILE, hostile_text

SETTINGS = settings(max_examples=40, deadline=5000, database=None,
                    suppress_health_check=[HealthCheck.function_scoped_fixture])
COMMANDS = ["models", "integrate", "continue", "cycle", "return-map", "bench"]
MODELS = ["capsule", "vanderpol", "lorenz", "nonexistent", "../../etc/passwd", "x.toml", "models.py", "_private"]
# Options with hostile values; anything that would start real work is kept short (--T 0.5 etc.).
FLAGS = ["--set", "--x0", "--T", "--tol", "--rtol", "--method", "--h", "--vary", "--range", "--start",
         "--section", "--coord", "--n", "--winding", "--period", "--guess", "--segments", "--only",
         "--ds", "--max-points", "--lo", "--transient", "--trajectories", "--curve", "--second"]


def _run(argv, capsys):
    try:
        rc = main(list(argv))
    except SystemExit as exc:  # argparse: usage errors exit 2, --help exits 0
        rc = exc.code
    out, err = capsys.readouterr()
    assert "Traceback" not in out + err
    return rc, out, err


def _files(root):
    return {os.path.relpath(os.path.join(d, f), root) for d, _, fs in os.walk(root) for f in fs}


@pytest.fixture
def sandbox(tmp_path, monkeypatch):
    """cwd = tmp/cwd (must stay empty), output folder tmp/out; returns a checker."""
    cwd, out = tmp_path / "cwd", tmp_path / "out"
    cwd.mkdir()
    monkeypatch.chdir(cwd)

    def check():
        stray = [f for f in _files(tmp_path) if not f.startswith("out" + os.sep)]
        assert not stray, f"files written outside the output folder: {stray}"
    return str(out), check


@SETTINGS
@given(st.lists(hostile_text, max_size=6))
def test_random_argv(sandbox, capsys, argv):
    out, check = sandbox
    rc, _, err = _run(argv, capsys)
    assert rc in (0, 2), (argv, rc, err)
    if rc == 2:
        assert err.strip(), "an error exit must say why"
    check()


@SETTINGS
@given(cmd=st.sampled_from(COMMANDS), model=st.sampled_from(MODELS),
       opts=st.lists(st.tuples(st.sampled_from(FLAGS), hostile_text), min_size=1, max_size=4))
def test_subcommand_with_hostile_options(sandbox, capsys, cmd, model, opts):
    out, check = sandbox
    argv = [cmd] + ([] if cmd in ("models", "bench") else [model])
    for flag, value in opts:
        argv += [flag, value]
    if cmd in ("continue", "return-map", "bench"):
        argv += ["--out", out]
    if cmd == "bench":
        argv += ["--list"]  # never start the benchmarks themselves
    rc, _, err = _run(argv, capsys)
    assert rc in (0, 1, 2), (argv, rc, err)
    check()


def _finite_number(text):
    try:
        return abs(float(text)) < float("inf")
    except ValueError:
        return False


@pytest.mark.parametrize("flag, text", [(f, t) for f in ("--set", "--x0", "--T", "--method") for t in HOSTILE
                                        if f == "--method" or not _finite_number(t)])
def test_integrate_rejects_hostile_values(sandbox, capsys, text, flag):
    """Every value in the list that Python's float() does not read as a finite number is invalid
    for these flags ("١٢٣" and "1_000" are numbers to float(), hence to bifurc): exit 2, a message."""
    out, check = sandbox
    value = {"--set": f"gamma={text}", "--x0": f"0.3,0,{text}"}.get(flag, text)
    rc, _, err = _run(["integrate", "capsule", "--T", "0.5", flag, value], capsys)
    assert rc == 2, (flag, value, err)
    assert "error" in err
    check()


def test_section_hostile_values_cli(sandbox, capsys):
    out, check = sandbox
    for text in HOSTILE[:20]:
        rc, _, err = _run(["return-map", "capsule", "--section", text, "--coord", "alpha", "--n", "2",
                           "--out", out], capsys)
        assert rc == 2, (text, err)
    check()
