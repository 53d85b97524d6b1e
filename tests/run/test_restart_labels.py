"""Issue 10 item 22: every special point is labelled; ``--from DIR --label N`` restarts from it.

Truth: the Brusselator's Hopf point is at B = 1 + A^2 with omega = A (the cycles start with period
2 pi / A, and the Hopf curve in (B, A) is B = 1 + A^2); x' = lam x - x^3, y' = -y has the trivial
branch x = 0 and, through the pitchfork at lam = 0, the branch x^2 = lam.
"""
import json

import numpy as np

from bifurc.cli.main import main

PITCH = """name = "pitch"
kind = "flow"
[states]
x = 0.0
y = 0.0
[parameters]
lam = -0.5
[equations]
x = "lam*x - x**3"
y = "-y"
"""


def _json(capsys):
    return json.loads(capsys.readouterr().out)


def test_labels_and_restart_from_hopf(tmp_path, capsys):
    out = str(tmp_path / "bru")
    assert main(["continue", "brusselator", "--set", "A=1,B=1", "--vary", "B", "--range", "0.5:3", "--start", "1,1",
                 "--out", out, "--json", "--no-progress"]) == 0
    doc = _json(capsys)
    labels = [sp["label"] for sp in doc["special_points"]]
    assert labels == list(range(1, len(labels) + 1))
    hb, = [sp for sp in doc["special_points"] if sp["type"] == "HB"]
    nodes = json.loads((tmp_path / "bru" / "diagram.json").read_text())["nodes"]
    assert hb["label"] in [n["data"].get("label") for n in nodes if n["kind"] == "HB"]
    # the cycles from the Hopf point, joining the diagram
    assert main(["continue", "brusselator", "--from", out, "--label", str(hb["label"]), "--vary", "B",
                 "--range", "1.5:2.5", "--out", out, "--json", "--no-progress"]) == 0
    doc2 = _json(capsys)
    assert len(doc2["branches"]) == 2
    assert len(json.loads((tmp_path / "bru" / "diagram.json").read_text())["branches"]) == 2
    ends = [sp for sp in doc2["special_points"] if sp["branch"] == 1]
    assert ends and all(sp["params"]["B"] >= 2.0 - 1e-9 for sp in ends)
    # the curve of the Hopf point in (B, A): B = 1 + A^2
    assert main(["continue", "brusselator", "--from", out, "--label", str(hb["label"]), "--vary", "B",
                 "--range", "1.2:3", "--second", "A", "--range", "0.5:1.4", "--json", "--no-progress"]) == 0
    doc3 = _json(capsys)
    curve = doc3["branches"][-1]["points"]
    A = np.array([p["params"]["A"] for p in curve])
    B = np.array([p["params"]["B"] for p in curve])
    assert len(A) > 5 and np.allclose(B, 1 + A ** 2, atol=1e-8)


def test_restart_from_branch_point(tmp_path, capsys):
    model = tmp_path / "pitch.toml"
    model.write_text(PITCH)
    out = str(tmp_path / "p")
    assert main(["continue", str(model), "--vary", "lam", "--range=-0.5:1", "--start", "0,0", "--out", out,
                 "--json", "--no-progress"]) == 0
    bp, = [sp for sp in _json(capsys)["special_points"] if sp["type"] == "BP"]
    assert main(["continue", str(model), "--from", out, "--label", str(bp["label"]), "--vary", "lam",
                 "--range=-0.5:1", "--json", "--no-progress"]) == 0
    other = _json(capsys)["branches"][-1]["points"]
    x = np.array([p["state"][0] for p in other])
    lam = np.array([p["params"]["lam"] for p in other])
    assert x.min() < -0.9 and x.max() > 0.9 and np.allclose(x ** 2, lam, atol=1e-8)


def test_bad_label_is_named(tmp_path, capsys):
    out = str(tmp_path / "bru")
    assert main(["continue", "brusselator", "--set", "A=1,B=1", "--vary", "B", "--range", "0.5:3", "--start", "1,1",
                 "--out", out, "--no-progress"]) == 0
    capsys.readouterr()
    assert main(["continue", "brusselator", "--from", out, "--label", "99", "--vary", "B", "--range", "1:3"]) == 2
    assert "labels: 1 (EP), 2 (HB), 3 (EP)" in capsys.readouterr().err


