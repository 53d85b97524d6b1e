"""finish_cycle_branch calls the homoclinic and grazing end checks only for the end statuses they read."""
from types import SimpleNamespace

import pytest

from bifurc.periodic import grazing, homoclinic
from bifurc.periodic.continuation import ENDS_CHECKED_AFTER
from bifurc.results import Status


def test_guard_is_exactly_the_statuses_the_checks_read(monkeypatch):
    read = set()

    def record(problem, branch, end, *args):
        read.add(branch.ends()[0][1])
        return None  # no loop, no graze: the branch is left alone

    monkeypatch.setattr(homoclinic, "homoclinic_end", record)
    monkeypatch.setattr(grazing, "grazing_end", record)
    for status in Status:
        branch = SimpleNamespace(ends=lambda status=status: [(1, status, "")])
        homoclinic.mark_homoclinic_ends(None, branch)
        grazing.mark_grazing_ends(None, branch)
    assert read == set(ENDS_CHECKED_AFTER)


@pytest.mark.parametrize("status", [s for s in Status if s not in ENDS_CHECKED_AFTER])
def test_other_ends_are_left_alone_without_the_checks(monkeypatch, status):
    from bifurc.periodic.continuation import finish_cycle_branch

    def fail(*args, **kw):
        raise AssertionError("end check called")

    monkeypatch.setattr(homoclinic, "mark_homoclinic_ends", fail)
    monkeypatch.setattr(grazing, "mark_grazing_ends", fail)
    # (lam: a VERTICAL end reads it for the folds of its stretch, which has no points here)
    branch = SimpleNamespace(special_points=[], lam=[], ends=lambda: [(1, status, ""), (-1, Status.BOUNDARY, "")])
    assert finish_cycle_branch(branch, problem=object()) is branch
    assert branch.kind == "periodic orbit"
