"""The spectrum at a point: test functions, the critical pair, stability counts.

One home for what eigenvalues (of an equilibrium's Jacobian: stability
boundary the imaginary axis) and multipliers (of a map's fixed point or a
periodic orbit's monodromy: boundary the unit circle) say, with one
tolerance policy and one set of data keys.

``where`` names the boundary: ``"flow"`` (eigenvalues ``lambda``, stable
half plane ``Re lambda < 0``) or ``"map"`` (multipliers ``mu``, stable disc
``|mu| < 1``; periodic orbits use ``"map"`` on their nontrivial multipliers).

Test functions (Kuznetsov, *Elements of Applied Bifurcation Theory*, 3rd
ed., 2004, sec. 10.2-10.3; Govaerts, *Numerical Methods for Bifurcations of
Dynamical Equilibria*, 2000):

- fold: ``prod lambda_i`` (= det A) for flows, ``prod (mu_i - 1)`` for maps;
- Hopf: ``prod_{i<j} (lambda_i + lambda_j)`` (det of ``2 A (.) I``);
- flip: ``prod (mu_i + 1)``;
- Neimark-Sacker: ``prod_{i<j} (mu_i mu_j - 1)`` (det of ``A (.) A - I``).

The Hopf and NS products also vanish at a *neutral saddle* (a real pair
``+-mu`` resp. ``mu, 1/mu``). Policy: a pair is complex (a genuine Hopf / NS
pair) when ``|Im| > IMAG_TOL * (1 + |value|)``; otherwise it is a neutral
saddle.

Stability counts: ``(n_unstable, n_stable)``, where a value *on* the
boundary (``Re lambda = 0`` exactly, ``|mu| = 1`` exactly) counts as stable
(not unstable): the same for flows, maps and cycles.

Data keys of special points (the one vocabulary):

- ``multiplier``: the critical multiplier (maps, cycles; NS: the one with
  ``Im > 0``);
- ``angle``: rotation angle of an NS pair ``exp(+-i angle)``, radians in
  ``(0, pi)``;
- ``omega``: Hopf frequency (imaginary part of the critical pair, > 0).
"""
from __future__ import annotations

import numpy as np

__all__ = ["IMAG_TOL", "fold_test", "hopf_test", "flip_test", "ns_test", "critical_pair",
           "critical_index", "is_complex_pair", "distance_to_boundary", "stability_counts", "is_stable",
           "hopf_data", "ns_data", "pair_sums", "pair_products", "EigenvalueStability", "MultiplierStability"]

#: a pair counts as complex when ``|Im| > IMAG_TOL * (1 + |value|)`` (else: neutral saddle)
IMAG_TOL = 1e-7

_WHERE = ("flow", "map")


def _check(where):
    if where not in _WHERE:
        raise ValueError(f"where = {where!r}; expected one of {_WHERE}")


def _pairs(n):
    return [(i, j) for i in range(n) for j in range(i + 1, n)]


#: Spectra up to this length are handled as Python complex numbers: a continuation point of a
#: small model asks for its test functions and counts several times, and numpy's per-call overhead
#: (~1-2 us per array built, reduced or compared) is most of it. The arithmetic is the same
#: (sums, sequential products, comparisons of the same doubles), so the results are the same.
_SMALL = 8


def _argmin(d) -> int:
    """``np.argmin`` of a list of floats: the first smallest (the first NaN, as numpy, where there is one)."""
    for k, x in enumerate(d):
        if x != x:
            return k
    return d.index(min(d))


def _small_values(values):
    """``values`` as a list of Python complex numbers when it is a short 1-d array or sequence, else None."""
    if type(values) is np.ndarray:
        if values.ndim != 1 or values.size > _SMALL or values.dtype.kind not in "fc":
            return None
        return [complex(v) for v in values.tolist()]
    if isinstance(values, (list, tuple)) and len(values) <= _SMALL:
        try:
            return [complex(v) for v in values]
        except TypeError:
            return None
    return None


def pair_sums(values) -> np.ndarray:
    """``lambda_i + lambda_j`` for ``i < j`` (complex, length n (n - 1) / 2)."""
    v = np.asarray(values, complex)
    return np.array([v[i] + v[j] for i, j in _pairs(len(v))], complex)


def pair_products(values) -> np.ndarray:
    """``mu_i mu_j`` for ``i < j`` (complex, length n (n - 1) / 2)."""
    v = np.asarray(values, complex)
    return np.array([v[i] * v[j] for i, j in _pairs(len(v))], complex)


def fold_test(values, where: str = "flow") -> float:
    """``prod lambda_i`` (flow) or ``prod (mu_i - 1)`` (map); real; 1.0 for no values."""
    _check(where)
    v = np.asarray(values, complex)
    return float(np.real(np.prod(v if where == "flow" else v - 1.0)))


def hopf_test(values) -> float:
    """``prod_{i<j} (lambda_i + lambda_j)`` (real; 1.0 for fewer than two values)."""
    v = _small_values(values)
    if v is not None:
        sums = [v[i] + v[j] for i, j in _pairs(len(v))]
        if not sums:
            return 1.0
        prod = sums[0]
        for q in sums[1:]:  # np.prod's order: ((s0 s1) s2) ...
            prod = prod * q
        return float(prod.real)
    return float(np.real(np.prod(pair_sums(values))))


