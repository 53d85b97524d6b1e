"""Defects found by the seventh tryout (the README as a tutorial, the run layer, bench, analyses,
phase-diagram), each test failing before its fix."""
import json
import re
import shlex
from pathlib import Path

import numpy as np
import pytest

from bifurc.cli.main import main

ROOT = Path(__file__).resolve().parents[2]
README = (ROOT / "README.md").read_text()


def test_readme_lists_every_built_in_model():
    """The README's list of built-in models left out ``henon`` (``bifurc models`` lists it, and the README's
    own ``bifurc continue henon ...`` example uses it): every model file under ``models/`` is named there."""
    para = README.split("Built-in (`bifurc models` lists them", 1)[1].split("A model file is TOML", 1)[0]
    named = set(re.findall(r"`([a-z_0-9]+)`", para))
    files = {p.stem for p in (ROOT / "models").iterdir() if p.suffix in (".toml", ".py") and p.stem != "__init__"}
    assert files <= named, sorted(files - named)


def test_readme_forced_oscillator_command_runs_as_written(tmp_path, monkeypatch, capsys):
    """``bifurc rotation forced.toml --set A=3,w=1 --section "x=0, up"`` (README) named a file the README
    never gave ('model file not found'); the README now holds it. Truth: a 1:1 locked response repeats
    with the forcing, period 2 pi / w, one upward crossing of x = 0 per period."""
    block = README.split("`forced.toml`", 1)[1].split("```toml\n", 1)[1].split("```", 1)[0]
    (tmp_path / "forced.toml").write_text(block)
    monkeypatch.chdir(tmp_path)
    line = next(ln for ln in README.splitlines() if ln.strip().startswith("bifurc rotation forced.toml"))
    argv = shlex.split(line.split("#")[0])[1:]
    assert main(argv + ["--T", "400", "--transient", "100", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["locked"] and doc["ratio"] == [1, 1] and doc["crossings"] == 1
    assert doc["orbit"]["period"] == pytest.approx(2 * np.pi, rel=1e-10)
