"""Append-only results of a scan on disk: every finished cell survives an interruption.

A run directory holds

- ``run.json``: what the run computes (model, fixed parameters, axes, lattice,
  classifier options): a resumed run must match it exactly, else it is
  refused naming the differences;
- ``cells.jsonl``: one JSON object per computed point, appended and flushed
  (``fsync``) as each finishes: ``{"key": [i, j], "params": {...}, "label":
  ..., "evidence": {...}}``;
- ``boundaries.jsonl``: one JSON object per traced (or sampled) boundary.

A process killed while writing leaves at most a truncated last line, which
:meth:`Store.load` skips (and the point is computed again). Nothing is ever
rewritten in place.

Every file is strict JSON (RFC 8259 has no NaN or Infinity, and readers such
as ``jq`` or JavaScript reject Python's ``NaN`` tokens): a non-finite float
is written as the string ``"NaN"``, ``"Infinity"`` or ``"-Infinity"`` and read
back as that float.
"""
from __future__ import annotations

import json
import os
from pathlib import Path

__all__ = ["Store", "RunMismatch", "RunExists"]


class RunMismatch(ValueError):
    """A resumed run asks for something other than what the directory holds."""


class RunExists(ValueError):
    """The directory already holds a run and resume was not asked for."""


def _diff(saved, given, where=""):
    out = []
    if isinstance(saved, dict) and isinstance(given, dict):
        for k in sorted(set(saved) | set(given)):
            if k not in saved or k not in given:
                out.append(f"{where}{k}: {'missing' if k not in saved else saved[k]!r} -> "
                           f"{'missing' if k not in given else given[k]!r}")
            else:
                out.extend(_diff(saved[k], given[k], f"{where}{k}."))
    elif saved != given:
        out.append(f"{where.rstrip('.')}: saved {saved!r}, asked {given!r}")
    return out


#: Non-finite floats as strings (strict JSON), and back.
_NONFINITE = {"NaN": float("nan"), "Infinity": float("inf"), "-Infinity": float("-inf")}


def _encode(obj):
    """``obj`` with every non-finite float replaced by its string (dicts, lists, tuples walked)."""
    if isinstance(obj, float):
        if obj != obj:
            return "NaN"
        if obj in (float("inf"), float("-inf")):
            return "Infinity" if obj > 0 else "-Infinity"
        return obj
    if isinstance(obj, dict):
        return {k: _encode(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_encode(v) for v in obj]
    return obj


def _decode(obj):
    """Inverse of :func:`_encode` on parsed JSON."""
    if isinstance(obj, str):
        return _NONFINITE.get(obj, obj)
    if isinstance(obj, dict):
        return {k: _decode(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_decode(v) for v in obj]
    return obj


def _dumps(obj, **kw) -> str:
    """Strict JSON of ``obj`` (numpy scalars as floats, non-finite floats as strings)."""
    plain = json.loads(json.dumps(obj, default=float))  # numpy scalars and the like -> Python floats
    return json.dumps(_encode(plain), allow_nan=False, **kw)


def _loads(text: str):
    """Parse strict JSON (Python's NaN tokens of older files accepted as well) and decode."""
    return _decode(json.loads(text))


def _jsonable(obj):
    return json.loads(_dumps(obj))


class Store:
    """The results directory of one scan.

    Parameters
    ----------
    path : str or Path
        Directory (created).
    spec : dict
        JSON-ready description of the run (written to ``run.json``).
    resume : bool
        Keep what ``path`` holds (it must describe the same ``spec``); without
        it an existing ``cells.jsonl`` is an error, :class:`RunExists` (never
        silently overwritten).
    """

    def __init__(self, path, spec: dict, resume: bool = False):
        self.path = Path(path)
        self.path.mkdir(parents=True, exist_ok=True)
        self.spec = _jsonable(spec)
        run, cells = self.path / "run.json", self.path / "cells.jsonl"
        if cells.exists() and not resume:
            raise RunExists(f"{self.path} already holds a run (cells.jsonl); pass resume=True "
                                  "(--resume) to continue it, or choose another directory")
        if resume and run.exists():
            # both sides encoded (an older run.json's NaN tokens too), so NaN == NaN compares equal
            diffs = _diff(_encode(json.loads(run.read_text())), self.spec)
            if diffs:
                raise RunMismatch(f"{self.path} holds a different run; differences: " + "; ".join(diffs))
        else:
            tmp = run.with_suffix(".tmp")
            tmp.write_text(json.dumps(self.spec, indent=1, sort_keys=True, allow_nan=False))
            os.replace(tmp, run)

    # -- reading -------------------------------------------------------------
    def _lines(self, name):
        p = self.path / name
        if not p.exists():
            return []
        out = []
        with open(p) as fh:
            for line in fh:
                try:
                    out.append(_loads(line))
                except json.JSONDecodeError:  # a line cut short by a kill: computed again
                    continue
        return out

    def load(self) -> dict:
        """Every finished point: ``(i, j) -> record`` (the last record of a key wins)."""
        return {tuple(r["key"]): r for r in self._lines("cells.jsonl")}

    def boundaries(self) -> list:
        return self._lines("boundaries.jsonl")

    # -- appending -----------------------------------------------------------
    def _append(self, name, record):
        line = _dumps(record, sort_keys=True) + "\n"
        with open(self.path / name, "a") as fh:
            fh.write(line)
            fh.flush()
            os.fsync(fh.fileno())

    def add(self, record: dict) -> None:
        """Append one finished point (``key``, ``params``, ``label``, ``evidence``)."""
        self._append("cells.jsonl", record)

    def add_boundary(self, record: dict) -> None:
        """Append one boundary (``type``, ``between``, ``points``, ...)."""
        self._append("boundaries.jsonl", record)