def test_restart_from_a_map_flip_gives_the_doubled_point(tmp_path, capsys):
    """Henon (b = 0.3): flip at a = 3 (1 - b)^2 / 4; the period-2 points are
    x = ((1 - b) +- sqrt(4 a - 3 (1 - b)^2)) / (2 a)."""
    out = str(tmp_path / "h")
    assert main(["continue", "henon", "--set", "a=0.1,b=0.3", "--vary", "a", "--range=-0.5:1", "--max-points", "300",
                 "--out", out, "--json", "--no-progress"]) == 0
    pd, = [sp for sp in _json(capsys)["special_points"] if sp["type"] == "PD"]
    assert abs(pd["params"]["a"] - 3 * 0.7 ** 2 / 4) < 1e-9
    assert main(["continue", "henon", "--from", out, "--label", str(pd["label"]), "--vary", "a", "--range=0:1",
                 "--json", "--no-progress"]) == 0
    pts = _json(capsys)["branches"][-1]["points"]
    a = np.array([p["params"]["a"] for p in pts])
    x = np.array([p["state"][0] for p in pts])
    assert a.max() > 0.99 and a.min() > 3 * 0.7 ** 2 / 4 - 1e-7  # born at the flip, on its side only
    r = np.sqrt(np.maximum(4 * a - 3 * 0.7 ** 2, 0.0))
    err = np.minimum(abs(x - (0.7 + r) / (2 * a)), abs(x - (0.7 - r) / (2 * a)))
    away = a > 3 * 0.7 ** 2 / 4 + 1e-6  # at the flip itself x is sqrt-sensitive to a
    assert away.sum() > 10 and np.max(err[away]) < 1e-8


ROSSLER = """name = "rossler"
kind = "flow"
[states]
x = 1.0
y = 1.0
z = 0.0
[parameters]
a = 0.2
b = 0.2
c = 2.5
[equations]
x = "-y - z"
y = "x + a*y"
z = "b + z*(x - c)"
"""


def test_restart_from_a_cycle_flip_gives_the_doubled_cycle(tmp_path, capsys):
    """Rossler (a = b = 0.2): PD at c = 2.832445028 (issue 10's scipy check); the new orbits close after
    their period (checked by integrating them) and not after half of it, with period ~ 2 T at the flip."""
    import bifurc
    model = tmp_path / "rossler.toml"
    model.write_text(ROSSLER)
    out = str(tmp_path / "r")
    assert main(["continue", str(model), "--cycle", "--set", "c=2.5", "--vary", "c", "--range", "2.5:3.2",
                 "--from-integration", "200", "--out", out, "--json", "--no-progress"]) == 0
    pd, = [sp for sp in _json(capsys)["special_points"] if sp["type"] == "PD"]
    assert abs(pd["params"]["c"] - 2.832445028) < 1e-8
    assert main(["continue", str(model), "--from", out, "--label", str(pd["label"]), "--vary", "c",
                 "--range", "2.5:3.2", "--json", "--no-progress"]) == 0
    pts = _json(capsys)["branches"][-1]["points"]
    c = np.array([p["params"]["c"] for p in pts])
    i0 = int(np.argmin(abs(c - pd["params"]["c"])))
    assert abs(pts[i0]["period"] - 2 * pd["data"]["period"]) < 1e-4
    i = int(np.argmin(abs(c - 3.0)))
    m = bifurc.load_model(str(model))
    x0, T = np.array(pts[i]["state"]), pts[i]["period"]
    tr = bifurc.integrate(m, x0, T, {"c": c[i]}, t_eval=[0.0, T / 2, T])
    assert np.max(abs(tr.x[-1] - x0)) < 1e-6
    assert np.max(abs(tr.x[1] - x0)) > 1e-2


