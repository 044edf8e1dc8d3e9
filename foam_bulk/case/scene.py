"""Scene files: a silo, a material and the numerics, as one checked, resolved object.

A scene is a TOML file (``cases/<name>/scene.toml``; every key: ``docs/scene.md``)::

    [material]
    file = "../example-powder/material.json"   # foam-bulk fit's output, relative to the scene

    [silo]
    shape = "axisymmetric"          # or "plane" (a slot silo; diameter is then the width)
    diameter = 1.0                  # m
    height = 7.0                    # m, shaft plus hopper
    hopper_half_angle_deg = 20.0    # from the vertical; 90 is a flat bottom
    outlet_diameter = 0.3           # m

    [mesh]
    level = "coarse"                # coarse | medium | fine | xfine | xxfine, each 4x the cells

    [wall]
    type = "friction"
    friction_angle_deg = 21.8

    [solver]
    name = "simpleFoam"             # or "pimpleFoam"

This module is the public face of the scene layers:

- :mod:`foam_bulk.case.schema`: the keys (:data:`SPEC`), their defaults
  (:func:`default_value`), :class:`Setting`;
- :mod:`foam_bulk.case.values`: reading the TOML and typing its values;
- :mod:`foam_bulk.case.resolve`: :func:`load_scene`, :func:`sequence_scenes`;
- :mod:`foam_bulk.case.derive`, :mod:`foam_bulk.case.mesh`: what a scene leaves open;
- :mod:`foam_bulk.case.settings`: :class:`Scene` and the settings of its parts.
"""

from __future__ import annotations

from foam_bulk.case.resolve import load_scene, sequence_scenes
from foam_bulk.case.schema import LEVELS, SPEC, Setting, default_value
from foam_bulk.case.settings import (
    ModelSettings,
    OutletSettings,
    Scene,
    SolverSettings,
    WallSettings,
    feeder_outlet_velocity,
)
from foam_bulk.model.material import pe_range

__all__ = [
    "LEVELS",
    "SPEC",
    "ModelSettings",
    "OutletSettings",
    "Scene",
    "Setting",
    "SolverSettings",
    "WallSettings",
    "default_value",
    "feeder_outlet_velocity",
    "load_scene",
    "pe_range",
    "sequence_scenes",
]
