"""Defects the tryout rounds found and left alone, each test failing before its fix."""
import time

import pytest

from bifurc.cli.main import main


@pytest.mark.parametrize("argv, flag", [
    (["rotation", "circle_map", "--T", "1e12"], "--T 1e+12 with --transient 1000"),
    (["rotation", "circle_map", "--transient", "1e300"], "--T 4000 with --transient 1e+300"),
    (["staircase", "circle_map", "--vary", "Omega", "--range", "0:1", "--T", "1e9", "--no-progress"],
     "--T 1e+09 with --transient 1000"),
    (["return-map", "circle_map", "--coord", "x", "--n", "1000000000000", "--no-progress"], "--n 1000000000000"),
    (["return-map", "circle_map", "--coord", "x", "--transient", "1e9", "--no-progress"],
     "--n 2000 with --transient 1e+09"),
    (["return-map", "adler", "--coord", "psi", "--section", "psi=0", "--n", "1000000000", "--no-progress"],
     "--n 1000000000")])
def test_iteration_and_crossing_counts_beyond_the_budget_are_refused_up_front(argv, flag, capsys):
    """``bifurc rotation circle_map --T 1e12`` (and a map's --transient, staircase's --T, return-map's --n)
    iterated on, keeping every iterate, until the memory ran out (2.6 GB after 30 s); ``return-map adler ...
    --n 1e9`` collected crossings for hours. Now: exit 2 at once, naming the flag, its value and the bound
    of 10**7 iterations or crossings."""
    t0 = time.perf_counter()
    rc = main(argv)
    err = capsys.readouterr().err
    assert rc == 2 and flag in err and "at most 10000000" in err, err
    assert time.perf_counter() - t0 < 10


def test_iterate_map_refuses_more_iterations_than_the_budget():
    """The library's own bound (``iterate_map``, which keeps every iterate), with ``n + transient`` named;
    a count within it is iterated (the circle map at K = 0 rotates by Omega an iteration)."""
    from bifurc.maps import iterate_map
    from bifurc.maps.options import MAX_COUNT
    with pytest.raises(ValueError, match=f"n \\+ transient = {MAX_COUNT} \\+ 1: expected at most {MAX_COUNT}"):
        iterate_map("circle_map", [0.0], MAX_COUNT, {"K": 0.0}, transient=1)
    orb = iterate_map("circle_map", [0.0], 10, {"K": 0.0, "Omega": 0.25}, transient=2)
    assert orb.ok and orb.x[-1][0] == pytest.approx(3.0)

