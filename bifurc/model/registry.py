"""Finding models by name or path: :func:`load_model`.

Built-in models live in the top-level ``models/`` folder of the source tree,
installed as the package ``bifurc_models`` (a name no other project claims).
A model file is either TOML (see :mod:`bifurc.model.toml`) or Python; a
Python model file defines ``model`` (a :class:`Model`) or ``build_model()``.

Building a model's sympy expressions (and importing sympy) costs more than a
whole continuation run whose generated code is cached, so the first load of a
model file also writes its numeric metadata (:meth:`Model.metadata`) into the
cache folder, ``models/<name>_<hash>.json``, hashed over the file's bytes, the
names, sizes and times of the model files beside it (a Python model may import
them) and the code generator's version. Later loads return
:meth:`Model.from_metadata`, whose expressions are built from the file on first
access. Parameter checks are functions, so they are recorded by file and name
and looked up by executing that file (a model file should import sympy inside the
functions that build expressions, not at its top); a model whose checks cannot
be recorded so is always built in full.
"""
from __future__ import annotations

import importlib.util
import json
import os
from pathlib import Path

from .._sha256 import sha256  # not hashlib: see bifurc._sha256
from ..errors import ModelError, ParseError
from .model import CODEGEN_VERSION, Model

__all__ = ["load_model", "available_models", "models_dir"]

_CACHE: dict = {}


def models_dir() -> Path:
    """Folder of the built-in models."""
    try:
        import bifurc_models
        return Path(bifurc_models.__file__).parent
    except ImportError:  # running from a source tree that is not installed
        here = Path(__file__).resolve().parents[2] / "models"
        if here.is_dir():
            return here
        raise ModelError("built-in models not found: install bifurc (pip install .)") from None


def available_models() -> list:
    """Names of the built-in models."""
    d = models_dir()
    return sorted(p.stem for p in d.iterdir()
                  if p.suffix in (".toml", ".py") and not p.stem.startswith("_"))


def _exec_file(path: Path, name: str):
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _file_error(path: Path, exc: Exception, what: str) -> ParseError:
    """A :class:`ParseError` naming ``path``, the line of it where ``exc`` was raised and the exception:
    a Python model file that fails (a syntax error, an exception at its top or in ``build_model()``)."""
    line = getattr(exc, "lineno", None) if isinstance(exc, SyntaxError) and exc.filename == str(path) else None
    if line is None:
        import traceback
        frames = [f for f in traceback.extract_tb(exc.__traceback__) if f.filename == str(path)]
        line = frames[-1].lineno if frames else None
    text = exc.msg if isinstance(exc, SyntaxError) and exc.msg else exc  # (its str repeats file and line)
    return ParseError(f"{what} raised {type(exc).__name__}: {text}", path=path, line=line)


def _load_py(path: Path) -> Model:
    try:
        mod = _exec_file(path, f"_bifurc_model_{path.stem}")
    except Exception as exc:  # the file's own error, not bifurc's: named, no traceback (exit status 2)
        if isinstance(exc, ModelError):
            raise
        raise _file_error(path, exc, "running the model file") from None
    if hasattr(mod, "build_model"):
        try:
            m = mod.build_model()
        except Exception as exc:
            if isinstance(exc, ModelError):
                raise
            raise _file_error(path, exc, "build_model()") from None
    elif hasattr(mod, "model"):
        m = mod.model
    else:
        raise ModelError(f"{path}: a Python model file must define 'model' or 'build_model()'")
    if not isinstance(m, Model):
        raise ModelError(f"{path}: 'model' is a {type(m).__name__}, expected bifurc.Model")
    return m


def load_model(name_or_path) -> Model:
    """Load a model by built-in name (``"capsule"``) or from a ``.toml``/``.py`` file.

    Parameters
    ----------
    name_or_path : str or pathlib.Path or Model
        A built-in name (see :func:`available_models`), or a path. A
        :class:`Model` is returned as it is.

    Returns
    -------
    Model
        Loaded once per process and file version, then shared.
    """
    if isinstance(name_or_path, Model):
        return name_or_path
    p = Path(str(name_or_path))
    if p.suffix in (".toml", ".py") and p.exists():
        path = p.resolve()
    elif p.suffix in (".toml", ".py"):
        raise ModelError(f"model file {str(p)!r} does not exist")
    else:
        d = models_dir()
        cands = [d / f"{name_or_path}.py", d / f"{name_or_path}.toml"]
        found = [c for c in cands if c.exists()]
        if not found or str(name_or_path).startswith("_"):
            raise ModelError(f"unknown model {str(name_or_path)!r}; built-in models: "
                             f"{', '.join(available_models())}; or give a path to a .toml or .py file")
        path = found[0]
    key = (str(path), path.stat().st_mtime_ns)
    if key not in _CACHE:
        _CACHE[key] = _load_cached(path)
    return _CACHE[key]


#: Version of the metadata files; part of their hash.
_META_VERSION = "1"


def _build(path: Path) -> Model:
    if path.suffix == ".toml":
        from .toml import load_toml_model
        return load_toml_model(path)
    return _load_py(path)


def _meta_path(path: Path) -> Path:
    from .codegen import _safe, cache_dir
    h = sha256(repr((_META_VERSION, CODEGEN_VERSION, str(path))).encode())
    h.update(path.read_bytes())
    for sib in sorted(path.parent.iterdir()):
        if sib.suffix in (".py", ".toml") and sib != path:
            st = sib.stat()
            h.update(repr((sib.name, st.st_size, st.st_mtime_ns)).encode())
    return cache_dir() / "models" / f"{_safe(path.stem)}_{h.hexdigest()[:24]}.json"


def _check_refs(model: Model):
    """``[[file, name], ...]`` of the model's parameter checks, or None if one is not a module-level function."""
    refs = []
    for chk in model.parameter_checks:
        code = getattr(chk, "__code__", None)
        name = getattr(chk, "__name__", None)
        if code is None or getattr(chk, "__qualname__", None) != name or not Path(code.co_filename).is_file():
            return None
        refs.append([code.co_filename, name])
    return refs


def _checks_from(refs):
    out, mods = [], {}
    for fname, name in refs:
        if fname not in mods:
            h = sha256(fname.encode()).hexdigest()[:12]
            mods[fname] = _exec_file(Path(fname), f"_bifurc_checks_{Path(fname).stem}_{h}")
        fn = getattr(mods[fname], name, None)
        if not callable(fn):
            raise ModelError(f"parameter check {name!r} not found in {fname}")
        out.append(fn)
    return out


def _load_cached(path: Path) -> Model:
    """The model of ``path``: from its metadata file when there is one (sympy side lazy), else built."""
    try:
        meta_path = _meta_path(path)
        doc = json.loads(meta_path.read_text()) if meta_path.exists() else None
    except (OSError, ValueError):
        meta_path, doc = None, None
    if doc is not None:
        try:
            checks = _checks_from(doc["checks"])
            return Model.from_metadata(doc["model"], lambda: _build(path), checks)
        except Exception:  # a stale or unreadable entry: build in full and rewrite it
            pass
    model = _build(path)
    refs = _check_refs(model)
    if meta_path is not None and refs is not None:
        try:
            import tempfile  # here: only a cache miss writes (see codegen)
            meta_path.parent.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(dir=meta_path.parent, suffix=".tmp")
            with os.fdopen(fd, "w") as fh:
                json.dump({"model": model.metadata(), "checks": refs}, fh)
            os.replace(tmp, meta_path)
        except OSError:  # a read-only cache folder: the model still loads, in full each time
            pass
    return model
