"""Safe TOML model files: the documented format loads, malformed files give located errors,
and nothing in a file is ever evaluated."""
import math

import numpy as np
import pytest
import sympy as sp

import bifurc
from bifurc.errors import ModelError, ParseError
from bifurc.model import parse_expression

BRUSSELATOR = '''
name = "brusselator"
kind = "flow"
[states]
x = 1.0
y = 3.0
[parameters]
A = 1.0
B = 3.0
[angles]
[definitions]
[equations]
x = "A - (B + 1)*x + x**2*y"
y = "B*x - x**2*y"
'''


def write(tmp_path, text, name="m.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_issue_format_loads_and_evaluates(tmp_path):
    m = bifurc.load_model(write(tmp_path, BRUSSELATOR))
    assert m.state_names == ("x", "y") and m.param_names == ("A", "B")
    assert m.defaults == {"A": 1.0, "B": 3.0}
    x, y, A, B = 0.7, 2.1, 1.3, 2.9
    np.testing.assert_allclose(m.rhs([x, y], {"A": A, "B": B}),
                               [A - (B + 1) * x + x * x * y, B * x - x * x * y], rtol=1e-14)
    np.testing.assert_allclose(m.jacobian([x, y], {"A": A, "B": B}),
                               [[-(B + 1) + 2 * x * y, x * x], [B - 2 * x * y, -x * x]], rtol=1e-14)


def test_full_format(tmp_path):
    text = '''
name = "pend"
description = "forced pendulum"
[states]
th = 0.1
v = 0.0
[parameters]
g = {default = 9.81, min = 0, description = "gravity"}
c = 0.1
[constants]
L = 2.0
[angles]
th = "2*pi"
[definitions]
w2 = "g/L"
[equations]
th = "v"
v = "-w2*sin(th) - c*v + where(v > 0, 0.0, 0.0) + piecewise((0, th < -100), (0, True))"
[domain]
"|v| < 100" = "100 - abs(v) > 0"
[outputs]
energy = "v**2/2 - w2*cos(th)"
'''
    m = bifurc.load_model(write(tmp_path, text))
    assert m.angles == {"th": pytest.approx(2 * math.pi)}
    np.testing.assert_allclose(m.rhs([0.5, 0.2]), [0.2, -9.81 / 2 * math.sin(0.5) - 0.02])
    assert m.output_values([0.0, 1.0])["energy"] == pytest.approx(0.5 - 9.81 / 2)
    assert m.in_domain([0, 50]) and not m.in_domain([0, 150])
    with pytest.raises(bifurc.ParameterError, match="g >= 0"):
        m.rhs([0, 0], {"g": -1})


def test_map_kind(tmp_path):
    m = bifurc.load_model("circle_map")
    assert m.kind == "map"
    Om, K, x = 0.2, 0.8, 0.3
    assert m.rhs([x], {"Omega": Om, "K": K})[0] == pytest.approx(x + Om - K / (2 * math.pi) * math.sin(2 * math.pi * x))
    with pytest.raises(ModelError, match="map"):
        bifurc.integrate(m, [0.1], 1.0)


@pytest.mark.parametrize("expr,token", [
    ("__import__('os').system('true')", "__import__"),
    ("x.__class__", "x.__class__"),
    ("(lambda: 1)()", "lambda"),
    ("eval('1')", "eval"),
    ("open('f')", "open"),
    ("[x for x in y]", "[x for x in y]"),
    ("'abc'", "'abc'"),
    ("x +* y", None),
    ("zz + x", "zz"),
])
def test_forbidden_or_unknown_constructs(tmp_path, expr, token):
    text = BRUSSELATOR.replace('y = "B*x - x**2*y"', f"y = \"{expr}\"")
    p = write(tmp_path, text)
    with pytest.raises(ParseError) as ei:
        bifurc.load_model(p)
    msg = str(ei.value)
    assert str(p) in msg and "line 14" in msg
    if token:
        assert token in msg


def test_parse_expression_builds_sympy_without_eval():
    x = sp.Symbol("x", real=True)
    e = parse_expression("2*sin(x)**2 + exp(-x) - 3/4", {"x": x})
    assert sp.simplify(e - (2 * sp.sin(x) ** 2 + sp.exp(-x) - sp.Rational(3, 4))) == 0


def test_malformed_toml_names_file_and_line(tmp_path):
    p = write(tmp_path, BRUSSELATOR.replace("B = 3.0", "B = = 3.0"))
    with pytest.raises(ParseError, match=r"m\.toml:line 9.*B = = 3.0"):
        bifurc.load_model(p)


def test_structural_errors(tmp_path):
    with pytest.raises(ParseError, match="no equation for states"):
        bifurc.load_model(write(tmp_path, BRUSSELATOR.replace('y = "B*x - x**2*y"', "")))
    with pytest.raises(ParseError, match="not a state"):
        bifurc.load_model(write(tmp_path, BRUSSELATOR.replace('[equations]', '[equations]\nz = "1"')))
    with pytest.raises(ParseError, match="unknown top-level key"):
        bifurc.load_model(write(tmp_path, "colour = 1\n" + BRUSSELATOR))
    with pytest.raises(ModelError, match="unknown model 'nope'.*capsule"):
        bifurc.load_model("nope")
    with pytest.raises(ModelError, match="does not exist"):
        bifurc.load_model(str(tmp_path / "missing.toml"))


@pytest.mark.parametrize("name", ["x", "A"])
def test_an_output_named_like_a_state_or_parameter_is_refused(tmp_path, name):
    """An output ``x`` beside the state ``x`` loaded, and every expression naming ``x`` (a section, an
    event) read the state: the output could not be reached by its name."""
    with pytest.raises(ModelError, match=rf"outputs named like a state, parameter or constant: \['{name}'\]"):
        bifurc.load_model(write(tmp_path, BRUSSELATOR + f'[outputs]\n{name} = "x*y"\n'))


def test_builtin_models_all_load():
    names = bifurc.available_models()
    for n in ["capsule", "vesicle", "fixed_shape", "lorenz", "brusselator", "vanderpol",
              "stuart_landau", "adler", "coupled_phases", "circle_map"]:
        assert n in names
        m = bifurc.load_model(n)
        assert np.all(np.isfinite(m.rhs(m.x0)))


@pytest.mark.parametrize("value", ['"1e999999**99999"', '"10**400"', '1e999999', 'nan', '"exp(1000)"'])
def test_constant_overflowing_a_double_is_refused_naming_file_and_line(tmp_path, value):
    # the [constants] table of BRUSSELATOR-like files; the constant's line is line 10 here
    text = ('name = "c"\n[states]\nx = 1.0\n[parameters]\nA = 1.0\n\n\n\n[constants]\n'
            f'big = {value}\n[equations]\nx = "A - big*x"\n')
    p = write(tmp_path, text)
    with pytest.raises(ParseError) as ei:
        bifurc.load_model(p)
    msg = str(ei.value)
    assert str(p) in msg and "line 10" in msg and ("overflows a double" in msg or "not a finite double" in msg)


def test_huge_constant_inside_an_equation_is_refused(tmp_path):
    p = write(tmp_path, BRUSSELATOR.replace('y = "B*x - x**2*y"', 'y = "B*x - 9**9**9**9*y"'))
    with pytest.raises(ParseError, match=r"line 14: the constant overflows a double.*'9\*\*9\*\*9'"):
        bifurc.load_model(p)
    # what fits in a double stays exact: 2**1000 ~ 1.07e301
    x = sp.Symbol("x", real=True)
    assert parse_expression("2**1000*x", {"x": x}) == sp.Integer(2) ** 1000 * x


def test_caret_says_use_double_star(tmp_path):
    p = write(tmp_path, BRUSSELATOR.replace('y = "B*x - x**2*y"', 'y = "B*x - x^2*y"'))
    with pytest.raises(ParseError, match=r"line 14: '\^' is not a power: use \*\* for powers"):
        bifurc.load_model(p)


@pytest.mark.parametrize("expr,col,token", [("x + * y", 5, "*"), ("x*y )", 5, ")"), ("sin(x", 4, "(")])
def test_syntax_error_points_at_the_token(expr, col, token):
    x, y = sp.symbols("x y", real=True)
    with pytest.raises(ParseError) as ei:
        parse_expression(expr, {"x": x, "y": y})
    assert ei.value.token == token and f"at column {col}" in str(ei.value)
