"""Stress cases (each module sets ``pytestmark = pytest.mark.stress``): those also marked ``slow`` are skipped
unless a marker expression is given (``pytest -m stress`` runs them all, ``-m "stress and not
slow"`` the fast subset that the default run also includes)."""
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent


def pytest_collection_modifyitems(config, items):
    selected = bool(config.getoption("markexpr", ""))
    skip = pytest.mark.skip(reason="slow stress case: run with -m stress")
    for item in items:
        if HERE not in Path(str(item.fspath)).resolve().parents:
            continue
        if "slow" in item.keywords and not selected:
            item.add_marker(skip)
