"""bifurc beside AUTO-07p on the four tasks of issue 14 (run: ``python analyses/bench/vs_auto.py``).

Tasks (the bifurc CLI commands; AUTO-07p is not installed here, so its figures are the
ones in issue 14, measured on a 2-core machine of this kind, idle, 5 alternating rounds):

- T1: the vesicle's tank-treading branch in eta_in at gamma = 0.5 from an integration, and
  the fold (LP) curve from its fold over gamma in [0.05, 0.79];
- T1': the same at gamma = 1 with the Hopf (HB) curve over gamma in [0.75, 3];
- T2: the capsule's swinging cycle at (5.5, 1.2, 1) continued in eta_in over [5.5, 6];
- T3: the capsule's cycle at (eta_in, gamma) = (5, 0.1) continued in gamma over [0.05, 0.1].

For each task: the process wall time of the CLI command (a subprocess, caches warm, rounds
alternating over the tasks, median), its CPU time (``resource.getrusage`` of the children,
user + system) and the run's own time (``wall_s`` in its JSON); the own time of the same
run repeated in one Python session (its model and integrators loaded by a first run, no results
kept: what the analysis costs from a Python prompt); a cold first run with an
empty ``BIFURC_CACHE``; and the wall and CPU time of
``python -c "import bifurc; bifurc.load_model('capsule')"``.

Values: every number each task prints (its JSON less the timings) is compared, to 1e-10
relative to max(1, |value|), with ``vs_auto_reference.json`` beside this file, in two parts:
the special points, branch ends, statuses and messages must agree; the sampled points between
them are where the step control puts them, so where it changed (issue 14's longer equilibrium
steps) they are reported as moved and checked on their own (equilibria: ``max |f(x, p)|`` at
every printed point, from the model; cycles: ``cycle_branch_resolve.py`` re-solves each one). That
reference was recorded from main *without* the speed work of issue 14 (``--record-from DIR``
on a checkout of main; re-recorded when other work merged into main changes what the tasks
print): it is a
regression check of that speed work (the speed changes must not move any printed value),
not a check of correctness; correctness is the test suite's (closed forms, AUTO's printed
digits, finite differences).

Python's bytecode cache counts as a warm cache: the children write and read ``.pyc`` files
under a private ``PYTHONPYCACHEPREFIX`` (an environment with ``PYTHONDONTWRITEBYTECODE=1``
otherwise recompiles every module of bifurc in every process, ~0.1 s); ``--no-bytecode``
keeps the environment as it is. ``--baseline DIR`` also times another checkout (e.g. main
before the speed work, ``git archive <commit> | tar -x -C DIR``) in the same rounds,
alternating with this one, so that before/after ratios compare like with like.

The machine may be shared: wall times are upper bounds; CPU times are the fairer measure. Its speed
also moves with its host: the report ends with a fixed Python loop's time before and after the
rounds and the share of CPU time the host stole meanwhile (``/proc/stat``), to read the timings by.
Outputs: ``analyses/bench/out/vs_auto.{md,json}`` (or ``--out DIR``).
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
REFERENCE = Path(__file__).with_name("vs_auto_reference.json")

TASKS = {
    "T1": "continue vesicle --set gamma=0.5,eta_in=1 --vary eta_in --range 1:8 --start-from-integration 200 "
          "--second gamma --range 0.05:0.79 --curve LP --json",
    "T1'": "continue vesicle --set gamma=1,eta_in=1 --vary eta_in --range 1:8 --start-from-integration 200 "
           "--second gamma --range 0.75:3 --curve HB --json",
    "T2": "continue capsule --cycle --set eta_in=5.5,gamma=1.2,k_e=1 --vary eta_in --range 5.5:6.0 "
          "--from-integration 500 --json",
    "T3": "continue capsule --cycle --set eta_in=5,gamma=0.1,k_e=1 --vary gamma --range 0.05:0.1 "
          "--from-integration 3000 --json",
}
#: the tasks of cycles (T2, T3) and of equilibria (T1, T1'), for the scripts that take task names
CYCLE_TASKS = tuple(k for k, v in TASKS.items() if "--cycle" in v.split())
EQUILIBRIUM_TASKS = tuple(k for k in TASKS if k not in CYCLE_TASKS)
#: AUTO-07p on the same tasks (issue 14): process wall (s), own time (s), points.
AUTO = {"T1": (0.35, 0.020, "461 + 49"), "T1'": (0.34, 0.018, "355 + 57"),
        "T2": (0.25, 0.044, "37"), "T3": (0.65, 0.098, "113")}
IMPORT_CODE = "import bifurc; bifurc.load_model('capsule')"
#: Keys whose values are timings or counters of work, not results.
TIMING_KEYS = {"wall_s", "timings", "time_s", "cpu_s"}
TOL = 1e-10
#: A cycle's special-point state printed at another point of its orbit must lie this close to the
#: reference's orbit (T2, T3 under longer steps: 6.9e-13 and 2.9e-12).
ORBIT_TOL = 1e-10


#: Set by run(): whether children use a bytecode cache (a private PYTHONPYCACHEPREFIX).
_PYCACHE = {"dir": None}
#: Set by run(): the interpreter of the children (``--python``; default this one).
_PYTHON = {"exe": sys.executable}


def python_argv(*args):
    """The children's interpreter with ``args``."""
    return [_PYTHON["exe"], *args]


