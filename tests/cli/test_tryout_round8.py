"""Defects found by the eighth tryout (cycle continuation as a demanding AUTO/MatCont user would try it:
model files with cycles known in closed form, every option, against short fixed steps), each test
failing before its fix."""
import json
import math

import pytest

from bifurc.cli.main import main

BAUTIN_MODEL = """name = "bautin"
kind = "flow"
[states]
x = 1.0
y = 0.0
[parameters]
mu = 0.1
[definitions]
R = "x**2 + y**2"
[equations]
x = "x*(mu + R - R**2) - (1 + 0.5*R)*y"
y = "y*(mu + R - R**2) + (1 + 0.5*R)*x"
"""

#: r' = r (mu + r^2 - r^4), theta' = 1 + r^2 / 2, with a z that splits off at r^2 = 0.8 (a pitchfork of
#: cycles, BP, at mu = r^4 - r^2 = -0.16), a fold of cycles (LPC) at mu = -1/4 and the Hopf point mu = 0
BP_MODEL = (BAUTIN_MODEL.replace('name = "bautin"', 'name = "bp"').replace("y = 0.0\n", "y = 0.0\nz = 0.0\n", 1)
            + 'z = "(R - 0.8)*z - z**3"\n')


def test_a_refused_restart_names_the_doubled_cycle_restart(tmp_path, capsys):
    """``bifurc continue bp.toml --from DIR --label 3`` (label 3 the BP of a branch of cycles) was refused
    with 'restarts so far go from HB (the cycles) and BP (the other branch) of equilibria, and with --second
    from their LP and HB points': no word of the restarts from a cycle's PD (the doubled cycle, README) or
    of the curves of cycles' and maps' points. Truth: the branch's points in closed form (r^2 = 0.8 at the
    BP, the LPC at mu = -1/4), and the restart from a PD that the message now names works (README)."""
    model = tmp_path / "bp.toml"
    model.write_text(BP_MODEL)
    out = tmp_path / "d"
    r0 = math.sqrt((1 + math.sqrt(1.4)) / 2)  # the cycle at mu = 0.1
    assert main(["continue", str(model), "--cycle", "--set", "mu=0.1", "--vary", "mu", "--range", "-0.5:0.5",
                 "--guess", f"{r0},0,0,{2 * math.pi / (1 + 0.5 * r0 ** 2)}", "--out", str(out), "--no-progress",
                 "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    pts = {s["type"]: s for s in doc["special_points"]}
    assert abs(pts["LPC"]["params"]["mu"] + 0.25) < 1e-9 and abs(pts["BP"]["params"]["mu"] + 0.16) < 1e-9
    x, y, _ = pts["BP"]["state"]
    assert abs(x * x + y * y - 0.8) < 1e-8
    rc = main(["continue", str(model), "--from", str(out), "--label", str(pts["BP"]["label"]),
               "--vary", "mu", "--range", "-0.5:0.5", "--no-progress"])
    err = capsys.readouterr().err
    assert rc == 2 and "from PD (the doubled cycle" in err and "cycles: LPC, PD, NS" in err, err




@pytest.mark.parametrize("lo", ["-0.24999999999", "-0.2500000000001"])
def test_a_range_ending_next_to_a_fold_names_its_own_bound(lo, tmp_path, capsys):
    """r' = r (mu + r^2 - r^4): the fold of cycles (LPC) at mu = -1/4, r^2 = 1/2. ``bifurc continue bautin.toml
    --cycle ... --range -0.24999999999:0.5`` (the fold 1e-11 outside the range) ended 'reached the parameter
    bound mu = -0.25' (the bound to 10 digits), where the fold lies, with no LPC: the message named the fold's
    value, not the range's end. Truth: the bound as given; the LPC only where the range holds it, and the
    end's orbit on the fold's stable side, r^2 = (1 + sqrt(1 + 4 mu)) / 2."""
    model = tmp_path / "bautin.toml"
    model.write_text(BAUTIN_MODEL)
    r0 = math.sqrt((1 + math.sqrt(1.4)) / 2)
    assert main(["continue", str(model), "--cycle", "--set", "mu=0.1", "--vary", "mu", "--range", f"{lo}:0.5",
                 "--guess", f"{r0},0,{2 * math.pi / (1 + 0.5 * r0 ** 2)}", "--no-progress", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    br, = doc["branches"]
    kinds = [s["type"] for s in doc["special_points"]]
    if float(lo) > -0.25:
        assert br["message_backward"] == f"reached the parameter bound mu = {lo}" and "LPC" not in kinds
        ep = [s for s in doc["special_points"] if s["type"] == "EP" and s["params"]["mu"] < 0][0]
        x, y = ep["state"]
        assert abs(x * x + y * y - (1 + math.sqrt(1 + 4 * float(lo))) / 2) < 1e-6  # the other side: 6.3e-6 off
    else:
        lpc, = [s for s in doc["special_points"] if s["type"] == "LPC"]
        assert abs(lpc["params"]["mu"] + 0.25) < 1e-12
