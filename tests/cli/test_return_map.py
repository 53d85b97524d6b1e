"""``bifurc return-map`` through the command-line entry point."""
import csv
import json
import math

import numpy as np
import pytest

from bifurc.cli.main import main


def test_flow_json_files_and_fixed_point(capsys, tmp_path):
    # Stuart-Landau, c = 0: x_{n+1}^2 = mu / (1 + (mu/x_n^2 - 1) exp(-2 mu T)), T = 2 pi / omega;
    # the fixed point x = sqrt(mu) has the multiplier exp(-2 mu T)
    mu, om = 0.5, 1.0
    T = 2 * math.pi / om
    out = tmp_path / "rm"
    rc = main(["return-map", "stuart_landau", "--set", f"mu={mu},omega={om},c=0", "--section", "y=0,x>0,up",
               "--coord", "x", "--n", "8", "--x0", "0.1,0", "--out", str(out), "--json"])
    assert rc == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["section"] == "y=0,x>0,up" and doc["coord"] == "x" and doc["status"] == "success"
    pairs = np.array(doc["pairs"])
    assert pairs.shape == (7, 2)
    expect = np.sqrt(mu / (1 + (mu / pairs[:, 0] ** 2 - 1) * math.exp(-2 * mu * T)))
    assert np.max(np.abs(pairs[:, 1] - expect)) < 1e-11
    (fp,) = doc["fixed_points"]
    assert fp["coord"] == pytest.approx(math.sqrt(mu), abs=1e-10)
    assert fp["return_time"] == pytest.approx(T, rel=1e-11)
    (re, im), = fp["multipliers"]
    assert re == pytest.approx(math.exp(-2 * mu * T), rel=1e-6) and im == 0 and fp["stable"] is True
    # the files hold the same pairs
    with open(out / "return_map.csv") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["n", "trajectory", "t_n", "x_n", "x_n1"]
    table = np.array(rows[1:], float)
    assert np.array_equal(table[:, 3:], pairs) and np.all(table[:, 1] == 0)
    assert np.allclose(np.diff(table[:, 2]), T, atol=1e-11)
    z = np.load(out / "return_map.npz")
    assert np.array_equal(z["pairs"], pairs) and z["x"].shape == (8, 2)
    assert str(z["section"]) == "y=0,x>0,up" and list(z["state_names"]) == ["x", "y"]
    assert (out / "return_map.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_angle_coordinate_reduced_and_text_output(capsys, tmp_path):
    # Adler: psi' = nu - K sin psi; at the section psi = 0 (mod 2 pi) the coordinate psi is 0 (mod 2 pi)
    rc = main(["return-map", "adler", "--set", "nu=1.5,K=1", "--section", "psi=0", "--coord", "psi",
               "--n", "5", "--x0", "0.3"])
    assert rc == 0
    out = capsys.readouterr().out
    assert "psi = 0 (mod 6.28319)" in out and "4 pairs" in out
    rc = main(["return-map", "adler", "--set", "nu=1.5,K=1", "--section", "psi=0", "--coord", "psi",
               "--n", "5", "--x0", "0.3", "--json", "--fixed-points", "0"])
    doc = json.loads(capsys.readouterr().out)
    assert doc["period"] == pytest.approx(2 * math.pi)
    assert np.max(np.abs(np.array(doc["pairs"]))) < 1e-9 and doc["fixed_points"] == []


def test_map_model_pairs_and_fixed_point(capsys):
    Om, K = 0.1, 1.0
    rc = main(["return-map", "circle_map", "--set", f"Omega={Om},K={K}", "--coord", "x", "--n", "30",
               "--x0", "0.4", "--json"])
    assert rc == 0
    doc = json.loads(capsys.readouterr().out)
    pairs = np.array(doc["pairs"])
    f = pairs[:, 0] + Om - K / (2 * math.pi) * np.sin(2 * math.pi * pairs[:, 0])
    assert np.max(np.abs(((f - pairs[:, 1]) + 0.5) % 1 - 0.5)) < 1e-12
    x_true = math.asin(2 * math.pi * Om / K) / (2 * math.pi)
    assert doc["fixed_points"][0]["coord"] == pytest.approx(x_true, abs=1e-12)
    (re, im), = doc["fixed_points"][0]["multipliers"]
    assert re == pytest.approx(1 - K * math.cos(2 * math.pi * x_true), abs=1e-12)


def test_capsule_fig6e_section_runs(capsys, tmp_path):
    from scipy.integrate import solve_ivp

    from model.test_capsule_equations import capsule_by_hand  # MODEL.md typed in by hand

    rc = main(["return-map", "capsule", "--set", "k_e=1,eta_in=6,gamma=0.95", "--section", "theta=0,alpha>0.2",
               "--coord", "phi", "--n", "40", "--transient", "200", "--json", "--fixed-points", "0",
               "--out", str(tmp_path)])
    assert rc == 0
    doc = json.loads(capsys.readouterr().out)
    pairs = np.array(doc["pairs"])
    assert pairs.shape == (39, 2) and doc["period"] == pytest.approx(math.pi)
    z = np.load(tmp_path / "return_map.npz")
    x, t = z["x"], z["t"]
    assert x.shape == (40, 3) and np.all(t > 200) and np.all(np.diff(t) > 0)
    # every crossing is on the section: theta = 0 (mod pi) and alpha > 0.2
    k = np.round(x[:, 1] / math.pi)
    assert np.max(np.abs(x[:, 1] - k * math.pi)) < 1e-10 and np.all(x[:, 0] > 0.2)
    # the pairs are successive values of phi reduced by plain numpy into [-pi/2, pi/2)
    phi = (x[:, 2] + math.pi / 2) % math.pi - math.pi / 2
    assert np.max(np.abs(pairs[:, 0] - phi[:-1])) < 1e-12 and np.max(np.abs(pairs[:, 1] - phi[1:])) < 1e-12
    assert np.array_equal(pairs[1:, 0], pairs[:-1, 1])
    # the first crossings agree with scipy's own event location on the hand-written equations
    P = dict(eta_in=6.0, gamma=0.95, k_e=1.0)
    # (theta = k pi are the zeros of sin theta; the guard alpha > 0.2 is applied afterwards: alpha
    # dips to ~0.01 between the counted crossings, and those crossings must not be counted)
    sol = solve_ivp(lambda s, y: capsule_by_hand(y, **P), (0, t[3] + 1), [0.3, 0.0, 0.0], method="DOP853",
                    rtol=1e-12, atol=1e-12, events=lambda s, y: math.sin(y[1]))
    te, ye = sol.t_events[0], sol.y_events[0]
    keep = (te > 200) & (ye[:, 0] > 0.2)
    assert np.sum((te > 200) & (te < t[3]) & ~keep) >= 3  # the guard did reject crossings
    assert te[keep][:4] == pytest.approx(t[:4], abs=1e-6)
    assert ye[keep][:4] == pytest.approx(x[:4], abs=1e-6)


def test_errors_show_where(capsys):
    rc = main(["return-map", "capsule", "--section", "theta=0,alfa>0.2", "--coord", "phi", "--n", "10"])
    err = capsys.readouterr().err
    assert rc == 2 and "unknown name 'alfa'" in err and "column 9" in err and "^" in err
    assert main(["return-map", "capsule", "--coord", "phi"]) == 2
    assert "--section is required" in capsys.readouterr().err
    assert main(["return-map", "circle_map", "--section", "x=0", "--coord", "x"]) == 2
    assert "drop --section" in capsys.readouterr().err
    assert main(["return-map", "capsule", "--section", "theta=0", "--coord", "phi", "--n", "1"]) == 2
    assert "--n 1: expected at least 2" in capsys.readouterr().err
    assert main(["return-map", "capsule", "--section", "theta=0", "--coord", "phi", "--method", "rk4"]) == 2
    assert "rk4" in capsys.readouterr().err


def test_progress_counts_the_crossings_and_changes_no_number():
    """Issue 10 item 19: the return map reports its crossings as they come (a progress bar), and the
    crossings are the same with and without it (the chunks do not change)."""
    import numpy as np
    from bifurc import run
    seen = []
    kw = dict(params={"k_e": 1, "eta_in": 6, "gamma": 0.95}, section="theta=0,alpha>0.2", n=60,
              transient=100.0, fixed_points=0)
    a = run.compute_return_map("capsule", "phi", progress=seen.append, **kw)
    b = run.compute_return_map("capsule", "phi", **kw)
    ca, cb = a.return_map.crossings, b.return_map.crossings
    assert sum(seen) == 60 == len(ca.t) and len(seen) >= 1
    assert np.array_equal(ca.t, cb.t) and np.array_equal(ca.x, cb.x)
