"""The README stays true: its test command is what CI runs, its Python example runs."""
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_ci_runs_the_readme_test_command():
    readme = (ROOT / "README.md").read_text()
    block = re.search(r"```bash\n(.*?)```", readme, re.S).group(1).strip().splitlines()
    assert len(block) == 2 and block[0].startswith("pip install . && bifurc ")
    assert block[1] in (ROOT / ".ci" / "run").read_text()


def test_python_example_runs(capsys):
    """The example runs, and what it prints is true by independent checks."""
    import numpy as np
    from model.test_capsule_equations import capsule_by_hand

    readme = (ROOT / "README.md").read_text()
    code = re.search(r"```python\n(.*?)```", readme, re.S).group(1)
    ns = {}
    exec(compile(code, "README.md", "exec"), ns)
    out = capsys.readouterr().out
    # TT at eta_in = 5.5 < 5.7484, gamma = 1.2 (the paper): phi turns once per period, theta does not
    assert ns["orbit"].winding == {"theta": 0, "phi": -1}
    hb = [sp for sp in ns["branch"].special_points if sp.kind == "HB"]
    assert len(hb) == 1 and f"'HB', {hb[0].lam:.4f}"[:12] in out
    # The Hopf point checked on the vesicle equations typed in by hand (k_e = 0):
    # f = 0, trace J = 0 < det J, with J by central differences.
    eta = hb[0].lam
    f = lambda z: capsule_by_hand([z[0], z[1], 0.0], eta_in=eta, gamma=1.0, k_e=0.0)[:2]
    a, th = np.asarray(hb[0].state, float)[:2]
    assert np.max(np.abs(f([a, th]))) < 1e-9
    h = 1e-6
    J = np.array([(f([a + h, th]) - f([a - h, th])) / (2 * h), (f([a, th + h]) - f([a, th - h])) / (2 * h)]).T
    assert abs(np.trace(J)) < 1e-6 * np.abs(J).max() and np.linalg.det(J) > 0


def test_run_layer_example_runs(capsys, tmp_path, monkeypatch):
    """The run-layer example (the README's second Python block) runs, and prints true numbers."""
    import numpy as np
    blocks = re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), re.S)
    assert len(blocks) >= 2 and "from bifurc import run" in blocks[1]
    monkeypatch.chdir(tmp_path)
    ns = {}
    exec(compile(blocks[1], "README.md", "exec"), ns)
    # Brusselator: Hopf at B = 1 + A^2 = 2, equilibrium (A, B/A) = (1, 2), omega = sqrt(det J) = 1 there
    assert abs(ns["hb"].lam - 2.0) < 1e-9 and np.allclose(ns["hb"].state, [1, 2], atol=1e-9)
    b = ns["branch"]
    first = int(np.argmin(b.lam))
    assert abs(b.u[first, -1] - 2 * np.pi) < 10 * (b.lam[first] - 2.0) + 1e-9
    assert ns["cyc"].failures() == []
    assert sorted(p.name for p in (tmp_path / "out" / "brusselator").iterdir()) == [
        "bifurc-files.json", "branch.png", "branch_0.json", "branch_0.npz", "branch_1.json", "branch_1.npz",
        "diagram.json"]
