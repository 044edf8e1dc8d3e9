"""Silo geometry, the parameter layer: sizes and cell counts (in the manner of classy_blocks).

1. Parameters (this module): :class:`SiloGeometry` (sizes in m, angle in deg) and
   :class:`MeshCounts` (cells and gradings), with :func:`geometric_cells` and
   :func:`flat_bottom_zone` that size them.
2. Blocks and patches: :mod:`foam_bulk.case.blocks` cuts the half section into quads and
   extrudes them into the hexahedral blocks of ``system/blockMeshDict``.
3. Dictionary: :meth:`foam_bulk.case.blocks.BlockMesh.as_dict`, written by foamlib.

Coordinates: z is vertical (gravity along -z), the outlet is at z = 0, the top at
z = height. The radial (plane: horizontal) direction is x; y is out of the plane.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

__all__ = [
    "MeshCounts",
    "Shape",
    "SiloGeometry",
    "flat_bottom_zone",
    "geometric_cells",
]

Shape = Literal["axisymmetric", "plane"]


@dataclass(frozen=True)
class SiloGeometry:
    """The silo's sizes, SI units.

    ``diameter`` is the shaft's diameter (plane: the slot's width), ``height`` the total
    height (shaft plus hopper), ``hopper_half_angle_deg`` the hopper wall's angle from
    the vertical (90 deg: a flat bottom), ``outlet_diameter`` the outlet's diameter (plane:
    width). ``transition_radius`` rounds the wall's corner at the shaft-hopper transition
    with a circular arc of that radius, tangent to the shaft and to the hopper wall (0: a
    sharp corner). Checked by :mod:`foam_bulk.case.resolve`, not here.
    """

    shape: Shape
    diameter: float
    height: float
    hopper_half_angle_deg: float
    outlet_diameter: float
    transition_radius: float = 0.0

    @property
    def radius(self) -> float:
        """Shaft radius (plane: half width) [m]."""
        return self.diameter / 2

    @property
    def outlet_radius(self) -> float:
        """Outlet radius (plane: half width) [m]."""
        return self.outlet_diameter / 2

    @property
    def flat_bottom(self) -> bool:
        """A flat-bottomed silo (hopper half-angle 90 deg)."""
        return self.hopper_half_angle_deg >= 90.0

    @property
    def hopper_height(self) -> float:
        """Height of the conical (plane: wedge-shaped) hopper [m]; 0 for a flat bottom."""
        if self.flat_bottom:
            return 0.0
        slope = math.tan(math.radians(self.hopper_half_angle_deg))
        return (self.radius - self.outlet_radius) / slope

    @property
    def shaft_height(self) -> float:
        """Height of the vertical-walled shaft [m]."""
        return self.height - self.hopper_height

    @property
    def transition_tangent(self) -> float:
        """Distance from the corner to where the rounding meets each wall [m].

        ``R tan(alpha/2)``, alpha the hopper half-angle (the angle the wall turns through);
        0 for a sharp corner or a flat bottom.
        """
        if self.flat_bottom or self.transition_radius <= 0:
            return 0.0
        return self.transition_radius * math.tan(math.radians(self.hopper_half_angle_deg) / 2)

    @property
    def transition_zone(self) -> tuple[float, float]:
        """Heights [m] where the rounded transition starts on the hopper and ends on the shaft.

        Both are the corner's height (:attr:`hopper_height`) for a sharp corner.
        """
        t = self.transition_tangent
        alpha = math.radians(self.hopper_half_angle_deg)
        return self.hopper_height - t * math.cos(alpha), self.hopper_height + t

    @property
    def hydraulic_ratio(self) -> float:
        """Cross-section over wetted perimeter A/U of the shaft [m] (Janssen)."""
        return self.diameter / 4 if self.shape == "axisymmetric" else self.diameter / 2


@dataclass(frozen=True)
class MeshCounts:
    """Cells and gradings of the section.

    ``cells_radial`` across the shaft (axis to wall), ``cells_shaft`` up the shaft,
    ``cells_lower`` up the lower zone (the hopper, or for a flat bottom a zone one diameter
    high above it). ``wall_grading`` is the size of the cell at the axis over the size of
    the cell at the wall (>= 1: finer at the wall); ``outlet_grading`` the size of the
    lower zone's top cell over its bottom cell (>= 1: finer at the outlet).
    ``wedge_angle_deg`` is the wedge's opening angle (axisymmetric only); ``thickness`` the
    plane silo's out-of-plane size [m]. ``cells_transition`` runs up the rounded transition
    (0 without one).
    """

    cells_radial: int
    cells_shaft: int
    cells_lower: int
    wall_grading: float
    outlet_grading: float
    wedge_angle_deg: float = 5.0
    thickness: float = 0.1
    cells_transition: int = 0

    @property
    def cells_vertical(self) -> int:
        """Cells up the wall (and up the axis), outlet to top."""
        return self.cells_shaft + self.cells_lower + self.cells_transition

    @property
    def total(self) -> int:
        """Number of cells of the mesh."""
        return self.cells_radial * self.cells_vertical


def geometric_cells(length: float, n_min: int, ratio: float, largest: float) -> int:
    """Fewest cells (>= n_min) of a graded edge whose largest cell is at most ``largest``.

    The edge of ``length`` m has cells growing geometrically so that the last is ``ratio``
    times the first (blockMesh's expansion ratio, here >= 1).
    """
    n = max(1, n_min)
    while n < 10_000:
        if n == 1 or ratio == 1.0:
            biggest = length / n
        else:
            r = ratio ** (1.0 / (n - 1))
            biggest = length * (r - 1) / (r**n - 1) * r ** (n - 1)
        if biggest <= largest * (1 + 1e-9):
            return n
        n += 1
    return n


def flat_bottom_zone(geometry: SiloGeometry) -> float:
    """Height of the graded zone above a flat bottom [m]: one diameter, at most half the silo."""
    return min(geometry.diameter, geometry.height / 2)
