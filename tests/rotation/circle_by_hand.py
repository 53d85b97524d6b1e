"""Edges of the sine circle map's tongues computed without bifurc (numpy and scipy only)."""
import numpy as np
from scipy.optimize import brentq, minimize_scalar


def edge_by_hand(p, q, K, lo, hi, side):
    """Independent edge of the p/q tongue of x -> x + W - K/(2 pi) sin(2 pi x): g(x) = F^q(x) - x - p is
    increasing in W; the tongue is min_x g <= 0 <= max_x g. Lower edge: max_x g = 0; upper: min_x g = 0."""
    def g(x, W):
        y = x
        for _ in range(q):
            y = y + W - K / (2 * np.pi) * np.sin(2 * np.pi * y)
        return y - x - p

    xs = np.linspace(0, 1, 4001)

    def extreme(W):
        v = g(xs, W)
        i = int(np.argmax(v) if side == "lo" else np.argmin(v))
        sgn = -1 if side == "lo" else 1
        r = minimize_scalar(lambda x: sgn * g(x, W), bounds=(xs[max(i - 1, 0)], xs[min(i + 1, 4000)]),
                            method="bounded", options={"xatol": 1e-13})
        return sgn * r.fun
    return brentq(extreme, lo, hi, xtol=1e-14)
