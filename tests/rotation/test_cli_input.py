"""The staircase and tongues commands: bad input exits 2 with its error alone (no progress bar drawn
before it). Truth: what the command writes on stderr."""
from bifurc.cli.main import main


def test_tongues_bad_input_shows_no_progress_bar(capsys):
    rc = main(["tongues", "circle_map", "--x", "K", "--y", "K", "--x-range", "0:1", "--y-range", "0:1",
               "--set", "K=0.5", "--progress"])
    err = capsys.readouterr().err
    assert rc == 2 and "x and y are both 'K'" in err
    assert "staircase samples" not in err and "%|" not in err


def test_staircase_bad_input_shows_no_progress_bar(capsys, monkeypatch):
    # an error raised inside the run before its first sample (here: the staircase's own check)
    import bifurc.rotation.staircase as sc

    def bad(*a, **k):
        raise ValueError("bad input found by the run")
    monkeypatch.setattr(sc, "rotation", bad)
    rc = main(["staircase", "adler", "--vary", "nu", "--range", "0:1", "--progress"])
    err = capsys.readouterr().err
    assert rc == 2 and "bad input found by the run" in err and "%|" not in err
