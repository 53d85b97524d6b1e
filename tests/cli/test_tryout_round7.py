"""Defects found by the seventh tryout (the README as a tutorial, the run layer, bench, analyses,
phase-diagram), each test failing before its fix."""
import json
import re
import shlex
from pathlib import Path

import numpy as np
import pytest

from bifurc.cli.main import main

ROOT = Path(__file__).resolve().parents[2]
README = (ROOT / "README.md").read_text()


def test_readme_lists_every_built_in_model():
    """The README's list of built-in models left out ``henon`` (``bifurc models`` lists it, and the README's
    own ``bifurc continue henon ...`` example uses it): every model file under ``models/`` is named there."""
    para = README.split("Built-in (`bifurc models` lists them", 1)[1].split("A model file is TOML", 1)[0]
    named = set(re.findall(r"`([a-z_0-9]+)`", para))
    files = {p.stem for p in (ROOT / "models").iterdir() if p.suffix in (".toml", ".py") and p.stem != "__init__"}
    assert files <= named, sorted(files - named)


def test_readme_forced_oscillator_command_runs_as_written(tmp_path, monkeypatch, capsys):
    """``bifurc rotation forced.toml --set A=3,w=1 --section "x=0, up"`` (README) named a file the README
    never gave ('model file not found'); the README now holds it. Truth: a 1:1 locked response repeats
    with the forcing, period 2 pi / w, one upward crossing of x = 0 per period."""
    block = README.split("`forced.toml`", 1)[1].split("```toml\n", 1)[1].split("```", 1)[0]
    (tmp_path / "forced.toml").write_text(block)
    monkeypatch.chdir(tmp_path)
    line = next(ln for ln in README.splitlines() if ln.strip().startswith("bifurc rotation forced.toml"))
    argv = shlex.split(line.split("#")[0])[1:]
    assert main(argv + ["--T", "400", "--transient", "100", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["locked"] and doc["ratio"] == [1, 1] and doc["crossings"] == 1
    assert doc["orbit"]["period"] == pytest.approx(2 * np.pi, rel=1e-10)


@pytest.mark.parametrize("address, expected", [
    ("tcp://127.0.0.1:1", "--scheduler tcp://127.0.0.1:1: no dask scheduler answered there (Timed out trying to connect"),
    ("localhost:1234", "--scheduler localhost:1234: expected an address like tcp://host:8786")])
def test_phase_diagram_scheduler_that_does_not_answer_is_bad_input(address, expected, tmp_path, capsys):
    """``bifurc phase-diagram vesicle ... --scheduler tcp://127.0.0.1:1`` (no scheduler there) ended after
    dask's connect timeout with distributed's traceback ('OSError: Timed out trying to connect') and exit 1;
    the address is bad input: exit 2 naming the flag, nothing written."""
    dask = pytest.importorskip("dask")
    pytest.importorskip("distributed")
    out = tmp_path / "pd"
    with dask.config.set({"distributed.comm.timeouts.connect": "1s"}):
        rc = main(["phase-diagram", "vesicle", "--x", "eta_in", "--x-range", "4:8", "--y", "gamma", "--y-range",
                   "0.1:2", "--out", str(out), "--scheduler", address, "--no-progress"])
    err = capsys.readouterr().err
    assert rc == 2 and expected in err and "Traceback" not in err, err
    assert not out.exists() or not any(out.iterdir())


def test_cycle_json_file_is_the_printed_document(tmp_path, capsys):
    """``bifurc cycle vanderpol --guess 2,0,6.6 --out DIR --json`` printed ``"status": "converged"`` but wrote
    ``"status": "CONVERGED"`` into DIR/cycle.json (the orbit's document held the Status enum, which the
    files' encoder writes by name): the file is now the printed document, status as README's
    ``Status.CONVERGED == "converged"``."""
    assert main(["cycle", "vanderpol", "--guess", "2,0,6.6", "--out", str(tmp_path / "c"), "--json"]) == 0
    printed = json.loads(capsys.readouterr().out)
    saved = json.loads((tmp_path / "c" / "cycle.json").read_text())
    assert printed["status"] == "converged" and saved == printed
def test_save_cycle_and_save_integration_need_no_document(tmp_path, capsys):
    """``run.save_cycle(found, DIR)`` and ``run.save_integration(res, DIR)`` (README: 'a run's files as one
    set') raised "TypeError: missing 1 required positional argument: 'doc'": the JSON document was built
    by the CLI alone. Now the run layer builds it (``cycle_doc``, ``integration_doc``), the CLI prints the
    same. Truth: van der Pol's period at mu = 1, 6.6632868593 (the literature's), and its trajectory by
    scipy's DOP853 on the equations typed in here."""
    from scipy.integrate import solve_ivp

    from bifurc import run
    found = run.find_cycle("vanderpol", {"mu": 1.0}, run.CycleStart(guess=[2.0, 0.0, 6.6]))
    files = run.save_cycle(found, tmp_path / "cyc")
    assert sorted(Path(f).name for f in files) == ["cycle.json", "cycle.npz", "cycle.png"]
    doc = json.loads((tmp_path / "cyc" / "cycle.json").read_text())
    assert doc["model"] == "vanderpol" and doc["period"] == pytest.approx(6.6632868593, abs=1e-9)
    assert doc["status"] == "converged" and len(doc["multipliers"]) == 1
    res = run.integrate_model("vanderpol", 20.0, params={"mu": 1.0}, x0=[2.0, 0.0])
    run.save_integration(res, tmp_path / "int")
    idoc = json.loads((tmp_path / "int" / "integrate.json").read_text())
    ref = solve_ivp(lambda t, z: [z[1], (1 - z[0] ** 2) * z[1] - z[0]], (0, 20.0), [2.0, 0.0], method="DOP853",
                    rtol=1e-12, atol=1e-12)
    assert idoc["T"] == 20.0 and np.allclose([idoc["final_state"]["x"], idoc["final_state"]["y"]], ref.y[:, -1],
                                             atol=1e-8)
    # the CLI's documents are these
    assert main(["integrate", "vanderpol", "--T", "20", "--x0", "2,0", "--json"]) == 0
    cli = json.loads(capsys.readouterr().out)
    assert {k: v for k, v in cli.items() if k != "wall_s"} == {k: v for k, v in idoc.items()
                                                               if k not in ("wall_s", "files")}
    assert main(["cycle", "vanderpol", "--guess", "2,0,6.6", "--json"]) == 0
    cli = json.loads(capsys.readouterr().out)
    assert cli == {k: v for k, v in doc.items() if k != "files"}


def test_readme_step_function_api_is_where_it_says():
    """README's Checkpoints named the engine's step function ``bifurc.continuation.start / step / result``:
    ``from bifurc.continuation import start`` raised ImportError (they are ``bifurc.continuation.engine``'s).
    The README's calls run as written, one pickled round trip in between, and give the branch of
    ``continuation()``. Truth: the Brusselator's Hopf point at B = 1 + A^2 = 2."""
    import pickle

    import bifurc
    from bifurc.continuation import PALC, ContinuationOptions, EquilibriumProblem, continuation
    para = README.split("## Checkpoints", 1)[1].split("##", 1)[0]
    mod = re.search(r"`(bifurc\.continuation\.engine)`: `state = start\(problem, method, options\)`, then "
                    r"`step\(problem, state\)` until\s+`state\.done`, then `result\(problem, state\)`", para)
    assert mod, para
    engine = __import__(mod.group(1), fromlist=["start"])
    problem = EquilibriumProblem(bifurc.load_model("brusselator"), "B", {"A": 1.0, "B": 1.0}, [1.0, 1.0])
    method, options = PALC(), ContinuationOptions(lam_min=0.5, lam_max=3.0, ds=0.05, ds_max=0.1, direction=0)
    state = engine.start(problem, method, options)
    while not state.done:
        state = pickle.loads(pickle.dumps(engine.step(problem, state)))
    branch = engine.result(problem, state)
    hb = [sp for sp in branch.special_points if sp.kind == "HB"]
    assert len(hb) == 1 and abs(hb[0].lam - 2.0) < 1e-9
    assert np.array_equal(branch.lam, continuation(problem, method, options).lam)
