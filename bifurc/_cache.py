"""Where bifurc caches what it generates: :func:`cache_dir` (re-exported by :mod:`bifurc.model.codegen`).

Its own module, without numpy, so that the CLI can find the cache before anything numerical
loads (:mod:`bifurc.cli.dataclass_code`).
"""
from __future__ import annotations

import os
from pathlib import Path

__all__ = ["cache_dir", "unwritable"]


def cache_dir(make: bool = True) -> Path:
    """Directory of generated code (``$BIFURC_CACHE`` or ``~/.cache/bifurc``), made if missing.

    An empty ``$BIFURC_CACHE`` counts as unset (not as the working directory, which ``Path("")``
    is). Raises :class:`bifurc.errors.CacheError` (an ``OSError``) naming the folder where it
    cannot be made: a path under a file, a read-only file system. ``make=False``: the path only
    (a reader that finds its file there needs no ``mkdir``, two system calls and an exception
    per file of a process's generated code; it makes the folder before it writes).
    """
    d = Path(os.environ.get("BIFURC_CACHE") or Path.home() / ".cache" / "bifurc")
    if not make:
        return d
    try:
        d.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise unwritable(d, exc) from None
    return d


def unwritable(directory, exc: OSError):
    """The :class:`~bifurc.errors.CacheError` for a cache ``directory`` that ``exc`` could not make or write."""
    from .errors import CacheError
    why = "it is not a folder" if isinstance(exc, (FileExistsError, NotADirectoryError)) else (exc.strerror or str(exc))
    return CacheError(f"cache folder {str(directory)!r} (BIFURC_CACHE) cannot be made or written: {why}; "
                      "set BIFURC_CACHE to a writable folder")
