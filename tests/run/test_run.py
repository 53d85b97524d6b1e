"""The run layer: Python calls give the CLI's numbers; the CLI imports no numerics beyond bifurc.run."""
import ast
import json
from pathlib import Path

import numpy as np
import pytest

from bifurc import run
from bifurc.cli.main import main

CLI = Path(__file__).resolve().parents[2] / "bifurc" / "cli"
#: what a CLI module may import from bifurc: the run layer, the error types, the JSON helpers of io, the version
# the CLI reaches the numerics through the run layer; the analyses built on it (rotation numbers,
# staircases and tongues; phase diagrams) sit above it (DESIGN.md) and are called directly
ALLOWED = ("bifurc.run", "bifurc.errors", "bifurc.io", "bifurc.__version__", "bifurc.rotation", "bifurc.scan",
           "bifurc.bench",  # and the benchmark runner (a tool, not numerics)
           "bifurc._cache")  # where the cache is (cli.dataclass_code keeps compiled dataclass methods there)


def _bifurc_imports(path):
    """Absolute names of the bifurc modules a cli module imports (relative imports resolved)."""
    out = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out += [a.name for a in node.names if a.name.startswith("bifurc")]
        elif isinstance(node, ast.ImportFrom):
            if node.level == 0:
                base = node.module or ""
            else:
                pkg = ["bifurc", "cli"][: 2 - (node.level - 1)]
                base = ".".join(pkg + ([node.module] if node.module else []))
            if base == "bifurc":  # from .. import run
                out += [f"bifurc.{a.name}" for a in node.names]
            elif base.startswith("bifurc"):
                out.append(base)
    return out


def test_cli_modules_import_no_numerics_beyond_the_run_layer():
    files = sorted(CLI.glob("*.py"))
    assert len(files) >= 8
    bad = {}
    for f in files:
        names = [n for n in _bifurc_imports(f) if not n.startswith("bifurc.cli")
                 and not any(n == a or n.startswith(a + ".") for a in ALLOWED)]
        if names:
            bad[f.name] = names
    assert not bad, bad
    # the scan sees relative imports: continue_.py reaches the run layer through "from .. import run"
    assert "bifurc.run" in _bifurc_imports(CLI / "continue_.py")


