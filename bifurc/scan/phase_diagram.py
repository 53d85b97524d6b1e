"""Two-parameter phase diagrams: adaptive sampling, any executor, resumable, boundaries traced.

:func:`phase_diagram` labels points of a quadtree (:mod:`.grid`) with the
modes of :mod:`.classify` (or the capsule's names, :mod:`.modes`), on any
executor (:mod:`.executors`), appending each finished point to a run
directory (:mod:`.store`) so that an interrupted run resumes without
recomputing; then traces the boundaries between labels by two-parameter
continuation where they are bifurcation curves (:mod:`.boundaries`).
"""
from __future__ import annotations

import signal
import sys
import threading
import time
from contextlib import contextmanager
from dataclasses import asdict, dataclass, field

from ..model import load_model
from .classify import ClassifyOptions, classify
from .grid import Lattice, lattice_for, refine

__all__ = ["PhaseDiagramOptions", "PhaseDiagram", "phase_diagram", "evaluate_point", "NAMERS"]

NAMERS = ("auto", "generic", "capsule")


@dataclass(frozen=True)
class PhaseDiagramOptions:
    """Options of :func:`phase_diagram` (validated).

    Parameters
    ----------
    resolution : int
        Points per axis of the finest level (as a uniform grid of that
        spacing would have); the quadtree computes far fewer.
    coarse : int
        Points per axis of the starting grid.
    names : {"auto", "generic", "capsule"}
        ``auto``: the capsule's names for the models ``capsule`` and
        ``vesicle``, the generic kinds otherwise.
    starts : tuple of tuples, optional
        Initial states tried at every point (default: the capsule's two, or
        the model's initial state).
    classify : ClassifyOptions
    trace : bool
        Trace the boundaries by continuation (else all are sampled).
    """

    resolution: int = 33
    coarse: int = 5
    names: str = "auto"
    starts: tuple | None = None
    classify: ClassifyOptions = field(default_factory=ClassifyOptions)
    trace: bool = True

    def __post_init__(self):
        if self.names not in NAMERS:
            raise ValueError(f"PhaseDiagramOptions.names = {self.names!r}; expected one of {NAMERS}")
        if not isinstance(self.classify, ClassifyOptions):
            raise ValueError(f"PhaseDiagramOptions.classify = {self.classify!r}; expected a ClassifyOptions")
        lattice_for((0, 1), (0, 1), self.resolution, self.coarse)  # validates both
        if self.starts is not None:
            object.__setattr__(self, "starts", tuple(tuple(float(v) for v in s) for s in self.starts))

    @classmethod
    def from_dict(cls, d: dict) -> "PhaseDiagramOptions":
        """Build from a mapping (``classify`` may be a dict); an unknown key names the valid ones."""
        d = dict(d)
        if isinstance(d.get("classify"), dict):
            d["classify"] = ClassifyOptions.from_dict(d["classify"])
        from ..run.options import options_from
        return options_from(cls, d)


@dataclass
class PhaseDiagram:
    """A computed phase diagram (plain data).

    Attributes
    ----------
    x, y : str
        Parameter names of the axes.
    x_range, y_range : (float, float)
    fixed : dict
        The other parameters' values.
    cells : list of dict
        ``{"key": [i, j], "params": {x: ., y: .}, "label": str, "evidence": {...}}``, sorted by key.
    boundaries : list of dict
        ``{"type": "LP"|"HB"|"LPC"|"PD"|"NS"|"HOM"|"GR"|"sampled", "between": [a, b],
        "points": [[x, y], ...], "message": str}`` (traced ones also ``"located"``: the point
        found on a cell edge; ``"sampled"`` ones say in ``message`` why they are not traced).
    lattice : Lattice
    status : str
        ``"complete"`` or ``"interrupted"``.
    message : str
    seconds : float
    computed : int
        Points computed by this call (the rest came from the store).
    """

    x: str
    y: str
    x_range: tuple
    y_range: tuple
    fixed: dict
    cells: list
    boundaries: list
    lattice: Lattice
    status: str = "complete"
    message: str = ""
    seconds: float = 0.0
    computed: int = 0

    def labels(self) -> dict:
        return {tuple(c["key"]): c["label"] for c in self.cells}

    def to_dict(self) -> dict:
        """The JSON document of ``bifurc phase-diagram --json``."""
        return {"x": self.x, "y": self.y, "x_range": list(self.x_range), "y_range": list(self.y_range),
                "fixed": dict(self.fixed), "resolution": self.lattice.n + 1, "status": self.status,
                "message": self.message,
                "cells": [{"params": c["params"], "label": c["label"], "evidence": c["evidence"]}
                          for c in self.cells],
                "boundaries": [dict(b) for b in self.boundaries]}


