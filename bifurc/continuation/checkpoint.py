"""Checkpoints of a continuation: its state on disk, to resume it in another process.

``continuation(problem, method, ContinuationOptions(..., checkpoint=CheckpointOptions(path, every=N)))``
writes the engine's state (:class:`~bifurc.continuation.state.ContinuationState`)
to ``path`` every ``N`` accepted points and when the run ends;
``continuation(problem, method, options, resume=path)`` (or
``CheckpointOptions(path, resume=True)``, which resumes when the file
exists) continues from it and gives the same points as a run that was never
stopped, provided the problem is built the same way (its adaptive data,
phase section or borders, is restored through ``ZeroProblem.set_state``).

A run stopped by KeyboardInterrupt or killed keeps its last checkpoint (a
state between two steps); the points computed after it are computed again,
identically, on resume.

File format (version :data:`FORMAT_VERSION`)
--------------------------------------------
A pickle (protocol 4) of one dict of plain data::

    {"format": "bifurc-continuation-checkpoint",
     "version": 1,
     "fingerprint": {"problem": "module.Class", "model": str or None, "kind": str,
                     "n": int, "param_name": str, "param_names": [str, ...],
                     "params": ndarray (the full parameter vector at the start),
                     "u0": ndarray (n,), "lam0": float,
                     "method": {"lam_weight": float},
                     "options": {field: value, ..., "newton": {field: value}}
                                (ContinuationOptions without its checkpoint)},
     "state": {"u0", "lam0", "plan", "starts", "walks", "problem_state",
               "accepted", "corrections", "rejected", "done"}}

where each walk is ``{"direction", "points", "s", "specials", "warnings",
"recovered", "h", "TP", "counts_ok", "status" (BranchStatus name or None),
"message"}``,
a point ``{"u", "lam", "F", "Ju", "Jlam", "tangent", "eigenvalues",
"extra"}`` and a special point ``{"kind", "u", "lam", "state", "params",
"index", "data"}`` (see :mod:`bifurc.continuation.state`). Only dicts,
lists, tuples, str, numbers, None and numeric numpy arrays occur; the file is
read with an unpickler that refuses every other class, so a checkpoint
cannot run code when it is loaded. Writes are atomic (a temporary file in
the same folder, then ``os.replace``): a killed run leaves the previous
checkpoint intact.

A checkpoint is refused (:class:`CheckpointMismatch`) for a problem, method
or options other than those of the run that wrote it.
"""
from __future__ import annotations

import os
import pickle
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from ..errors import BifurcError
from .state import ContinuationState, plain, state_from_data, state_to_data
from .._checks import is_integer

__all__ = ["CheckpointOptions", "CheckpointMismatch", "FORMAT_VERSION", "fingerprint", "save_checkpoint",
           "load_checkpoint"]

FORMAT = "bifurc-continuation-checkpoint"
#: version of the on-disk format (see the module docstring)
FORMAT_VERSION = 1


@dataclass(frozen=True)
class CheckpointOptions:
    """Where and how often a continuation writes its state (validated).

    Parameters
    ----------
    path : str or os.PathLike
        The checkpoint file (its folder must exist).
    every : int
        Write after every ``every`` accepted points (and when the run ends).
    resume : bool
        Resume from ``path`` when that file exists (else start afresh).
    """

    path: str
    every: int = 10
    resume: bool = False

    def __post_init__(self):
        if not isinstance(self.path, (str, os.PathLike)) or not str(self.path):
            raise ValueError(f"CheckpointOptions.path = {self.path!r}; expected a file path")
        object.__setattr__(self, "path", str(self.path))
        if not (is_integer(self.every) and self.every >= 1):
            raise ValueError(f"CheckpointOptions.every = {self.every!r}; expected an integer >= 1")
        if not isinstance(self.resume, bool):
            raise ValueError(f"CheckpointOptions.resume = {self.resume!r}; expected True or False")
        folder = Path(self.path).resolve().parent
        if not folder.is_dir():
            raise ValueError(f"CheckpointOptions.path = {self.path!r}: folder {str(folder)!r} does not exist")


class CheckpointMismatch(BifurcError, ValueError):
    """A checkpoint belongs to another problem, method or options, or is not a checkpoint."""


def _options_data(options) -> dict:
    d = asdict(options)
    d.pop("checkpoint", None)  # where the state is written is no part of the computation
    return d


