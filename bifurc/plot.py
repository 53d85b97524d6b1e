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

__all__ = ["plot_branch", "plot_diagram", "save_figure", "plot_continuation", "plot_return_map", "plot_orbit_profile", "style_legend",
           "return_map_axes", "continuation_axes"]

_MARKERS = {"LP": "o", "HB": "s", "BP": "^", "EP": "x", "CP": "D", "BT": "P", "GH": "*", "ZH": "h", "HH": "H"}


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


def _between(branch, sp):
    """``(k, w)``: ``sp`` lies between branch points ``k`` and ``k + 1`` at the fraction ``w`` in [0, 1] (the
    projection of its ``u`` on the chord; ``w = 0`` at an end or on a one-point branch)."""
    n = len(branch)
    k = min(max(int(sp.index), 0), n - 1)
    if k + 1 >= n:
        return (k, 0.0) if n < 2 else (n - 2, 1.0)
    u = np.asarray(branch.u, float)
    du = u[k + 1] - u[k]
    d = float(du @ du)
    w = float((np.asarray(sp.u, float) - u[k]) @ du) / d if d > 0 else 0.0
    return k, (min(max(w, 0.0), 1.0) if np.isfinite(w) else 0.0)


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
    marks = {}  # special point -> where it is drawn
    for sp in branch.special_points:
        sx, sy = _sp_value(branch, sp, x, state_names), _sp_value(branch, sp, y, state_names)
        k, w = _between(branch, sp)
        # a callable (a cycle's max or min over the orbit): interpolated between the branch points the
        # special point lies between (the value at one of them put fold markers off the drawn curve)
        k1 = min(k + 1, len(X) - 1)
        sx = X[k] + w * (X[k1] - X[k]) if sx is None else sx
        sy = Y[k] + w * (Y[k1] - Y[k]) if sy is None else sy
        marks[id(sp)] = (k, float(sx), float(sy))
    line = None
    # runs of equal stability; where the stability changes between points j and j + 1 the chord is split
    # at the special point located there (else halfway), so a solid line never runs past a PD or a Hopf point
    i = 0
    while i < len(X):
        j = i
        while j + 1 < len(X) and stable[j + 1] == stable[i]:
            j += 1
        xs, ys = list(X[i:j + 1]), list(Y[i:j + 1])
        if i > 0:
            xs.insert(0, cut[0])
            ys.insert(0, cut[1])
        if j + 1 < len(X):
            at = [(mx, my) for sp in branch.special_points if sp.kind != "EP"
                  for (mk, mx, my) in [marks[id(sp)]] if mk == j and np.isfinite(mx) and np.isfinite(my)]
            cut = at[0] if at else (0.5 * (X[j] + X[j + 1]), 0.5 * (Y[j] + Y[j + 1]))
            xs.append(cut[0])
            ys.append(cut[1])
        kw = dict(color=color if line is None else line.get_color(), lw=1.5)
        line = ax.plot(xs, ys, "-" if stable[i] else "--", label=label if i == 0 else None, **kw)[0]
        i = j + 1
    if annotate:
        for sp in branch.special_points:
            if sp.kind == "EP":
                continue
            _, sx, sy = marks[id(sp)]
            if not (np.isfinite(sx) and np.isfinite(sy)):
                continue
            ax.plot(sx, sy, _MARKERS.get(sp.kind, "o"), color="k", ms=5)
            text = sp.kind
            if sp.kind == "GR" and sp.data.get("winding_before") is not None and sp.data.get("winding_after"):
                w = lambda d: ",".join(f"{a} {m}" for a, m in d.items())  # noqa: E731
                text = f"GR (winding {w(sp.data['winding_before'])} -> {w(sp.data['winding_after'])})"
            ax.annotate(text, (sx, sy), textcoords="offset points", xytext=(4, 4), fontsize=8)
    ax.set_xlabel(x if isinstance(x, str) else "")
    if not callable(y):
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
        style_legend(ax)
    return ax


def _overlapping(labels, renderer) -> bool:
    """Whether any two visible, non-empty tick labels overlap on the canvas."""
    boxes = [t.get_window_extent(renderer) for t in labels if t.get_visible() and t.get_text()]
    return any(a.overlaps(b) for i, a in enumerate(boxes) for b in boxes[i + 1:])