def _lattice_hint(out, lat: Lattice, options) -> str:
    """The saved and asked lattices in the options' terms (``resolution``, ``coarse``), where they differ:
    the store names its own keys (``levels``, the halvings of the coarse spacing)."""
    import json
    from pathlib import Path
    try:
        saved = json.loads((Path(out) / "run.json").read_text())
        was = Lattice(lat.x_range, lat.y_range, int(saved["coarse"]), int(saved["levels"]))
    except (OSError, ValueError, KeyError, TypeError):
        return ""
    if (was.coarse, was.levels) == (lat.coarse, lat.levels):
        return ""
    return (f" (the lattice: saved resolution {was.n + 1}, coarse {was.coarse} (--resolution, --coarse); "
            f"asked resolution {options.resolution}, coarse {options.coarse}"
            + (f", a {lat.n + 1} x {lat.n + 1} lattice" if lat.n + 1 != options.resolution else "") + ")")


def _namer(model, names):
    if names == "auto":
        return "capsule" if model.name in ("capsule", "vesicle") else "generic"
    return names


def evaluate_point(task: dict) -> dict:
    """Classify one point (the function every executor runs; a picklable task in, a record out).

    ``task``: ``key``, ``model`` (name or path), ``params`` (all of them),
    ``axes`` (the two names), ``names``, ``starts`` (or None), ``options``
    (ClassifyOptions fields).
    """
    model = load_model(task["model"]) if isinstance(task["model"], str) else task["model"]
    opts = ClassifyOptions(**task["options"])
    params = task["params"]
    if task["names"] == "capsule":
        from .modes import CAPSULE_STARTS, capsule_modes
        cl = capsule_modes(model, params, task["starts"] or CAPSULE_STARTS, opts)
    else:
        cl = classify(model, params, task["starts"], options=opts)
    return {"key": list(task["key"]), "params": {a: float(params[a]) for a in task["axes"]},
            "label": cl.label, "evidence": {"attractors": [a.to_dict() for a in cl.attractors]}}


