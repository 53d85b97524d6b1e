"""What every run function does first: the model, its parameters, the checks of the choices."""
from __future__ import annotations

import dataclasses

import numpy as np

from ..model import load_model

__all__ = ["model_of", "params_of", "check_choices", "check_curve", "state_vector", "reduced_state", "a_an",
           "within_bounds", "ranges_within_bounds"]


def a_an(word):
    """``word`` with its indefinite article: 'an EP', 'an HB', 'an equilibrium', 'a BT', 'a periodic orbit'.

    An all-capitals label is read letter by letter (the letters A E F H I L M N O R S X are said
    with a vowel first); a word by its first letter."""
    w = str(word)
    vowel = w[:1] in "AEFHILMNORSX" if w.isupper() else w[:1].lower() in "aeiou"
    return f"{'an' if vowel and w else 'a'} {w}"


def reduced_state(model, x):
    """``x`` (shape (..., n)) with each angle reduced into ``[-P/2, P/2)`` (the lifts a branch holds can
    be many turns away)."""
    from ..angles import modulo as wrap  # = bifurc.maps.wrap, without importing bifurc.maps (and sympy)
    x = np.array(x, float)
    for i, (is_angle, per) in enumerate(zip(model.angle_mask, model.periods)):
        if is_angle:
            x[..., i] = wrap(x[..., i], per, -per / 2)
    return x


def model_of(model):
    """A :class:`~bifurc.model.Model` from a model or its name / file."""
    return load_model(model) if isinstance(model, str) else model


def params_of(model, params):
    """All parameters by name: ``params`` (a mapping, maybe partial) over the model's defaults."""
    return model.param_dict(dict(params or {}))


def state_vector(model, values, what):
    """``values`` as a state vector of ``model`` (a ``ValueError`` naming ``what`` and the states if not)."""
    x = np.asarray(values, float).reshape(-1)
    if x.shape != (model.n_states,):
        raise ValueError(f"{what} {', '.join(f'{v:g}' for v in x)}: expected {model.n_states} numbers "
                         f"({', '.join(model.state_names)})")
    return x


def check_curve(model, curve, cycle=False):
    """``curve`` if it is a kind of point the branches of ``model`` (cycles with ``cycle``) have to follow."""
    from .options import CYCLE_CURVES, EQUILIBRIUM_CURVES, MAP_CURVES
    if cycle:
        curves, hint = CYCLE_CURVES, f"one of {', '.join(CYCLE_CURVES)} with --cycle"
    elif model.kind == "map":
        curves, hint = MAP_CURVES, "LP, PD or NS for maps"
    else:
        curves, hint = EQUILIBRIUM_CURVES, "LP or HB for equilibria (LPC, PD, NS need --cycle)"
    if curve is not None and curve not in curves:
        extra = "; HOM starts from a BT point of a saved diagram: --from DIR --label N" if curve == "HOM" else ""
        raise ValueError(f"--curve {curve!r}: expected {hint}{extra}")
    return curve


def within_bounds(model, name, rng, flag="--range"):
    """``rng = (lo, hi)`` of parameter ``name`` cut to the parameter's own closed bounds, so that a branch
    reaches such a bound and ends on it (a range past it ended 1e-9 short, the corrector's trial points
    out of bounds: status DOMAIN). A strict bound (``lo < value``) cannot be reached: the range stays.

    Raises
    ------
    ValueError
        ``rng`` lies wholly outside the parameter's bounds.
    """
    prm = model.parameters[model.param_index(name)]
    lo, hi = rng
    (blo, bhi), (slo, shi) = prm.bounds, prm.strict
    if (blo is not None and (hi < blo or (slo and hi == blo))) or (bhi is not None and (lo > bhi or (shi and lo == bhi))):
        raise ValueError(f"{flag} {lo:g}:{hi:g} of {name}: outside the parameter's bounds "
                         f"[{'-inf' if blo is None else f'{blo:g}'}, {'inf' if bhi is None else f'{bhi:g}'}]")
    if blo is not None and not slo and lo < blo:
        lo = float(blo)
    if bhi is not None and not shi and hi > bhi:
        hi = float(bhi)
    return (lo, hi) if lo < hi else rng


def ranges_within_bounds(model, vary, lam_range, second):
    """``(lam_range, second)``: the range of ``vary`` and ``second``'s (a :class:`SecondParameter` or None)
    each cut by :func:`within_bounds`."""
    lam_range = within_bounds(model, vary, lam_range)
    if second is not None:
        second = dataclasses.replace(second, range=within_bounds(model, second.name, second.range,
                                                                 f"the range of {second.name}"))
    return lam_range, second


def check_choices(model, params, vary, lam_range, second, cycle=False):
    """Check ``vary``, ``second`` (its name and curve kind, one of ``curves``) and the starting value of
    ``vary`` against ``lam_range`` before anything is computed (``ValueError`` saying what was expected)."""
    model.param_index(vary)
    if second is not None:
        model.param_index(second.name)
        if second.name == vary:
            others = [n for n in model.param_names if n != vary]
            raise ValueError(f"--second {second.name!r} is the parameter --vary already varies: expected a "
                             f"second parameter, one of {', '.join(others)}")
        check_curve(model, second.curve, cycle)
    lo, hi = lam_range
    if not lo <= params[vary] <= hi:
        raise ValueError(f"starting value {vary} = {params[vary]:g} (from --set or the default) is outside "
                         f"--range {lo:g}:{hi:g}")
