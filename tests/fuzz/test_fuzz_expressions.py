"""Property-based tests of the expression parser, the section grammar and TOML model files:
any input either parses or raises the library's own error (ParseError / ModelError), never
another exception, never runs code, never hangs."""
import pytest
import sympy as sp
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import bifurc
from bifurc.errors import ModelError
from bifurc.model import parse_expression

from fuzz.hostile import HOSTILE, hostile_text

SETTINGS = settings(max_examples=40, deadline=2000, database=None,
                    suppress_health_check=[HealthCheck.function_scoped_fixture])
X, Y = sp.symbols("x y", real=True)


def _expr_ok(text):
    try:
        e = parse_expression(text, {"x": X, "y": Y})
    except ModelError:
        return None
    assert isinstance(e, sp.Basic)
    return e


@pytest.mark.parametrize("text", HOSTILE)
def test_hostile_expressions(text, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    _expr_ok(text)
    assert not (tmp_path / "PWNED").exists()


@SETTINGS
@given(st.one_of(hostile_text, st.builds(lambda a, op, b: f"{a}{op}{b}", hostile_text,
                                         st.sampled_from(["+", "*", "**", "/", "-", ",", " "]), hostile_text)))
def test_expression_fuzz(text):
    _expr_ok(text)


@SETTINGS
@given(st.recursive(st.sampled_from(["x", "y", "1", "2.5", "pi", "1e300"]),
                    lambda s: st.one_of(st.builds(lambda a, b: f"({a})**({b})", s, s),
                                        st.builds(lambda a, b: f"{a}*{b}", s, s),
                                        st.builds(lambda a: f"exp({a})", s), st.builds(lambda a: f"-{a}", s)),
                    max_leaves=12))
def test_nested_expression_fuzz(text):
    """Random nesting of powers and exponentials: a sympy expression or a ParseError, quickly."""
    _expr_ok(text)


@pytest.fixture(scope="module")
def capsule():
    return bifurc.load_model("capsule")


@SETTINGS
@given(st.one_of(hostile_text, st.builds(lambda a, b, c: f"{a}={b},{c}", st.sampled_from(["theta", "alpha", "phi",
                                                                                        "psi", "F", "x"]),
                                         hostile_text, st.sampled_from(["alpha>0.2", "up", "down", "", "either",
                                                                        "theta<1e999", "sideways"]))))
def test_section_fuzz(capsule, text):
    try:
        s = bifurc.parse_section(text, capsule)
    except ModelError:
        return
    assert s is not None


TEMPLATE = """name = "fz"
kind = "flow"
[states]
x = 1.0
[parameters]
a = {param}
[constants]
c = {const}
[equations]
x = {eq}
"""


def _toml_str(s):
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def _load(tmp_path, text, name="fz.toml"):
    p = tmp_path / name
    p.write_text(text, encoding="utf-8", errors="surrogatepass") if isinstance(text, str) else p.write_bytes(text)
    try:
        return bifurc.load_model(p)
    except ModelError:
        return None


@SETTINGS
@given(eq=hostile_text, const=st.sampled_from(["1.0", "nan", "inf", "-inf", "1e308", '"x"', '"1e999999"',
                                               '"9**9**9**9"', "[1, 2]", "{a = 1}", "true"]),
       param=st.sampled_from(["1.0", "nan", "inf", '"a"', "{default = 1, min = 2}", "{default = nan}", "1e999"]))
def test_toml_model_fuzz(tmp_path, monkeypatch, eq, const, param):
    monkeypatch.chdir(tmp_path)
    m = _load(tmp_path, TEMPLATE.format(param=param, const=const, eq=_toml_str(eq)))
    assert not (tmp_path / "PWNED").exists()
    if m is not None:
        assert m.state_names == ("x",)


@SETTINGS
@given(st.binary(max_size=200))
def test_toml_random_bytes(tmp_path, data):
    _load(tmp_path, data)


@SETTINGS
@given(st.text(max_size=300))
def test_toml_random_text(tmp_path, text):
    _load(tmp_path, text.encode("utf-8", "surrogatepass"))


@pytest.mark.parametrize("const", ['"1e999999**99999"', '"1e999999"', '"1e308*10"', "1e999"])
def test_constant_overflowing_a_double_is_refused(tmp_path, const):
    """Issue 13: a constant no double can hold is refused at load, naming the file and line."""
    with pytest.raises(ModelError) as exc:
        bifurc.load_model(_write(tmp_path, TEMPLATE.format(param="1.0", const=const, eq='"c*x"')))
    assert "fz.toml" in str(exc.value) and "line" in str(exc.value)


def _write(tmp_path, text):
    p = tmp_path / "fz.toml"
    p.write_text(text)
    return p
