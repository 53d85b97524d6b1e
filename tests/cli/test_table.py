"""What the table of special points says (issue 10 items 3 and 17)."""
import pytest

from bifurc.cli.main import main

FOLD = """name = "fold"
kind = "flow"
[states]
x = 1.0
[parameters]
a = 1.0
[equations]
x = "a - x**2"
"""
PITCHFORK = FOLD.replace('"fold"', '"pf"').replace('"a - x**2"', '"a*x - x**3"')


def _rows(argv, capsys, kind):
    assert main(argv) == 0
    out = capsys.readouterr().out
    return [l for l in out.splitlines() if l.startswith(kind + " ")], out


def test_lp_row_names_its_coefficient_apart_from_a_parameter_a(tmp_path, capsys):
    f = tmp_path / "fold.toml"
    f.write_text(FOLD)
    (row,), _ = _rows(["continue", str(f), "--vary", "a", "--range=-1:2", "--start", "1"], capsys, "LP")
    fields = row.split()
    assert float(fields[2]) == pytest.approx(0.0, abs=1e-10)  # x' = a - x^2 folds at a = 0, x = 0
    assert not any(t.startswith("a=") for t in fields) and any(t.startswith("nf.a=") for t in fields)


def test_a_pitchfork_is_one_row(tmp_path, capsys):
    f = tmp_path / "pf.toml"
    f.write_text(PITCHFORK)
    # from the bifurcating branch x^2 = a through the pitchfork at a = 0, x = 0 to x < 0
    rows, out = _rows(["continue", str(f), "--set", "a=0.25", "--vary", "a", "--range=-1:1", "--start", "0.5"],
                      capsys, "BP")
    assert len(rows) == 1 and "pitchfork" in rows[0]
    assert abs(float(rows[0].split()[2])) < 1e-2  # located to the step today (issue 8 item 6)
    assert not [l for l in out.splitlines() if l.split()[:1] == ["LP"]]


def test_angles_reduced_with_the_winding_and_the_ns_angle(capsys):
    import json
    import numpy as np
    argv = ["continue", "capsule", "--cycle", "--set", "eta_in=5.7,gamma=1.2,k_e=1", "--vary", "eta_in",
            "--range", "5.7:5.76", "--from-integration", "300"]
    (row,), out = _rows(argv, capsys, "NS")
    state = [float(v) for v in row[row.index("(") + 1:row.index(")")].split(",")]
    assert all(-np.pi / 2 <= v < np.pi / 2 for v in state[1:])  # theta and phi have period pi (MODEL.md)
    assert "winding theta=0,phi=-1" in row
    assert main(argv + ["--json"]) == 0
    ns, = [s for s in json.loads(capsys.readouterr().out)["special_points"] if s["type"] == "NS"]
    # the reduced state differs from the lifts by whole periods, and the printed rotation angle is the
    # argument of the critical multipliers (independent of the printed data: from the multipliers)
    k = (np.array(ns["state"][1:]) - np.array(ns["state_reduced"][1:])) / np.pi
    assert k == pytest.approx(np.round(k), abs=1e-9)
    re, im = max(ns["data"]["multipliers"], key=lambda m: m[1])
    theta = float(next(t for t in row.split() if t.startswith("ns.theta=")).split("=")[1])
    assert theta == pytest.approx(abs(np.arctan2(im, re)), abs=1e-5)


def test_return_map_says_when_no_fixed_point_is_found(capsys):
    import numpy as np
    # circle map x -> x + Omega - K/(2 pi) sin(2 pi x): fixed points iff |Omega| <= K/(2 pi) = 0.0796 at K = 0.5
    assert main(["return-map", "circle_map", "--set", "Omega=0.3,K=0.5", "--coord", "x", "--n", "50"]) == 0
    assert "no fixed point found" in capsys.readouterr().out
    assert main(["return-map", "circle_map", "--set", "Omega=0.01,K=0.5", "--coord", "x", "--n", "50"]) == 0
    out = capsys.readouterr().out
    line = next(l for l in out.splitlines() if l.startswith("fixed point"))
    x = np.arcsin(2 * np.pi * 0.01 / 0.5) / (2 * np.pi)  # the stable one (multiplier 1 - K cos 2 pi x < 1)
    assert float(line.split("x = ")[1].split()[0]) == pytest.approx(x, abs=1e-9)
    assert "winding x=0" in line and "no fixed point" not in out


def test_periodic_points_of_one_orbit_are_one_group():
    import numpy as np
    from bifurc import map_fixed_point
    from bifurc.model import load_model
    from bifurc.run.return_map import orbit_groups
    m = load_model("circle_map")
    p = {"Omega": 0.5, "K": 0.5}
    f = lambda x: x + 0.5 - 0.5 / (2 * np.pi) * np.sin(2 * np.pi * x)  # the circle map by hand
    fps = [map_fixed_point(m, [x0], p, period=2) for x0 in (0.02, 0.49, 0.3, 0.8)]
    assert all(fp.converged for fp in fps)
    g = orbit_groups(m, fps)
    for i in range(4):
        for j in range(4):
            xi, xj = fps[i].x[0], fps[j].x[0]
            d = (f(xi) - xj + 0.5) % 1 - 0.5, (xi - xj + 0.5) % 1 - 0.5
            assert (g[i] == g[j]) == (min(abs(d[0]), abs(d[1])) < 1e-8), (i, j, xi, xj, g)
    assert g[0] == g[1] and len(set(g)) == 2  # 0 <-> 0.5 is one orbit; the unstable pair is the other


def test_cycle_and_integrate_print_angles_reduced(capsys):
    import json
    import numpy as np
    argv = ["cycle", "capsule", "--set", "eta_in=5.5,gamma=1.2,k_e=1", "--from-integration", "300"]
    assert main(argv + ["--json"]) == 0
    lift = json.loads(capsys.readouterr().out)["state"][2]
    assert main(argv) == 0
    line = next(l for l in capsys.readouterr().out.splitlines() if l.startswith("state:"))
    phi = float(line.split("phi = ")[1].split()[0])
    assert -np.pi / 2 <= phi < np.pi / 2 and "winding -1" in line.split("phi = ")[1]
    k = (lift - phi) / np.pi  # the same point: the lift minus whole periods (pi, MODEL.md)
    assert k == pytest.approx(round(k), abs=1e-9) and abs(lift) > np.pi  # the lift is many turns away
    assert main(["integrate", "capsule", "--set", "eta_in=5.5,gamma=1.2,k_e=1", "--T", "300"]) == 0
    line = next(l for l in capsys.readouterr().out.splitlines() if l.startswith("final state:"))
    assert -np.pi / 2 <= float(line.split("phi = ")[1].split()[0]) < np.pi / 2
