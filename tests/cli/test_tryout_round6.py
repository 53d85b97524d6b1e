"""Defects found by the sixth tryout (return-map, integrate, cycle, continue, models and the files), each
test failing before its fix."""
import pytest

from bifurc.cli.main import main


@pytest.mark.parametrize("text, line, what", [
    ('import math\nraise RuntimeError("boom")\n', 2, "RuntimeError: boom"),
    ("def f(:\n", 1, "SyntaxError"),
    ("import bifurc\n\ndef build_model():\n    return 1 / 0\n", 4, "ZeroDivisionError"),
    ("import no_such_module_of_bifurc\n", 1, "ModuleNotFoundError")])
def test_a_python_model_file_that_fails_is_bad_input(text, line, what, tmp_path, capsys):
    """``bifurc models broken.py`` (a file raising at its top, a syntax error, ``build_model()`` raising)
    ended with the file's traceback and exit 1; a malformed model file is bad input: exit 2 naming the
    file, the line and the error."""
    f = tmp_path / "broken.py"
    f.write_text(text)
    assert main(["models", str(f)]) == 2
    err = capsys.readouterr().err
    assert f"{f}:line {line}:" in err and what in err and "Traceback" not in err


@pytest.mark.parametrize("table, expected", [("{default = 5, min = 0, max = 1}", "expected a <= 1"),
                                             ("{default = -0.5, min = 0}", "expected a >= 0"),
                                             ("{default = 0.5, min = 1, max = 0}", "expected a >= 1")])
def test_a_default_outside_its_own_bounds_is_a_bad_model_file(table, expected, tmp_path, capsys):
    """A TOML file with ``a = {default = 5, min = 0, max = 1}`` loaded (``bifurc models`` printed
    'a  5  [0, 1]') and every run with the default then failed with "parameter 'a' = 5.0 is out of
    bounds", as if the user had given it; the file is refused when loaded, naming the parameter."""
    f = tmp_path / "m.toml"
    f.write_text(f'name = "m"\n[states]\nx = 1.0\n[parameters]\na = {table}\n[equations]\nx = "a - x"\n')
    assert main(["models", str(f)]) == 2
    err = capsys.readouterr().err
    assert str(f) in err and "the default a = " in err and expected in err and "Traceback" not in err


def test_a_default_on_its_bound_loads(tmp_path, capsys):
    """The check refuses only what is outside: a default on a (non-strict) bound loads and integrates
    (x' = a - x from x = 1 with a = 0: x(1) = exp(-1))."""
    import math
    f = tmp_path / "m.toml"
    f.write_text('name = "m"\n[states]\nx = 1.0\n[parameters]\na = {default = 0, min = 0, max = 1}\n'
                 '[equations]\nx = "a - x"\n')
    assert main(["integrate", str(f), "--T", "1", "--json"]) == 0
    import json
    doc = json.loads(capsys.readouterr().out)
    assert doc["final_state"]["x"] == pytest.approx(math.exp(-1), rel=1e-12)
