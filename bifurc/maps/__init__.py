"""Poincaré sections, return maps, Poincaré maps, and maps as models.

- sections: :class:`Section`, :func:`parse_section` (grammar in :mod:`bifurc.maps.sections`)
- flows: :func:`section_crossings`, :func:`return_map`, :class:`PoincareMap`,
  :func:`poincare_fixed_point`, :func:`return_map_fixed_points`
- maps (``model.kind == "map"``): :func:`iterate_map`, :func:`map_return_map`,
  :func:`map_fixed_point`, :func:`map_return_map_fixed_points`,
  :func:`map_multipliers`, :class:`MapFixedPointProblem` (continuation with
  fold, flip and Neimark-Sacker detection)
"""
from .fixed_points import (MapFixedPoint, MapFixedPointProblem, map_fixed_point, map_multipliers,
                           map_return_map_fixed_points)
from .iterate import MapOrbit, iterate_map, map_return_map
from .crossings import Crossings, section_crossings
from .options import IntegratorOptions, PoincareOptions, ReturnMapOptions
from .poincare import NoReturnError, PoincareImage, PoincareMap
from .return_maps import ReturnMap, coordinate_values, return_map
from .poincare_fixed import PoincareFixedPoint, poincare_fixed_point, return_map_fixed_points
from .sections import Section, parse_section

__all__ = ["Section", "parse_section", "section_crossings", "return_map", "ReturnMap", "Crossings",
           "ReturnMapOptions", "IntegratorOptions", "PoincareMap", "PoincareOptions", "PoincareImage",
           "NoReturnError", "PoincareFixedPoint", "poincare_fixed_point", "return_map_fixed_points",
           "MapOrbit", "iterate_map", "MapFixedPoint", "map_fixed_point", "map_multipliers",
           "MapFixedPointProblem", "map_return_map", "map_return_map_fixed_points", "coordinate_values"]
