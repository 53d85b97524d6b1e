"""Saving and loading branches and bifurcation diagrams (JSON metadata + NPZ arrays).

Format (version 1)
------------------
A branch ``NAME`` is two files:

``NAME.json``::

    {"format": "bifurc-branch", "version": 1, "arrays": "NAME.npz",
     "kind": "equilibrium", "param_name": "eta_in", "param_names": [...],
     "status": "BOUNDARY", "message": "...", "status_backward": ..., "message_backward": "...",
     "warnings": [...], "meta": {...},
     "special_points": [{"kind": "HB", "index": 41, "lam": 5.56, "u": [...],
                         "state": [...], "params": {"eta_in": 5.56, ...}, "data": {...}}]}

``NAME.npz``: ``u (k, n)``, ``lam (k,)``, ``s (k,)``, ``state (k, n_states)``,
``params (k, n_params)``, and when present ``eigenvalues (k, ne)`` complex,
``stable (k,)`` bool, ``tangent (k, n+1)``; ``meta`` arrays of two or more dimensions as
``meta__NAME`` (cycle branches: ``meta__profile_x (k, m+1, n_states)``, each point's orbit over one
period at the phases ``profile_phase (m+1,)`` in [0, 1], kept in the JSON's ``meta``).

Inside JSON, arrays are lists; complex arrays are ``{"re": [...], "im": [...]}``;
non-finite numbers are ``null``.

A diagram in folder ``DIR`` is ``DIR/diagram.json``::

    {"format": "bifurc-diagram", "version": 1,
     "branches": [{"label": "...", "file": "branch_0.json"}, ...],
     "nodes": [{"id": 0, "kind": "LP", "lam": ..., "state": [...], "params": [...],
                "data": {...}, "branches": [0]}],
     "edges": [{"u": 0, "v": 1, "branch": 0, "start": 0, "stop": 57}]}

plus ``branch_<i>.json`` / ``branch_<i>.npz`` for each branch.
"""
from __future__ import annotations

import enum
import json
import math
from pathlib import Path

import numpy as np

from .continuation.branch import Branch, BranchStatus, SpecialPoint
from .diagram import BifurcationDiagram

__all__ = ["save_branch", "load_branch", "save_diagram", "load_diagram", "to_jsonable", "from_jsonable"]

FORMAT_VERSION = 1
#: NPZ key prefix of a branch's ``meta`` arrays of 2 or more dimensions (``meta__profile_x``)
META_ARRAY = "meta__"


