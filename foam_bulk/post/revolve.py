"""The full silo from its axisymmetric wedge: ``sectors`` copies around the axis.

The wedge spans an angle theta about the x-z plane. Sector k spans 360/N deg about the
angle k 360/N: its points are the wedge's, turned about the z axis with their angle
stretched by (360/N)/theta (no stretch when N = 360/theta), and its vectors (U,
wallShearStress) are turned with the sector. Points on the common faces of two sectors
(and on the axis) are merged, so the result is one closed mesh.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from foam_bulk.errors import ReportError

__all__ = ["MAX_SECTORS", "revolve", "wedge_angle_deg"]

#: more sectors than this make a large file for no finer a picture
MAX_SECTORS = 720


def wedge_angle_deg(points: np.ndarray) -> float:
    """The wedge's angle [deg] (the spread of the off-axis points' angles about z)."""
    off = points[:, 0] > 1e-9 * max(float(points[:, 0].max()), 1e-300)
    theta = np.arctan2(points[off, 1], points[off, 0])
    return math.degrees(float(theta.max() - theta.min()))


def _turn(vectors: np.ndarray, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    out = vectors.copy()
    out[:, 0] = c * vectors[:, 0] - s * vectors[:, 1]
    out[:, 1] = s * vectors[:, 0] + c * vectors[:, 1]
    return out


def _sector(mesh: Any, k: int, sectors: int, wedge: float) -> Any:
    step = 2 * math.pi / sectors
    copy = mesh.copy(deep=True)
    pts = np.asarray(copy.points, dtype=float)
    r = np.hypot(pts[:, 0], pts[:, 1])
    phi = np.arctan2(pts[:, 1], pts[:, 0]) * (step / wedge) + k * step
    copy.points = np.column_stack([r * np.cos(phi), r * np.sin(phi), pts[:, 2]])
    for name in list(copy.cell_data.keys()):
        values = np.asarray(copy.cell_data[name])
        if values.ndim == 2 and values.shape[1] == 3:
            copy.cell_data[name] = _turn(values.astype(float), k * step)
    return copy


def revolve(mesh: Any, sectors: int, shape: str) -> Any:
    """The full revolution of a wedge ``mesh`` (pyvista, cell data) as ``sectors`` copies."""
    if shape != "axisymmetric":
        msg = f"--revolve {sectors}: the case is a {shape} (slot) silo: only a wedge revolves"
        raise ReportError(msg)
    if not 3 <= sectors <= MAX_SECTORS:
        msg = f"--revolve {sectors}: expected 3 to {MAX_SECTORS} sectors"
        raise ReportError(msg)
    wedge = math.radians(wedge_angle_deg(np.asarray(mesh.points, dtype=float)))
    if not wedge > 0:
        msg = "--revolve: the mesh spans no angle about the axis: not a wedge"
        raise ReportError(msg)
    parts = [_sector(mesh, k, sectors, wedge) for k in range(sectors)]
    merged = parts[0].merge(parts[1:], merge_points=True,
                            tolerance=1e-7 * float(np.ptp(np.asarray(mesh.points), axis=0).max()))
    return merged
