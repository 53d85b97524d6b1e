"""The JIT: first compile against cached load, in fresh processes.

Each row is a fresh Python process that imports bifurc, loads a model and
runs one short ``integrate`` (heyoka, tol 1e-15): with both caches empty (a
true first compile: bifurc's ``BIFURC_CACHE`` of generated code and pickled
integrators, and heyoka's own on-disk cache of compiled LLVM code), then again
on the filled caches (the everyday case, the baseline), then with only
bifurc's cache emptied. Models: van der Pol (2 states), and in full runs the
capsule (3 states, the paper's model). Times come from inside the process
(``perf_counter``) and, for the whole process, from outside.

Usage: ``python analyses/bench/jit.py [--quick] [--out DIR]``.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from bifurc.bench import Section, Table, script_main  # noqa: E402

SECTION_NAME = "jit"
ORDER = 60
ROOT = Path(__file__).resolve().parents[2]

_CODE = r"""
import json, sys, time
t0 = time.perf_counter(); c0 = time.process_time()
sys.path.insert(0, {root!r})
import bifurc
import heyoka
if hasattr(heyoka, "llvm_state") and hasattr(heyoka.llvm_state, "set_diskcache_path"):
    heyoka.llvm_state.set_diskcache_path({hy_cache!r})
t1 = time.perf_counter()
m = bifurc.load_model({model!r})
t2 = time.perf_counter()
bifurc.integrate(m, None, 1.0, tol=1e-15)
t3 = time.perf_counter()
print(json.dumps({{"import_s": t1 - t0, "load_model_s": t2 - t1, "first_integrate_s": t3 - t2,
                  "cpu_s": time.process_time() - c0}}))
"""


def _process(model, bcache, hcache):
    env = dict(os.environ, BIFURC_CACHE=str(bcache))
    code = _CODE.format(root=str(ROOT), model=model, hy_cache=str(hcache))
    t0 = time.perf_counter()
    cp = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=600)
    wall = time.perf_counter() - t0
    if cp.returncode != 0:
        raise RuntimeError(f"{model}: subprocess failed: {cp.stderr[-500:]}")
    d = json.loads(cp.stdout.strip().splitlines()[-1])
    d["process_s"] = wall
    return d


def run(quick: bool) -> Section:
    """The JIT section (see the module docstring)."""
    rows = []
    for model in (("vanderpol",) if quick else ("vanderpol", "capsule")):
        with tempfile.TemporaryDirectory(prefix="bifurc_bench_jit_") as tmp:
            a, b, h = Path(tmp) / "a", Path(tmp) / "b", Path(tmp) / "heyoka"
            runs = [("first (both caches empty)", a), ("cached (baseline)", a),
                    ("bifurc cache empty, heyoka's warm", b)]
            res = []
            for label, bc in runs:
                print(f"  jit: {model}, {label}", file=sys.stderr, flush=True)
                res.append((label, _process(model, bc, h)))
            base = dict(res)["cached (baseline)"]
            base_t = base["load_model_s"] + base["first_integrate_s"]
            for label, d in res:
                t = d["load_model_s"] + d["first_integrate_s"]
                rows.append((model, label, d["import_s"], d["load_model_s"], d["first_integrate_s"], d["cpu_s"],
                             d["process_s"], t / base_t))
    sec = Section("JIT: first compile and cached load", notes=[__doc__.split("\n\n")[1].replace("\n", " ")])
    sec.tables.append(Table("fresh processes", ("model", "caches", "import [s]", "load_model [s]",
                                                "first integrate [s]", "process CPU [s]", "process wall [s]",
                                                "load + integrate vs baseline"), rows))
    return sec


if __name__ == "__main__":
    sys.exit(script_main(run, SECTION_NAME, description=__doc__.splitlines()[0]))