def test_equilibria_from_python_equal_the_cli(capsys):
    res = run.continue_equilibria("brusselator", "B", (0.5, 3.0), params={"A": 1, "B": 1},
                                  start=run.EquilibriumStart([1, 1]))
    hb, = res.branches[0].points_of("HB")
    assert hb.lam == pytest.approx(2.0, abs=1e-9)  # B = 1 + A^2
    assert main(["continue", "brusselator", "--set", "A=1,B=1", "--vary", "B", "--range", "0.5:3",
                 "--start", "1,1", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    hbc, = [s for s in doc["special_points"] if s["type"] == "HB"]
    assert hbc["params"]["B"] == hb.lam and hbc["state"] == list(hb.state)
    assert len(doc["branches"][0]["points"]) == len(res.branches[0])
    assert doc["failures"] == [] and res.failures() == []


def test_fold_curve_from_python_equal_the_cli(capsys):
    # adler psi' = nu - K sin psi: folds at nu = +-K, the fold curve in (nu, K) is nu = K (a closed form)
    sec = run.SecondParameter("K", (0.5, 1.5), "LP")
    res = run.continue_equilibria("adler", "nu", (-2, 2), params={"nu": 0, "K": 1}, start=run.EquilibriumStart([0.1]),
                                  second=sec)
    curve = res.branches[1]
    nu, K = curve.param("nu"), curve.param("K")
    assert np.max(np.abs(np.abs(nu) - K)) < 1e-8 and K.min() == pytest.approx(0.5) and K.max() == pytest.approx(1.5)
    assert main(["continue", "adler", "--set", "nu=0,K=1", "--vary", "nu", "--range=-2:2", "--start", "0.1",
                 "--second", "K", "--range", "0.5:1.5", "--curve", "LP", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    pts = doc["branches"][1]["points"]
    assert [p["params"]["K"] for p in pts] == K.tolist() and [p["params"]["nu"] for p in pts] == nu.tolist()


def test_cycles_from_hopf_from_python_equal_the_cli(capsys):
    start = run.CycleStart(from_hopf=True)
    res = run.continue_cycles("brusselator", "B", (1.5, 2.3), params={"A": 1, "B": 1.5}, start=start)
    assert [b.kind for b in res.branches] == ["equilibrium", "periodic orbit"]
    assert res.period_columns[0] is None and res.period_columns[1] is not None
    cyc = res.branches[1]
    T = cyc.u[:, res.period_columns[1]]
    assert T[np.argmin(cyc.lam)] == pytest.approx(2 * np.pi, rel=1e-2)  # born at the Hopf point, omega = 1
    assert main(["continue", "brusselator", "--cycle", "--set", "A=1,B=1.5", "--vary", "B", "--range", "1.5:2.3",
                 "--from-hopf", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert [p["period"] for p in doc["branches"][1]["points"]] == T.tolist()


def test_cycle_step_options_do_not_cut_the_equilibrium_branch_of_from_hopf():
    # --max-points 5 (and a stop value) are the cycles': the equilibrium branch still reaches its Hopf
    # point at B = 1 + A^2 = 2 (before: 'no Hopf point on the equilibrium branch')
    res = run.continue_cycles("brusselator", "B", (1.5, 2.5), params={"A": 1, "B": 1.5},
                              start=run.CycleStart(from_hopf=True),
                              steps=run.Steps(max_points=5, stop_at=(("B", 1.6),)))
    eq, cyc = res.branches
    hb, = eq.points_of("HB")
    assert abs(hb.lam - 2.0) < 1e-8
    assert len(cyc) <= 5 and cyc.status.name == "MAX_POINTS"


def test_find_cycle_equals_the_cli(capsys):
    found = run.find_cycle("stuart_landau", {"mu": 1, "omega": 1, "c": 0}, run.CycleStart(guess=[1.1, 0, 6]))
    assert found.orbit.period == pytest.approx(2 * np.pi, rel=1e-12)
    assert main(["cycle", "stuart_landau", "--set", "mu=1,omega=1,c=0", "--guess", "1.1,0,6", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["period"] == found.orbit.period


def test_options_are_validated():
    with pytest.raises(ValueError, match=r"unknown option\(s\) dss; valid: ds, ds_max, max_points"):
        run.options_from(run.Steps, {"dss": 0.1})
    assert run.options_from(run.Steps, {"ds": 0.1}) == run.Steps(ds=0.1)
    with pytest.raises(ValueError, match=r"ds = -1: expected a finite number > 0"):
        run.Steps(ds=-1)
    with pytest.raises(ValueError, match=r"expected finite numbers A < B"):
        run.SecondParameter("K", (2, 1))
    with pytest.raises(ValueError, match=r"excludes guess"):
        run.CycleStart(guess=[1, 0, 6], from_hopf=True)
    with pytest.raises(ValueError, match=r"winding phi=0.5: expected an integer"):
        run.CycleStart(winding={"phi": 0.5})
    with pytest.raises(Exception, match="frozen|cannot assign"):
        run.Steps().ds = 1.0


def test_bad_choices_are_named_before_computing():
    with pytest.raises(ValueError, match=r"outside --range 0:2"):
        run.continue_equilibria("lorenz", "rho", (0, 2))
    with pytest.raises(ValueError, match=r"--curve 'HB': expected LP, PD or NS for maps"):
        run.continue_equilibria("circle_map", "Omega", (-0.2, 0.2), params={"Omega": 0},
                                second=run.SecondParameter("K", (0.2, 1), "HB"))
    with pytest.raises(ValueError, match=r"--guess 2,0: expected 2 states \(x, y\) followed by the period"):
        run.find_cycle("vanderpol", None, run.CycleStart(guess=[2, 0]))


def test_map_fold_curve_goes_to_the_one_two_parameter_call(capsys):
    """--second on a map follows its fixed point's fold with the map's own problem (f(x) = x), through
    bifurc.continuation.curves.continue_curve; until that lands, a clear refusal (not the flow's system)."""
    import importlib.util
    argv = ["continue", "circle_map", "--set", "Omega=0,K=0.5", "--vary", "Omega", "--range=-0.2:0.2",
            "--start", "0", "--max-points", "300", "--second", "K", "--range", "0.2:1", "--curve", "LP", "--json"]
    rc = main(argv)
    cap = capsys.readouterr()
    if importlib.util.find_spec("bifurc.continuation.curves") is None:
        assert rc == 2 and "continue_curve" in cap.err and "not available yet" in cap.err
        return
    assert rc == 0
    pts = json.loads(cap.out)["branches"][1]["points"]
    # the 0/1 tongue's edges of the circle map: Omega = +-K / (2 pi) (a closed form)
    assert len(pts) > 5
    for p in pts:
        assert abs(p["params"]["Omega"]) == pytest.approx(p["params"]["K"] / (2 * np.pi), abs=1e-10)


def test_starts_are_values():
    assert run.CycleStart(guess=np.array([1.0, 0, 6])) == run.CycleStart(guess=[1, 0, 6])
    assert hash(run.EquilibriumStart([1, 2])) == hash(run.EquilibriumStart((1.0, 2.0)))
    with pytest.raises(ValueError, match=r"guess = .*: expected a vector of finite numbers"):
        run.EquilibriumStart([1, float("nan")])


def test_an_integration_start_that_settles_on_no_equilibrium_says_so():
    """The capsule at eta_in = 5, gamma = 0.05, k_e = 1 is on its locked 1:2 orbit (README, Noguchi's
    Fig. 5a): no equilibrium there, so the end of the integration is no start; the message says the
    integration settled on none (|f| at its end is far from 0) instead of suggesting the
    --start-from-integration that was given."""
    from bifurc.continuation.equilibria import guess_from_integration
    from bifurc.errors import StartFailed
    from bifurc import load_model
    model = load_model("capsule")
    p = {"eta_in": 5.0, "gamma": 0.05, "k_e": 1.0}
    x_end = guess_from_integration(model, p, 500.0)
    assert np.max(np.abs(model.rhs(x_end, p))) > 1e-3  # not near an equilibrium
    with pytest.raises(StartFailed) as err:
        run.continue_equilibria(model, "gamma", (0.01, 1.0), params=p,
                                start=run.EquilibriumStart(from_integration=500.0))
    msg = str(err.value)
    assert "T = 500" in msg and "settled on no equilibrium" in msg and "--start-from-integration" not in msg
