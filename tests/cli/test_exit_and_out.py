"""Exit status of runs that end by failure (issue 10 item 8) and the --out folder (item 9)."""
import json

import pytest

from bifurc.cli.main import main

# x' = lam - x - H(x): equilibria x = lam for lam <= 0 and x = lam - 1 for lam > 1, none in (0, 1]:
# a branch started at lam = -0.5 meets the end of its solution set at lam = 0, where the corrector fails
GAP = """name = "gap"
kind = "flow"
[states]
x = -0.5
[parameters]
lam = -0.5
[equations]
x = "lam - x - where(x > 0, 1, 0)"
"""


@pytest.fixture
def gap(tmp_path):
    p = tmp_path / "gap.toml"
    p.write_text(GAP)
    return str(p)


def _run(argv, capsys):
    try:
        rc = main(argv)
    except SystemExit as exc:
        rc = exc.code
    cap = capsys.readouterr()
    return rc, cap.out, cap.err


def test_a_branch_ended_by_failure_exits_1_with_its_message(gap, capsys):
    rc, out, err = _run(["continue", gap, "--vary", "lam", "--range=-1:2", "--json"], capsys)
    assert rc == 1
    doc = json.loads(out)
    (f,) = doc["failures"]
    assert f["branch"] == 0 and "corrector failed" in f["message"] and "corrector failed" in err
    lam = [p["params"]["lam"] for p in doc["branches"][0]["points"]]
    assert min(lam) == pytest.approx(-1) and max(lam) == pytest.approx(0, abs=1e-6)  # the end of the solutions
    rc, out, err = _run(["continue", gap, "--vary", "lam", "--range=-1:-0.1"], capsys)
    assert rc == 0 and "failure" not in err  # both ends at the bounds


def test_out_onto_a_file_or_under_one_exits_2_before_computing(gap, tmp_path, capsys):
    f = tmp_path / "taken"
    f.write_text("not a folder")
    for out in (f, f / "sub"):
        rc, _, err = _run(["continue", gap, "--vary", "lam", "--range=-1:-0.1", "--out", str(out)], capsys)
        assert rc == 2 and str(out) in err and "Traceback" not in err
    assert f.read_text() == "not a folder"
    rc, _, err = _run(["return-map", "circle_map", "--coord", "x", "--n", "5", "--out", str(f)], capsys)
    assert rc == 2 and "existing file" in err


def test_a_run_replaces_the_files_of_the_last_run(tmp_path, capsys):
    out = tmp_path / "o"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    base = ["continue", "vesicle", "--set", "eta_in=5,gamma=1", "--vary", "eta_in", "--range", "0.5:12",
            "--start", "0.3,-0.1", "--out", str(out), "--json"]
    rc, o, _ = _run(base + ["--second", "gamma", "--range", "0.5:3", "--curve", "HB"], capsys)
    assert rc == 0 and (out / "branch_1.json").exists() and (out / "curve.png").exists()
    rc, o, _ = _run(base, capsys)
    assert rc == 0
    names = sorted(p.name for p in out.iterdir())
    # the one-parameter run wrote one branch: the old branch_1.* and curve.png are gone, notes.txt stays
    assert names == ["bifurc-files.json", "branch.png", "branch_0.json", "branch_0.npz", "diagram.json",
                     "notes.txt"]
    assert sorted(json.loads(o)["files"]) == sorted(str(out / n) for n in names
                                                    if n not in ("notes.txt", "bifurc-files.json"))


def test_the_plot_marks_where_a_branch_failed(gap):
    import matplotlib.pyplot as plt
    import numpy as np

    from bifurc import run
    from bifurc.plot import continuation_axes
    res = run.continue_equilibria(gap, "lam", (-1, 2))
    ax, _ = continuation_axes(res)
    assert "ended by failure" in [t.get_text() for t in ax.get_legend().get_texts()]
    cross = next(l for l in ax.get_lines() if l.get_label() == "ended by failure")
    assert np.allclose(cross.get_xydata(), [[0.0, 0.0]], atol=1e-6)  # the end of the solutions x = lam <= 0
    plt.close(ax.figure)


def test_out_where_nothing_can_be_written_exits_2(gap, capsys):
    import os
    if not os.path.isdir("/proc/self"):
        pytest.skip("no /proc")
    rc, _, err = _run(["continue", gap, "--vary", "lam", "--range=-1:-0.1", "--out", "/proc/bifurc-out"], capsys)
    assert rc == 2 and "cannot write" in err
