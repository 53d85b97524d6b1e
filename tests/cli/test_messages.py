"""Error messages a user can act on (issue 10 item 12)."""
import subprocess
import sys

from bifurc.cli.main import main


def _err(argv, capsys):
    try:
        rc = main(argv)
    except SystemExit as exc:
        rc = exc.code
    cap = capsys.readouterr()
    return rc, cap.out, cap.err


def test_a_wrong_winding_sign_suggests_the_right_one(capsys):
    # the capsule's tank-treading orbit at eta_in = 5.5, gamma = 1.2: phi turns -1 per period (the paper)
    rc, _, err = _err(["cycle", "capsule", "--set", "eta_in=5.5,gamma=1.2,k_e=1", "--from-integration", "300",
                       "--winding", "phi=1"], capsys)
    assert rc == 2 and "try --winding theta=0,phi=-1" in err
    assert len(err) < 300 and "phi': -10" not in err  # not ~85 windings sorted as strings


def test_no_internal_names(capsys):
    rc, _, err = _err(["cycle", "vanderpol", "--guess", "2,0,0"], capsys)
    assert rc == 2 and "--guess" in err and "period" in err and "CycleGuess" not in err
    rc, _, err = _err(["integrate", "vanderpol", "--T", "1", "--method", "rk4"], capsys)
    assert rc == 2 and "--h" in err and "h=" not in err


def test_version():
    out = subprocess.run([sys.executable, "-m", "bifurc", "--version"], capture_output=True, text=True)
    import bifurc
    assert out.returncode == 0 and out.stdout.strip() == f"bifurc {bifurc.__version__}"
