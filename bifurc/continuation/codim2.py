"""Fold (LP) and Hopf (HB) curves of equilibria: the old entry point, now a thin wrapper.

The formulation lives in :mod:`bifurc.continuation.curves` (one minimally
augmented system for equilibria, maps and cycles; the bordered solve and the
matrix products in :mod:`bifurc.continuation.defining`). This module keeps
``continue_codim2``, ``FoldCurveProblem``, ``HopfCurveProblem`` and
``bialternate`` importable from their old path.
"""
from __future__ import annotations

from .branch import Branch
from .curves import FoldCurveProblem, HopfCurveProblem, continue_curve
from .defining import bialternate
from .engine import PALC, ContinuationOptions

__all__ = ["FoldCurveProblem", "HopfCurveProblem", "continue_codim2", "bialternate"]


def continue_codim2(model, start, p1: str, p2: str, *, options: ContinuationOptions | None = None,
                    method: PALC = PALC(), first_range=None) -> Branch:
    """Follow a fold or Hopf point of an equilibrium branch in two parameters.

    Parameters
    ----------
    model : Model
    start : SpecialPoint
        An ``LP`` or ``HB`` point from an equilibrium branch in ``p1``.
    p1, p2 : str
        The parameter of that branch (joins the unknowns) and the second one.
    options : ContinuationOptions, optional
        Default: both ways, the engine's steps.
    first_range : (float, float), optional
        Bounds of ``p1``.

    Returns
    -------
    Branch
        As :func:`bifurc.continuation.curves.continue_curve`.
    """
    from .equilibria import EquilibriumProblem
    if start.kind not in ("LP", "HB"):
        raise ValueError(f"start point is a {start.kind!r}; expected an 'LP' or 'HB' point")
    base = EquilibriumProblem(model, p1, start.params, start.state)
    opts = options if options is not None else ContinuationOptions(direction=0)
    return continue_curve(base, start, p2, first_range=first_range, options=opts, method=method)