def _env(cache, root=ROOT):
    env = dict(os.environ, BIFURC_CACHE=str(cache))
    env["PYTHONPATH"] = str(root) + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    if _PYCACHE["dir"] is not None:
        env.pop("PYTHONDONTWRITEBYTECODE", None)
        env["PYTHONPYCACHEPREFIX"] = str(_PYCACHE["dir"])
    return env


def run_timed(argv, cache, root=ROOT):
    """Run ``argv`` with ``root`` first on the path; return (wall s, CPU s of the child, stdout)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run(argv, env=_env(cache, root), capture_output=True, text=True, cwd=root)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(argv)} failed ({proc.returncode}):\n{proc.stderr[-3000:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, proc.stdout


#: A Python session (one process): each task run once to load its model and integrators, then
#: ``repeat`` times timed; prints JSON {task: [[own wall_s, CPU s of the run], ...]}. No results are
#: kept between runs (bifurc caches compiled code and models only, as AUTO's executable has them).
SESSION_CODE = """
import contextlib, io, json, sys, time
from bifurc.cli.main import main
tasks, repeat = json.loads(sys.argv[1]), int(sys.argv[2])
out = {}
for name, argv in tasks.items():
    rows = []
    for k in range(repeat + 1):
        buf = io.StringIO()
        c0 = time.process_time()
        with contextlib.redirect_stdout(buf):
            rc = main(argv)
        cpu = time.process_time() - c0
        if rc not in (0, None):
            raise SystemExit(f"{name} failed ({rc})")
        if k:
            rows.append([json.loads(buf.getvalue())["wall_s"], cpu])
    out[name] = rows
print(json.dumps(out))
"""


def session_times(repeat, cache, root=ROOT):
    """Own ``wall_s`` and CPU of each task run ``repeat`` times in one Python session (after a first run)."""
    argv = python_argv("-c", SESSION_CODE, json.dumps({t: TASKS[t].split() for t in TASKS}), str(repeat))
    return json.loads(run_timed(argv, cache, root)[2])


def task_argv(task):
    return python_argv("-m", "bifurc", *TASKS[task].split())


def strip_timings(obj):
    """The JSON less its timing entries (the values a task prints)."""
    if isinstance(obj, dict):
        return {k: strip_timings(v) for k, v in obj.items() if k not in TIMING_KEYS}
    if isinstance(obj, list):
        return [strip_timings(v) for v in obj]
    return obj


def compare(new, ref, path="", out=None, diffs=None):
    """Differences between two JSON values: list of 'path: message' (floats to TOL).

    Keys the reference does not have are outputs added to the CLI since it was recorded
    (e.g. ``failures``, ``state_reduced``): not values of the reference, so not compared.
    ``diffs`` (a list), if given, collects the absolute differences of the floats that differ.
    """
    out = [] if out is None else out
    if isinstance(ref, dict):
        if isinstance(new, dict):
            new = {k: v for k, v in new.items() if k in ref}
        if not isinstance(new, dict) or set(new) != set(ref):
            out.append(f"{path}: keys {sorted(new) if isinstance(new, dict) else type(new).__name__}"
                       f" != {sorted(ref)}")
            return out
        for k in ref:
            compare(new[k], ref[k], f"{path}/{k}", out, diffs)
    elif isinstance(ref, list):
        if not isinstance(new, list) or len(new) != len(ref):
            out.append(f"{path}: length {len(new) if isinstance(new, list) else new!r} != {len(ref)}")
            return out
        for i, (a, b) in enumerate(zip(new, ref)):
            compare(a, b, f"{path}[{i}]", out, diffs)
    elif isinstance(ref, float) and isinstance(new, (int, float)) and not isinstance(new, bool):
        if ref != ref:
            if new == new:
                out.append(f"{path}: {new!r} != nan")
        elif abs(new - ref) > TOL * max(1.0, abs(ref)):
            out.append(f"{path}: {new!r} != {ref!r} (diff {abs(new - ref):.3g})")
            if diffs is not None:
                diffs.append(abs(new - ref))
    elif new != ref:
        out.append(f"{path}: {new!r} != {ref!r}")
    return out


def _without_samples(doc):
    """The document less its branches' sampled points (what the step control chooses)."""
    doc = json.loads(json.dumps(doc))
    for b in doc.get("branches", []):
        b.pop("points", None)
    return doc


