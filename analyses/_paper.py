"""Shared helpers of the paper's figure scripts (analyses/fig*.py): output folder, timing, the record
of paper values against computed ones (collected by analyses/paper.py into results.json)."""
from __future__ import annotations

import json
import os
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))  # run from a checkout without installing

OUT = Path(os.environ.get("BIFURC_PAPER_OUT", HERE / "out"))
QUICK = "--quick" in sys.argv or os.environ.get("BIFURC_PAPER_QUICK") == "1"


class Figure:
    """One figure's run: ``rec(...)`` records a paper value next to the computed one; ``done()`` writes
    ``out/figNN.json`` and prints the time."""

    def __init__(self, name: str, title: str):
        self.name, self.title = name, title
        self.rows = []
        self.t0, self.c0 = time.perf_counter(), time.process_time()
        OUT.mkdir(parents=True, exist_ok=True)
        print(f"[{name}] {title}" + (" (quick)" if QUICK else ""), flush=True)

    def path(self, suffix: str) -> Path:
        return OUT / f"{self.name}{suffix}"

    def rec(self, quantity, paper, computed, method, note=""):
        diff = None
        if isinstance(paper, (int, float)) and isinstance(computed, (int, float)):
            diff = computed - paper
        row = {"figure": self.name, "quantity": quantity, "paper": paper, "computed": computed,
               "method": method, "difference": diff, "note": note}
        self.rows.append(row)
        c = f"{computed:.6g}" if isinstance(computed, float) else computed
        d = "" if diff is None else f"  (diff {diff:+.3g})"
        print(f"  {quantity}: paper {paper}, computed {c}{d}  [{method}]" + (f"  {note}" if note else ""),
              flush=True)
        return row

    def done(self):
        secs, cpu = time.perf_counter() - self.t0, time.process_time() - self.c0
        self.path(".json").write_text(json.dumps({"figure": self.name, "title": self.title, "seconds": secs,
                                                  "cpu_seconds": cpu, "quick": QUICK, "rows": self.rows},
                                                 indent=1, default=str))
        print(f"[{self.name}] done in {secs:.1f} s (this process's CPU {cpu:.1f} s; worker processes not counted)",
              flush=True)
        return secs


def wrap(v):
    """Angles of period pi reduced to [-pi/2, pi/2)."""
    import numpy as np
    return (np.asarray(v, float) + np.pi / 2) % np.pi - np.pi / 2


def continue_attractor(model, params, param, lam_range, *, options=None, ds=0.01, ds_max=0.05, max_points=200,
                       attractor=0):
    """The stable orbit found at ``params`` (bifurc.scan.capsule_modes) continued in ``param``.

    Returns ``(label, winding, branch)``; ``branch`` is None where the attractor is not a periodic orbit
    (a torus, chaos).
    """
    from bifurc.periodic import CycleGuess, CycleProblem, continue_cycle, solve_cycle
    from bifurc.scan.classify import ClassifyOptions
    from bifurc.scan.modes import capsule_modes
    cl = capsule_modes(model, params, options=options or ClassifyOptions(transient=300.0, T=400.0))
    a = cl.attractors[attractor]
    if "period" not in a.evidence:
        return cl.label, None, None
    pr = CycleProblem(model, params, a.evidence["winding"])
    orb = solve_cycle(pr, CycleGuess(a.x, a.evidence["period"]))
    br = continue_cycle(pr, orb, param, lam_range=lam_range, ds=ds, ds_max=ds_max, max_points=max_points)
    return cl.label, a.evidence["winding"], br


def special(branch, kinds=None):
    """``[(kind, lam, message)]`` of a branch's special points of the given kinds (default: all but EP)."""
    if branch is None:
        return []
    return [(s.kind, float(s.lam), getattr(s, "message", "")) for s in branch.special_points
            if (s.kind != "EP" if kinds is None else s.kind in kinds)]


def plt():
    """matplotlib.pyplot with the Agg backend."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as pyplot
    return pyplot


def point_task(params, i, options, model="capsule", axes=("eta_in", "gamma")):
    """A task of bifurc.scan.phase_diagram.evaluate_point: the capsule's modes at ``params`` (any executor)."""
    import bifurc
    return {"key": (i, 0), "model": model, "params": {**bifurc.load_model(model).defaults, **params},
            "axes": axes, "names": "capsule", "starts": None,
            "options": {f: getattr(options, f) for f in options.__dataclass_fields__}}