def keep_ticks_apart(fig) -> None:
    """Fewer ticks, then slanted labels, on every axis whose tick labels overlap.

    Parameter values of a branch in a narrow range print with many digits
    (5.7484816, 5.7484818, ...), and matplotlib's default ticks then run into
    each other.
    """
    from matplotlib.ticker import MaxNLocator
    renderer = fig.canvas.get_renderer()
    fig.canvas.draw()  # one draw tells which axes need anything (usually none)
    crowded = [(axis, labels) for ax in fig.axes
               for axis, labels in ((ax.xaxis, ax.get_xticklabels), (ax.yaxis, ax.get_yticklabels))
               if _overlapping(labels(), renderer)]
    for axis, labels in crowded:
        for nbins in (6, 4, 3):
            axis.set_major_locator(MaxNLocator(nbins=nbins))
            fig.canvas.draw()
            if not _overlapping(labels(), renderer):
                break
        else:
            if axis is axis.axes.xaxis:
                for t in labels():
                    t.set_rotation(30)
                    t.set_horizontalalignment("right")


def save_figure(ax, path, dpi=120):
    """Save the figure of ``ax`` as PNG (or any suffix matplotlib knows) and close it."""
    fig = ax.figure
    fig.set_dpi(dpi)
    fig.tight_layout()
    keep_ticks_apart(fig)
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def style_legend(ax, hopf=False, key=True):
    """The branch labels, then (``key``) what solid and dashed mean (on Hopf curves: Hopf / neutral
    saddle); without ``key`` (curves with no stability, as a cycle-fold curve) the labels alone."""
    from matplotlib.lines import Line2D
    handles, labels = ax.get_legend_handles_labels()
    # a branch is keyed by its colour alone (its first run may be dashed; the keys below say what dashes mean)
    handles = [Line2D([], [], color=h.get_color(), lw=1.5, ls="-") if isinstance(h, Line2D) and h.get_linestyle()
               in ("-", "--") else h for h in handles]
    solid, dashed = ("Hopf", "neutral saddle") if hopf else ("stable", "unstable")
    if hopf == "mixed":  # Hopf curves beside curves whose dashes mean unstable (a fold curve through BT)
        solid, dashed = "Hopf / stable", "neutral saddle / unstable"
    if key:
        handles += [Line2D([], [], color="k", lw=1.2, ls="-"), Line2D([], [], color="k", lw=1.2, ls="--")]
        labels += [f"solid: {solid}", f"dashed: {dashed}"]
    ax.legend(handles, labels, fontsize=7, loc="best")
    return ax


def _cycle_values(branch, col, what, state_names):
    """``[(label suffix, f(branch))]`` of a cycle branch: its period, or max and min of a state over
    each orbit (``meta["profile_x"]``; the state at the section point if there are no profiles)."""
    if what == "period":
        return [("period", lambda b: b.u[:, col])]
    if what in branch.param_names:
        return [("", what)]
    i = list(state_names).index(what)
    prof = branch.meta.get("profile_x")
    if prof is None:
        return [("", what)]
    import warnings
    with warnings.catch_warnings():  # an orbit without a profile (NaN row) is NaN, without numpy's warning
        warnings.simplefilter("ignore", RuntimeWarning)
        hi, lo = np.nanmax(prof[:, :, i], axis=1), np.nanmin(prof[:, :, i], axis=1)
    return [(f"max {what}", lambda b: hi), (f"min {what}", lambda b: lo)]


def _mark_failures(ax, run, y, cols):
    """A red cross, keyed "ended by failure", at each end where a branch's corrector failed."""
    from .run.result import FAILED
    keyed = False
    for b, col in zip(run.diagram.branches, cols):
        if b.kind.endswith("curve") or not len(b) or (col is None and y == "period"):
            continue
        for st, end in ((b.status, -1), (b.status_backward, 0)):
            if st not in FAILED:
                continue
            if col is not None and y == "period":
                yv = b.u[end, col]
            elif y in b.param_names:
                yv = b.param(y)[end]
            else:
                yv = b.state[end, list(run.model.state_names).index(y)]
            ax.plot([b.lam[end]], [yv], "x", color="red", ms=9, mew=2,
                    label=None if keyed else "ended by failure")
            keyed = True


def _unzoom_roundoff(ax, rel: float = 1e-9, tiny: float = 1e-12, axis: str = "y") -> None:
    """An axis (``"x"`` or ``"y"``) whose data agree to ``rel`` (a constant, e.g. the period of a family of
    isochronous cycles) spans 2% of their size instead, and data all below ``tiny`` (an equilibrium at 0
    to Newton's accuracy, a Hopf curve on b1 = 0) span +-0.05 about 0: matplotlib would stretch the
    roundoff over the whole axis."""
    v0, v1 = ax.dataLim.intervaly if axis == "y" else ax.dataLim.intervalx
    set_lim = ax.set_ylim if axis == "y" else ax.set_xlim
    scale = max(abs(v0), abs(v1))
    if not np.isfinite(scale) or scale == 0:
        return
    if scale < tiny:
        set_lim(-0.05, 0.05)
    elif v1 - v0 < rel * scale:
        mid = 0.5 * (v0 + v1)
        set_lim(mid - 1e-2 * scale, mid + 1e-2 * scale)


