"""Defects found by trying bifurc as a new user, third round (one test per defect, each failing before
its fix). The models are written here, with their closed forms."""
from __future__ import annotations

import json

import numpy as np
import pytest

from bifurc.cli.main import main

#: x' = mu - x^3 with mu <= 2: the branch x = mu^(1/3) has no special point; at the bound x = 2^(1/3).
BOUNDED = """
name = "bounded"
kind = "flow"
[states]
x = -1.0
[parameters]
mu = {default = -1.0, max = 2}
[equations]
x = "mu - x**3"
"""


@pytest.fixture
def bounded(tmp_path):
    f = tmp_path / "bounded.toml"
    f.write_text(BOUNDED)
    return str(f)


def test_range_ending_on_model_bound_ends_there(bounded, tmp_path, capsys):
    """With ``mu = {max = 2}`` and ``--range -1:2`` the branch ended with status DOMAIN at mu = 1.999999991
    ('parameter out of bounds'): the corrector stepped past the bound, shorter steps never reached it."""
    out = tmp_path / "o"
    assert main(["continue", bounded, "--vary", "mu", "--range", "-1:2", "--no-progress", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "out of bounds" not in text and "reached the parameter bound mu = 2" in text, text
    from bifurc.io import load_diagram
    br = load_diagram(str(out)).branches[0]
    assert "BOUNDARY" in (br.status.name, br.status_backward.name)
    lam = np.asarray(br.lam, float)
    x = np.asarray(br.u, float)[:, 0]
    assert lam.max() == 2.0
    assert x[np.argmax(lam)] == pytest.approx(2 ** (1 / 3), rel=1e-9)


def test_start_that_does_not_converge_exits_1(tmp_path, capsys):
    """The README lists 'a start that did not converge' under exit 1 (numerical failure), but a first
    start that did not converge exited 2, as bad input. x' = mu + x^2 has no equilibrium for mu > 0."""
    f = tmp_path / "none.toml"
    f.write_text('name = "none"\nkind = "flow"\n[states]\nx = 0.0\n[parameters]\nmu = 1.0\n'
                 '[equations]\nx = "mu + x**2"\n')
    assert main(["continue", str(f), "--vary", "mu", "--range", "0.5:2", "--no-progress"]) == 1
    assert "starting point" in capsys.readouterr().err
    # bad input stays 2
    assert main(["continue", str(f), "--vary", "nu", "--range", "0.5:2", "--no-progress"]) == 2


def test_interrupted_return_map_exits_130(monkeypatch, capsys):
    """Ctrl-C during ``bifurc return-map`` printed 'interrupted (interrupted by the user)' and the crossings
    so far, but exited 1 (as a failure); the other subcommands exit 130 when interrupted."""
    import bifurc.maps.crossings as crossings
    real, calls = crossings._collect, []

    def collect(*a, **k):
        calls.append(1)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(*a, **k)

    monkeypatch.setattr(crossings, "_collect", collect)
    rc = main(["return-map", "lorenz", "--section", "z=27", "--coord", "x", "--n", "100000", "--no-progress",
               "--fixed-points", "0"])
    out = capsys.readouterr().out
    assert "interrupted" in out and len(calls) == 3, out
    assert rc == 130


def test_articles_and_plurals_in_messages(capsys, tmp_path):
    """'label 1 is a EP point on a equilibrium branch' and 'model circle_map: 1 tongues in (K, Omega)'."""
    out = tmp_path / "vdp"
    assert main(["continue", "vanderpol", "--vary", "mu", "--range", "-1:1", "--no-progress", "--out", str(out)]) == 0
    capsys.readouterr()
    assert main(["continue", "vanderpol", "--from", str(out), "--label", "1", "--vary", "mu", "--range", "-1:1",
                 "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "is an EP point on an equilibrium branch" in err, err
    assert main(["tongues", "circle_map", "--set", "K=0.8", "--x", "K", "--x-range", "0.7:0.9", "--y", "Omega",
                 "--y-range", "-0.1:0.1", "--max-q", "1", "--no-progress", "--T", "200", "--transient", "50",
                 "--samples", "5", "--max-samples", "8", "--max-points", "5"]) == 0
    first = capsys.readouterr().out.splitlines()[0]
    assert ": 1 tongue in (K, Omega)" in first, first
    from bifurc.run.common import a_an
    assert [a_an(w) for w in ("HB", "LP", "BT", "GR", "NS", "PD", "equilibrium", "periodic orbit")] == \
        ["an HB", "an LP", "a BT", "a GR", "an NS", "a PD", "an equilibrium", "a periodic orbit"]


def test_cycle_fold_curve_png_has_no_stability_key(monkeypatch, tmp_path):
    """curve.png of an LPC curve kept the key 'solid: stable / dashed: unstable' though the curve has no
    stability (drawn solid throughout). The Bautin cycles' LPC curve is mu = -c^2/4."""
    import tests.cli.test_tryout_round2 as r2

    import bifurc.plot as plot
    f = tmp_path / "bautin.toml"
    f.write_text(r2.BAUTIN)
    legends, real = {}, plot.save_figure

    def save(ax, path, dpi=120):
        legends[str(path).rsplit("/", 1)[-1]] = [t.get_text() for t in ax.get_legend().get_texts()]
        if str(path).endswith("curve.png"):
            x = np.concatenate([ln.get_xdata() for ln in ax.lines])
            y = np.concatenate([ln.get_ydata() for ln in ax.lines])
            assert np.abs(x + y ** 2 / 4).max() < 1e-6, np.abs(x + y ** 2 / 4).max()
        return real(ax, path, dpi)

    monkeypatch.setattr(plot, "save_figure", save)
    assert main(["continue", str(f), "--cycle", "--from-hopf", "--start", "0,0,0", "--set", "mu=-0.1", "--vary",
                 "mu", "--range", "-1:1", "--second", "c", "--range", "0.5:2", "--curve", "LPC", "--out",
                 str(tmp_path / "o"), "--no-progress"]) == 0
    assert legends["curve.png"] == ["LPC curve in (mu, c)"], legends
    assert "solid: stable" in legends["branch.png"]


#: The Bogdanov-Takens normal form: equilibria x^2 + b2 x + b1 = 0, y = 0; fold b1 = b2^2/4; BT at 0;
#: Hopf on b1 = 0 (x = 0) for b2 < 0 (omega^2 = -b2), a neutral saddle for b2 > 0.
BT = """
name = "bt"
kind = "flow"
[states]
x = 0.0
y = 0.0
[parameters]
b1 = -0.1
b2 = 0.0
[equations]
x = "y"
y = "b1 + b2*x + x**2 - x*y"
"""


def test_hopf_curve_from_bt_dashes_its_neutral_saddle_part(tmp_path, capsys):
    """``--curve HOM`` from a BT point adds the Hopf curve through the BT point, drawn solid on both sides
    (no meta['hopf']): its b2 > 0 half is a neutral saddle (real eigenvalues +-sqrt(b2)), which the
    Hopf curves of ``--second`` dash (and curve.png keyed 'solid: stable')."""
    f = tmp_path / "bt.toml"
    f.write_text(BT)
    d1, d2 = tmp_path / "fold", tmp_path / "hom"
    assert main(["continue", str(f), "--set", "b1=-0.1,b2=-0.2", "--start", "0.4,0", "--vary", "b1", "--range",
                 "-0.5:0.5", "--second", "b2", "--range", "-0.5:0.5", "--curve", "LP", "--no-progress",
                 "--out", str(d1)]) == 0
    bt, = [ln for ln in capsys.readouterr().out.splitlines() if ln.startswith("BT")]
    label = bt.split("label ")[1].split()[0]
    assert main(["continue", str(f), "--from", str(d1), "--label", label, "--vary", "b1", "--range", "-0.5:0.5",
                 "--second", "b2", "--range", "-0.5:0.5", "--curve", "HOM", "--no-progress", "--out", str(d2)]) == 0
    from bifurc.io import load_diagram
    hopf, = [b for b in load_diagram(str(d2)).branches if b.kind == "Hopf curve"]
    b2 = np.asarray(hopf.params, float)[:, 1]
    assert b2.min() < -0.1 and b2.max() > 0.1
    is_hopf = np.asarray(hopf.meta["hopf"], bool)
    assert (is_hopf == (b2 < 0))[np.abs(b2) > 1e-9].all()
    kap = np.asarray(hopf.meta["kappa"], float)
    assert np.allclose(kap, -b2, atol=1e-8)


def test_through_graze_profiles_and_periods_span_the_whole_orbit(tmp_path, capsys):
    """``continue vesicle --cycle --through-graze``: past the graze the rows are on two shooting segments
    (u = [X0, X1, T]) but the profiles behind branch.png's max/min alpha and the JSON's per-point period
    read the period from column 2 (X1's alpha, ~0.29): each 'orbit' was integrated over ~0.3 time units,
    and branch.png showed max alpha 0.05-0.29 with saw teeth where scipy's orbits reach 0.29-0.34."""
    from scipy.integrate import solve_ivp

    from bifurc.io import load_diagram
    from bifurc.run.common import model_of
    out = tmp_path / "v"
    assert main(["continue", "vesicle", "--cycle", "--set", "eta_in=5.8,gamma=1", "--vary", "eta_in", "--range",
                 "5.56:6.2", "--from-integration", "500", "--through-graze", "--no-progress", "--json",
                 "--out", str(out)]) == 0
    doc = json.loads(capsys.readouterr().out)
    b = load_diagram(str(out)).branches[0]
    T = np.asarray(b.u, float)[:, -1]
    assert T.min() > 15
    periods = [pt["period"] for pt in doc["branches"][0]["points"]]
    assert np.allclose(periods, T)
    m = model_of("vesicle")
    px = np.asarray(b.meta["profile_x"], float)
    for i in (0, len(T) // 3, len(T) - 1):  # both windings
        p = m.param_vector(dict(zip(b.param_names, np.asarray(b.params[i], float))))
        sol = solve_ivp(lambda t, x: m.rhs(x, p), (0, T[i]), np.asarray(b.state[i], float), rtol=1e-10, atol=1e-12,
                        t_eval=np.linspace(0, T[i], 2001))
        assert abs(np.nanmax(px[i, :, 0]) - sol.y[0].max()) < 2e-3 * sol.y[0].max()
        assert abs(np.nanmin(px[i, :, 0]) - sol.y[0].min()) < 2e-3


def test_interrupt_beyond_the_graze_exits_130(monkeypatch, capsys):
    """Ctrl-C while ``--through-graze`` continued the orbits beyond the graze back towards it: that walk
    ended 'interrupted', the walk onwards then ran to the end of the range regardless, and the run
    printed 'reached the parameter bound eta_in = 6.2' and exited 0."""
    import bifurc.continuation.engine as engine
    import bifurc.periodic.segments as segments
    real_adaptive, real_advance = segments.continue_cycle_adaptive, engine._Walker.advance
    state = {"calls": 0, "steps": 0}

    def adaptive(*a, **k):
        state["calls"] += 1
        return real_adaptive(*a, **k)

    def advance(self, walk, counters):
        if state["calls"] >= 2:  # the first walk beyond the graze
            state["steps"] += 1
            if state["steps"] == 5:
                raise KeyboardInterrupt
        return real_advance(self, walk, counters)

    monkeypatch.setattr(segments, "continue_cycle_adaptive", adaptive)
    monkeypatch.setattr(engine._Walker, "advance", advance)
    rc = main(["continue", "vesicle", "--cycle", "--set", "eta_in=5.8,gamma=1", "--vary", "eta_in", "--range",
               "5.56:6.2", "--from-integration", "500", "--through-graze", "--no-progress"])
    out = capsys.readouterr().out
    assert state["steps"] == 5 and state["calls"] == 2, state
    assert "interrupted" in out and "6.2" not in out.split("ends:")[1].splitlines()[0], out
    assert rc == 130


def test_collocation_refuses_fractional_intervals_and_negative_periods():
    """collocation_from_orbit(..., N=3.5) ran on 3 intervals (int() truncated it silently) and T = -1
    (a negative period) was sampled and accepted as a start."""
    from bifurc import load_model
    from bifurc.periodic import CycleProblem
    from bifurc.periodic.collocation import CollocationMesh, collocation_from_orbit
    pr = CycleProblem(load_model("vanderpol"), {"mu": 1.0})
    with pytest.raises(ValueError, match="N = 3.5"):
        collocation_from_orbit(pr, "mu", [2.0, 0.0], 6.66, N=3.5)
    with pytest.raises(ValueError, match="T = -1"):
        collocation_from_orbit(pr, "mu", [2.0, 0.0], -1.0)
    assert CollocationMesh.uniform(np.int64(5)).N == 5


def test_curve_hom_without_from_says_where_it_starts(tmp_path, capsys):
    """``--curve HOM`` on a fresh run answered "expected LP or HB for equilibria (LPC, PD, NS need --cycle)",
    as though HOM did not exist; it starts from a BT point of a saved diagram (--from DIR --label N)."""
    f = tmp_path / "bt.toml"
    f.write_text(BT)
    assert main(["continue", str(f), "--set", "b1=-0.1,b2=-0.2", "--start", "0.4,0", "--vary", "b1", "--range",
                 "-0.5:0.5", "--second", "b2", "--range", "-0.5:0.5", "--curve", "HOM", "--no-progress"]) == 2
    assert "--from DIR --label N" in capsys.readouterr().err


@pytest.mark.parametrize("bad", ['states = ["x"]', 'domain = "x > 0"'])
def test_model_file_with_a_list_for_a_table_is_bad_input(tmp_path, capsys, bad):
    """A model file with ``states = ["x"]`` (a list where a table belongs, as other tools write it) ended
    in a traceback (AttributeError: 'list' object has no attribute 'items'), not a ParseError naming it."""
    f = tmp_path / "m.toml"
    states = bad if bad.startswith("states") else "[states]\nx = 1.0"
    dom = bad if bad.startswith("domain") else ""
    f.write_text(f'name = "m"\nkind = "flow"\n{dom}\n{states}\n[parameters]\nmu = 1.0\n[equations]\nx = "mu - x"\n')
    assert main(["continue", str(f), "--vary", "mu", "--range", "0:2", "--no-progress"]) == 2
    key = bad.split()[0]
    assert f"{key} is a" in capsys.readouterr().err


def test_curve_png_key_of_hopf_and_fold_curves_together(tmp_path, monkeypatch):
    """curve.png of a BT point's Hopf and fold curves keyed 'dashed: neutral saddle', but the fold curve's
    dashed half (b2 > 0, the other eigenvalue b2/2 > 0) is unstable, not a neutral saddle."""
    import bifurc.plot as plot
    f = tmp_path / "bt.toml"
    f.write_text(BT)
    legends, real = {}, plot.save_figure

    def save(ax, path, dpi=120):
        legends[str(path).rsplit("/", 1)[-1]] = [t.get_text() for t in ax.get_legend().get_texts()]
        return real(ax, path, dpi)

    monkeypatch.setattr(plot, "save_figure", save)
    d1 = tmp_path / "fold"
    assert main(["continue", str(f), "--set", "b1=-0.1,b2=-0.2", "--start", "0.4,0", "--vary", "b1", "--range",
                 "-0.5:0.5", "--second", "b2", "--range", "-0.5:0.5", "--curve", "LP", "--no-progress",
                 "--out", str(d1)]) == 0
    assert legends["curve.png"][-2:] == ["solid: stable", "dashed: unstable"]
    from bifurc.io import load_diagram
    bt, = [sp for b in load_diagram(str(d1)).branches for sp in b.special_points if sp.kind == "BT"]
    assert main(["continue", str(f), "--from", str(d1), "--label", str(bt.data["label"]), "--vary", "b1", "--range",
                 "-0.5:0.5", "--second", "b2", "--range", "-0.5:0.5", "--curve", "HOM", "--no-progress",
                 "--out", str(tmp_path / "hom")]) == 0
    assert legends["curve.png"][-2:] == ["solid: Hopf / stable", "dashed: neutral saddle / unstable"], legends


def test_boolean_meta_reloads_as_a_mask(tmp_path):
    """A Hopf curve's ``meta["hopf"]`` (True on the Hopf part) came back from bifurc.io as floats 1.0 / 0.0:
    ``params[meta["hopf"]]`` raised IndexError ('arrays used as indices must be of integer (or boolean) type')."""
    from bifurc.io import load_diagram
    f = tmp_path / "bt.toml"
    f.write_text(BT)
    out = tmp_path / "hb"
    assert main(["continue", str(f), "--set", "b1=-0.1,b2=-0.2", "--start", "-0.23,0", "--vary", "b1", "--range",
                 "-0.5:0.5", "--second", "b2", "--range", "-0.5:0.5", "--curve", "HB", "--no-progress",
                 "--out", str(out)]) == 0
    hopf, = [b for b in load_diagram(str(out)).branches if b.kind == "Hopf curve"]
    mask = hopf.meta["hopf"]
    assert mask.dtype == bool
    b2 = np.asarray(hopf.params, float)[:, 1]
    assert (b2[mask] < 1e-9).all() and (b2[~mask] > -1e-9).all() and mask.any() and not mask.all()


def test_curve_kind_that_is_not_the_labelled_point_is_refused(tmp_path, capsys):
    """``--from DIR --label N --second ... --curve X`` ignored ``--curve``: from an HB label with ``--curve LP``
    it followed the Hopf point (and from the vesicle's GR label with ``--curve LPC``, the GR curve, for
    108 s) without a word."""
    f = tmp_path / "bt.toml"
    f.write_text(BT)
    d1 = tmp_path / "eq"
    assert main(["continue", str(f), "--set", "b1=-0.1,b2=-0.2", "--start", "-0.23,0", "--vary", "b1", "--range",
                 "-0.5:0.5", "--no-progress", "--out", str(d1)]) == 0
    hb, = [ln for ln in capsys.readouterr().out.splitlines() if ln.startswith("HB")]
    label = hb.split("label ")[1].split()[0]
    base = ["continue", str(f), "--from", str(d1), "--label", label, "--vary", "b1", "--range", "-0.5:0.5",
            "--second", "b2", "--range", "-0.5:0.5", "--no-progress"]
    assert main(base + ["--curve", "LP"]) == 2
    assert "--curve LP: label" in capsys.readouterr().err
    assert main(base + ["--curve", "HB"]) == 0 and main(base) == 0
