"""Fixtures of the periodic-orbit tests: models written as TOML files (not built in). Tests marked ``slow``
here are skipped unless a marker expression is given (``pytest -m slow tests/periodic``)."""
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent


def pytest_collection_modifyitems(config, items):
    if config.getoption("markexpr", ""):
        return
    skip = pytest.mark.skip(reason="slow periodic-orbit case: run with -m slow")
    for item in items:
        if "slow" in item.keywords and HERE in Path(str(item.fspath)).resolve().parents:
            item.add_marker(skip)

from bifurc import load_model


@pytest.fixture(scope="module")
def tor():
    """AUTO's demo tor: ``(model, problem, branch)``, its cycle branch in rn over [-0.7, -0.4] from an
    integration at rn = -0.6 (PD, NS, LPC and the Hopf end of the asymmetric cycles)."""
    from bifurc import run
    from bifurc.continuation import ContinuationOptions
    from bifurc.periodic import CycleContinuationProblem
    from bifurc.periodic.segments import continue_cycle_adaptive
    m = load_model("tor")
    found = run.find_cycle(m, {"rn": -0.6}, run.CycleStart(from_integration=1000, x0=[0.1, 0.1, 0.1]))
    prob = CycleContinuationProblem(found.problem, "rn", found.orbit)
    branch, prob = continue_cycle_adaptive(prob, options=ContinuationOptions(
        lam_min=-0.7, lam_max=-0.4, direction=0, ds=0.005, ds_max=0.05, max_points=400))
    return m, prob, branch



# A circle of radius 1 around (a, 0), run at unit angular speed: period 2 pi, radial
# multiplier exp(-2 * 2 pi) (r' = r (1 - r^2) has slope -2 at r = 1), for every a.
CIRCLE = """
name = "drifting_circle_test"
kind = "flow"
[states]
x = 1.0
y = 0.0
[parameters]
a = 0.0
[equations]
x = "-y + (x - a)*(1 - (x - a)**2 - y**2)"
y = "(x - a) + y*(1 - (x - a)**2 - y**2)"
"""


# The Bogdanov-Takens normal form (Kuznetsov sec. 8.4) and the same field time-reversed (its cycles
# unstable, for the adaptive-segment tests).
BT = """
name = "bt_normal_form_test"
kind = "flow"
[states]
x = 0.0
y = 0.0
[parameters]
b1 = 0.0
b2 = -0.5
[equations]
x = "y"
y = "b1 + b2*x + x**2 - x*y"
"""

BT_REVERSED = """
name = "bt_reversed_test"
kind = "flow"
[states]
x = 0.0
y = 0.0
[parameters]
b1 = 0.0
b2 = -0.5
[equations]
x = "-y"
y = "-(b1 + b2*x + x**2 - x*y)"
"""


# The damped pendulum with a constant torque: its rotating cycles (winding 1 in th) end on the saddle
# loop at tau* ~ 0.5973832 (g = 0.5), where the period diverges.
PENDULUM = """
name = "torqued_pendulum_test"
kind = "flow"
[states]
th = 0.0
v = 4.0
[parameters]
tau = 2.0
g = 0.5
[angles]
th = "2*pi"
[equations]
th = "v"
v = "tau - sin(th) - g*v"
"""


def _toml_model(tmp_path_factory, name, text):
    path = tmp_path_factory.mktemp("models") / f"{name}.toml"
    path.write_text(text)
    return load_model(str(path))


@pytest.fixture(scope="module")
def capsule_orbit():
    """The capsule's swinging cycle at (eta_in, gamma, k_e) = (5.7, 1.2, 1), from an integration: (model,
    problem, orbit); per module, as the corrector's and the predictor's tests count evaluations on it."""
    from bifurc.periodic import CycleProblem, guess_from_integration, solve_cycle
    m = load_model("capsule")
    probe = CycleProblem(m, {"eta_in": 5.7, "gamma": 1.2, "k_e": 1.0})
    g = guess_from_integration(probe, transient=500)
    pr = CycleProblem(m, probe.p, g.winding)
    o = solve_cycle(pr, g)
    assert o.converged, o.message
    return m, pr, o


@pytest.fixture(scope="session")
def rossler():
    return load_model("rossler")


@pytest.fixture(scope="session")
def circle(tmp_path_factory):
    return _toml_model(tmp_path_factory, "drifting_circle_test", CIRCLE)


@pytest.fixture(scope="session")
def bt_toml(tmp_path_factory):
    """The BT normal form's model file (for the CLI)."""
    path = tmp_path_factory.mktemp("models") / "bt_normal_form_test.toml"
    path.write_text(BT)
    return path


@pytest.fixture(scope="session")
def bt(bt_toml):
    return load_model(str(bt_toml))


@pytest.fixture(scope="session")
def btr(tmp_path_factory):
    return _toml_model(tmp_path_factory, "bt_reversed_test", BT_REVERSED)


@pytest.fixture(scope="session")
def pendulum(tmp_path_factory):
    return _toml_model(tmp_path_factory, "torqued_pendulum_test", PENDULUM)