def sweep_labels(executor, base, param, values, tol, options, axes=("eta_in", "gamma")):
    """The capsule's modes at ``values`` of ``param`` (others at ``base``), every change of label bisected to ``tol``.

    Returns ``(records, changes)``: ``records`` maps each computed value to evaluate_point's record,
    ``changes`` is a sorted list of ``(lo, hi, label_lo, label_hi)`` with ``hi - lo <= tol``.
    """
    from bifurc.scan.phase_diagram import evaluate_point
    res = {}

    def run(vals):
        tasks = [point_task({**base, param: float(v)}, i, options, axes=axes) for i, v in enumerate(vals)]
        for t, r in executor.run(evaluate_point, tasks):
            res[float(t["params"][param])] = r

    values = [float(v) for v in values]
    run(values)
    lab = lambda v: res[float(v)]["label"]
    pairs = [(a, b) for a, b in zip(values[:-1], values[1:]) if lab(a) != lab(b)]
    changes = []
    while pairs:
        run([0.5 * (a + b) for a, b in pairs])
        nxt = []
        for a, b in pairs:
            c = 0.5 * (a + b)
            for lo, hi in ((a, c), (c, b)):
                if lab(lo) != lab(hi):
                    (nxt.append((lo, hi)) if hi - lo > tol else changes.append((lo, hi, lab(lo), lab(hi))))
        pairs = nxt
    return res, sorted(changes)


def stable_interval(branch, lam0):
    """The interval of the branch's parameter around ``lam0`` on which its orbit stays stable.

    Walks the branch from its point nearest ``lam0`` both ways while ``branch.stable`` holds; each
    end is refined to the special point (LPC, NS, PD, GR, BP) inside the last step if there is one.

    Returns ``((lo, kind_lo), (hi, kind_hi))``; a kind is "EP" (the branch ended stable: its range
    bound or its last point) or "unstable" (stability lost with no special point located there).
    """
    import numpy as np
    lam = np.asarray(branch.lam, float)
    st = np.array([bool(s) for s in branch.stable])
    i0 = int(np.argmin(np.abs(lam - lam0)))
    ends = []
    for step in (-1, 1):
        i = i0
        while 0 <= i + step < len(lam) and st[i + step]:
            i += step
        j = i + step
        if not (0 <= j < len(lam)):
            # a located end (GR: the orbit grazes alpha = 0) is kept as a special point at the branch's end
            sps = [s for s in branch.special_points if s.kind != "EP" and s.index in (i - 1, i)]
            ends.append((float(sps[0].lam), sps[0].kind) if sps else (float(lam[i]), "EP"))
            continue
        sps = [s for s in branch.special_points if s.kind != "EP" and s.index == min(i, j)]
        if sps:
            s = min(sps, key=lambda s: abs(s.lam - lam[i]))
            ends.append((float(s.lam), s.kind))
        else:
            ends.append((float(0.5 * (lam[i] + lam[j])), "unstable"))
    lo, hi = sorted(ends, key=lambda e: e[0])
    return lo, hi


def diagram(fig, params, x, x_range, y, y_range, *, resolution, coarse=5, options, trace=False, suffix="",
            title="", reference=None, paper_labels=None):
    """A capsule phase diagram by bifurc.scan.phase_diagram (a process pool), its PNG and its records.

    Writes ``figNN{suffix}.png``; records the set of labels found (against ``paper_labels``, the
    phases the paper names in that diagram) and the boundaries' types. Returns the PhaseDiagram.
    """
    from bifurc.scan.executors import ProcessExecutor
    from bifurc.scan.figure import plot_phase_diagram
    from bifurc.scan.phase_diagram import PhaseDiagramOptions, phase_diagram
    opts = PhaseDiagramOptions(resolution=resolution, coarse=coarse, classify=options, trace=trace)
    with ProcessExecutor() as ex:
        pd = phase_diagram("capsule", params, x, x_range, y, y_range, options=opts, executor=ex)
    plot_phase_diagram(pd, fig.path(f"{suffix}.png"), title=f"{title}\n{pd.message}", reference=reference)
    found = sorted({c["label"] for c in pd.cells})
    where = f"{x} in {list(x_range)}, {y} in {list(y_range)}"
    fig.rec(f"{title}: modes found ({where})", paper_labels or "(figure)", ", ".join(found),
            f"bifurc.scan.phase_diagram, quadtree {coarse} -> {pd.lattice.n + 1} per axis, {len(pd.cells)} points, "
            f"classification T = {options.T:g} after {options.transient:g}")
    kinds = sorted({(b["type"], tuple(b["between"])) for b in pd.boundaries})
    traced = [f"{t} ({' / '.join(bw)})" for t, bw in kinds if t != "sampled"]
    fig.rec(f"{title}: boundaries", "(figure)", "; ".join(traced) if traced else
            f"{len(kinds)} sampled" + ("" if trace else " (tracing off for time)"),
            "phase_diagram boundaries (traced by continuation where on)")
    return pd
