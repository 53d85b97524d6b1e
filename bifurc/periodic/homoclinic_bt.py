"""The homoclinic curve started at a Bogdanov-Takens point of a fold or Hopf curve.

At a BT point (a double zero eigenvalue) a Hopf curve, a fold curve and a
homoclinic curve meet (Kuznetsov, *Elements of Applied Bifurcation Theory*,
3rd ed., 2004, sec. 8.4: in the normal form ``x' = y``, ``y' = b1 + b2 x +
x^2 - x y`` the Hopf curve is ``b1 = 0, b2 < 0`` and the homoclinic curve
``b1 = -(6/25) b2^2 + o(b2^2)``, on the same side). :func:`homoclinic_from_bt`
reaches the homoclinic curve by the path the theory gives, each step a
computation that exists already:

1. the Hopf curve from the BT point (:class:`~bifurc.continuation.curves.HopfCurveProblem`),
   to the point at ``distance`` in the second parameter on the side where the
   critical pair is complex (``kappa = omega^2 > 0``);
2. the cycles born at that Hopf point, continued in the first parameter
   (adaptive shooting, :mod:`bifurc.periodic.segments`) until their period
   diverges: a ``HOM`` end (:mod:`bifurc.periodic.homoclinic`);
3. the homoclinic curve from that end, as a curve of orbits of its fixed large
   period (:func:`~bifurc.periodic.homoclinic_curve.continue_homoclinic_curve`),
   in the second parameter, towards the BT point and away from it.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..continuation import PALC, Branch, BranchStatus, ContinuationOptions, continuation
from ..continuation.curves import HopfCurveProblem, _hopf_meta

__all__ = ["HomoclinicFromBT", "homoclinic_from_bt"]


@dataclass
class HomoclinicFromBT:
    """The branches computed on the way from a BT point to its homoclinic curve (plain data).

    Attributes
    ----------
    hopf : Branch
        The Hopf curve from the BT point (both ways).
    cycles : Branch
        The cycles from the Hopf point at ``distance``, ending ``HOMOCLINIC``.
    curve : Branch
        The homoclinic curve (kind ``"homoclinic curve"``).
    hopf_point : (dict, ndarray)
        Parameters and equilibrium where the cycles start.
    """

    hopf: Branch
    cycles: Branch
    curve: Branch
    hopf_point: tuple


def homoclinic_from_bt(model, params, x_bt, first: str, second: str, *, distance: float | None = None,
                       first_range=None, second_range=None, cycle_options: ContinuationOptions | None = None,
                       curve_options: ContinuationOptions | None = None, method: PALC = PALC()) -> HomoclinicFromBT:
    """The homoclinic curve in ``(first, second)`` that leaves the BT point at ``params``, ``x_bt``.

    Parameters
    ----------
    model : Model
        A flow.
    params : mapping or array
        Parameters at the BT point.
    x_bt : array_like (n,)
        The equilibrium there.
    first, second : str
        The cycles are continued in ``first``; the curves in ``second`` (``first`` solved for).
    distance : float, optional
        How far in ``second`` from the BT point the cycles start (default: a quarter of
        ``second_range``'s width, else ``0.1 (1 + |second_BT|)``).
    first_range, second_range : (float, float), optional
    cycle_options, curve_options : ContinuationOptions, optional
        Of the cycle continuation (default 300 points, ``ds_max`` a twentieth of ``first_range``'s
        width or 0.5; its direction is the Hopf start's) and of the homoclinic curve (default both
        ways, 200 points, ``ds_max`` a twentieth of ``second_range``).

    Returns
    -------
    HomoclinicFromBT

    Raises
    ------
    ValueError
        No Hopf side found near the BT point, or the cycles do not end on a homoclinic loop
        (the message says where they ended).
    """
    from .continuation import CycleContinuationProblem, start_at_hopf
    from .homoclinic_curve import continue_homoclinic_curve
    from .segments import continue_cycle_adaptive
    p0 = model.param_vector(params)
    l0 = float(p0[model.param_index(second)])
    if distance is None:
        distance = 0.25 * abs(second_range[1] - second_range[0]) if second_range is not None else 0.1 * (1 + abs(l0))
    if not (np.isfinite(distance) and distance > 0):
        raise ValueError(f"distance = {distance!r}; expected a positive number")
    # 1. the Hopf curve, to +-distance in the second parameter
    hp = HopfCurveProblem(model, first, second, p0, np.asarray(x_bt, float), first_range)
    lo, hi = l0 - distance, l0 + distance
    if second_range is not None:
        lo, hi = max(lo, min(second_range)), min(hi, max(second_range))
    hopf = continuation(hp, method, ContinuationOptions(direction=0, ds=distance / 50, ds_max=distance / 10,
                                                        max_points=200, lam_min=lo, lam_max=hi))
    _hopf_meta(hp, hopf)  # meta kappa, l1, hopf: branch.png / curve.png dash the neutral-saddle part
    kap = hopf.meta["kappa"]
    cand = [i for i in (0, len(hopf) - 1) if kap[i] > 0]
    if not cand:
        raise ValueError(f"no Hopf side of the curve within {second} = {l0:g} +- {distance:g} of the BT point "
                         f"(kappa = omega^2 at its ends: {kap[0]:.3g}, {kap[-1]:.3g})")
    i = max(cand, key=lambda j: abs(hopf.lam[j] - l0))
    pH = np.array(hopf.params[i], float)
    xH = np.array(hopf.state[i], float)
    # 2. the cycles from there, in the first parameter, to their homoclinic end
    problem, orbit, phase, direction = start_at_hopf(model, pH, first, xH)
    prob = CycleContinuationProblem(problem, first, orbit, phase)
    if cycle_options is None:
        w = abs(first_range[1] - first_range[0]) if first_range is not None else 10.0
        kw = {"max_points": 300, "ds": min(0.01, w / 200), "ds_max": min(0.5, w / 20)}
        if first_range is not None:
            kw.update(lam_min=float(min(first_range)), lam_max=float(max(first_range)))
        cycle_options = ContinuationOptions(**kw)
    cycles, final = continue_cycle_adaptive(prob, method, replace(cycle_options, direction=direction))
    if cycles.status is not BranchStatus.HOMOCLINIC:
        raise ValueError(f"the cycles from the Hopf point at {second} = {pH[model.param_index(second)]:.6g} did not "
                         f"end on a homoclinic loop: {cycles.status.name}: {cycles.message}")
    hom = cycles.special_points[-1]
    # 3. the homoclinic curve
    if curve_options is None:
        kw = {"direction": 0, "max_points": 200, "ds": distance / 50, "ds_max": distance / 5}
        if second_range is not None:
            kw.update(lam_min=float(min(second_range)), lam_max=float(max(second_range)))
        curve_options = ContinuationOptions(**kw)
    curve = continue_homoclinic_curve(final, hom, second, options=curve_options, method=method)
    curve.meta["bt_point"] = {first: float(p0[model.param_index(first)]), second: l0}
    return HomoclinicFromBT(hopf, cycles, curve, (model.param_dict(pH), xH))
