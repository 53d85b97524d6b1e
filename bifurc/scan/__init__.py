"""Phase diagrams: dynamic modes with evidence, adaptive two-parameter scans, traced boundaries.

- :mod:`.lyapunov`: :func:`lyapunov_spectrum` (Benettin, periodic QR), :class:`LyapunovOptions`
- :mod:`.classify`: :func:`classify` (attractors from several starts, with evidence),
  :class:`ClassifyOptions`, :class:`Classification`, :class:`Attractor`
- :mod:`.modes`: the capsule's names (TT, TB, SW, Sync p:q, ...): :func:`capsule_modes`
- :mod:`.grid`: the adaptive quadtree; :mod:`.executors`: serial, process pool, dask;
  :mod:`.store`: append-only results with resume; :mod:`.boundaries`: traced boundaries
  (:func:`register_tracer`: the hook for curves such as the grazing curve GR);
  :mod:`.figure`: :func:`plot_phase_diagram`;
  :mod:`.phase_diagram`: :func:`phase_diagram`, the driver

The modules are imported on first use of their names.
"""
import importlib

_LAZY = {"lyapunov_spectrum": "lyapunov", "LyapunovOptions": "lyapunov", "LyapunovResult": "lyapunov",
         "classify": "classify", "classify_one": "classify", "ClassifyOptions": "classify",
         "Classification": "classify", "Attractor": "classify",
         "capsule_modes": "modes", "mode_name": "modes",
         "phase_diagram": "phase_diagram", "PhaseDiagramOptions": "phase_diagram", "PhaseDiagram": "phase_diagram",
         "register_tracer": "boundaries", "plot_phase_diagram": "figure"}

__all__ = list(_LAZY)


def __getattr__(name):
    if name in _LAZY:
        return getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