def equilibrium_residual(doc):
    """``max |f(x, p)|`` over the printed points of the equilibrium-type branches (None if none).

    Independent of the continuation: the model's right-hand side at each printed state and parameters.
    """
    from bifurc import load_model
    rows = [p for b in doc.get("branches", []) if "period" not in (b.get("points") or [{}])[0]
            for p in b.get("points", [])]
    if not rows:
        return None
    model = load_model(doc["model"])
    return max(float(np.max(np.abs(model.rhs(np.asarray(p["state"], float), p["params"])))) for p in rows)


def _without_orbit_phase(doc):
    """The document less the states of a cycle task's special points (and their angle-reduced copies).

    A cycle's printed state is its orbit's point on the phase section, which moves with every accepted
    point of the branch: under another step control the same orbit is printed at another point of
    it (T2's NS point under longer steps: 1.2e-6 along phi, its parameter, period and multipliers the
    same to 1e-12). :func:`orbit_distance` checks those states instead: on the reference's orbit.
    """
    doc = json.loads(json.dumps(doc))
    if doc.get("cycle"):
        for sp in doc.get("special_points", []):
            sp.pop("state", None)
            sp.pop("state_reduced", None)
    return doc


def orbit_distance(new, ref):
    """The largest distance of a cycle task's printed special-point states from the reference's orbits.

    Each reference special point's orbit is integrated from its printed state at its parameters (the
    model's own flow); the nearest of 400 samples over its period to the new state starts Newton on
    the time ``t`` along the orbit where ``f(x(t)) . (x(t) - x_new) = 0`` (the foot of the
    perpendicular), and the distance there is returned; angles compared modulo their period.
    Returns ``(distance, n)``, or ``(None, 0)`` where the states are the same or the task has no cycles.
    """
    if not ref.get("cycle"):
        return None, 0
    pairs = [(a, b) for a, b in zip(new.get("special_points", []), ref.get("special_points", []))
             if a.get("state") != b.get("state")]
    if not pairs:
        return None, 0
    from bifurc import load_model
    from bifurc.backends.registry import get_backend
    model = load_model(ref["model"])
    backend, num = get_backend(model), model.numeric
    per = np.where(model.angle_mask, model.periods, np.inf)
    wrap = np.isfinite(per)

    def gap(x, y):
        d = np.asarray(x, float) - np.asarray(y, float)
        d[wrap] = (d[wrap] + per[wrap] / 2) % per[wrap] - per[wrap] / 2
        return d

    worst = 0.0
    for a, b in pairs:
        x0, T = np.asarray(b["state"], float), float(b["data"]["period"])
        p = model.param_vector(b["params"])
        xn = np.asarray(a["state"], float)
        K = 400
        xs, x = [x0], x0
        for _ in range(K - 1):
            x = backend.flow(x, T / K, p)
            xs.append(x)
        k = int(np.argmin([np.linalg.norm(gap(y, xn)) for y in xs]))
        t, x = k * T / K, xs[k]
        for _ in range(8):  # Newton on g(t) = f . gap; g' = f . f + (J f) . gap
            d, fx = gap(x, xn), np.asarray(num.f(x, p), float)
            step = -float(fx @ d) / float(fx @ fx + (np.asarray(num.J(x, p), float) @ fx) @ d)
            t = (t + step) % T
            x = backend.flow(x0, t, p) if t > 0 else x0
            if abs(step) <= 1e-14 * T:
                break
        worst = max(worst, float(np.linalg.norm(gap(x, xn))))
    return worst, len(pairs)


