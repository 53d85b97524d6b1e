"""The benchmark runner and report writer (bifurc.bench) and ``bifurc bench``, on toy scripts."""
import os
import struct

import pytest

from bifurc.bench import Section, Table, WorkPrecision, discover, run_sections, write_report
from bifurc.bench.runner import select
from bifurc.cli.main import main
from bifurc.errors import BifurcError

GOOD = '''
from bifurc.bench import Section, Table, WorkPrecision
SECTION_NAME = "toy"
ORDER = 1
def run(quick: bool) -> Section:
    s = Section("Toy section")
    s.tables.append(Table("t", ("method", "|error|"), [("a", 1e-3), ("b", 2.5), ("c", 2e-9)]))
    s.figures.append(WorkPrecision("wp", "toy", {"a": [(1.0, 1e-3), (2.0, 1e-6)], "b": [(0.5, 0.0)]}))
    s.notes.append("quick" if quick else "full")
    return s
'''
BROKEN = '''
def run(quick):
    raise RuntimeError("boom")
'''
OPT_IN = '''
from bifurc.bench import Section
IN_DEFAULT = False
def run(quick):
    return Section("Opt-in")
'''
NOT_A_SECTION = '''
print("a plain script; must not be imported")
raise SystemExit(3)
'''


@pytest.fixture
def scripts(tmp_path):
    d = tmp_path / "bench"
    d.mkdir()
    (d / "toy.py").write_text(GOOD)
    (d / "broken.py").write_text(BROKEN)
    (d / "optin.py").write_text(OPT_IN)
    (d / "plain.py").write_text(NOT_A_SECTION)
    (d / "_helper.py").write_text(BROKEN)
    return d


def _png_size(path):
    with open(path, "rb") as fh:
        head = fh.read(24)
    assert head[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", head[16:24])


def test_discover_and_select(scripts):
    found = discover(scripts)
    assert [s.name for s in found] == ["toy", "broken", "optin"]  # ORDER 1 first, then by name
    assert [s.name for s in select(found)] == ["toy", "broken"]
    assert [s.name for s in select(found, ["optin", "toy", "optin"])] == ["optin", "toy"]
    with pytest.raises(BifurcError, match="unknown benchmark section.*'nope'.*expected some of: broken, optin, toy"):
        select(found, ["nope"])
    with pytest.raises(BifurcError, match="does not exist"):
        discover(scripts / "missing")


def test_run_and_report(scripts, tmp_path, capsys):
    secs = run_sections(select(discover(scripts)), quick=True)
    err = capsys.readouterr().err
    assert "[1/2] toy" in err and "[2/2] broken" in err
    assert secs[0].status == "ok" and secs[0].notes == ["quick"] and secs[0].wall_s >= 0
    assert secs[1].status == "failed: RuntimeError: boom"
    path = write_report(secs, tmp_path / "out", quick=True)
    text = path.read_text()
    assert "| method | \\|error\\| |" in text  # a '|' in a header does not split the column
    assert "| a | 0.001 |" in text and "| b | 2.5 |" in text and "| c | 2.000e-09 |" in text
    assert "![toy](toy_wp.png)" in text and "failed: RuntimeError: boom" in text and "`--quick` run" in text
    assert sorted(os.listdir(tmp_path / "out")) == ["report.md", "toy_wp.png"]
    w, h = _png_size(tmp_path / "out" / "toy_wp.png")
    assert w > 300 and h > 200


def test_cli_bench(scripts, tmp_path, capsys):
    out = tmp_path / "report"
    assert main(["bench", "--scripts", str(scripts), "--only", "toy", "--out", str(out)]) == 0
    assert (out / "report.md").read_text().count("## Toy section") == 1
    assert main(["bench", "--scripts", str(scripts), "--list"]) == 0
    assert "optin" in capsys.readouterr().out
    # a failed section: report still written, exit status 1
    assert main(["bench", "--scripts", str(scripts), "--out", str(out)]) == 1
    assert main(["bench", "--scripts", str(scripts), "--only", "nope", "--out", str(out)]) == 2
    assert main(["bench", "--scripts", str(scripts)]) == 2  # --out missing
    assert "--out DIR is required" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        main(["bench", "--only", ",", "--out", str(out)])
    assert exc.value.code == 2


def test_plain_data_validation():
    with pytest.raises(ValueError, match="row .* has 1 cells; expected 2"):
        Table("t", ("a", "b"), [(1,)])
    with pytest.raises(ValueError, match="figure name '../x'"):
        WorkPrecision("../x", "t", {})
    assert Section("s").status == "ok"


def test_repository_scripts_are_discovered():
    """Every script in analyses/bench joins the report (rotation.py joins when it lands)."""
    names = {s.name for s in discover()}
    assert {"integrators", "wrapper", "floquet", "periodic", "return_map", "continuation", "jit",
            "integrate"} <= names
