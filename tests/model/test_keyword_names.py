"""A parameter named like a Python keyword (``lambda``, as AUTO and MatCont users write) is usable in
expressions (it was a syntax error at the keyword)."""
import numpy as np
import pytest
import sympy as sp

from bifurc import continue_equilibrium, load_model
from bifurc.errors import ParseError
from bifurc.model.expr import parse_expression

PP = '''name = "pp"
kind = "flow"
[states]
x = 0.5
y = 0.5
[parameters]
lambda = 0.5
K = 2.0
[equations]
x = "x*(1 - x/K) - x*y/(1 + x)"
y = "x*y/(1 + x) - lambda*y"
'''


def test_keyword_name_parses():
    lam, y, lamA = sp.symbols("lambda y lambdA")
    assert parse_expression("lambda*y - lambdA", {"lambda": lam, "y": y, "lambdA": lamA}) == lam * y - lamA
    with pytest.raises(ParseError, match=r"unknown name 'lambdA' \(known: lambda, y\)"):  # no alias leaks
        parse_expression("lambdA*y", {"lambda": lam, "y": y})
    with pytest.raises(ParseError, match="not allowed"):  # a keyword that is not a name stays refused
        parse_expression("lambda x: x", {"x": y})


def test_predator_prey_hopf_in_lambda(tmp_path):
    """Rosenzweig-MacArthur: equilibrium x = lambda/(1 - lambda); Hopf where x = (K - 1)/2, i.e. lambda = 1/3
    at K = 2, with y = (1 + x)(1 - x/K) = 1.125."""
    f = tmp_path / "pp.toml"
    f.write_text(PP)
    m = load_model(str(f))
    br = continue_equilibrium(m, "lambda", {"lambda": 0.5, "K": 2.0}, [1.0, 0.5], lam_range=(0.1, 0.6))
    hb, = [s for s in br.special_points if s.kind == "HB"]
    assert hb.lam == pytest.approx(1 / 3, abs=1e-9)
    assert np.allclose(hb.state, [0.5, 1.125], atol=1e-9)
