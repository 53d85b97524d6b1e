"""vs_auto's value checks (analyses/bench/vs_auto.py) on cases whose answer is known by construction:
a cycle's special point printed at another point of the same orbit passes, one off the orbit does not."""
import sys
from pathlib import Path

import numpy as np
import pytest

from bifurc import load_model
from bifurc.backends.registry import get_backend
from bifurc.periodic import CycleProblem, guess_from_integration, solve_cycle

BENCH = Path(__file__).resolve().parents[2] / "analyses" / "bench"


def _doc(state, params, period):
    sp = {"type": "NS", "params": params, "state": [float(v) for v in state], "data": {"period": period}}
    return {"model": "brusselator", "cycle": True, "special_points": [sp]}


def test_a_state_moved_along_its_orbit_is_on_it_and_one_moved_off_it_is_not(vs_auto):
    m = load_model("brusselator")
    params = {"A": 1.0, "B": 2.5}
    pr = CycleProblem(m, params)
    o = solve_cycle(pr, guess_from_integration(pr, transient=100))
    p = m.param_vector(params)
    x0, T = np.asarray(o.x0, float), float(o.period)
    ref = _doc(x0, params, T)
    along = get_backend(m).flow(x0, 0.37 * T, p)  # the same orbit, printed at another phase
    gap, n = vs_auto.orbit_distance(_doc(along, params, T), ref)
    assert n == 1 and gap < 1e-11
    f = np.asarray(m.numeric.f(along, p), float)
    normal = np.array([-f[1], f[0]]) / np.linalg.norm(f)  # off the orbit by 1e-6, across it
    gap, _ = vs_auto.orbit_distance(_doc(along + 1e-6 * normal, params, T), ref)
    assert gap == pytest.approx(1e-6, rel=1e-3)
    # describe_values: the first passes the special-value check, the second fails it
    line, ok = vs_auto.describe_values(_doc(along, params, T), ref)
    assert ok and "same orbit" in line
    line, ok = vs_auto.describe_values(_doc(along + 1e-6 * normal, params, T), ref)
    assert not ok


@pytest.mark.parametrize("script, argv, said", [
    ("cycle_branch_resolve.py", ["--quick"], "unrecognized arguments: --quick"),
    ("cycle_branch_resolve.py", ["T4"], "unknown task(s) T4: expected some of T2, T3"),
    ("cycle_corrector.py", ["T9"], "unknown task(s) T9: expected some of T2, T3"),
    ("eq_work.py", ["--tasks", "bogus"], "--tasks bogus: expected some of T1, T1'"),
    ("cycle_steps.py", ["--ds-max", "bogus"], "--ds-max bogus: expected a number, 'default' or 'previous'"),
    ("cycle_steps.py", ["--control", "bogus"], "--control bogus: expected 'default' or 'previous'")])
def test_bench_scripts_refuse_unknown_tasks(script, argv, said):
    """``python analyses/bench/cycle_branch_resolve.py --quick`` (the other scripts' smoke flag) ended with
    'KeyError: --quick' and a traceback (any argument was taken as a task name); ``cycle_corrector.py T9``
    and ``eq_work.py --tasks bogus`` the same ('KeyError'), ``cycle_steps.py --ds-max bogus`` 'ValueError:
    could not convert string to float'. Now argparse's usage and exit 2, the valid names given: the cycle
    tasks of vs_auto.py (T2, T3: '--cycle' in their commands) or its equilibrium tasks (T1, T1')."""
    import subprocess
    r = subprocess.run([sys.executable, str(BENCH / script), *argv], capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and said in r.stderr and "Traceback" not in r.stderr, r.stderr
