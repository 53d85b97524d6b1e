"""The paper table in analyses/README.md is the figure scripts' output, not typed by hand.

analyses/paper.py --readme keeps every script's records in analyses/results.json and writes the
README's table from them; these tests rebuild the table from that JSON and compare it with the
README character by character, and check the JSON covers every figure script of a full run.
"""
import json
import math
import re
from pathlib import Path

import pytest

ANALYSES = Path(__file__).resolve().parents[2] / "analyses"


@pytest.fixture(scope="module")
def results():
    return json.loads((ANALYSES / "results.json").read_text())


def test_readme_table_is_rebuilt_from_the_json(paper, results, tmp_path):
    readme = (ANALYSES / "README.md").read_text()
    copy = tmp_path / "README.md"
    copy.write_text(readme)
    paper.write_readme(results, copy)
    assert copy.read_text() == readme, "analyses/README.md's table differs from analyses/results.json: " \
                                       "run `python analyses/paper.py --readme-only` (or a full --readme run)"
    # and the table is really there, one line per record
    body = readme.split(paper.BEGIN, 1)[1].split(paper.END, 1)[0]
    assert len(re.findall(r"\n\| fig\d\d", body)) == len(results["rows"]) > 30


def test_json_is_a_full_run_of_every_script(paper, results):
    assert results["quick"] is False
    scripts = sorted(p.stem for p in ANALYSES.glob("fig*.py"))
    assert sorted(paper.FIGURES) == scripts
    assert sorted(results["seconds"]) == scripts
    per_fig = {r["figure"] for r in results["rows"]}
    assert per_fig == set(scripts)


def test_differences_are_computed_minus_paper(results):
    """Checked here by independent arithmetic, not by the recorder's own subtraction."""
    for r in results["rows"]:
        p, c = r["paper"], r["computed"]
        if isinstance(p, (int, float)) and isinstance(c, (int, float)) and not isinstance(p, bool):
            assert math.isclose(r["difference"], c - p, rel_tol=0, abs_tol=1e-12), r
        else:
            assert r["difference"] is None, r


def test_table_cells_escape_pipes_and_refuses_a_readme_without_markers(paper, tmp_path):
    row = {"figure": "figX", "quantity": "a | b", "paper": 1.0, "computed": 1.25, "method": "m",
           "difference": 0.25, "note": ""}
    line = paper.table([row]).splitlines()[2]
    assert line == "| figX | a \\| b | 1 | 1.25 | m | +0.25 |  |"
    bad = tmp_path / "R.md"
    bad.write_text("no markers here\n")
    with pytest.raises(SystemExit, match="lacks the markers"):
        paper.write_readme({"seconds": {}, "total": 0.0, "rows": [row]}, bad)


@pytest.mark.parametrize("argv", [["--bogus"], ["fig99"], ["--help"]])
def test_driver_refuses_unknown_arguments_before_running(paper, argv, monkeypatch):
    """``python analyses/paper.py --help`` (or a misspelt flag) used to be ignored and start the whole
    ~10-minute run; now argparse answers (exit 0 for --help, 2 for bad input) before any figure runs."""
    ran = []
    monkeypatch.setattr(paper.importlib, "import_module", lambda n: ran.append(n))
    with pytest.raises(SystemExit) as e:
        paper.main(argv)
    assert e.value.code == (0 if argv == ["--help"] else 2)
    assert ran == []
