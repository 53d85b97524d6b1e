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