def continuation_axes(run, plot_state=None):
    """``(axes of the one-parameter branches, [(curve, label), ...])`` of a ContinuationRun (see
    :func:`plot_continuation`); a failed end is marked by a red cross."""
    model = run.model
    names = model.state_names
    y = plot_state or names[0]
    cols = list(run.period_columns) + [None] * (len(run.diagram.branches) - len(run.period_columns))
    _, ax = plt.subplots(figsize=(6, 4))
    curves = []
    for j, (b, lab, col) in enumerate(zip(run.diagram.branches, run.diagram.labels, cols)):
        if b.kind.endswith("curve"):
            curves.append((b, lab))
            continue
        color = f"C{j % 10}"
        if col is None:
            if y != "period":
                plot_branch(b, x=run.vary, y=y, ax=ax, state_names=names, color=color, label=lab)
            continue
        values = _cycle_values(b, col, y, names)
        suffix = f"max/min {y}" if len(values) == 2 else values[0][0]
        for k, (_, f) in enumerate(values):
            plot_branch(b, x=run.vary, y=f, ax=ax, state_names=names, color=color,
                        label=(f"{lab}: {suffix}" if suffix else lab) if k == 0 else None, annotate=k == 0)
    _mark_failures(ax, run, y, cols)
    _unzoom_roundoff(ax)
    ax.set_xlabel(run.vary)
    ax.set_ylabel(y)
    style_legend(ax)
    return ax, curves


def plot_continuation(run, branch_png, curve_png=None, plot_state=None):
    """The figures of a :class:`~bifurc.run.result.ContinuationRun`.

    ``branch_png``: the one-parameter branches against the first parameter: ``plot_state`` (default
    the first state; for cycles its max and min over the orbit, as AUTO and MatCont draw them) or
    ``"period"`` (cycle branches only). ``curve_png``: the two-parameter curves (second against
    first parameter). Solid: stable (Hopf on Hopf curves), dashed: unstable (neutral saddle).
    """
    ax, curves = continuation_axes(run, plot_state)
    save_figure(ax, branch_png)
    if curves and curve_png is not None:
        save_figure(curve_axes(run, curves), curve_png)


def curve_axes(run, curves):
    """The axes of the two-parameter ``curves`` (``[(curve, label), ...]`` of :func:`continuation_axes`):
    second against first parameter; an axis on which a curve's parameter is constant (a Hopf curve on
    b1 = 0, to round-off) is not stretched over the round-off."""
    _, ax = plt.subplots(figsize=(6, 4))
    for j, (b, lab) in enumerate(curves):
        plot_branch(b, x=run.vary, y=run.second.name, ax=ax, label=lab, color=f"C{j % 10}")
    hopf = [b for b, _ in curves if "hopf" in b.meta]
    other = [b for b, _ in curves if "hopf" not in b.meta and b.stable is not None]
    style_legend(ax, hopf="mixed" if hopf and other else bool(hopf), key=bool(hopf or other))
    _unzoom_roundoff(ax, axis="x")
    _unzoom_roundoff(ax, axis="y")
    return ax


def plot_return_map(run, path):
    """The return map of a :class:`~bifurc.run.return_map.ReturnMapRun` (:func:`return_map_axes`),
    saved to ``path``."""
    ax = return_map_axes(run)
    ax.figure.tight_layout()
    keep_ticks_apart(ax.figure)
    ax.figure.savefig(path)
    plt.close(ax.figure)


