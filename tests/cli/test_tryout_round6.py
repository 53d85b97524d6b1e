"""Defects found by the sixth tryout (return-map, integrate, cycle, continue, models and the files), each
test failing before its fix."""
import pytest

from bifurc.cli.main import main


@pytest.mark.parametrize("text, line, what", [
    ('import math\nraise RuntimeError("boom")\n', 2, "RuntimeError: boom"),
    ("def f(:\n", 1, "SyntaxError"),
    ("import bifurc\n\ndef build_model():\n    return 1 / 0\n", 4, "ZeroDivisionError"),
    ("import no_such_module_of_bifurc\n", 1, "ModuleNotFoundError")])
def test_a_python_model_file_that_fails_is_bad_input(text, line, what, tmp_path, capsys):
    """``bifurc models broken.py`` (a file raising at its top, a syntax error, ``build_model()`` raising)
    ended with the file's traceback and exit 1; a malformed model file is bad input: exit 2 naming the
    file, the line and the error."""
    f = tmp_path / "broken.py"
    f.write_text(text)
    assert main(["models", str(f)]) == 2
    err = capsys.readouterr().err
    assert f"{f}:line {line}:" in err and what in err and "Traceback" not in err


@pytest.mark.parametrize("table, expected", [("{default = 5, min = 0, max = 1}", "expected a <= 1"),
                                             ("{default = -0.5, min = 0}", "expected a >= 0"),
                                             ("{default = 0.5, min = 1, max = 0}", "expected a >= 1")])
def test_a_default_outside_its_own_bounds_is_a_bad_model_file(table, expected, tmp_path, capsys):
    """A TOML file with ``a = {default = 5, min = 0, max = 1}`` loaded (``bifurc models`` printed
    'a  5  [0, 1]') and every run with the default then failed with "parameter 'a' = 5.0 is out of
    bounds", as if the user had given it; the file is refused when loaded, naming the parameter."""
    f = tmp_path / "m.toml"
    f.write_text(f'name = "m"\n[states]\nx = 1.0\n[parameters]\na = {table}\n[equations]\nx = "a - x"\n')
    assert main(["models", str(f)]) == 2
    err = capsys.readouterr().err
    assert str(f) in err and "the default a = " in err and expected in err and "Traceback" not in err


def test_a_default_on_its_bound_loads(tmp_path, capsys):
    """The check refuses only what is outside: a default on a (non-strict) bound loads and integrates
    (x' = a - x from x = 1 with a = 0: x(1) = exp(-1))."""
    import math
    f = tmp_path / "m.toml"
    f.write_text('name = "m"\n[states]\nx = 1.0\n[parameters]\na = {default = 0, min = 0, max = 1}\n'
                 '[equations]\nx = "a - x"\n')
    assert main(["integrate", str(f), "--T", "1", "--json"]) == 0
    import json
    doc = json.loads(capsys.readouterr().out)
    assert doc["final_state"]["x"] == pytest.approx(math.exp(-1), rel=1e-12)


#: van der Pol's limit cycle at mu = 1: period 6.663286859323130 (a closed form does not exist; the value
#: of the literature, e.g. Grimshaw, Nonlinear ODEs, and any tight integration)
VDP_PERIOD = 6.66328685932313


def _pendulum(tmp_path):
    f = tmp_path / "pendulum.toml"
    f.write_text('name = "pendulum"\n[states]\nth = 0.0\nv = 0.0\n[parameters]\nb = 0.5\nI = 1.5\n'
                 '[angles]\nth = "2*pi"\n[equations]\nth = "v"\nv = "I - b*v - sin(th)"\n')
    return f


def _pendulum_period(b=0.5, I=1.5):
    """The rotating pendulum's period by scipy (an independent integrator): from the state with th = 0 on
    the attracting rotation, the time th takes to gain 2 pi."""
    import numpy as np
    from scipy.integrate import solve_ivp
    f = lambda t, s: [s[1], I - b * s[1] - np.sin(s[0])]  # noqa: E731
    settle = solve_ivp(f, (0, 200), [0.0, 0.0], rtol=1e-12, atol=1e-12)
    x = settle.y[:, -1]
    x[0] = x[0] % (2 * np.pi)
    ev = lambda t, s: s[0] - x[0] - 2 * np.pi  # noqa: E731
    ev.terminal = True
    return solve_ivp(f, (0, 50), x, events=ev, rtol=1e-12, atol=1e-12).t_events[0][0]


