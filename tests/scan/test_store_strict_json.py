"""cells.jsonl and run.json are strict JSON (no NaN / Infinity tokens), and non-finite numbers survive a
round trip and a resume. Truth: Python's json parser with ``parse_constant`` raising (the tokens
RFC 8259 does not have), and math.isnan / isinf of what is read back."""
import json
import math

import numpy as np
import pytest

from bifurc.scan.store import RunMismatch, Store


def _strict(text):
    def bad(tok):
        raise ValueError(f"non-standard token {tok}")
    return json.loads(text, parse_constant=bad)


def test_nonfinite_numbers_are_strict_json_and_read_back(tmp_path):
    spec = {"model": "m", "axes": {"a": [0.0, 1.0]}, "tol": float("nan"), "cap": np.float64(np.inf)}
    st = Store(tmp_path, spec)
    st.add({"key": [0, 1], "params": {"a": 0.5}, "label": "x",
            "evidence": {"period": float("nan"), "mu": [np.float64(-np.inf), 1.0, np.nan], "note": "ok"}})
    st.add_boundary({"type": "t", "points": [[0.1, float("inf")]]})
    for name in ("cells.jsonl", "boundaries.jsonl"):
        for line in (tmp_path / name).read_text().splitlines():
            _strict(line)
    _strict((tmp_path / "run.json").read_text())
    # Python's default encoder writes bare NaN, which the strict parser refuses: the check can fail
    with pytest.raises(ValueError):
        _strict(json.dumps({"x": float("nan")}))
    again = Store(tmp_path, spec, resume=True)  # the same spec, NaN included, resumes
    rec = again.load()[(0, 1)]
    ev = rec["evidence"]
    assert math.isnan(ev["period"]) and ev["mu"][0] == -math.inf and ev["mu"][1] == 1.0 and math.isnan(ev["mu"][2])
    assert ev["note"] == "ok" and rec["label"] == "x"
    assert again.boundaries()[0]["points"][0][1] == math.inf
    with pytest.raises(RunMismatch):
        Store(tmp_path, {**spec, "tol": 1e-6}, resume=True)


def test_older_files_with_nan_tokens_still_resume(tmp_path):
    spec = {"model": "m", "tol": float("nan")}
    (tmp_path / "run.json").write_text(json.dumps(spec))  # Python's NaN token, as older runs wrote
    (tmp_path / "cells.jsonl").write_text(json.dumps({"key": [2, 3], "evidence": {"T": float("nan")}}) + "\n")
    st = Store(tmp_path, spec, resume=True)
    assert math.isnan(st.load()[(2, 3)]["evidence"]["T"])
