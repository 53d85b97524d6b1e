"""What the table of special points says (issue 10 items 3 and 17)."""
import pytest

from bifurc.cli.main import main

FOLD = """name = "fold"
kind = "flow"
[states]
x = 1.0
[parameters]
a = 1.0
[equations]
x = "a - x**2"
"""
PITCHFORK = FOLD.replace('"fold"', '"pf"').replace('"a - x**2"', '"a*x - x**3"')


def _rows(argv, capsys, kind):
    assert main(argv) == 0
    out = capsys.readouterr().out
    return [l for l in out.splitlines() if l.split()[:1] == [kind]], out


def test_lp_row_names_its_coefficient_apart_from_a_parameter_a(tmp_path, capsys):
    f = tmp_path / "fold.toml"
    f.write_text(FOLD)
    (row,), _ = _rows(["continue", str(f), "--vary", "a", "--range=-1:2", "--start", "1"], capsys, "LP")
    fields = row.split()
    assert float(fields[2]) == pytest.approx(0.0, abs=1e-10)  # x' = a - x^2 folds at a = 0, x = 0
    assert not any(t.startswith("a=") for t in fields) and any(t.startswith("nf.a=") for t in fields)


def test_a_pitchfork_is_one_row(tmp_path, capsys):
    f = tmp_path / "pf.toml"
    f.write_text(PITCHFORK)
    # from the bifurcating branch x^2 = a through the pitchfork at a = 0, x = 0 to x < 0
    rows, out = _rows(["continue", str(f), "--set", "a=0.25", "--vary", "a", "--range=-1:1", "--start", "0.5"],
                      capsys, "BP")
    assert len(rows) == 1 and "pitchfork" in rows[0]
    assert abs(float(rows[0].split()[2])) < 1e-2  # located to the step today (issue 8 item 6)
    assert not [l for l in out.splitlines() if l.split()[:1] == ["LP"]]