@contextmanager
def _sigterm_as_interrupt():
    """SIGTERM raises KeyboardInterrupt (so finished points stay stored and workers are stopped)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum, frame):
        raise KeyboardInterrupt(f"signal {signum}")

    old = signal.signal(signal.SIGTERM, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, old)


def _model_ref(model, given):
    if isinstance(given, str):
        return given
    return model  # a Model object: only the serial executor can take it


def phase_diagram(model, params, x: str, x_range, y: str, y_range, *,
                  options: PhaseDiagramOptions = PhaseDiagramOptions(), executor=None, out=None,
                  resume: bool = False, progress: bool = False) -> PhaseDiagram:
    """The phase diagram of ``model`` in ``(x, y)`` with the other parameters at ``params``.

    Parameters
    ----------
    model : Model or str
        A flow; a name or path (not a Model object) for the parallel executors.
    params : dict, optional
        Values of the other parameters (defaults for the missing ones).
    x, y : str
        The axes' parameters.
    x_range, y_range : (float, float)
    options : PhaseDiagramOptions
    executor : Executor, optional
        Default: a :class:`~bifurc.scan.executors.ProcessExecutor` for a
        named model, :class:`~bifurc.scan.executors.SerialExecutor` for a
        Model object.
    out : str or Path, optional
        Run directory (:class:`~bifurc.scan.store.Store`): every finished
        point is kept there.
    resume : bool
        Continue the run in ``out`` (its points are not computed again).
    progress : bool
        A tqdm bar on stderr.

    Returns
    -------
    PhaseDiagram
        ``status="interrupted"`` if a KeyboardInterrupt (Ctrl-C, SIGTERM)
        stopped the sampling; what finished is in the result and in ``out``.
    """
    from .executors import ProcessExecutor, SerialExecutor
    from .store import RunMismatch, Store
    given = model
    model = load_model(model)
    for name in (x, y):
        if name not in model.param_names:
            raise ValueError(f"parameter {name!r} is not a parameter of model {model.name!r}; expected one of "
                             f"{list(model.param_names)}")
    if x == y:
        raise ValueError(f"x and y are both {x!r}; expected two different parameters")
    lat = lattice_for(x_range, y_range, options.resolution, options.coarse)
    base = model.param_dict(model.param_vector(params))
    fixed = {k: v for k, v in base.items() if k not in (x, y)}
    names = _namer(model, options.names)
    copts = asdict(options.classify)
    spec = {"model": model.name, "x": x, "y": y, "x_range": list(lat.x_range), "y_range": list(lat.y_range),
            "coarse": lat.coarse, "levels": lat.levels, "fixed": fixed, "names": names,
            "starts": None if options.starts is None else [list(s) for s in options.starts], "classify": copts}
    try:
        store = Store(out, spec, resume=resume) if out is not None else None
    except RunMismatch as exc:
        raise RunMismatch(f"{exc}{_lattice_hint(out, lat, options)}") from None
    records = store.load() if store is not None and resume else {}
    labels = {k: r["label"] for k, r in records.items()}
    ref = _model_ref(model, given)
    own = executor is None
    if own:
        executor = ProcessExecutor() if isinstance(ref, str) else SerialExecutor()
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=len(labels), initial=len(labels), file=sys.stderr, unit="pt", desc="phase diagram")
    t0 = time.perf_counter()
    status, message, computed = "complete", "", 0
    try:
        with _sigterm_as_interrupt():
            while True:
                need = refine(lat, labels)
                if not need:
                    break
                if bar is not None:
                    bar.total += len(need)
                    bar.refresh()
                tasks = []
                for k in need:
                    xv, yv = lat.value(k)
                    tasks.append({"key": k, "model": ref, "params": {**base, x: xv, y: yv}, "axes": (x, y),
                                  "names": names, "starts": spec["starts"], "options": copts})
                for task, rec in executor.run(evaluate_point, tasks):
                    key = tuple(rec["key"])
                    records[key], labels[key] = rec, rec["label"]
                    computed += 1
                    if store is not None:
                        store.add(rec)
                    if bar is not None:
                        bar.update(1)
                        bar.set_postfix_str(rec["label"][:24])
    except KeyboardInterrupt as exc:
        status = "interrupted"
        message = (f"interrupted ({str(exc) or 'Ctrl-C'}) after {computed} new points; "
                   + (f"they are kept in {out}: resume with resume=True (--resume)" if out else "nothing was saved"))
    finally:
        if own:
            executor.close()
        if bar is not None:
            bar.close()
    cells = [records[k] for k in sorted(records)]
    pdg = PhaseDiagram(x, y, lat.x_range, lat.y_range, fixed, cells, [], lat, status, message, 0.0, computed)
    if status == "complete":
        from .boundaries import boundaries
        try:
            with _sigterm_as_interrupt():
                pdg.boundaries = boundaries(model, base, pdg, trace=options.trace, store=store)
        except KeyboardInterrupt as exc:
            # every point is computed; the boundaries finished so far (and the curve being traced, up to
            # its last point) are in the store
            pdg.status = "interrupted"
            pdg.message = (f"interrupted ({str(exc) or 'Ctrl-C'}) while tracing the boundaries; "
                           + (f"the points, the finished curves and the curve being traced are kept in {out}: "
                              "resume with resume=True (--resume)" if out else "nothing was saved"))
        else:
            pdg.message = (f"{len(cells)} points ({computed} computed now) of a {lat.n + 1} x {lat.n + 1} "
                           f"lattice; {len(pdg.boundaries)} boundaries")
    pdg.seconds = time.perf_counter() - t0
    return pdg
