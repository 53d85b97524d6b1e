"""The CLI's disk cache of dataclass methods (bifurc.cli.dataclass_code).

Truth: the standard library's own ``dataclasses``, in a process where nothing was installed, makes
the methods of the same class definition: the cached ones must be the same code (their marshal
bytes, which hold the bytecode, constants, names and line table) and behave the same (repr,
equality, hash, the frozen error), whether compiled in the process or read from the file a
previous process wrote; a damaged file is ignored and replaced; a Python caller of ``main`` gets
nothing installed, the program (``python -m bifurc``) does.
"""
import dataclasses
import json
import marshal
import os
import subprocess
import sys
from pathlib import Path

from bifurc.cli import dataclass_code, main as cli_main

ROOT = Path(__file__).resolve().parents[2]

#: One class of each kind of generated method: frozen (``__setattr__``/``__delattr__``, ``__hash__``),
#: defaults and a default factory (``__init__``), ``__repr__``, ``__eq__``, a ``__post_init__``.
CLASSES = '''
import dataclasses, typing
@dataclasses.dataclass(frozen=True)
class Options:
    tol: float = 1e-9
    names: tuple = ("a", "b")
    extra: frozenset = dataclasses.field(default_factory=frozenset)
    kind: typing.Optional[str] = None
    def __post_init__(self):
        if not self.tol > 0:
            raise ValueError(f"tol = {self.tol!r}")
@dataclasses.dataclass
class Result:
    x: list
    status: str = "ok"
    n: int = dataclasses.field(default=0, repr=False)
'''

#: Prints the methods' code (marshal bytes, hex) and what they do, as JSON.
REPORT = '''
import dataclasses, json, marshal
methods = {}
for cls in (Options, Result):
    for name in ("__init__", "__repr__", "__eq__", "__hash__", "__setattr__", "__delattr__"):
        fn = cls.__dict__.get(name)
        if fn is not None:
            methods[f"{cls.__name__}.{name}"] = marshal.dumps(fn.__code__).hex()
o = Options(2.0, extra=frozenset({"k"}))
try:
    o.tol = 3.0
    frozen = "assigned"
except dataclasses.FrozenInstanceError as exc:
    frozen = type(exc).__name__
try:
    Options(-1.0)
    post = "accepted"
except ValueError as exc:
    post = str(exc)
r = Result([1, 2], n=3)
print(json.dumps({"methods": methods, "repr": [repr(o), repr(r)], "eq": [o == Options(2.0, extra=frozenset({"k"})),
                  o == Options(), r == Result([1, 2], n=3)], "hash": hash(o) == hash(Options(2.0, extra=frozenset({"k"}))),
                  "frozen": frozen, "post": post, "result_hash": Result.__hash__ is None}))
'''


def _run(code, cache, **env):
    e = dict(os.environ, PYTHONPATH=str(ROOT), BIFURC_CACHE=str(cache))
    e.update(env)
    r = subprocess.run([sys.executable, "-c", code], env=e, capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr[-3000:]
    return r.stdout


def _stdlib(tmp_path):
    """The report of the classes made by the standard library alone (nothing installed)."""
    return json.loads(_run(CLASSES + REPORT, tmp_path / "unused"))


def _cached(cache, prelude=""):
    code = (prelude + "from bifurc.cli import dataclass_code as d\nprint(d.install(), flush=True)\n"
            + CLASSES + REPORT + "print(d._STATE.get('new', 0))\n")
    installed, report, new = _run(code, cache).splitlines()
    return installed, json.loads(report), int(new)


def test_cached_methods_are_the_standard_librarys_compiled_and_from_the_file(tmp_path):
    truth = _stdlib(tmp_path)
    assert len(truth["methods"]) == 9 and truth["frozen"] == "FrozenInstanceError"
    cache = tmp_path / "cache"
    installed, first, new = _cached(cache)  # compiles, writes the file at exit
    assert installed == "True" and new == 9
    assert first == truth
    path = Path(dataclass_code.cache_file(cache))
    assert path.is_file()
    installed, second, new = _cached(cache)  # everything read from the file: nothing compiled
    assert installed == "True" and new == 0
    assert second == truth


def test_a_damaged_cache_file_is_ignored_and_replaced(tmp_path):
    truth = _stdlib(tmp_path)
    cache = tmp_path / "cache"
    cache.mkdir()
    path = Path(dataclass_code.cache_file(cache))
    for junk in (b"", b"\x00garbage", marshal.dumps(["not", "a", "dict"]), marshal.dumps({"def f(): pass": 3})):
        path.write_bytes(junk)
        _, report, new = _cached(cache)
        assert report == truth and new == 9
        codes = marshal.loads(path.read_bytes())
        assert isinstance(codes, dict) and len(codes) == 9


def test_install_leaves_another_tools_exec_hook_alone(tmp_path):
    prelude = "import dataclasses, builtins\ndataclasses.exec = builtins.exec\n"
    installed, report, _ = _cached(tmp_path / "cache", prelude)
    assert installed == "False"
    assert report == _stdlib(tmp_path)
    assert not Path(dataclass_code.cache_file(tmp_path / "cache")).exists()


def test_the_program_installs_it_and_main_does_not(tmp_path, capsys):
    cache = tmp_path / "cache"
    env = dict(os.environ, PYTHONPATH=str(ROOT), BIFURC_CACHE=str(cache))
    r = subprocess.run([sys.executable, "-m", "bifurc", "models"], env=env, capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr[-3000:]
    codes = marshal.loads(Path(dataclass_code.cache_file(cache)).read_bytes())
    # the model's dataclasses (bifurc.model.model.Parameter: name, default, bounds, ...) were made
    assert any(src.startswith("def __create_fn__(") and "def __init__(self,name" in src for src in codes)
    assert cli_main.main(["models"]) == 0  # in this (pytest) process: nothing installed
    capsys.readouterr()
    assert "exec" not in vars(dataclasses)