def flip_test(values) -> float:
    """``prod (mu_i + 1)`` (real; 1.0 for no values)."""
    return float(np.real(np.prod(np.asarray(values, complex) + 1.0)))


def ns_test(values) -> float:
    """``prod_{i<j} (mu_i mu_j - 1)`` (real; 1.0 for fewer than two values)."""
    return float(np.real(np.prod(pair_products(values) - 1.0)))


def critical_pair(values, where: str = "flow"):
    """Indices ``(i, j)``, ``i < j``, of the pair nearest a Hopf (flow) or NS (map) pair.

    Flow: smallest ``|lambda_i + lambda_j|``; map: smallest ``|mu_i mu_j - 1|``.
    None for fewer than two values.
    """
    _check(where)
    sv = _small_values(values)
    if sv is not None:  # the same |sums| or |products - 1| (hypot, as np.abs), the first smallest
        P = _pairs(len(sv))
        if not P:
            return None
        d = [abs(sv[i] + sv[j]) for i, j in P] if where == "flow" else [abs(sv[i] * sv[j] - 1.0) for i, j in P]
        return P[_argmin(d)]
    v = np.asarray(values, complex)
    P = _pairs(len(v))
    if not P:
        return None
    d = np.abs(pair_sums(v)) if where == "flow" else np.abs(pair_products(v) - 1.0)
    return P[int(np.argmin(d))]


def critical_index(values, kind: str) -> int:
    """Index of the value nearest a fold of a flow (``"LP"``: 0), of a map (``"LPm"``: +1) or a flip (``"PD"``: -1)."""
    v = np.asarray(values, complex)
    target = {"LP": 0.0, "LPm": 1.0, "PD": -1.0}
    if kind not in target:
        raise ValueError(f"kind = {kind!r}; expected one of {tuple(target)}")
    sv = _small_values(v)
    if sv is not None and sv:
        c = target[kind]
        return _argmin([abs(a - c) for a in sv])
    return int(np.argmin(np.abs(v - target[kind])))


def is_complex_pair(a, tol: float = IMAG_TOL) -> bool:
    """Whether ``a`` (one value of a critical pair) is complex by the one policy (not a neutral saddle)."""
    a = complex(a)
    return bool(abs(a.imag) > tol * (1.0 + abs(a)))


def distance_to_boundary(values, where: str = "flow") -> np.ndarray:
    """Signed distance to the stability boundary: ``Re lambda`` (flow), ``|mu| - 1`` (map); > 0 unstable."""
    _check(where)
    v = np.asarray(values, complex)
    return np.real(v) if where == "flow" else np.abs(v) - 1.0


def stability_counts(values, where: str = "flow", exclude: int = 0):
    """``(n_unstable, n_stable)``, leaving out the ``exclude`` values nearest the boundary.

    A value on the boundary counts as stable (see the module notes).
    """
    v = _small_values(values) if where == "flow" else None
    if v is not None:  # Re lambda as Python floats; sorted() is stable, as argsort(kind="stable")
        d = [a.real for a in v]
        if exclude:
            d = sorted(d, key=abs)[exclude:]
        n_up = sum(1 for x in d if x > 0)
        return n_up, sum(1 for x in d if x <= 0)
    d = distance_to_boundary(values, where)
    if exclude:
        d = d[np.argsort(np.abs(d), kind="stable")][exclude:]
    return int(np.sum(d > 0)), int(np.sum(d <= 0))


def is_stable(values, where: str = "flow") -> bool:
    """Every value strictly inside the stable region (``Re < 0`` or ``|mu| < 1``)."""
    v = _small_values(values) if where == "flow" else None
    if v is not None:
        return all(a.real < 0 for a in v)
    return bool(np.all(distance_to_boundary(values, where) < 0))


def hopf_data(values, tol: float = IMAG_TOL):
    """``{"omega": ...}`` at a Hopf point of a flow, or None where the critical pair is a neutral saddle."""
    v = np.asarray(values, complex)
    ij = critical_pair(v, "flow")
    if ij is None:
        return None
    a, b = v[ij[0]], v[ij[1]]
    if not is_complex_pair(a, tol) or abs(a - np.conj(b)) > 1e-6 * (1.0 + float(np.max(np.abs(v)))):
        return None
    return {"omega": float(0.5 * (abs(a.imag) + abs(b.imag)))}


def ns_data(values, tol: float = IMAG_TOL):
    """``{"multiplier", "angle"}`` at an NS point of a map or cycle; None for a neutral saddle."""
    v = np.asarray(values, complex)
    ij = critical_pair(v, "map")
    if ij is None:
        return None
    a = v[ij[0]]
    if not is_complex_pair(a, tol):
        return None
    a = a if a.imag > 0 else np.conj(a)
    return {"multiplier": complex(a), "angle": float(abs(np.angle(a)))}


class _Stability:
    """Mixin: ``stable`` and ``stability_counts`` of a zero problem from ``point.eigenvalues``."""

    where = "flow"

    def stable(self, point):
        return is_stable(point.eigenvalues, self.where)

    def stability_counts(self, point, exclude: int = 0):
        return stability_counts(point.eigenvalues, self.where, exclude)


class EigenvalueStability(_Stability):
    """Stability of equilibria: the eigenvalues' half planes."""

    where = "flow"


class MultiplierStability(_Stability):
    """Stability of map points and cycles: the multipliers' unit circle."""

    where = "map"