def compare_values(new, ref):
    """``(special, samples, sample_diffs)``: the differences (as :func:`compare`) of everything but
    the branches' sampled points, of the sampled points alone, and the sizes of the latter's
    float differences.

    Special points, branch ends, statuses and messages must not move; the sampled points between them
    move wherever the step control changes (longer steps: fewer samples), and are then checked on
    their own (:func:`equilibrium_residual`; cycles: ``cycle_branch_resolve.py``). A cycle's special
    points are compared less their states (the orbit's point on the moving phase section), which
    :func:`orbit_distance` checks instead.
    """
    special = compare(_without_samples(_without_orbit_phase(new)), _without_samples(_without_orbit_phase(ref)))
    sample_diffs = []
    samples = compare({"b": [b.get("points", []) for b in new.get("branches", [])]},
                      {"b": [b.get("points", []) for b in ref.get("branches", [])]}, diffs=sample_diffs)
    return special, samples, sample_diffs


def describe_values(new, ref):
    """One line for the report, and whether the values pass: the special values agree and every
    printed equilibrium solves f = 0 to 1e-9."""
    special, samples, sample_diffs = compare_values(new, ref)
    if special:
        return f"{len(special)} special values differ: " + "; ".join(special[:3]), False
    line = "special points, ends, messages same to 1e-10"
    gap, n_moved = orbit_distance(new, ref)
    if gap is not None:
        line += (f" ({n_moved} special points' states printed at another point of the same orbit: "
                 f"{gap:.1e} from the reference's orbit)")
        if gap > ORBIT_TOL:
            return line, False
    if not samples:
        return line + "; samples same", True
    np_new, np_ref = _points(new), _points(ref)
    moved = f"samples {np_ref} -> {np_new} points" if np_new != np_ref else f"{len(samples)} sample values moved"
    res = equilibrium_residual(new)
    tail = f", max |f| at them {res:.1e}" if res is not None else " (re-solve: cycle_branch_resolve.py)"
    if np_new == np_ref:
        moved += f" (by <= {max(sample_diffs, default=0.0):.2g})"
    return f"{line}; {moved}{tail}", res is None or res < 1e-9


def _points(doc):
    return " + ".join(str(len(b.get("points", []))) for b in doc.get("branches", []))


SECTION_NAME = "vs_auto"


def _cpu_ticks():
    """``(steal, total)`` jiffies of all CPUs since boot (Linux ``/proc/stat``), or None elsewhere."""
    try:
        with open("/proc/stat") as f:
            fields = [int(v) for v in f.readline().split()[1:]]
    except (OSError, ValueError):
        return None
    return (fields[7] if len(fields) > 7 else 0), sum(fields[:8])


def reference_loop(n: int = 2_000_000) -> float:
    """Seconds of a fixed pure-Python loop (median of 3): this machine's speed at the moment.

    The same code measured at two times of one session differed twofold (T2's process wall 0.33 s
    and 0.19 s ten minutes apart, the same checkout, load below 1): the virtual machine's host
    lends its cores unevenly (steal time). Read the timings beside this number and the steal share:
    AUTO's figures (issue 14) came from a machine of this kind at one such moment.
    """
    times = []
    for _ in range(3):
        t = time.perf_counter()
        s = 0
        for i in range(n):
            s += i
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def run(quick: bool = False):
    """The benchmark as a report section (:class:`bifurc.bench.Section`; see :func:`measure`)."""
    sys.path.insert(0, str(ROOT))
    from bifurc.bench import Section, Table
    res = measure(quick)
    sec = Section("bifurc beside AUTO-07p (issue 14)", notes=[__doc__.split("\n\n")[1].replace("\n", " ")])
    rows = []
    for task, r in res["tasks"].items():
        aw, ao, ap = AUTO[task]
        rows.append((task, aw, ao, ap, r["wall_median"], r["cpu_median"], r["own_median"], r["points"],
                     r["cold_wall"], r["cold_cpu"], r["values"]))
    imp = res["import"]
    sec.tables.append(Table(f"CLI tasks, caches warm ({res['rounds']} rounds, medians)",
                            ("task", "AUTO wall [s]", "AUTO own [s]", "AUTO points", "wall [s]", "CPU [s]",
                             "own wall_s [s]", "points", "cold wall [s]", "cold CPU [s]", "values"), rows,
                            note=f"import bifurc + load_model('capsule'): wall {imp['wall_median']:.3f} s, "
                                 f"CPU {imp['cpu_median']:.3f} s"))
    if any(not r["values_ok"] for r in res["tasks"].values()):
        sec.status = "values differ from the reference"
    return sec


