"""Figures of branches and diagrams (matplotlib, Agg backend).

Stable parts are solid, unstable parts dashed, special points marked and
labeled with their kind. On Hopf curves (two-parameter), the Hopf part is
solid and its neutral-saddle continuation past a Bogdanov-Takens point dashed. The core modules never import this one.
"""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

__all__ = ["plot_branch", "plot_diagram", "save_figure", "plot_continuation", "plot_return_map", "plot_orbit_profile"]

_MARKERS = {"LP": "o", "HB": "s", "BP": "^", "EP": "x", "CP": "D", "BT": "P", "GH": "*", "ZH": "h"}


def _values(branch, what, state_names):
    """Values along a branch of a parameter name, a state name or index, or a callable."""
    if callable(what):
        return np.asarray(what(branch), float)
    if isinstance(what, str):
        if what in branch.param_names:
            return branch.param(what)
        if state_names is not None and what in state_names:
            return branch.state[:, list(state_names).index(what)]
        raise ValueError(f"{what!r} is neither a parameter {list(branch.param_names)} "
                       f"nor a state {list(state_names or [])}")
    return branch.state[:, int(what)]


def _sp_value(branch, sp, what, state_names):
    if callable(what):
        return None
    if isinstance(what, str):
        if what in branch.param_names:
            return float(sp.params[list(branch.param_names).index(what)])
        return float(sp.state[list(state_names).index(what)])
    return float(sp.state[int(what)])


def plot_branch(branch, x=None, y=0, ax=None, state_names=None, color=None, label=None, annotate=True):
    """Plot one branch: ``y`` against ``x`` (default: the continuation parameter).

    Parameters
    ----------
    branch : Branch
    x, y : str, int or callable
        Parameter name, state name (needs ``state_names``) or index, or
        ``f(branch) -> (k,)``.
    ax : matplotlib Axes, optional
    state_names : sequence of str, optional
    color, label : matplotlib style
    annotate : bool
        Mark and label the special points.

    Returns
    -------
    matplotlib Axes
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 4))
    if len(branch) == 0:
        return ax
    x = branch.param_name if x is None else x
    X, Y = _values(branch, x, state_names), _values(branch, y, state_names)
    # Hopf curves: solid on the Hopf part, dashed on the neutral-saddle part (meta["hopf"])
    stable = branch.meta.get("hopf", branch.stable)
    stable = np.asarray(stable, bool) if stable is not None else np.ones(len(branch), bool)
    line = None
    # split into runs of equal stability; consecutive runs share their end point
    i = 0
    while i < len(X) - 1 or (len(X) == 1 and i == 0):
        j = i
        while j + 1 < len(X) and stable[j + 1] == stable[i]:
            j += 1
        seg = slice(i, min(j + 2, len(X)))
        kw = dict(color=color if line is None else line.get_color(), lw=1.5)
        line = ax.plot(X[seg], Y[seg], "-" if stable[i] else "--",
                       label=label if i == 0 else None, **kw)[0]
        i = j + 1
        if len(X) == 1:
            break
    if annotate:
        for sp in branch.special_points:
            if sp.kind == "EP":
                continue
            sx, sy = _sp_value(branch, sp, x, state_names), _sp_value(branch, sp, y, state_names)
            if sx is None or sy is None:
                continue
            ax.plot(sx, sy, _MARKERS.get(sp.kind, "o"), color="k", ms=5)
            ax.annotate(sp.kind, (sx, sy), textcoords="offset points", xytext=(4, 4), fontsize=8)
    ax.set_xlabel(x if isinstance(x, str) else "")
    ax.set_ylabel(y if isinstance(y, str) else (state_names[y] if state_names is not None else f"x[{y}]"))
    return ax


def plot_diagram(diagram, x=None, y=0, ax=None, state_names=None):
    """Plot every branch of a :class:`~bifurc.diagram.BifurcationDiagram` on one Axes."""
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 4))
    for b, label in zip(diagram.branches, diagram.labels):
        bx = x
        if bx is None:
            bx = b.param_name
        plot_branch(b, x=bx, y=y, ax=ax, state_names=state_names, label=label)
    if diagram.branches:
        ax.legend(fontsize=7, loc="best")
    return ax


def save_figure(ax, path, dpi=120):
    """Save the figure of ``ax`` as PNG (or any suffix matplotlib knows) and close it."""
    fig = ax.figure
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def plot_continuation(run, branch_png, curve_png=None, plot_state=None):
    """The figures of a :class:`~bifurc.run.result.ContinuationRun`.

    ``branch_png``: the one-parameter branches (``plot_state``, default the first state, against the
    first parameter); ``curve_png``: the two-parameter curves (second against first parameter).
    """
    from .diagram import BifurcationDiagram
    model = run.model
    y = plot_state or model.state_names[0]
    one, curves = BifurcationDiagram(), []
    for b, lab in zip(run.diagram.branches, run.diagram.labels):
        if b.kind.endswith("curve"):
            curves.append((b, lab))
        else:
            one.branches.append(b)
            one.labels.append(lab)
    save_figure(plot_diagram(one, x=run.vary, y=y, state_names=model.state_names), branch_png)
    if curves and curve_png is not None:
        _, ax = plt.subplots(figsize=(6, 4))
        for b, lab in curves:
            plot_branch(b, x=run.vary, y=run.second.name, ax=ax, label=lab)
        ax.legend(fontsize=7)
        save_figure(ax, curve_png)


def plot_return_map(run, path):
    """The return map of a :class:`~bifurc.run.return_map.ReturnMapRun`: the pairs, the diagonal and
    the fixed points (filled: stable, open: unstable), saved to ``path``."""
    rm = run.return_map
    pairs, c, period = rm.pairs, run.coord, rm.period
    fig, ax = plt.subplots(figsize=(4.5, 4.5), dpi=120)
    if len(pairs):
        ax.plot(pairs[:, 0], pairs[:, 1], ".", ms=2, color="C0", label=f"{c}_n -> {c}_(n+1)")
        lo, hi = float(np.min(pairs)), float(np.max(pairs))
        if period:
            lo = min(lo, float(np.floor(lo / period * 2) * period / 2))
            hi = lo + period if hi - lo <= period else hi
        ax.plot([lo, hi], [lo, hi], "k--", lw=0.8, label="diagonal")
        ax.set_xlim(lo, hi)
        ax.set_ylim(lo, hi)
    for fp, u in zip(run.fixed_points, run.fixed_values):
        ax.plot([u], [u], "o", mfc="none", color="C3" if fp.stable else "C1")
    ax.set_xlabel(f"{c}_n")
    ax.set_ylabel(f"{c}_(n+1)")
    ax.set_title(f"{run.model.name}: " + ", ".join(f"{k}={v:g}" for k, v in run.params.items() if np.isfinite(v)),
                 fontsize=7)
    if run.section:
        ax.text(0.02, 0.98, f"section {run.section}", transform=ax.transAxes, va="top", fontsize=7)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def plot_orbit_profile(model, t, x, path, title=""):
    """Each state against time (an orbit over one period, or a trajectory; angles as lifts), saved to ``path``."""
    n = x.shape[1]
    fig, axes = plt.subplots(n, 1, figsize=(6, 1.6 * n + 0.6), sharex=True, squeeze=False)
    for i, ax in enumerate(axes[:, 0]):
        ax.plot(t, x[:, i], lw=1.2)
        ax.set_ylabel(model.state_names[i])
    axes[-1, 0].set_xlabel("t")
    if title:
        axes[0, 0].set_title(title, fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