def fingerprint(problem, method, options, u0, lam0) -> dict:
    """What identifies a run: problem class, model, size, parameters, start, method and options."""
    model = getattr(problem, "model", None)
    u0 = np.asarray(u0, float)
    return plain({"problem": f"{type(problem).__module__}.{type(problem).__qualname__}",
                  "model": getattr(model, "name", None), "kind": str(getattr(problem, "kind", "")),
                  "n": int(problem.n), "param_name": str(problem.param_name),
                  "param_names": [str(p) for p in problem.param_names],
                  "params": np.asarray(problem.params(u0, float(lam0)), float), "u0": u0, "lam0": float(lam0),
                  "method": asdict(method), "options": _options_data(options)}, "fingerprint")


def _differences(saved, given, where=""):
    """Paths at which two plain-data trees differ."""
    if isinstance(saved, dict) and isinstance(given, dict):
        out = []
        for k in sorted(set(saved) | set(given)):
            if k not in saved or k not in given:
                out.append(f"{where}{k}")
            else:
                out += _differences(saved[k], given[k], f"{where}{k}.")
        return out
    if isinstance(saved, np.ndarray) or isinstance(given, np.ndarray):
        a, b = np.asarray(saved), np.asarray(given)
        same = a.shape == b.shape and np.array_equal(a, b, equal_nan=a.dtype.kind in "fc" and b.dtype.kind in "fc")
        return [] if same else [where.rstrip(".")]
    if isinstance(saved, (list, tuple)) and isinstance(given, (list, tuple)):
        if len(saved) != len(given):
            return [where.rstrip(".")]
        return [d for i, (a, b) in enumerate(zip(saved, given)) for d in _differences(a, b, f"{where}{i}.")]
    return [] if saved == given else [where.rstrip(".")]


def _show(v):
    if isinstance(v, np.ndarray):
        return np.array2string(v, precision=10, threshold=8)
    return repr(v)


def save_checkpoint(path, problem, state: ContinuationState) -> None:
    """Write ``state`` of a continuation of ``problem`` to ``path`` atomically."""
    data = {"format": FORMAT, "version": FORMAT_VERSION,
            "fingerprint": fingerprint(problem, state.method, state.options, state.u0, state.lam0),
            "state": state_to_data(state)}
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        with open(tmp, "wb") as fh:
            pickle.dump(data, fh, protocol=4)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


class _PlainUnpickler(pickle.Unpickler):
    """Unpickles plain data only: numpy arrays and dtypes, complex; no other class."""

    _ALLOWED = {("numpy.core.multiarray", "_reconstruct"), ("numpy._core.multiarray", "_reconstruct"),
                ("numpy", "ndarray"), ("numpy", "dtype"), ("builtins", "complex")}

    def find_class(self, module, name):
        if (module, name) in self._ALLOWED:
            return super().find_class(module, name)
        raise pickle.UnpicklingError(f"{module}.{name} is not plain data")


def load_checkpoint(path, problem, method, options, u0, lam0) -> ContinuationState:
    """The state saved in ``path``, checked to belong to this run.

    Raises
    ------
    FileNotFoundError
        No file at ``path``.
    CheckpointMismatch
        Not a checkpoint of this format version, or written for another
        problem, start, method or options (the message names what differs).
    """
    path = Path(path)
    with open(path, "rb") as fh:
        try:
            data = _PlainUnpickler(fh).load()
        except (pickle.UnpicklingError, EOFError, ValueError, TypeError, AttributeError) as exc:
            raise CheckpointMismatch(f"{str(path)!r} is not a continuation checkpoint: {exc}") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise CheckpointMismatch(f"{str(path)!r} is not a continuation checkpoint")
    if data.get("version") != FORMAT_VERSION:
        raise CheckpointMismatch(f"{str(path)!r} has checkpoint format version {data.get('version')!r}; "
                                 f"expected {FORMAT_VERSION}")
    saved, given = data["fingerprint"], fingerprint(problem, method, options, u0, lam0)
    diff = _differences(saved, given)
    if diff:
        def value(tree, key):
            for part in key.split("."):
                if isinstance(tree, dict):
                    tree = tree.get(part)
                elif isinstance(tree, (list, tuple)) and part.isdigit() and int(part) < len(tree):
                    tree = tree[int(part)]
                else:
                    return None
            return tree
        shown = "; ".join(f"{k}: saved {_show(value(saved, k))}, given {_show(value(given, k))}" for k in diff[:6])
        raise CheckpointMismatch(f"checkpoint {str(path)!r} belongs to another run ({shown}"
                                 f"{'; ...' if len(diff) > 6 else ''})")
    return state_from_data(data["state"], method, options)
