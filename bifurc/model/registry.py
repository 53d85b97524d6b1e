"""Finding models by name or path: :func:`load_model`.

Built-in models live in the top-level ``models/`` folder of the source tree,
installed as the package ``bifurc_models`` (a name no other project claims).
A model file is either TOML (see :mod:`bifurc.model.toml`) or Python; a
Python model file defines ``model`` (a :class:`Model`) or ``build_model()``.
"""
from __future__ import annotations

import importlib.util
from pathlib import Path

from ..errors import ModelError
from .model import Model
from .toml import load_toml_model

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


def _load_py(path: Path) -> Model:
    spec = importlib.util.spec_from_file_location(f"_bifurc_model_{path.stem}", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    if hasattr(mod, "build_model"):
        m = mod.build_model()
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
        _CACHE[key] = load_toml_model(path) if path.suffix == ".toml" else _load_py(path)
    return _CACHE[key]
