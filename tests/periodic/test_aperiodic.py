"""Issue 10 item 5: a chaotic attractor has no cycle to converge to; say so.

Truth: the Lorenz system at sigma = 10, rho = 28, beta = 8/3 is chaotic (its largest Lyapunov
exponent is about 0.9): no close return of a trajectory on it closes into an attracting cycle.
"""
import json

import bifurc
from bifurc.cli.main import main
from bifurc.periodic import CycleProblem, cycle_from_integration
from bifurc.results import Status


def test_lorenz_chaos_is_reported_as_aperiodic():
    m = bifurc.load_model("lorenz")
    orbit, _ = cycle_from_integration(CycleProblem(m, {"rho": 28.0}), transient=200.0)
    assert not orbit.converged
    assert orbit.status == Status.APERIODIC
    assert "aperiodic" in orbit.message and "close returns" in orbit.message


def test_cli_cycle_lorenz_chaos_exit_1(capsys):
    rc = main(["cycle", "lorenz", "--set", "rho=28", "--from-integration", "200", "--json"])
    assert rc == 1
    doc = json.loads(capsys.readouterr().out)
    assert doc["status"] == "aperiodic" and "aperiodic" in doc["message"]
