"""``bifurc continue`` through the command line, against closed forms."""
import json
import subprocess
import sys

import numpy as np
import pytest

from bifurc.cli.main import main
from bifurc.io import load_diagram
from model.test_capsule_equations import capsule_by_hand  # MODEL.md typed in by hand (tests/conftest.py)


def vesicle_by_hand(x, eta_in, gamma, eta_mb=0.0, f3=0.0):
    """The vesicle is the capsule without shear elasticity (k_e = 0), where phi drops out of
    (alpha', theta'): MODEL.md's equations, independent of models/vesicle.py."""
    return capsule_by_hand([x[0], x[1], 0.0], eta_in=eta_in, gamma=gamma, k_e=0.0, eta_mb=eta_mb, f3=f3)[:2]


def fd_jacobian(f, x, h=1e-6):
    """Central finite differences (error ~ h^2 + eps/h ~ 1e-10 here)."""
    x = np.asarray(x, float)
    return np.column_stack([(f(x + h * e) - f(x - h * e)) / (2 * h) for e in np.eye(len(x))])


def _json(argv, capsys):
    assert main(argv + ["--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_brusselator_hopf_json(capsys, tmp_path):
    doc = _json(["continue", "brusselator", "--set", "A=1,B=1", "--vary", "B", "--range", "0.5:3",
                 "--start", "1,1", "--out", str(tmp_path)], capsys)
    hbs = [sp for sp in doc["special_points"] if sp["type"] == "HB"]
    assert len(hbs) == 1
    assert hbs[0]["params"]["B"] == pytest.approx(2.0, abs=1e-9)  # B = 1 + A^2
    assert hbs[0]["params"]["A"] == 1.0
    assert hbs[0]["state"] == pytest.approx([1.0, 2.0], abs=1e-9)
    assert hbs[0]["data"]["l1"] < 0 and hbs[0]["data"]["criticality"] == "supercritical"
    pts = doc["branches"][0]["points"]
    Bs = np.array([p["params"]["B"] for p in pts])
    assert Bs.min() == pytest.approx(0.5) and Bs.max() == pytest.approx(3.0)  # both ways, inside --range
    assert all(p["stable"] == (p["params"]["B"] < 2) for p in pts)
    # the files load back and agree with the document
    d = load_diagram(tmp_path)
    assert len(d.branches) == 1 and d.branches[0].points_of("HB")[0].lam == pytest.approx(2.0, abs=1e-9)
    assert (tmp_path / "branch.png").stat().st_size > 1000


def test_vesicle_hopf_curve_with_second(capsys):
    doc = _json(["continue", "vesicle", "--set", "eta_in=5,gamma=1", "--vary", "eta_in", "--range", "0.5:12",
                 "--start", "0.3,-0.1", "--second", "gamma", "--range", "0.05:3", "--curve", "HB"], capsys)
    assert len(doc["branches"]) == 2
    curve = doc["branches"][1]
    gam = [p["params"]["gamma"] for p in curve["points"]]
    assert max(gam) == pytest.approx(3.0)
    bts = [sp for sp in doc["special_points"] if sp["type"] == "BT"]
    assert len(bts) == 1 and bts[0]["branch"] == 1
    assert 0.5 < bts[0]["params"]["gamma"] < 1.0
    # Bogdanov-Takens: an equilibrium with a double zero eigenvalue (trace J = det J = 0), checked
    # on the hand-written equations with a finite-difference Jacobian
    pr = {k: bts[0]["params"][k] for k in ("eta_in", "gamma", "eta_mb", "f3")}
    x = np.array(bts[0]["state"])
    assert np.abs(vesicle_by_hand(x, **pr)).max() < 1e-10
    J = fd_jacobian(lambda y: vesicle_by_hand(y, **pr), x)
    assert abs(np.trace(J)) < 1e-8 and abs(np.linalg.det(J)) < 1e-8
    assert np.abs(J).max() > 0.1  # a nilpotent J, not a vanishing one
    # every point of the Hopf curve is an equilibrium with trace J = 0 (det > 0 before the BT)
    for q in curve["points"][::7]:
        pq = {k: q["params"][k] for k in ("eta_in", "gamma", "eta_mb", "f3")}
        xq = np.array(q["state"])
        assert np.abs(vesicle_by_hand(xq, **pq)).max() < 1e-9
        assert abs(np.trace(fd_jacobian(lambda y: vesicle_by_hand(y, **pq), xq))) < 1e-7


def test_text_table_and_errors(capsys):
    assert main(["continue", "lorenz", "--set", "rho=0.5", "--vary", "rho", "--range", "0:2",
                 "--start", "0,0,0"]) == 0
    out = capsys.readouterr().out
    line = next(l for l in out.splitlines() if l.startswith("BP"))
    assert float(line.split()[2]) == pytest.approx(1.0, abs=1e-9)
    assert main(["continue", "lorenz", "--vary", "rho", "--range", "0:2"]) == 2  # rho = 28 outside the range
    assert "outside --range" in capsys.readouterr().err
    assert main(["continue", "lorenz", "--vary", "rhoo", "--range", "0:30"]) == 2
    err = capsys.readouterr().err
    assert "unknown parameter 'rhoo'" in err and "sigma, rho, beta" in err
    assert main(["continue", "lorenz", "--set", "rho=0.5", "--vary", "rho", "--range", "0:2",
                 "--second", "sigma"]) == 2
    assert "second --range" in capsys.readouterr().err
    assert main(["continue", "lorenz", "--set", "rho=0.5", "--vary", "rho", "--range", "0:2",
                 "--second", "rho", "--range", "0:1"]) == 2
    err = capsys.readouterr().err
    assert "--second 'rho'" in err and "one of sigma, beta" in err
    assert main(["continue", "lorenz", "--set", "rho=0.5", "--vary", "rho", "--range", "0:2", "--curve", "XX"]) == 2
    err = capsys.readouterr().err
    assert "--curve 'XX'" in err and "expected LP or HB" in err


def test_readme_job_subprocess():
    out = subprocess.run([sys.executable, "-m", "bifurc", "continue", "vesicle", "--set", "eta_in=5,gamma=1",
                          "--vary", "eta_in", "--range", "0.5:12", "--start", "0.3,-0.1"],
                         capture_output=True, text=True, check=True)
    line = next(l for l in out.stdout.splitlines() if l.startswith("HB"))
    assert "supercritical" in line
    # "HB  0  eta_in  (alpha, theta) omega=... l1=...": the printed point is a Hopf point of the
    # hand-written equations (the state is printed to 6 digits: refine it by scipy's fsolve at the
    # printed eta_in, then trace J = 0 and omega^2 = det J)
    from scipy.optimize import fsolve
    fields = line.split()
    eta_in = float(fields[2])
    x_printed = np.array([float(v) for v in line[line.index("(") + 1:line.index(")")].split(",")])
    omega = float(next(f for f in fields if f.startswith("omega=")).split("=")[1])
    f = lambda y: vesicle_by_hand(y, eta_in, 1.0)
    x = fsolve(f, x_printed, xtol=1e-12)
    assert np.abs(f(x)).max() < 1e-12 and np.abs(x - x_printed).max() < 1e-5
    J = fd_jacobian(f, x)
    assert abs(np.trace(J)) < 1e-7  # eta_in printed to 10 digits
    assert np.sqrt(np.linalg.det(J)) == pytest.approx(omega, abs=1e-6)
