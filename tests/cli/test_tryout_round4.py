"""Defects found by trying bifurc as a new user, fourth round (one test per defect, each failing before
its fix). The models are written here, with their closed forms."""
from __future__ import annotations

import json

import pytest

from bifurc.cli.main import main

#: Sel'kov's glycolysis model: equilibrium (b, b / (a + b^2)), Hopf points where the trace
#: 2 b^2 / (a + b^2) - 1 - a - b^2 vanishes: b^2 = (1 - 2a +- sqrt(1 - 8a)) / 2, at a = 0.08
#: b = sqrt(0.12) and sqrt(0.72), omega = sqrt(a + b^2).
SELKOV = """
name = "selkov"
kind = "flow"
[states]
x = 0.5
y = 0.5
[parameters]
a = 0.08
b = 0.6
[equations]
x = "-x + a*y + x**2*y"
y = "b - a*y - x**2*y"
"""


@pytest.fixture
def selkov(tmp_path):
    f = tmp_path / "selkov.toml"
    f.write_text(SELKOV)
    return str(f)


def _run(selkov, *extra):
    return main(["continue", selkov, "--vary", "b", "--range", "0.1:1.2", "--start", "0.6,1.36", "--no-progress",
                 *extra])


def test_step_below_the_spacing_of_doubles_is_bad_input(selkov, capsys):
    """``--ds 1e-18`` (a step that moves no number at b = 0.6) gave 6 equal points and 'the branch closed on
    itself after arclength 3.1e-17', exit 0, with neither Hopf point; it is refused (exit 2) naming the
    value and the smallest step that can move the parameter."""
    assert _run(selkov, "--ds", "1e-18") == 2
    err = capsys.readouterr().err
    assert "1e-18" in err and "--ds" in err and "Traceback" not in err, err
    assert _run(selkov, "--ds", "1e-15", "--json") == 0  # a short step that moves is taken
    doc = json.loads(capsys.readouterr().out)
    hb = sorted(sp["params"]["b"] for sp in doc["special_points"] if sp["type"] == "HB")
    assert hb == pytest.approx([0.12 ** 0.5, 0.72 ** 0.5], abs=1e-10)


@pytest.mark.parametrize("flag", ["--at", "--stop-at"])
def test_period_of_equilibria_is_refused_naming_the_flag(selkov, capsys, flag):
    """``--at period=3`` without ``--cycle`` gave 'user point name 'period': expected one of b, a': no flag
    named, and 'a', which the same check refuses for ``--at a=1``, offered as valid."""
    assert _run(selkov, flag, "period=3") == 2
    err = capsys.readouterr().err
    assert f"{flag} period=3" in err and "'b'" in err and "--cycle" in err and "one of b, a" not in err, err


@pytest.mark.parametrize("argv", [["continue", "brusselator", "--set", "A=1,B=1.5", "--vary", "B", "--range", "1.5:3",
                                   "--cycle", "--from-hopf", "--no-progress"],
                                  ["cycle", "vanderpol", "--guess", "2,0,6.6"]])
def test_too_many_segments_is_bad_input(argv, capsys):
    """``--segments 1000000`` ended in numpy's ArrayMemoryError traceback (a dense 2000001 x 2000001 shooting
    Jacobian: 29 TiB), exit 1; it is refused (exit 2) naming the value and the most segments allowed."""
    assert main(argv + ["--segments", "1000000"]) == 2
    err = capsys.readouterr().err
    assert "1000000" in err and "--segments" in err and "64" in err and "Traceback" not in err, err


def test_curve_on_a_constant_parameter_is_not_stretched_over_roundoff():
    """The Stuart-Landau oscillator's Hopf curve in (mu, c) is mu = 0 (to 1e-16): curve.png stretched mu's
    axis over the round-off (ticks from -1e-16 to 1e-16, the curve drawn as a slanted line); the axis now
    spans +-0.05 about 0, as branch.png's y axis already did."""
    from bifurc import run
    from bifurc.plot import continuation_axes, curve_axes
    r = run.continue_equilibria("stuart_landau", "mu", (-0.5, 0.5), params={"mu": -0.2},
                                start=run.EquilibriumStart([0.0, 0.0]),
                                second=run.SecondParameter("c", (-1.0, 1.0), "HB"))
    curve = r.branches[-1]
    assert abs(curve.param("mu")).max() < 1e-12 and curve.lam.min() == -1.0 and curve.lam.max() == 1.0
    _, curves = continuation_axes(r)
    lo, hi = curve_axes(r, curves).get_xlim()
    assert hi - lo >= 0.05


def test_start_that_fails_still_prints_the_json_document(tmp_path, capsys):
    """x' = a + x^2 has no equilibrium for a > 0: ``--json`` printed nothing on stdout (only the error on
    stderr, exit 1), so ``... --json | jq`` met an empty document; it prints one with the failure in
    ``"failures"``, as a branch that ends by failure does."""
    f = tmp_path / "noeq.toml"
    f.write_text('name = "noeq"\nkind = "flow"\n[states]\nx = 0.0\n[parameters]\na = 1.0\n'
                 '[equations]\nx = "a + x**2"\n')
    assert main(["continue", str(f), "--vary", "a", "--range", "0.5:2", "--no-progress", "--json"]) == 1
    out = capsys.readouterr()
    doc = json.loads(out.out)
    assert doc["branches"] == [] and "starting point" in doc["failures"][0]["message"], doc
    assert "starting point" in out.err


@pytest.mark.parametrize("command", [["continue", "--vary", "b", "--range", "0.1:1.2", "--cycle"], ["cycle"]])
def test_integration_onto_an_equilibrium_is_a_failed_start(selkov, capsys, command):
    """Sel'kov at b = 0.2 (below its first Hopf point sqrt(0.12)) settles on its stable equilibrium: ``--cycle
    --from-integration 200`` answered 'the trajectory does not move (an equilibrium?)' as bad input (exit 2)
    and ``--json`` printed nothing; no cycle found is a failed start (exit 1) with the JSON document."""
    argv = [command[0], selkov, *command[1:], "--set", "b=0.2", "--from-integration", "200", "--json"]
    assert main(argv + (["--no-progress"] if command[0] == "continue" else [])) == 1
    doc = json.loads(capsys.readouterr().out)
    assert doc["status"] == "start_failed" and "equilibrium" in doc["message"], doc


def test_a_period_value_at_or_below_zero_is_refused(capsys):
    """--at period=-1 / --stop-at period=0 were accepted and never reached (a period is positive)."""
    for flag in ("--at", "--stop-at"):
        rc = main(["continue", "brusselator", "--cycle", "--from-hopf", "--set", "A=1,B=1.5", "--vary", "B",
                   "--range", "1.5:2.5", flag, "period=-1", "--no-progress"])
        err = capsys.readouterr().err
        assert rc == 2 and f"{flag} period=-1" in err and "expected a period > 0" in err


def test_a_restart_from_another_models_diagram_says_so(tmp_path, capsys):
    """--from DIR with a model other than the diagram's: its parameters and state size named, not a
    continuation of the wrong model from the labelled state."""
    out = tmp_path / "v"
    assert main(["continue", "brusselator", "--set", "A=1,B=1", "--vary", "B", "--range", "1:3", "--start", "1,1",
                 "--out", str(out), "--no-progress"]) == 0
    capsys.readouterr()
    rc = main(["continue", "vanderpol", "--vary", "mu", "--range", "-1:1", "--from", str(out), "--label", "2",
               "--no-progress"])
    err = capsys.readouterr().err
    assert rc == 2 and "parameters A, B" in err and "model 'vanderpol' has mu" in err
