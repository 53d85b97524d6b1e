"""A disk cache of the code that :mod:`dataclasses` compiles, for the CLI's process.

Every ``@dataclass`` compiles its methods (``__init__``, ``__repr__``, ``__eq__``, ``__hash__`` and,
frozen, ``__setattr__``/``__delattr__``) from source text with :func:`exec` when its module is
imported: Python's bytecode cache (``.pyc``) does not keep them, so every process parses and
compiles them again. A cycle continuation from the CLI creates ~35 of bifurc's dataclasses
(~165 functions): parsing and compiling them was ~10% of the instructions of a whole
``bifurc continue --cycle`` process (issue 14; callgrind, 105 M of 1040 M), 0.5-1 ms a class.

:func:`install` (called by :func:`bifurc.cli.main.run`, the program, not by :func:`~bifurc.cli.main.main`,
which Python callers use) makes the ``exec`` that :mod:`dataclasses` calls look the compiled code
up by its source text in a file of the cache directory (``$BIFURC_CACHE``), and compile only
what is not there; what was compiled is written back when the process ends. The code object
is the one ``exec`` would compile from the same text (``compile(text, "<string>", "exec")``,
no inherited ``__future__`` flags, as ``dataclasses`` has none), so the classes are the same;
the file is per Python version (bytecode differs between versions). Only ``exec`` inside
:mod:`dataclasses` is affected, and only in a process that installed it.
"""
from __future__ import annotations

import builtins
import os
import sys

__all__ = ["install", "cache_file", "MAX_ENTRIES"]

#: Entries kept in the file at most: past this the file is rewritten with this process's entries
#: only (edits of the code base leave texts no class has any more).
MAX_ENTRIES = 4096

_STATE = {}


def cache_file(directory) -> str:
    """The cache file in ``directory`` for this Python (its implementation tag and exact version)."""
    return os.path.join(str(directory), f"dataclass_code_{sys.implementation.cache_tag}_{sys.hexversion:x}.marshal")


def _load(path) -> dict:
    """The cache ``{source text: code}`` in ``path``; empty where it is missing or unreadable."""
    import marshal
    try:
        with open(path, "rb") as fh:
            data = fh.read()  # marshal.load on a file reads it in small pieces: ~40x slower
        codes = marshal.loads(data)
    except (OSError, EOFError, ValueError, TypeError):
        return {}
    if not isinstance(codes, dict):
        return {}
    code_type = type(_load.__code__)
    return {k: v for k, v in codes.items() if isinstance(k, str) and isinstance(v, code_type)}


def install(directory=None) -> bool:
    """Let :mod:`dataclasses` take its compiled methods from the cache in ``directory`` (default:
    :func:`bifurc.model.codegen.cache_dir`, from :mod:`bifurc._cache`, which loads no numpy); return
    whether it was installed now.

    Idempotent; does nothing where ``dataclasses`` has a module-level ``exec`` already (another
    tool's hook) or where the directory cannot be made.
    """
    import dataclasses
    if _STATE or "exec" in vars(dataclasses):
        return False
    if directory is None:
        from .._cache import cache_dir
        try:
            directory = cache_dir()
        except OSError:
            return False
    path = cache_file(directory)
    codes, used = _load(path), {}
    _STATE.update(path=path, codes=codes, used=used, new=0)

    def exec(source, globals=None, locals=None, /):  # noqa: A001  (dataclasses' name for it)
        """:func:`builtins.exec`, with a source text's code taken from (or added to) the cache."""
        if isinstance(source, str):
            code = codes.get(source)
            if code is None:
                code = compile(source, "<string>", "exec", dont_inherit=True)
                codes[source] = code
                _STATE["new"] += 1
            used[source] = code
            source = code
        return builtins.exec(source, globals, locals)

    dataclasses.exec = exec
    import atexit
    atexit.register(_save)
    return True


def _save():
    """Write the cache back if this process compiled anything (atomically: a temporary file, then
    a rename, so that a concurrent process reads the old file or the new one)."""
    if not _STATE.get("new"):
        return
    import marshal
    codes = _STATE["codes"] if len(_STATE["codes"]) <= MAX_ENTRIES else _STATE["used"]
    path = _STATE["path"]
    tmp = f"{path}.{os.getpid()}.tmp"
    try:
        with open(tmp, "wb") as fh:
            fh.write(marshal.dumps(codes))
        os.replace(tmp, path)
    except OSError:  # a cache only: a read-only or full disk costs the next process the compile
        try:
            os.unlink(tmp)
        except OSError:
            pass
    _STATE["new"] = 0
