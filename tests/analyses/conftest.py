"""Fixtures of the analyses tests: the scripts under analyses/ imported as modules, each with its folder
first on ``sys.path`` while the tests of a module use it (their own imports of sibling scripts resolve)."""
import importlib
import importlib.util
import sys
from contextlib import contextmanager
from pathlib import Path

import pytest

ANALYSES = Path(__file__).resolve().parents[2] / "analyses"


@contextmanager
def imported(folder: Path, name: str, as_name: str | None = None):
    """The script ``folder/name.py`` as a module (loaded under ``as_name`` where its own name would clash
    with a package: analyses/paper.py beside bifurc's own modules), ``folder`` on ``sys.path`` meanwhile."""
    sys.path.insert(0, str(folder))
    try:
        if as_name is None:
            yield importlib.import_module(name)
        else:
            spec = importlib.util.spec_from_file_location(as_name, folder / f"{name}.py")
            mod = importlib.util.module_from_spec(spec)
            spec.loader.exec_module(mod)
            yield mod
    finally:
        sys.path.remove(str(folder))


@pytest.fixture(scope="module")
def vs_auto():
    """analyses/bench/vs_auto.py."""
    with imported(ANALYSES / "bench", "vs_auto") as mod:
        yield mod


@pytest.fixture(scope="module")
def helpers():
    """analyses/_paper.py, the figure scripts' helpers."""
    with imported(ANALYSES, "_paper") as mod:
        yield mod


@pytest.fixture(scope="module")
def paper():
    """analyses/paper.py, the driver of the figure scripts."""
    with imported(ANALYSES, "paper", as_name="paper_driver") as mod:
        yield mod
