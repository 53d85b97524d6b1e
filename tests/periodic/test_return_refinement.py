"""The close returns of an integration refined on the sampled path, all candidates at once
(bifurc.periodic.start._closest_on_polyline), against a brute-force distance to the two pieces
around each candidate, sampled finely; and the guesses cut to what a caller tries."""
import numpy as np

from bifurc import load_model
from bifurc.periodic import CycleProblem
from bifurc.periodic.start import _closest_on_polyline, _returns, returns_from_integration


def test_polyline_distance_against_fine_sampling():
    rng = np.random.default_rng(4)
    X = np.cumsum(rng.standard_normal((40, 3)), axis=0)
    X[7] = X[6]  # a zero-length piece
    xa = rng.standard_normal(3)
    D = X - xa  # no angles: the plain difference
    cand = np.arange(1, 39)
    dist, s = _closest_on_polyline(D, X, cand)
    u = np.linspace(0.0, 1.0, 200001)
    for k, i in enumerate(cand):
        best, where = np.inf, None
        for j in (i - 1, i):
            pts = X[j] + u[:, None] * (X[j + 1] - X[j])
            dd = np.linalg.norm(pts - xa, axis=1)
            m = int(np.argmin(dd))
            if dd[m] < best - 1e-12:
                best, where = dd[m], j + u[m]
        assert abs(dist[k] - best) < 1e-9
        if np.linalg.norm(X[int(np.floor(where))] - X[min(int(np.floor(where)) + 1, 39)]) > 0:
            assert abs(s[k] - where) < 1e-4


def test_guesses_limited_and_filtered():
    m = load_model("capsule")
    pr = CycleProblem(m, {"eta_in": 5.0, "gamma": 0.1, "k_e": 1.0})
    every = returns_from_integration(pr, transient=300)
    assert len(every) > 5
    few, _ = _returns(pr, None, 300.0, None, 20.0, 0.1, None, {}, limit=3)
    assert [g.period for g in few] == [g.period for g in every[:3]]
    first = {}
    want = every[0].winding
    same, _ = _returns(pr, None, 300.0, None, 20.0, 0.1, None, {}, winding=want, limit=2, first=first)
    assert first == want and all(g.winding == want for g in same)
    assert [g.period for g in same] == [g.period for g in every if g.winding == want][:2]