@pytest.mark.parametrize("times", [2, 3])
def test_a_guess_of_a_multiple_of_the_period_gives_the_orbit_once_round(times, capsys):
    """``bifurc cycle vanderpol --set mu=1 --guess 2,0,13.3`` printed 'period T = 13.3265737186463' and
    the multiplier squared: shooting converged onto the orbit traversed twice. The orbit is given once
    round, period 6.6633, and the message says what the solve found."""
    import json
    assert main(["cycle", "vanderpol", "--set", "mu=1", "--guess", f"2,0,{times * 6.66}", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["period"] == pytest.approx(VDP_PERIOD, rel=1e-10)
    assert f"traversed {times} times" in doc["message"]
    # the one multiplier, from Liouville's formula: exp of the integral of div f = mu (1 - x^2) over one period
    import numpy as np
    from scipy.integrate import solve_ivp
    f = lambda t, s: [s[1], (1 - s[0] ** 2) * s[1] - s[0], 1 - s[0] ** 2]  # noqa: E731
    r = solve_ivp(f, (0, VDP_PERIOD), [*doc["state"], 0.0], rtol=1e-12, atol=1e-12)
    (re, im), = doc["multipliers"]
    assert re == pytest.approx(np.exp(r.y[2, -1]), rel=1e-6) and im == 0


def test_a_winding_that_is_a_multiple_of_the_orbits_gives_the_orbit_once_round(tmp_path, capsys):
    """``bifurc cycle pendulum.toml --winding th=2`` (a torqued pendulum rotating once per period)
    printed period 4.2144, winding th=2: the rotation traversed twice. Now period 2.1072 (scipy's), winding
    th=1 and the multiplier exp(-b T) (Liouville: the divergence is -b)."""
    import json
    import math
    assert main(["cycle", str(_pendulum(tmp_path)), "--winding", "th=2", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    T = _pendulum_period()
    assert doc["period"] == pytest.approx(T, rel=1e-9) and doc["winding"] == {"th": 1}
    assert doc["multipliers"][0][0] == pytest.approx(math.exp(-0.5 * T), rel=1e-8)
    assert "traversed 2 times" in doc["message"]


def test_a_guess_of_the_period_is_left_as_it_is(capsys):
    """The check leaves an orbit found once round alone (no note) and a period-doubled orbit (the
    Rossler flow past its first flip, c = 3.5: minimal period about twice the primary's, ~11.7)."""
    import json
    assert main(["cycle", "vanderpol", "--set", "mu=1", "--guess", "2,0,6.6", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["period"] == pytest.approx(VDP_PERIOD, rel=1e-10) and "traversed" not in doc["message"]
    assert main(["cycle", "rossler", "--set", "a=0.2,b=0.2,c=3.5", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert "traversed" not in doc["message"] and 11 < doc["period"] < 12.5


@pytest.mark.parametrize("argv", [["return-map", "henon", "--coord", "x", "--h", "0.01"],
                                  ["cycle", "vanderpol", "--h", "0.01"],
                                  ["continue", "brusselator", "--vary", "B", "--range", "0.5:3", "--he"]])
def test_an_abbreviation_of_help_is_an_unknown_flag(argv, capsys):
    """``bifurc return-map ... --method rk4 --h 0.01`` (integrate's RK4 step, which return-map has not)
    printed return-map's help and exited 0 without computing: argparse read ``--h`` as ``--help``."""
    with pytest.raises(SystemExit) as e:  # argparse's own error
        main(argv)
    cap = capsys.readouterr()
    assert e.value.code == 2 and "unrecognized arguments: --h" in cap.err and "options:" not in cap.out


def test_other_abbreviations_and_the_help_still_work(capsys):
    """``--sec``/``--no-prog`` still abbreviate ``--second``/``--no-progress``: the Brusselator's Hopf
    curve B = 1 + A^2 from its Hopf point at (A, B) = (1, 2); ``-h`` and ``--help`` print the help."""
    import json
    assert main(["continue", "brusselator", "--set", "A=1,B=1", "--vary", "B", "--range", "0.5:3", "--start", "1,1",
                 "--sec", "A", "--range", "0.5:2", "--no-prog", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    curve = doc["branches"][1]["points"]
    assert len(curve) > 3 and all(abs(p["params"]["B"] - 1 - p["params"]["A"] ** 2) < 1e-8 for p in curve)
    for flag in ("-h", "--help"):
        with pytest.raises(SystemExit) as e:
            main(["cycle", flag])
        assert e.value.code == 0 and "--guess" in capsys.readouterr().out


def _ctrl_c(*args, **kwargs):
    raise KeyboardInterrupt


def test_ctrl_c_while_the_files_are_written_keeps_the_results(tmp_path, capsys, monkeypatch):
    """``timeout -s INT 4 bifurc continue ... --out DIR --json`` (Ctrl-C in the second the plot takes)
    printed only 'bifurc: interrupted': no JSON document, though every point was computed, and the
    manifest listed a branch.png that was never written. Now the document is printed, stderr names the
    files written and not written, the manifest lists only those written, and the exit status is 130."""
    import json

    import bifurc
    import bifurc.plot
    monkeypatch.setattr(bifurc.plot, "plot_continuation", _ctrl_c)
    out = tmp_path / "br"
    rc = main(["continue", "brusselator", "--set", "A=1,B=1", "--vary", "B", "--range", "0.5:3", "--start", "1,1",
               "--out", str(out), "--json", "--no-progress"])
    cap = capsys.readouterr()
    assert rc == 130
    doc = json.loads(cap.out)
    hb, = [sp for sp in doc["special_points"] if sp["type"] == "HB"]
    assert hb["params"]["B"] == pytest.approx(2.0, abs=1e-9)  # B = 1 + A^2
    assert "interrupted while writing the files" in cap.err and "not written: branch.png" in cap.err
    listed = json.loads((out / "bifurc-files.json").read_text())["files"]
    assert "branch.png" not in listed and all((out / f).is_file() for f in listed)
    assert sorted(doc["files"]) == sorted(str(out / f) for f in listed)
    d = bifurc.load_diagram(out)  # what was written reloads
    assert [sp.kind for sp in d.branches[0].special_points if sp.kind == "HB"] == ["HB"]


@pytest.mark.parametrize("cmd, plot", [(["integrate", "vanderpol", "--T", "10"], "plot_orbit_profile"),
                                       (["cycle", "vanderpol", "--guess", "2,0,6.6"], "plot_orbit_profile"),
                                       (["return-map", "henon", "--coord", "x", "--n", "50", "--no-progress"],
                                        "plot_return_map")])
def test_ctrl_c_while_writing_is_130_for_each_subcommand(cmd, plot, tmp_path, capsys, monkeypatch):
    """``bifurc integrate|cycle|return-map ... --out DIR`` interrupted while plotting: exit 130 with the
    results printed (not 'bifurc: interrupted' alone) and the files written so far listed."""
    import json

    import bifurc.plot
    monkeypatch.setattr(bifurc.plot, plot, _ctrl_c)
    out = tmp_path / "o"
    assert main(cmd + ["--out", str(out)]) == 130
    cap = capsys.readouterr()
    assert cap.out.startswith("model ") and "interrupted while writing the files" in cap.err
    listed = json.loads((out / "bifurc-files.json").read_text())["files"]
    assert listed and not any(f.endswith(".png") for f in listed) and all((out / f).is_file() for f in listed)


def test_ctrl_c_while_the_orbit_profiles_are_computed_keeps_the_branch(tmp_path, capsys, monkeypatch):
    """``timeout -s INT 1.9 bifurc continue pendulum.toml --cycle ... --out DIR`` (the signal after the
    branch was complete, while each orbit's profile for the plot was integrated) printed only 'bifurc:
    interrupted': the whole branch was lost. Now the branch is printed and written with the profiles
    computed so far (the others NaN), a warning says so, and the exit status is 130."""
    import json
    import math
    import sys

    import numpy as np
    mod = sys.modules["bifurc.integrate"]
    real, calls = mod.integrate, []

    def integrate(*args, t_eval=None, **kw):
        if t_eval is not None and len(t_eval) == 101:  # add_orbit_profiles' 100 steps over one period
            calls.append(1)
            if len(calls) > 4:
                raise KeyboardInterrupt
        return real(*args, t_eval=t_eval, **kw)
    monkeypatch.setattr(mod, "integrate", integrate)
    out = tmp_path / "br"
    rc = main(["continue", "brusselator", "--cycle", "--set", "A=1,B=1.5", "--vary", "B", "--range", "1.5:2.3",
               "--start", "1,1.5", "--from-hopf", "--out", str(out), "--json", "--no-progress"])
    cap = capsys.readouterr()
    assert rc == 130 and "interrupted" in cap.err and "RuntimeWarning" not in cap.err
    doc = json.loads(cap.out)
    cyc = doc["branches"][1]
    assert cyc["status"] == "BOUNDARY" and any("orbits' profiles: 4 of" in w for w in cyc["warnings"])
    # the first orbit, at the Hopf point B = 1 + A^2 = 2, has the period 2 pi / omega, omega = A = 1
    assert cyc["points"][0]["params"]["B"] == pytest.approx(2.0, abs=1e-4)
    assert cyc["points"][0]["period"] == pytest.approx(2 * math.pi, rel=1e-3)
    z = np.load(out / "branch_1.npz")
    prof = z["meta__profile_x"]
    assert np.all(np.isfinite(prof[:4])) and np.all(np.isnan(prof[4:])) and len(prof) == len(cyc["points"])


def test_ctrl_c_before_or_inside_the_diagram_files(tmp_path, capsys, monkeypatch):
    """Ctrl-C while the plotting was imported (before the folder is opened) or inside the writing of
    diagram.json and the branch files: 'bifurc: interrupted' only, and branch files written but not in the
    manifest (left beside the next run's). Now the results are printed, exit 130, and the manifest
    lists exactly the files on disk."""
    import json

    import bifurc.io
    import bifurc.run
    argv = ["continue", "brusselator", "--set", "A=1,B=1", "--vary", "B", "--range", "0.5:3", "--start", "1,1",
            "--no-progress"]
    real = bifurc.io.save_branch

    def half(branch, path, *a, **kw):  # the first branch file is written, then Ctrl-C
        real(branch, path, *a, **kw)
        raise KeyboardInterrupt
    monkeypatch.setattr(bifurc.io, "save_branch", half)
    out = tmp_path / "a"
    assert main(argv + ["--out", str(out)]) == 130
    cap = capsys.readouterr()
    assert "HB" in cap.out and "not written: " in cap.err
    listed = json.loads((out / "bifurc-files.json").read_text())["files"]
    on_disk = sorted(p.name for p in out.iterdir() if p.name != "bifurc-files.json")
    assert listed == on_disk and listed
    monkeypatch.setattr(bifurc.run, "save_continuation", _ctrl_c)
    assert main(argv + ["--out", str(tmp_path / "b")]) == 130
    cap = capsys.readouterr()
    assert "HB" in cap.out and "none written" in cap.err


@pytest.mark.parametrize("extra", [[], ["--trajectories", "2"]])
def test_the_crossings_time_is_that_of_the_last_crossing(extra, tmp_path, capsys):
    """``bifurc return-map pendulum.toml --section th=0 --coord v --n 20 --transient 50`` said '20 crossings
    in t = 100' (the end of the integrated chunk; the crossings after the 20th are dropped): read as one
    crossing per 5 time units, where the rotation crosses once per period T = 2.107 (scipy). Now the
    time is the last kept crossing's: between 19 T and 20 T of the start (per trajectory: 10 each)."""
    import json
    import re
    f = _pendulum(tmp_path)
    assert main(["return-map", str(f), "--section", "th=0", "--coord", "v", "--n", "20", "--transient", "50",
                 "--json", "--no-progress", "--fixed-points", "0"] + extra) == 0
    doc = json.loads(capsys.readouterr().out)
    span = float(re.search(r" t = ([0-9.e+-]+)", doc["message"]).group(1))
    T, per = _pendulum_period(), 20 // (2 if extra else 1)
    assert (per - 1) * T <= span <= per * T


@pytest.mark.parametrize("flags, named", [(["--workers", "2"], "--workers 2: expected at most --trajectories 1"),
                                          (["--trajectories", "4", "--workers", "5"], "--workers 5"),
                                          (["--trajectories", "65"], "--trajectories 65: expected an integer from 1 to 64")])
def test_ensemble_flags_out_of_range_name_the_flag(flags, named, tmp_path, capsys):
    """``bifurc return-map pendulum.toml --section th=0 --coord v --workers 2`` said
    'ReturnMapOptions.workers = 2; expected an integer from 1 to trajectories = 1' (a field of a class the
    user never wrote); the message names the flags."""
    assert main(["return-map", str(_pendulum(tmp_path)), "--section", "th=0", "--coord", "v", "--no-progress"]
                + flags) == 2
    err = capsys.readouterr().err
    assert named in err and "ReturnMapOptions" not in err


def test_integrate_json_says_after_what_time_the_frequencies_were_measured(tmp_path, capsys):
    """``bifurc integrate pendulum.toml --T 200 --json`` (and integrate.json) gave the frequencies without
    the time they were measured after (the text said 'after t = 50'): a reader could not tell the window.
    Now ``"transient"`` (default T/4, or --transient); with it the frequency is the lift's mean rate over
    the window, checked against scipy's th(200) - th(50)."""
    import json
    import math

    from scipy.integrate import solve_ivp
    f = _pendulum(tmp_path)
    assert main(["integrate", str(f), "--T", "200", "--json", "--out", str(tmp_path / "o")]) == 0
    doc = json.loads(capsys.readouterr().out)
    saved = json.loads((tmp_path / "o" / "integrate.json").read_text())
    assert doc["transient"] == saved["transient"] == 50.0
    r = solve_ivp(lambda t, s: [s[1], 1.5 - 0.5 * s[1] - math.sin(s[0])], (0, 200), [0, 0], t_eval=[50, 200],
                  rtol=1e-12, atol=1e-12, method="DOP853")
    # the mean rate from the first sample at or after t = 50 (a step of the integrator, < 0.3 later)
    assert doc["frequencies"]["th"] == pytest.approx((r.y[0, 1] - r.y[0, 0]) / (2 * math.pi * 150), rel=3e-3)
    assert main(["integrate", str(f), "--T", "200", "--transient", "20", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["transient"] == 20.0


def test_a_maps_restart_from_pd_walks_the_doubled_orbit_once(tmp_path, capsys):
    """``bifurc continue logistic.toml --from DIR --label 2 --vary r --range 2.9:3.5`` (from the flip at
    r = 3 of x -> r x (1 - x)) walked the period-2 branch both ways from the flip: each orbit twice
    (its two points swapped), two PD rows for the one next doubling, and BP, BP, LP at r = 3, the flip
    itself. Now one side, as the doubled cycle: one PD at r = 1 + sqrt(6) on the period-2 orbit
    x = ((r + 1) +- sqrt((r + 1)(r - 3))) / (2 r), nothing at r = 3, a warning saying why."""
    import json
    import math
    f = tmp_path / "logistic.toml"
    f.write_text('name = "logistic"\nkind = "map"\n[states]\nx = 0.5\n[parameters]\nr = 2.5\n'
                 '[equations]\nx = "r*x*(1-x)"\n')
    out = tmp_path / "lg"
    assert main(["continue", str(f), "--vary", "r", "--range", "2:3.3", "--start", "0.6", "--out", str(out),
                 "--no-progress", "--json"]) == 0
    pd, = [sp for sp in json.loads(capsys.readouterr().out)["special_points"] if sp["type"] == "PD"]
    assert pd["params"]["r"] == pytest.approx(3.0, abs=1e-10)
    assert main(["continue", str(f), "--from", str(out), "--label", str(pd["label"]), "--vary", "r",
                 "--range", "2.9:3.5", "--out", str(out), "--no-progress", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    new = [sp for sp in doc["special_points"] if sp["branch"] == 1 and sp["type"] != "EP"]
    assert [sp["type"] for sp in new] == ["PD"]
    r = 1 + math.sqrt(6)
    xs = [((r + 1) + s * math.sqrt((r + 1) * (r - 3))) / (2 * r) for s in (1, -1)]
    assert new[0]["params"]["r"] == pytest.approx(r, abs=1e-9)
    assert min(abs(new[0]["state"][0] - x) for x in xs) < 1e-8
    pts = doc["branches"][1]["points"]
    rs = [p["params"]["r"] for p in pts]
    assert all(b > a for a, b in zip(rs, rs[1:]))  # one walk from the flip: every orbit once
    # each point is a period-2 point: the closed form at its r
    for p in pts[1:]:
        rr, x = p["params"]["r"], p["state"][0]
        assert min(abs(x - ((rr + 1) + s * math.sqrt((rr + 1) * (rr - 3))) / (2 * rr)) for s in (1, -1)) < 1e-8
    assert any("period doubling itself" in w for w in doc["branches"][1]["warnings"])
