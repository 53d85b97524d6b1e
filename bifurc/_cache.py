"""Where bifurc caches what it generates: :func:`cache_dir` (re-exported by :mod:`bifurc.model.codegen`).

Its own module, without numpy, so that the CLI can find the cache before anything numerical
loads (:mod:`bifurc.cli.dataclass_code`).
"""
from __future__ import annotations

import os
from pathlib import Path

__all__ = ["cache_dir"]


def cache_dir() -> Path:
    """Directory of generated code (``$BIFURC_CACHE`` or ``~/.cache/bifurc``), made if missing."""
    d = Path(os.environ.get("BIFURC_CACHE", Path.home() / ".cache" / "bifurc"))
    d.mkdir(parents=True, exist_ok=True)
    return d
