"""The figure scripts' helpers (analyses/_paper.py) on cases whose answer is known by construction."""
from types import SimpleNamespace as NS

import numpy as np


def branch(lam, stable, sps):
    return NS(lam=np.asarray(lam, float), stable=list(stable),
              special_points=[NS(kind=k, lam=v, index=i) for k, v, i in sps])


def test_stable_interval_ends_at_a_fold_and_at_a_located_end(helpers):
    # a fold between points 1 and 2 (its lam beyond both: the turning point), stable from 2 to the
    # branch's last point, which is a grazing end located at 1.0
    b = branch([0.30, 0.29, 0.30, 0.5, 0.8, 0.99], [False, False, True, True, True, True],
               [("EP", 0.30, 0), ("LPC", 0.2899, 1), ("GR", 1.0, 5)])
    (lo, klo), (hi, khi) = helpers.stable_interval(b, 0.5)
    assert (lo, klo) == (0.2899, "LPC") and (hi, khi) == (1.0, "GR")


def test_stable_interval_says_when_no_special_point_explains_the_loss(helpers):
    b = branch([0.0, 1.0, 2.0, 3.0], [True, True, False, False], [("EP", 0.0, 0), ("EP", 3.0, 3)])
    (lo, klo), (hi, khi) = helpers.stable_interval(b, 0.2)
    assert (lo, klo) == (0.0, "EP") and (hi, khi) == (1.5, "unstable")


def test_sweep_labels_brackets_every_change_within_tol(helpers):
    """Labels from a known step function: the located changes bracket its thresholds."""
    cuts = (0.3137, 0.7071)

    class Fake:
        def run(self, fn, tasks):
            for t in tasks:
                x = t["params"]["gamma"]
                yield t, {"label": "ABC"[sum(x > c for c in cuts)]}

    from bifurc.scan.classify import ClassifyOptions
    res, changes = helpers.sweep_labels(Fake(), {"k_e": 1.0}, "gamma", np.linspace(0, 1, 6), 1e-3,
                                        ClassifyOptions())
    assert [(l1, l2) for _, _, l1, l2 in changes] == [("A", "B"), ("B", "C")]
    for (lo, hi, _, _), c in zip(changes, cuts):
        assert lo <= c <= hi and hi - lo <= 1e-3
    assert len(res) < 6 + 2 * 12  # bisection only near the changes