def return_map_axes(run):
    """Axes with the pairs of a return map, the diagonal and the fixed points (filled: stable, open:
    unstable), each kind keyed in the legend. A 1-D map (``run.graph``) gets a second panel beside it:
    the graph of the map, the diagonal and a cobweb of the first iterates."""
    rm = run.return_map
    pairs, c, period = rm.pairs, run.coord, rm.period
    if run.graph is not None:
        fig, (ax, ax2) = plt.subplots(1, 2, figsize=(9, 4.5), dpi=120)
        _cobweb(ax2, run)
    else:
        fig, ax = plt.subplots(figsize=(4.5, 4.5), dpi=120)
    if len(pairs):
        ax.plot(pairs[:, 0], pairs[:, 1], ".", ms=2, color="C0", label=f"{c}_n -> {c}_(n+1)")
        lo, hi = float(np.min(pairs)), float(np.max(pairs))
        if period:
            lo = min(lo, float(np.floor(lo / period * 2) * period / 2))
            hi = lo + period if hi - lo <= period else hi
        span = 1e-2 * max(abs(lo), abs(hi), 1.0)  # pairs on a converged orbit agree to roundoff:
        if hi - lo < span:  # show them as one point on a readable scale, not the roundoff magnified
            lo, hi = 0.5 * (lo + hi) - span, 0.5 * (lo + hi) + span
        ax.plot([lo, hi], [lo, hi], "k--", lw=0.8, label="diagonal")
        ax.set_xlim(lo, hi)
        ax.set_ylim(lo, hi)
    keyed = set()
    for fp, u in zip(run.fixed_points, run.fixed_values):
        key = f"{'stable' if fp.stable else 'unstable'} fixed point (period {fp.period})"
        ax.plot([u], [u], "o", ms=7, mfc="C3" if fp.stable else "none", mec="C3",
                label=None if key in keyed else key)
        keyed.add(key)
    if len(pairs) or run.fixed_points:
        ax.legend(fontsize=7, loc="lower right")
    ax.set_xlabel(f"{c}_n")
    ax.set_ylabel(f"{c}_(n+1)")
    ax.set_title(f"{run.model.name}: " + ", ".join(f"{k}={v:g}" for k, v in run.params.items() if np.isfinite(v)),
                 fontsize=7)
    if run.section:
        ax.text(0.02, 0.98, f"section {run.section}", transform=ax.transAxes, va="top", fontsize=7)
    return ax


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
    keep_ticks_apart(fig)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _cobweb(ax, run, steps: int = 40):
    """The graph of a 1-D map, the diagonal and the cobweb of its first ``steps`` iterates."""
    u, fu = run.graph
    c = run.coord
    ax.plot(u, fu, color="C2", lw=1.2, label=f"graph {c} -> f({c})")
    ax.plot([u[0], u[-1]], [u[0], u[-1]], "k--", lw=0.8, label="diagonal")
    rm = run.return_map
    v = (rm.lifts if rm.period else rm.values)[: steps + 1]
    if len(v) > 1:
        xs, ys = [v[0]], [v[0]]
        for a, b in zip(v[:-1], v[1:]):
            xs += [a, b]
            ys += [b, b]
        if rm.period:  # drawn on the lifts, reduced piece by piece: broken where it wraps, not drawn across
            xs, ys = _wrapped_path(np.array(xs), np.array(ys), rm.period, rm.lo)
        ax.plot(xs, ys, color="C0", lw=0.6, alpha=0.8, label=f"cobweb of {len(v) - 1} iterates")
    ax.set_xlim(u[0], u[-1])
    ax.set_xlabel(c)
    ax.set_ylabel(f"f({c})")
    ax.legend(fontsize=7, loc="lower right")


def _wrapped_path(xs, ys, period, lo):
    """The path through the lifts ``(xs, ys)`` reduced into ``[lo, lo + period)`` in both coordinates: each
    segment cut where a coordinate crosses ``lo + k period``, each piece reduced by its own shift, and NaN
    between pieces that do not join (so that no line is drawn across the plot at a wrap)."""
    out_x, out_y = [], []
    for (x0, y0), (x1, y1) in zip(zip(xs[:-1], ys[:-1]), zip(xs[1:], ys[1:])):
        cuts = {0.0, 1.0}
        for a, b in ((x0, x1), (y0, y1)):
            if a != b:
                ks = np.arange(np.ceil((min(a, b) - lo) / period), np.floor((max(a, b) - lo) / period) + 1)
                cuts.update(float(s) for s in (lo + ks * period - a) / (b - a) if 0 < s < 1)
        ss = sorted(cuts)
        for s0, s1 in zip(ss[:-1], ss[1:]):
            px = np.array([x0 + s0 * (x1 - x0), x0 + s1 * (x1 - x0)])
            py = np.array([y0 + s0 * (y1 - y0), y0 + s1 * (y1 - y0)])
            sm = 0.5 * (s0 + s1)  # the piece's shift: that of its middle, so that its ends land on lo, lo + period
            px -= np.floor((x0 + sm * (x1 - x0) - lo) / period) * period
            py -= np.floor((y0 + sm * (y1 - y0) - lo) / period) * period
            if not (out_x and out_x[-1] == px[0] and out_y[-1] == py[0]):  # a new piece, not joined
                if out_x:
                    out_x.append(np.nan)
                    out_y.append(np.nan)
                out_x.append(px[0])
                out_y.append(py[0])
            out_x.append(px[1])
            out_y.append(py[1])
    return np.array(out_x), np.array(out_y)