def measure(quick: bool = False, rounds: int | None = None, out_dir: Path | None = None, record: bool = False,
            baseline: Path | None = None, bytecode: bool = True, python: str | None = None):
    """Time the tasks; return the results dict (also written as markdown and JSON).

    Parameters
    ----------
    quick : bool
        Two warm rounds instead of five (a smoke run; its medians are not the ones to quote).
    rounds : int, optional
        Warm rounds (overrides ``quick``).
    out_dir : Path, optional
        Where ``vs_auto.md`` / ``vs_auto.json`` go (default ``analyses/bench/out``).
    record : bool
        Write the values of this run as the reference (only before speed changes).
    baseline : Path, optional
        Another checkout timed in the same rounds (warm only), e.g. main before the speed work.
    bytecode : bool
        Let the children cache bytecode (in a private folder) even where the environment says not to.
    python : str, optional
        The children's interpreter (default this one), e.g. that of a virtual environment made as
        the README installs bifurc (``python -m venv V && V/bin/pip install .``): its start-up runs
        only that environment's ``.pth`` hooks (none of an editable install's finder, ~20 ms, or of
        the host's other hooks). The checkout timed still comes first on ``PYTHONPATH``.
    """
    _PYTHON["exe"] = python or sys.executable
    rounds = rounds or (2 if quick else 5)
    _PYCACHE["dir"] = Path(tempfile.mkdtemp(prefix="bifurc-vs-auto-pyc-")) if bytecode else None
    out_dir = Path(out_dir or Path(__file__).with_name("out"))
    out_dir.mkdir(parents=True, exist_ok=True)
    res = {"rounds": rounds, "tasks": {}, "import": {}, "machine": {"reference_loop_s": [reference_loop()]}}
    ticks0 = _cpu_ticks()
    warm = Path(tempfile.mkdtemp(prefix="bifurc-vs-auto-warm-"))
    try:
        docs = {}
        if _PYCACHE["dir"] is not None:  # libraries' bytecode as an ordinary install has it (cold = empty BIFURC_CACHE)
            subprocess.run(python_argv("-c", "import bifurc.cli.main, sympy, heyoka, scipy.integrate, networkx, "
                            "matplotlib.pyplot"), env=_env(warm), capture_output=True, cwd=ROOT)
        for task in TASKS:  # cold first runs, each into an empty cache
            cold = Path(tempfile.mkdtemp(prefix="bifurc-vs-auto-cold-"))
            try:
                w, c, text = run_timed(task_argv(task), cold)
            finally:
                shutil.rmtree(cold, ignore_errors=True)
            docs[task] = json.loads(text)
            res["tasks"][task] = {"cold_wall": w, "cold_cpu": c, "wall": [], "cpu": [], "own": []}
        base_warm = Path(tempfile.mkdtemp(prefix="bifurc-vs-auto-base-")) if baseline else None
        for task in TASKS:  # fill the warm caches
            run_timed(task_argv(task), warm)
            if baseline:
                run_timed(task_argv(task), base_warm, baseline)
        imp = res["import"] = {"wall": [], "cpu": []}
        if baseline:
            res["baseline"] = {"root": str(baseline), "import": {"wall": [], "cpu": []},
                               "tasks": {t: {"wall": [], "cpu": [], "own": []} for t in TASKS}}
        for _ in range(rounds):
            for task in TASKS:
                w, c, text = run_timed(task_argv(task), warm)
                doc = json.loads(text)
                r = res["tasks"][task]
                r["wall"].append(w), r["cpu"].append(c), r["own"].append(doc.get("wall_s", float("nan")))
                docs[task] = doc
                if baseline:
                    w, c, text = run_timed(task_argv(task), base_warm, baseline)
                    r = res["baseline"]["tasks"][task]
                    r["wall"].append(w), r["cpu"].append(c), r["own"].append(json.loads(text).get("wall_s"))
            w, c, _ = run_timed(python_argv("-c", IMPORT_CODE), warm)
            imp["wall"].append(w), imp["cpu"].append(c)
            if baseline:
                w, c, _ = run_timed(python_argv("-c", IMPORT_CODE), base_warm, baseline)
                res["baseline"]["import"]["wall"].append(w), res["baseline"]["import"]["cpu"].append(c)
        sess = session_times(max(3, rounds), warm)
        for task, rows in sess.items():
            res["tasks"][task]["session_own"] = [r[0] for r in rows]
            res["tasks"][task]["session_cpu"] = [r[1] for r in rows]
        if baseline:
            for task, rows in session_times(max(3, rounds), base_warm, baseline).items():
                res["baseline"]["tasks"][task]["session_own"] = [r[0] for r in rows]
        if base_warm:
            shutil.rmtree(base_warm, ignore_errors=True)
    finally:
        shutil.rmtree(warm, ignore_errors=True)
        if _PYCACHE["dir"] is not None:
            shutil.rmtree(_PYCACHE["dir"], ignore_errors=True)

    mach = res["machine"]
    mach["reference_loop_s"].append(reference_loop())
    ticks1 = _cpu_ticks()
    if ticks0 and ticks1 and ticks1[1] > ticks0[1]:
        mach["steal_share"] = (ticks1[0] - ticks0[0]) / (ticks1[1] - ticks0[1])
    values = {t: strip_timings(d) for t, d in docs.items()}
    if record:
        REFERENCE.write_text(json.dumps(values, indent=1) + "\n")
    ref = json.loads(REFERENCE.read_text()) if REFERENCE.exists() else None
    for task, r in res["tasks"].items():
        for k in ("wall", "cpu", "own", "session_own", "session_cpu"):
            r[k + "_median"] = statistics.median(r[k])
        r["points"] = _points(docs[task])
        if ref and task in ref:
            r["values"], r["values_ok"] = describe_values(values[task], ref[task])
        else:
            r["values"], r["values_ok"] = "no reference", True
    imp["wall_median"], imp["cpu_median"] = statistics.median(imp["wall"]), statistics.median(imp["cpu"])

    lines = [f"# bifurc beside AUTO-07p (issue 14; {rounds} warm rounds, medians; wall times are upper "
             "bounds on a shared machine)", "",
             "| task | AUTO wall | AUTO own (points) | bifurc wall | bifurc CPU | bifurc own `wall_s` (points)"
             " | own in a Python session (CPU) | cold wall / CPU | values |", "|---|---|---|---|---|---|---|---|---|"]
    for task, r in res["tasks"].items():
        aw, ao, ap = AUTO[task]
        lines.append(f"| {task} | {aw:.2f} s | {ao:.3f} s ({ap}) | {r['wall_median']:.2f} s | "
                     f"{r['cpu_median']:.2f} s | {r['own_median']:.3f} s ({r['points']}) | "
                     f"{r['session_own_median']:.3f} s ({r['session_cpu_median']:.3f} s) | "
                     f"{r['cold_wall']:.2f} / {r['cold_cpu']:.2f} s | {r['values']} |")
    lines += ["", f"`import bifurc; bifurc.load_model('capsule')`: wall {imp['wall_median']:.3f} s, "
              f"CPU {imp['cpu_median']:.3f} s (floor 0.2 s wall, idle machine)", "",
              "Own in a Python session: the run's `wall_s` (and its CPU time) when the task runs again in one "
              "process (`bifurc.cli.main.main(argv)`), its model and integrators loaded by a first run and no "
              "results kept: the cost of the analysis itself, as AUTO's own time is that of an executable with "
              "the model compiled in."]
    if baseline:
        b = res["baseline"]
        lines += ["", f"Baseline `{baseline}` in the same rounds (medians; ratio = baseline / this):", "",
                    "| task | wall | CPU | own `wall_s` | own in a session |", "|---|---|---|---|---|"]
        for task, r in b["tasks"].items():
            me = res["tasks"][task]
            cells = []
            for k in ("wall", "cpu", "own", "session_own"):
                r[k + "_median"] = statistics.median(r[k])
                cells.append(f"{r[k + '_median']:.3f} s (x{r[k + '_median'] / me[k + '_median']:.2f})")
            lines.append(f"| {task} | " + " | ".join(cells) + " |")
        bi = b["import"]
        bi["wall_median"], bi["cpu_median"] = statistics.median(bi["wall"]), statistics.median(bi["cpu"])
        lines.append(f"| import + load_model | {bi['wall_median']:.3f} s (x{bi['wall_median'] / imp['wall_median']:.2f})"
                     f" | {bi['cpu_median']:.3f} s (x{bi['cpu_median'] / imp['cpu_median']:.2f}) | | |")
    lines.append(f"bytecode cache: {'on (private PYTHONPYCACHEPREFIX)' if bytecode else 'as the environment has it'}; "
                 f"interpreter of the children: `{_PYTHON['exe']}`")
    try:
        load = os.getloadavg()
        lines.append(f"load average at the end: {load[0]:.1f} on {os.cpu_count()} CPUs")
    except OSError:
        pass
    loops = mach["reference_loop_s"]
    lines.append(f"machine speed: reference loop (`reference_loop`, 2e6 Python additions) {loops[0]:.3f} s before, "
                 f"{loops[1]:.3f} s after" + (f"; CPU time stolen by the host during the run: "
                                              f"{100 * mach['steal_share']:.1f}%" if "steal_share" in mach else ""))
    text = "\n".join(lines) + "\n"
    (out_dir / "vs_auto.md").write_text(text)
    (out_dir / "vs_auto.json").write_text(json.dumps(res, indent=1) + "\n")
    print(text)
    return res


