"""What importing heyoka costs bifurc's process (issue 14: the cost of a fresh process).

Truth: in a fresh process heyoka loads without sympy, certifi, cloudpickle, multiprocessing or
concurrent.futures' process pool (read back from ``sys.modules``), which all stay importable;
heyoka's ensemble propagation (whose module a stand-in replaced while heyoka loaded) still gives
the closed-form solution of x' = -a x; an integrator with a Python event callback (which heyoka
serialises with cloudpickle) pickles and unpickles to one that records the closed-form crossing.
"""
import os
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("heyoka")

ROOT = Path(__file__).resolve().parents[2]


def _py(code):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr[-3000:]
    return r.stdout.split()


LOADED = ("sympy", "certifi", "multiprocessing", "concurrent.futures.process", "heyoka._ensemble_impl", "cloudpickle")


def test_heyoka_loads_without_what_bifurc_does_not_use():
    out = _py("import sys; sys.modules.pop('certifi', None); import numpy; "
              "from bifurc.backends import heyoka_backend as hb; hy = hb._import_heyoka(); "
              f"print(*[m in sys.modules for m in {LOADED!r}]); "
              "import importlib.util; print(*[importlib.util.find_spec(m) is not None for m in "
              "('sympy', 'certifi', 'multiprocessing')]); "
              "x = hy.make_vars('x'); ta = hy.taylor_adaptive([(x, -x)], [1.0]); ta.propagate_until(1.0); "
              "print(abs(ta.state[0] - 2.718281828459045 ** -1) < 1e-14)")
    assert out[:6] == ["False"] * 6
    assert out[-1] == "True"
    if out[7] == "True":  # certifi installed: importable once heyoka has loaded
        assert _py("from bifurc.backends import heyoka_backend as hb; hb._import_heyoka(); "
                   "import certifi; print(bool(certifi.where()))") == ["True"]


@pytest.mark.parametrize("name", ["ensemble_propagate_until", "ensemble_propagate_for"])
def test_heyoka_ensembles_still_work(name):
    out = _py("import sys, math; from bifurc.backends import heyoka_backend as hb; hy = hb._import_heyoka(); "
              "x = hy.make_vars('x'); ta = hy.taylor_adaptive([(x, -hy.par[0] * x)], [1.0], pars=[1.0])\n"
              "def gen(t, i):\n    t.pars[0] = 1.0 + i\n    return t\n"
              f"res = hy.{name}(ta, 1.5, 3, gen)\n"
              "print(max(abs(r[0].state[0] - math.exp(-1.5 * (1.0 + i))) for i, r in enumerate(res)) < 1e-14, "
              "'multiprocessing' in sys.modules)")
    assert out == ["True", "True"]  # the real module (and its pools) loaded on the first call


def test_an_integrator_with_a_python_callback_pickles_through_the_cloudpickle_stand_in():
    out = _py("import sys, math, pickle; from bifurc.backends import heyoka_backend as hb; hy = hb._import_heyoka()\n"
              "class Rec:\n    def __init__(self): self.t = []\n"
              "    def __call__(self, ta, t, d): self.t.append(t)\n"
              "x = hy.make_vars('x')\n"
              "ta = hy.taylor_adaptive([(x, -x)], [1.0], nt_events=[hy.nt_event(x - 0.5, Rec())])\n"
              "print('cloudpickle' in sys.modules)\n"
              "tb = pickle.loads(pickle.dumps(ta)); tb.propagate_until(2.0)\n"
              "print(abs(tb.nt_events[0].callback.t[0] - math.log(2.0)) < 1e-14, 'cloudpickle' in sys.modules, "
              "hy.get_serialization_backend().dumps is sys.modules['cloudpickle'].dumps, "
              "hy.get_serialization_backend().__version__ == sys.modules['cloudpickle'].__version__)")
    assert out == ["False", "True", "True", "True", "True"]
