"""Checkpoints: a run killed in one process and resumed in another gives the points of an uninterrupted run.

Each killed run is a subprocess (tests/continuation/checkpoint_worker.py) that
ends by ``os._exit`` in the middle of a step, between two checkpoints (one
every 3 points); the resumed run is another subprocess. The truth is the
same continuation run here without a checkpoint, never stopped.
"""
import os
import pickle
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from bifurc.continuation import PALC, ContinuationOptions, continuation
from bifurc.continuation.checkpoint import (CheckpointMismatch, CheckpointOptions, load_checkpoint,
                                            save_checkpoint)
from bifurc.continuation.engine import result, start, step
from bifurc.periodic import CycleContinuationProblem

sys.path.insert(0, str(Path(__file__).parent))
import checkpoint_worker as worker  # noqa: E402

WORKER = str(Path(__file__).parent / "checkpoint_worker.py")


def _start(*args):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(Path(__file__).parents[2])] + env.get("PYTHONPATH", "").split(os.pathsep))
    return subprocess.Popen([sys.executable, WORKER, *map(str, args)], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def _wait(proc):
    out, err = proc.communicate(timeout=120)
    return proc.returncode, err


def _reference(case):
    prob, opts = worker.CASES[case]()
    return prob, opts, worker.branch_data(continuation(prob, options=opts))


def _same(a, b, tol=1e-12):
    assert a["status"] == b["status"] and a["status_backward"] == b["status_backward"]
    assert a["message"] == b["message"] and a["warnings"] == b["warnings"]
    assert a["u"].shape == b["u"].shape
    for key in ("u", "lam", "s", "tangent"):
        assert np.max(np.abs(a[key] - b[key]), initial=0.0) <= tol, key
    if a["eigenvalues"] is not None:
        assert np.max(np.abs(a["eigenvalues"] - b["eigenvalues"])) <= tol
    assert [(k, i) for k, i, _, _ in a["special"]] == [(k, i) for k, i, _, _ in b["special"]]
    for (_, _, la, ua), (_, _, lb, ub) in zip(a["special"], b["special"]):
        assert abs(la - lb) <= tol and np.max(np.abs(ua - ub)) <= tol


def _kill_and_resume(tmp_path, case, kill_after, walk, check=None):
    ck, out = tmp_path / f"{case}.ckpt", tmp_path / f"{case}.out"
    killed = _start(case, ck, out, kill_after)
    prob, opts, ref = _reference(case)  # meanwhile
    rc, err = _wait(killed)
    assert rc == 17, err
    assert ck.exists() and not out.exists()
    opts = replace(opts, checkpoint=CheckpointOptions(str(ck), every=3))
    state = load_checkpoint(ck, prob, PALC(), opts, prob.u0, prob.lam0)
    # killed in the walk we meant, after a checkpoint and before the end
    assert not state.done and state.walk == walk and 0 < state.accepted < len(ref["lam"]) + 1
    if check is not None:
        check(ck, opts, ref)
    rc, err = _wait(_start(case, ck, out, 0, "resume"))
    assert rc == 0, err
    with open(out, "rb") as fh:
        got = pickle.load(fh)
    _same(got, ref)
    return prob, state, ref


def _needs_the_section(ck, opts, ref):
    """Without restoring the phase section the resumed points differ: the comparison can fail."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(CycleContinuationProblem, "set_state", lambda self, s: None)
        prob, _ = worker.CASES["cycles"]()
        got = worker.branch_data(continuation(prob, options=replace(opts, checkpoint=None), resume=ck))
    assert got["u"].shape == ref["u"].shape
    assert np.max(np.abs(got["u"] - ref["u"])) > 1e-6


@pytest.mark.parametrize("kill_after, walk", [(5, 0), (12, 1)])
def test_cycle_branch_with_moving_section_resumes(tmp_path, kill_after, walk):
    prob, state, ref = _kill_and_resume(tmp_path, "cycles", kill_after, walk,
                                        _needs_the_section if walk == 0 else None)
    # the phase section had moved away from where the problem was built: set_state carried it over
    c0, x0 = prob.phase0
    assert np.linalg.norm(state.problem_state["phase_point"] - x0) > 1e-4
    assert len(ref["lam"]) == 15 and ref["status_backward"] == "MAX_POINTS"


def test_equilibria_with_folds_resume(tmp_path):
    _, _, ref = _kill_and_resume(tmp_path, "cusp", 45, 1)
    lps = sorted(lam for k, _, lam, _ in ref["special"] if k == "LP")
    assert lps == pytest.approx([-2 / 3 ** 1.5, 2 / 3 ** 1.5], abs=1e-10)  # closed form


def test_equilibria_with_hopf_resume(tmp_path):
    _, _, ref = _kill_and_resume(tmp_path, "brusselator", 14, 0)
    hb = [lam for k, _, lam, _ in ref["special"] if k == "HB"]
    assert hb == pytest.approx([2.0], abs=1e-10)  # B = 1 + A^2


def test_fold_curve_with_borders_resumes(tmp_path):
    prob, state, ref = _kill_and_resume(tmp_path, "fold_curve", 10, 0)
    assert set(state.problem_state["borders"]) == {"b", "c"}  # the borders travel with the state
    b1, b2 = ref["u"][:, 1], ref["lam"]
    assert np.allclose(27 * b1 ** 2, 4 * b2 ** 3, atol=1e-9)  # the cusp's fold curve


def test_step_loop_and_checkpoint_round_trip(tmp_path):
    prob, opts = worker.CASES["cusp"]()
    ref = worker.branch_data(continuation(prob, options=opts))
    state = start(prob, options=opts)
    n = 0
    while not state.done:
        step(prob, state)
        n += 1
        if n == 20:  # through the disk, on a fresh problem
            save_checkpoint(tmp_path / "c.ckpt", prob, state)
            prob, _ = worker.CASES["cusp"]()
            state = load_checkpoint(tmp_path / "c.ckpt", prob, state.method, opts, prob.u0, prob.lam0)
    _same(worker.branch_data(result(prob, state)), ref, tol=0.0)
    assert state.accepted == len(ref["lam"]) + 1  # the shared start is computed by both walks
    # the final checkpoint of a finished run gives the branch without computing
    path = tmp_path / "done.ckpt"
    full = replace(opts, checkpoint=CheckpointOptions(str(path), every=1000))
    continuation(prob, options=full)
    assert load_checkpoint(path, prob, state.method, full, prob.u0, prob.lam0).done
    _same(worker.branch_data(continuation(prob, options=full, resume=path)), ref, tol=0.0)
    auto = replace(full, checkpoint=CheckpointOptions(str(path), every=1000, resume=True))  # resumes if there
    _same(worker.branch_data(continuation(prob, options=auto)), ref, tol=0.0)
    fresh = replace(full, checkpoint=CheckpointOptions(str(tmp_path / "new.ckpt"), resume=True))  # else starts
    _same(worker.branch_data(continuation(prob, options=fresh)), ref, tol=0.0)
    assert (tmp_path / "new.ckpt").exists()


def test_checkpoint_of_another_problem_is_refused(tmp_path):
    path = tmp_path / "cusp.ckpt"
    prob, opts = worker.CASES["cusp"]()
    opts = replace(opts, max_points=5, checkpoint=CheckpointOptions(str(path), every=2))
    continuation(prob, options=opts)
    other, _ = worker.cusp_equilibria(b2=1.5)
    with pytest.raises(CheckpointMismatch, match="params"):
        continuation(other, options=opts, resume=path)
    with pytest.raises(CheckpointMismatch, match=r"options\.ds"):
        continuation(prob, options=replace(opts, ds=0.03), resume=path)
    bru, _ = worker.CASES["brusselator"]()
    with pytest.raises(CheckpointMismatch, match="problem|model"):
        continuation(bru, options=opts, resume=path)


def test_checkpoint_files_are_plain_data(tmp_path):
    class Evil:
        def __reduce__(self):
            return (os.system, ("echo unsafe",))
    bad = tmp_path / "evil.ckpt"
    with open(bad, "wb") as fh:
        pickle.dump({"format": "bifurc-continuation-checkpoint", "version": 1, "x": Evil()}, fh)
    prob, opts = worker.CASES["cusp"]()
    with pytest.raises(CheckpointMismatch, match="not a continuation checkpoint"):
        continuation(prob, options=opts, resume=bad)


def test_checkpoint_options_validate(tmp_path):
    with pytest.raises(ValueError, match="every"):
        CheckpointOptions(str(tmp_path / "a"), every=0)
    with pytest.raises(ValueError, match="does not exist"):
        CheckpointOptions(str(tmp_path / "missing" / "a"))
    with pytest.raises(ValueError, match="checkpoint"):
        ContinuationOptions(checkpoint="file.ckpt")


def _cycle_curve():
    from bifurc.continuation import SpecialPoint
    from bifurc.periodic.codim2 import CycleCurveProblem
    base, _ = worker.CASES["cycles"]()
    u = np.asarray(base.u0, float)
    sp = SpecialPoint("LPC", u, base.lam0, u[:2], base.params(u, base.lam0))
    return CycleCurveProblem(base, sp, "A", "LPC")


@pytest.mark.parametrize("build", [lambda: worker.CASES["cycles"]()[0], lambda: worker.CASES["fold_curve"]()[0],
                                   _cycle_curve], ids=["cycle", "fold_curve", "cycle_curve"])
def test_problem_state_carries_the_equations(build):
    """get_state/set_state of the adaptive problems: plain data that fixes the equations."""
    from bifurc.continuation.state import plain
    a, fresh = build(), build()
    def leaves(tree, f):
        """``tree`` (dicts / lists of arrays, nested) with ``f`` applied to every array."""
        if isinstance(tree, dict):
            return {k: leaves(v, f) for k, v in tree.items()}
        if isinstance(tree, (list, tuple)):
            return [leaves(v, f) for v in tree]
        return None if tree is None else f(tree)

    moved = leaves(a.get_state(), lambda v: v + 0.01 * (1 + np.arange(v.size)).reshape(v.shape))
    a.set_state(moved)
    snapshot = a.get_state()
    plain(snapshot)  # raises on anything but plain data

    def zero(v):
        v[...] = 0.0  # a copy: the problem is not changed through it
        return v

    leaves(snapshot, zero)
    b = build()
    b.set_state(a.get_state())
    z = (np.asarray(a.u0, float), float(a.lam0))
    Fa, Ja, La = a.residual_jacobian(*z)
    Fb, Jb, Lb = b.residual_jacobian(*z)
    assert np.array_equal(Fa, Fb) and np.array_equal(Ja, Jb) and np.array_equal(La, Lb)
    F0, J0, L0 = fresh.residual_jacobian(*z)
    # the state is what the equations depend on (at a fold the border scalar is 0 whatever the
    # borders: there its gradient differs)
    assert max(np.max(np.abs(F0 - Fa)), np.max(np.abs(J0 - Ja)), np.max(np.abs(L0 - La))) > 1e-6


def test_interrupted_run_resumes_from_its_last_checkpoint(tmp_path):
    """KeyboardInterrupt: the points so far are returned, the checkpoint stays the last one written."""
    from bifurc.continuation import BranchStatus, EquilibriumProblem

    class Stops(EquilibriumProblem):
        limit = None

        def residual_jacobian(self, u, lam):
            if self.limit is not None:
                self.limit -= 1
                if self.limit < 0:
                    raise KeyboardInterrupt
            return super().residual_jacobian(u, lam)

    def build(limit=None):
        prob = Stops(worker.cusp(), "b1", {"b1": 0.0, "b2": 1.0}, [1.0])
        prob.limit = limit
        return prob

    _, opts = worker.CASES["cusp"]()
    ref = worker.branch_data(continuation(build(), options=opts))
    path = tmp_path / "i.ckpt"
    ck = replace(opts, checkpoint=CheckpointOptions(str(path), every=4))
    cut = continuation(build(limit=150), options=ck)
    assert cut.status is BranchStatus.INTERRUPTED and 4 <= len(cut) < len(ref["lam"])
    saved = load_checkpoint(path, build(), PALC(), ck, [1.0], 0.0)
    assert not saved.done and sum(len(w.points) for w in saved.walks) <= len(cut) + 1  # + the shared start
    _same(worker.branch_data(continuation(build(), options=ck, resume=path)), ref, tol=0.0)