def to_jsonable(o):
    """Numbers, arrays, dicts and lists as JSON-ready Python objects."""
    if isinstance(o, dict):
        return {str(k): to_jsonable(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [to_jsonable(v) for v in o]
    if isinstance(o, np.ndarray):
        if np.iscomplexobj(o):
            return {"re": to_jsonable(o.real.tolist()), "im": to_jsonable(o.imag.tolist())}
        return to_jsonable(o.tolist())
    if isinstance(o, (complex, np.complexfloating)):
        return {"re": to_jsonable(float(o.real)), "im": to_jsonable(float(o.imag))}
    if isinstance(o, (bool, np.bool_)):
        return bool(o)
    if isinstance(o, (int, np.integer)):
        return int(o)
    if isinstance(o, (float, np.floating)):
        return float(o) if math.isfinite(o) else None
    if isinstance(o, enum.Enum):
        return o.name
    return o


def from_jsonable(o):
    """Inverse of :func:`to_jsonable` for ``{"re", "im"}`` pairs and numeric lists (-> arrays)."""
    if isinstance(o, dict):
        if set(o) == {"re", "im"}:
            re, im = np.asarray(_nan(o["re"]), float), np.asarray(_nan(o["im"]), float)
            return re + 1j * im if re.ndim else complex(re, im)
        return {k: from_jsonable(v) for k, v in o.items()}
    if isinstance(o, list) and o and all(isinstance(v, bool) for v in _flat(o)):
        return np.asarray(o, bool)  # a mask (a Hopf curve's meta["hopf"]) stays one, not 0.0 / 1.0
    if isinstance(o, list) and o and all(isinstance(v, (int, float)) or v is None for v in _flat(o)):
        return np.asarray(_nan(o), float)
    if isinstance(o, list):
        return [from_jsonable(v) for v in o]
    return o


def _flat(o):
    for v in o:
        if isinstance(v, list):
            yield from _flat(v)
        else:
            yield v


def _nan(o):
    if isinstance(o, list):
        return [_nan(v) for v in o]
    return float("nan") if o is None else o


def _sp_doc(sp: SpecialPoint, names):
    return {"kind": sp.kind, "index": int(sp.index), "lam": sp.lam, "u": sp.u, "state": sp.state,
            "params": dict(zip(names, np.asarray(sp.params, float).tolist())), "data": sp.data}


def save_branch(branch: Branch, path) -> Path:
    """Write ``path.json`` and ``path.npz`` (``path`` without suffix); returns the JSON path."""
    path = Path(path)
    if path.suffix in (".json", ".npz"):
        path = path.with_suffix("")
    path.parent.mkdir(parents=True, exist_ok=True)
    arrays = {"u": branch.u, "lam": branch.lam, "s": branch.s, "state": branch.state, "params": branch.params}
    if branch.eigenvalues is not None:
        arrays["eigenvalues"] = np.asarray(branch.eigenvalues, complex)
    if branch.stable is not None:
        arrays["stable"] = np.asarray(branch.stable, bool)
    meta = dict(branch.meta)
    if "tangent" in meta:
        arrays["tangent"] = np.asarray(meta.pop("tangent"), float)
    for k in [k for k, v in meta.items() if isinstance(v, np.ndarray) and v.ndim >= 2]:
        arrays[META_ARRAY + k] = meta.pop(k)  # big tables (orbit profiles) go to the NPZ, not the JSON
    np.savez(path.with_suffix(".npz"), **arrays)
    doc = {"format": "bifurc-branch", "version": FORMAT_VERSION, "arrays": path.with_suffix(".npz").name,
           "kind": branch.kind, "param_name": branch.param_name, "param_names": list(branch.param_names),
           "status": branch.status.name, "message": branch.message,
           "status_backward": branch.status_backward.name if branch.status_backward else None,
           "message_backward": branch.message_backward, "warnings": list(branch.warnings),
           "meta": meta,
           "special_points": [_sp_doc(sp, branch.param_names) for sp in branch.special_points]}
    jpath = path.with_suffix(".json")
    jpath.write_text(json.dumps(to_jsonable(doc), indent=1))
    return jpath


def load_branch(path) -> Branch:
    """Read a branch written by :func:`save_branch` (``path`` with or without ``.json``)."""
    path = Path(path)
    jpath = path if path.suffix == ".json" else path.with_suffix(".json")
    doc = json.loads(jpath.read_text())
    if doc.get("format") != "bifurc-branch":
        raise ValueError(f"{jpath}: not a bifurc branch file (format = {doc.get('format')!r})")
    if doc.get("version") != FORMAT_VERSION:
        raise ValueError(f"{jpath}: branch format version {doc.get('version')!r}; expected {FORMAT_VERSION}")
    with np.load(jpath.with_name(doc["arrays"])) as z:
        arr = {k: z[k] for k in z.files}
    names = tuple(doc["param_names"])
    sps = []
    for d in doc["special_points"]:
        data = from_jsonable(d["data"])
        sps.append(SpecialPoint(d["kind"], np.asarray(_nan(d["u"]), float), float(_nan(d["lam"])),
                                np.asarray(_nan(d["state"]), float),
                                np.array([_nan(d["params"][k]) for k in names], float), int(d["index"]), data))
    meta = from_jsonable(doc.get("meta", {}))
    if "tangent" in arr:
        meta["tangent"] = arr["tangent"]
    for k in [k for k in arr if k.startswith(META_ARRAY)]:
        meta[k[len(META_ARRAY):]] = arr.pop(k)
    sb = doc.get("status_backward")
    return Branch(arr["u"], arr["lam"], arr["s"], arr["state"], arr["params"], names, doc["param_name"],
                  arr.get("eigenvalues"), arr.get("stable"), sps, BranchStatus[doc["status"]], doc["message"],
                  BranchStatus[sb] if sb else None, doc.get("message_backward", ""), list(doc.get("warnings", [])),
                  doc.get("kind", ""), meta)


def save_diagram(diagram: BifurcationDiagram, folder) -> Path:
    """Write ``folder/diagram.json`` and one branch file pair per branch; returns the JSON path."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    files = []
    for i, (b, label) in enumerate(zip(diagram.branches, diagram.labels)):
        save_branch(b, folder / f"branch_{i}")
        files.append({"label": label, "file": f"branch_{i}.json"})
    nodes = [dict({k: v for k, v in a.items()}, id=int(n)) for n, a in diagram.graph.nodes(data=True)]
    edges = [dict(a, u=int(u), v=int(v)) for u, v, a in diagram.graph.edges(data=True)]
    doc = {"format": "bifurc-diagram", "version": FORMAT_VERSION, "tol": diagram.tol,
           "branches": files, "nodes": nodes, "edges": edges}
    path = folder / "diagram.json"
    path.write_text(json.dumps(to_jsonable(doc), indent=1))
    return path


def load_diagram(folder) -> BifurcationDiagram:
    """Read a diagram written by :func:`save_diagram` (folder or its ``diagram.json``)."""
    folder = Path(folder)
    path = folder if folder.suffix == ".json" else folder / "diagram.json"
    doc = json.loads(path.read_text())
    if doc.get("format") != "bifurc-diagram":
        raise ValueError(f"{path}: not a bifurc diagram file (format = {doc.get('format')!r})")
    d = BifurcationDiagram(tol=doc.get("tol", 1e-6))
    for f in doc["branches"]:
        d.branches.append(load_branch(path.parent / f["file"]))
        d.labels.append(f["label"])
    for nd in doc["nodes"]:
        d.graph.add_node(nd["id"], kind=nd["kind"], lam=float(_nan(nd["lam"])),
                         state=np.asarray(_nan(nd["state"]), float), params=np.asarray(_nan(nd["params"]), float),
                         data=from_jsonable(nd["data"]), branches=list(nd["branches"]))
    for e in doc["edges"]:
        d.graph.add_edge(e["u"], e["v"], branch=e["branch"], start=e["start"], stop=e["stop"])
    return d
