"""Following a special point in two parameters: the one place the CLI and the run functions do it.

``follow_point`` picks the point, checks its second parameter against its
range and calls the two-parameter continuation of the problem it lies on.
When :func:`bifurc.continuation.curves.continue_curve` lands, the call in
:func:`_continue` is the only line to change.
"""
from __future__ import annotations

__all__ = ["pick_point", "follow_point"]


def pick_point(model, branch, second, kinds, vary, where="branch"):
    """The first special point of ``kinds`` (``second.curve`` if given) on ``branch``, with ``second.name``
    inside ``second.range``; a ``ValueError`` saying what is missing otherwise."""
    kinds = kinds if second.curve is None else (second.curve,)
    sp = next((p for p in branch.special_points if p.kind in kinds), None)
    if sp is None:
        raise ValueError(f"no {' or '.join(kinds)} point on the {where} in {vary} to follow in {second.name}")
    lo2, hi2 = second.range
    value = float(sp.params[model.param_index(second.name)])
    if not lo2 <= value <= hi2:
        raise ValueError(f"{second.name} = {value:g} at the {sp.kind} point is outside --range {lo2:g}:{hi2:g}")
    return sp


def _continue(problem, sp, second, first_range, options):
    # The two-parameter call (one line to switch to bifurc.continuation.curves.continue_curve).
    from ..continuation.equilibria import EquilibriumProblem
    if isinstance(problem, EquilibriumProblem):
        from ..continuation.codim2 import continue_codim2
        return continue_codim2(problem.model, sp, problem.param_name, second.name, options=options,
                               first_range=first_range)
    from ..periodic.continuation import CycleContinuationProblem
    if isinstance(problem, CycleContinuationProblem) and sp.kind != "GR":
        from ..periodic.codim2 import continue_cycle_curve
        return continue_cycle_curve(problem, sp, second.name, first_range=first_range, options=options)
    try:
        from ..continuation.curves import continue_curve
    except ImportError:
        raise ValueError(f"two-parameter curves of a {problem.kind} need bifurc.continuation.curves."
                         "continue_curve, which is not available yet") from None
    return continue_curve(problem, sp, second.name, first_range=first_range, second_range=second.range,
                          options=options)


def follow_point(problem, branch, second, first_range, options, kinds, where="branch"):
    """The curve of ``branch``'s special point (of ``kinds``, or ``second.curve``) in
    ``(problem.param_name, second.name)``: a :class:`~bifurc.continuation.branch.Branch`."""
    sp = pick_point(problem.model, branch, second, kinds, problem.param_name, where)
    return sp, _continue(problem, sp, second, first_range, options)
