"""A special point the root finder could not pin down is reported honestly.

Truth: the brusselator's Hopf point B = 1 + A^2 (closed form). A sign change whose point cannot be
corrected must be named in the branch's warnings by the parameter values of the step that holds
it (point numbers of one direction's walk are wrong once the walks are merged: the backward walk
is reversed); a point found only to a bracket (``located`` False) must say so in the CLI's table
and JSON instead of printing as if located.
"""
import io
import re

import numpy as np

import bifurc
from bifurc.cli.continuation_output import print_special_points, special_point_doc
from bifurc.continuation.branch import SpecialPoint
from bifurc.continuation.engine import _Walker


def test_a_point_that_cannot_be_corrected_is_named_by_its_step_parameters(monkeypatch):
    orig_find, orig_point = _Walker.find_specials, _Walker.point_on_step

    def find(self, *a):
        self._failing = True
        try:
            return orig_find(self, *a)
        finally:
            self._failing = False

    def point(self, *a):  # every corrector inside a located special point fails
        return None if getattr(self, "_failing", False) else orig_point(self, *a)
    monkeypatch.setattr(_Walker, "find_specials", find)
    monkeypatch.setattr(_Walker, "point_on_step", point)
    m = bifurc.load_model("brusselator")
    A = 1.0
    # started above the Hopf point: the backward walk meets it (its own point numbers count from B = 2.5)
    b = bifurc.continue_equilibrium(m, "B", {"A": A, "B": 2.5}, [A, 2.5 / A], lam_range=(0.5, 3.0))
    assert not b.points_of("HB")
    hits = [re.fullmatch(r"HB between B = (\S+) and (\S+) could not be located", w) for w in b.warnings]
    hits = [h for h in hits if h]
    assert len(hits) == 1, b.warnings
    lo, hi = sorted(float(v) for v in hits[0].groups())
    assert lo < 1 + A ** 2 < hi and hi - lo < 0.5
    # the step is one of the branch's own steps, read off the merged branch
    i = int(np.argmin(np.abs(b.lam - lo)))
    assert abs(b.lam[i] - lo) < 1e-9 and abs(b.lam[i + 1] - hi) < 1e-9, b.lam[i - 1:i + 3]


def _doc(located):
    sp = SpecialPoint("R1", np.zeros(3), -0.5, np.array([0.1, 0.2]), np.array([-0.5, 0.4]), 3,
                      {"tangent": np.ones(3), "located": located, "label": 7})
    return special_point_doc(sp, ["rn", "be"], 1)


def test_a_point_found_only_to_a_bracket_says_so_in_table_and_json():
    rows = {}
    for located in (True, False):
        doc = _doc(located)
        assert doc["data"].get("located", True) is located
        out = io.StringIO()
        print_special_points([doc], "rn", "be", out=out)
        rows[located] = out.getvalue().splitlines()[1]
    assert "not located" in rows[False] and "label 7" in rows[False]
    assert "not located" not in rows[True]
