"""The small phase diagram the scan tests share: the Brusselator in (A, B), whose equilibrium
(A, B/A) loses stability at the Hopf curve B = 1 + A^2 (a closed form)."""
from bifurc.scan.classify import ClassifyOptions
from bifurc.scan.phase_diagram import PhaseDiagramOptions

CASE = ("brusselator", {"A": 1.0}, "A", (0.6, 1.4), "B", (1.2, 3.4))


def options(resolution=9):
    return PhaseDiagramOptions(resolution=resolution, coarse=3, classify=ClassifyOptions(transient=100.0, T=200.0))