def test_second_from_a_map_flip_is_the_flip_curve(tmp_path, capsys):
    """Henon: the flip curve is a = 3 (1 - b)^2 / 4."""
    out = str(tmp_path / "h")
    assert main(["continue", "henon", "--set", "a=0.1,b=0.3", "--vary", "a", "--range=-0.5:1", "--max-points", "300",
                 "--out", out, "--json", "--no-progress"]) == 0
    pd, = [sp for sp in _json(capsys)["special_points"] if sp["type"] == "PD"]
    assert main(["continue", "henon", "--from", out, "--label", str(pd["label"]), "--vary", "a", "--range=-0.5:1",
                 "--second", "b", "--range=-0.5:0.5", "--json", "--no-progress"]) == 0
    pts = _json(capsys)["branches"][-1]["points"]
    a = np.array([p["params"]["a"] for p in pts])
    b = np.array([p["params"]["b"] for p in pts])
    assert len(a) > 10 and np.ptp(b) > 0.5 and np.allclose(a, 3 * (1 - b) ** 2 / 4, atol=1e-9)


def test_second_from_a_cycle_flip_is_a_flip_curve(tmp_path, capsys):
    """Rossler: at a point of the PD curve in (c, b), the cycle solved alone has a multiplier -1."""
    model = tmp_path / "rossler.toml"
    model.write_text(ROSSLER)
    out = str(tmp_path / "r")
    assert main(["continue", str(model), "--cycle", "--set", "c=2.5", "--vary", "c", "--range", "2.5:3.2",
                 "--from-integration", "200", "--out", out, "--json", "--no-progress"]) == 0
    pd, = [sp for sp in _json(capsys)["special_points"] if sp["type"] == "PD"]
    assert main(["continue", str(model), "--from", out, "--label", str(pd["label"]), "--vary", "c",
                 "--range", "2.5:3.2", "--second", "b", "--range", "0.15:0.3", "--json", "--no-progress"]) == 0
    pts = _json(capsys)["branches"][-1]["points"]
    p = max(pts, key=lambda q: abs(q["params"]["b"] - 0.2))  # the farthest from the start
    assert abs(p["params"]["b"] - 0.2) > 0.04
    from bifurc import run
    alone = run.find_cycle(str(model), p["params"], run.CycleStart(guess=list(p["state"]) + [p["period"]]))
    assert alone.orbit.converged
    assert np.min(abs(np.asarray(alone.orbit.multipliers) + 1)) < 1e-5


def test_a_curve_from_a_label_is_the_curve_second_follows(tmp_path, capsys):
    """``--from DIR --label N --second`` follows the labelled Hopf point with the step control of
    ``--second`` (a flow's fold and Hopf curves step up to a tenth of the second range, as --ds-max's
    help says): the same points as the curve that ``--second`` gives from the same branch, on the
    Brusselator's Hopf curve B = 1 + A^2. Before, the restart stepped at most a 25th of the range
    (run/restart.py used the branches' step control): 3x the points."""
    out = str(tmp_path / "bru")
    base = ["continue", "brusselator", "--set", "A=1,B=1", "--vary", "B", "--range", "0.5:3", "--start", "1,1",
            "--no-progress", "--json"]
    second = ["--second", "A", "--range", "0.5:1.4"]
    assert main(base + second) == 0
    direct = _json(capsys)["branches"][1]["points"]
    assert main(base + ["--out", out]) == 0
    hb, = [sp for sp in _json(capsys)["special_points"] if sp["type"] == "HB"]
    assert main(["continue", "brusselator", "--from", out, "--label", str(hb["label"]), "--vary", "B",
                 "--range", "0.5:3", "--json", "--no-progress"] + second) == 0
    restart = _json(capsys)["branches"][-1]["points"]
    for curve in (direct, restart):
        A = np.array([p["params"]["A"] for p in curve])
        B = np.array([p["params"]["B"] for p in curve])
        assert np.allclose(B, 1 + A ** 2, atol=1e-8)
    key = lambda pts: sorted((p["params"]["A"], p["params"]["B"]) for p in pts)  # noqa: E731
    assert len(restart) == len(direct) and np.allclose(key(restart), key(direct), atol=1e-10, rtol=0)