def record_from(root):
    """Write the reference from the checkout ``root`` (main before the speed work), one run of each task."""
    cache = Path(tempfile.mkdtemp(prefix="bifurc-vs-auto-ref-"))
    try:
        values = {t: strip_timings(json.loads(run_timed(task_argv(t), cache, Path(root))[2])) for t in TASKS}
    finally:
        shutil.rmtree(cache, ignore_errors=True)
    REFERENCE.write_text(json.dumps(values, indent=1) + "\n")
    print(f"reference written from {root}: {REFERENCE}")
    return 0


def check(tasks):
    """Run ``tasks`` once (``$BIFURC_CACHE`` as it is) and compare their values with the reference."""
    ref = json.loads(REFERENCE.read_text())
    cache = Path(os.environ.get("BIFURC_CACHE", Path.home() / ".cache" / "bifurc"))
    bad = 0
    for task in tasks:
        w, c, text = run_timed(task_argv(task), cache)
        doc = json.loads(text)
        line, ok = describe_values(strip_timings(doc), ref[task])
        bad += not ok
        print(f"{task}: wall {w:.2f} s, CPU {c:.2f} s, own {doc.get('wall_s', float('nan')):.3f} s, {line}")
    return 1 if bad else 0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="two warm rounds (smoke run)")
    ap.add_argument("--rounds", type=int, default=None, help="warm rounds (default 5, 2 with --quick)")
    ap.add_argument("--out", type=Path, default=None, help="output folder")
    ap.add_argument("--record", action="store_true",
                    help="write this run's values as the reference (only before speed changes)")
    ap.add_argument("--check", nargs="*", metavar="TASK", default=None,
                    help="only run the tasks named (all without names) once with the current cache and "
                         "compare their values with the reference; no timing")
    ap.add_argument("--baseline", type=Path, default=None, help="another checkout to time in the same rounds")
    ap.add_argument("--no-bytecode", action="store_true", help="keep the environment's PYTHONDONTWRITEBYTECODE")
    ap.add_argument("--record-from", type=Path, default=None, metavar="DIR",
                    help="write the reference from another checkout (main without the speed work)")
    ap.add_argument("--python", default=None, metavar="EXE",
                    help="the children's interpreter (default this one), e.g. a venv's made by the README's "
                         "`pip install .`")
    a = ap.parse_args(argv)
    if a.python is not None and not shutil.which(a.python):
        ap.error(f"--python {a.python!r}: no such executable (expected the path of a Python interpreter)")
    if a.record_from is not None:
        return record_from(a.record_from)
    if a.check is not None:
        return check(a.check or list(TASKS))
    res = measure(a.quick, a.rounds, a.out, a.record, a.baseline, not a.no_bytecode, a.python)
    bad = [t for t, r in res["tasks"].items() if not r["values_ok"]]
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
