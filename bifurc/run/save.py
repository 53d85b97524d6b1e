"""Saving a run: one folder per run, its files written as one set.

A run's folder holds a manifest, ``bifurc-files.json``, listing the files bifurc wrote there;
the next run into the same folder deletes those files first, so old ``branch_<i>.*`` files
never sit beside a new ``diagram.json``. Files bifurc did not write are left alone.
:func:`check_out` is called before anything is computed.
"""
from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

__all__ = ["MANIFEST", "check_out", "OutputFolder", "WriteInterrupted", "save_continuation", "check_plot_state"]

MANIFEST = "bifurc-files.json"


def check_out(folder) -> Path:
    """``folder`` as a Path, if a run can write there: a folder, or a place where one can be made.

    Raises ``ValueError`` (exit status 2 of the CLI) naming the folder when it is an existing file,
    lies under a file, or cannot be written; nothing is created.
    """
    out = Path(folder)
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {folder}: is an existing file; expected a folder (new or one bifurc wrote)")
    probe = out
    while not probe.exists():
        probe = probe.parent
    if not probe.is_dir():
        raise ValueError(f"--out {folder}: {probe} is a file, so the folder cannot be made")
    try:  # os.access says yes to root everywhere: try it
        fd, name = tempfile.mkstemp(dir=probe, prefix=".bifurc-probe-")
        os.close(fd)
        os.unlink(name)
    except OSError as exc:
        raise ValueError(f"--out {folder}: cannot write in {probe} ({exc.strerror or exc})") from None
    return out


class WriteInterrupted(KeyboardInterrupt):
    """Ctrl-C while an :class:`OutputFolder`'s files were written: ``written``, the paths of those that were
    (the manifest lists them), and ``missing``, the names of those that were not."""

    def __init__(self, folder, written, missing):
        super().__init__(f"interrupted while writing the files in {folder}")
        self.folder, self.written, self.missing = str(folder), list(written), list(missing)


class OutputFolder:
    """A run's output folder: clears what the previous bifurc run wrote there, records what this one writes.

    Use ``with OutputFolder(path) as out: out.path(name)`` for each file written; the manifest is
    written on exit.
    """

    def __init__(self, folder):
        self.folder = check_out(folder)
        self.files: list = []

    def __enter__(self):
        self.folder.mkdir(parents=True, exist_ok=True)
        man = self.folder / MANIFEST
        if man.exists():
            try:
                old = json.loads(man.read_text()).get("files", [])
            except (ValueError, AttributeError):
                old = []
            for name in old:
                p = self.folder / name
                # only plain names bifurc wrote in this folder (never a path out of it)
                if Path(name).name == name and p.is_file():
                    p.unlink()
            man.unlink()
        return self

    def path(self, name: str) -> Path:
        """The path of file ``name`` in the folder, recorded in the manifest."""
        if name not in self.files:
            self.files.append(name)
        return self.folder / name

    def paths(self) -> list:
        return [str(self.folder / n) for n in sorted(self.files)]

    def __exit__(self, exc_type, exc, tb):
        cut = isinstance(exc, KeyboardInterrupt) and not isinstance(exc, WriteInterrupted)
        # the manifest lists the files written, not those named before a writing that did not come (Ctrl-C,
        # a curve.png with no curve to draw)
        missing = [n for n in self.files if not (self.folder / n).is_file()]
        self.files = [n for n in self.files if n not in missing]
        (self.folder / MANIFEST).write_text(json.dumps({"format": "bifurc-files", "files": sorted(self.files)},
                                                       indent=1))
        if cut:
            raise WriteInterrupted(self.folder, self.paths(), missing) from exc
        return False


def check_plot_state(model, name):
    """``name`` (a state, a parameter or ``"period"``) for the plots; ``ValueError`` otherwise."""
    if name is None or name in model.state_names or name in model.param_names or name == "period":
        return name
    raise ValueError(f"--plot-state {name!r}: expected a state ({', '.join(model.state_names)}) "
                     f"or a parameter ({', '.join(model.param_names)}), or period for cycles")


def save_continuation(run, folder, plot_state=None) -> list:
    """Write a :class:`~bifurc.run.result.ContinuationRun` into ``folder``: the diagram
    (``diagram.json``, ``branch_<i>.json/.npz``, see :mod:`bifurc.io`), ``branch.png`` and, with a
    second parameter, ``curve.png``. Returns the paths written (sorted)."""
    from ..io import save_diagram
    from ..plot import plot_continuation
    with OutputFolder(folder) as out:
        out.path("diagram.json")  # named before they are written: a Ctrl-C inside leaves none unlisted
        for i in range(len(run.diagram.branches)):
            out.path(f"branch_{i}.json")
            out.path(f"branch_{i}.npz")
        save_diagram(run.diagram, out.folder)
        plot_continuation(run, out.path("branch.png"), out.path("curve.png") if run.second else None,
                          plot_state)
    return out.paths()
