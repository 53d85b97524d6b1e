"""The cache folder ($BIFURC_CACHE) where it cannot be made or written: a clear error naming it
(exit 2 from the CLI), not a traceback; an empty $BIFURC_CACHE counts as unset.

Truth: the folder named in the environment, the exit statuses the README documents (2: bad input).
"""
import os
import subprocess
import sys
from pathlib import Path

import pytest

from bifurc._cache import cache_dir
from bifurc.cli.main import main
from bifurc.errors import CacheError

ROOT = Path(__file__).resolve().parents[2]

CUSP = """name = "cusp_cache_folder"
kind = "flow"
[states]
x = 1.0
[parameters]
b1 = 0.0
b2 = 1.0
[equations]
x = "b1 + b2*x - x**3"
"""


def test_a_cache_path_that_is_a_file_is_named(tmp_path, monkeypatch):
    f = tmp_path / "not-a-folder"
    f.write_text("x")
    monkeypatch.setenv("BIFURC_CACHE", str(f))
    with pytest.raises(CacheError, match="not-a-folder.*not a folder.*BIFURC_CACHE"):
        cache_dir()
    monkeypatch.setenv("BIFURC_CACHE", str(f / "sub"))
    with pytest.raises(OSError, match="sub"):  # a CacheError is an OSError (dataclass_code.install skips it)
        cache_dir()


def test_the_cli_exits_2_naming_an_unusable_cache_folder(tmp_path):
    """In a fresh process (the program, with its dataclass cache, which must skip the folder too)."""
    f = tmp_path / "cachefile"
    f.write_text("x")
    model = tmp_path / "cusp.toml"
    model.write_text(CUSP)
    env = dict(os.environ, BIFURC_CACHE=str(f), PYTHONPATH=str(ROOT))
    r = subprocess.run([sys.executable, "-m", "bifurc", "continue", str(model), "--vary", "b1", "--range", "-1:1",
                        "--no-progress"], capture_output=True, text=True, env=env, timeout=300)
    assert r.returncode == 2, r.stderr
    assert "Traceback" not in r.stderr and str(f) in r.stderr and "BIFURC_CACHE" in r.stderr


def test_a_read_only_cache_folder_is_named(tmp_path, monkeypatch, capsys):
    """Writing a generated module fails (as in a read-only folder; simulated, since root may write
    anywhere): the CLI says which folder, exit 2."""
    import tempfile
    monkeypatch.setenv("BIFURC_CACHE", str(tmp_path / "ro"))

    def refuse(*a, **k):
        raise PermissionError(13, "Permission denied")
    monkeypatch.setattr(tempfile, "mkstemp", refuse)
    model = tmp_path / "cusp.toml"
    model.write_text(CUSP.replace("cusp_cache_folder", "cusp_cache_folder_ro"))
    assert main(["continue", str(model), "--vary", "b1", "--range", "-1:1", "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert str(tmp_path / "ro") in err and "Permission denied" in err


def test_an_empty_bifurc_cache_is_the_default_not_the_working_directory(tmp_path, monkeypatch):
    monkeypatch.setenv("BIFURC_CACHE", "")
    monkeypatch.setenv("HOME", str(tmp_path))
    monkeypatch.chdir(tmp_path)
    assert cache_dir() == tmp_path / ".cache" / "bifurc"


def test_a_reader_does_not_make_the_folder_a_writer_does(tmp_path, monkeypatch):
    """``cache_dir(make=False)`` names the folder without making it; the generated code's loader
    makes it only where it writes a file (a folder removed under a running process is made again)."""
    import shutil
    import bifurc
    d = tmp_path / "new" / "deeper"
    monkeypatch.setenv("BIFURC_CACHE", str(d))
    assert cache_dir(make=False) == d and not d.exists()
    model = tmp_path / "cusp.toml"
    model.write_text(CUSP.replace("cusp_cache_folder", "cusp_cache_folder_make"))
    m = bifurc.load_model(str(model))
    assert m.numeric.raw("f")([1.0], [0.5, 1.0]).tolist() == [0.5]  # b1 + b2 x - x^3 at x = 1
    assert any(p.name.endswith("_base.py") for p in d.iterdir())
    shutil.rmtree(d)
    d3 = m.numeric.raw("d3")  # not loaded yet: generated, and its folder made again
    assert d3([1.0], [0.5, 1.0]).ravel().tolist() == [-6.0]  # d^3/dx^3 (-x^3)
    assert any(p.name.endswith("_d3.py") for p in d.iterdir())
