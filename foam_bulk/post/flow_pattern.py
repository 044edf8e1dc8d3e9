"""The flow pattern of a discharge from its velocity field, and Jenike's mass-flow limit.

A hopper runs in **mass flow** when the solid slides along the whole hopper wall, in
**funnel flow** when part of it rests on the wall (a stagnant zone) and the solid flows
in a channel above the outlet (Jenike 1964; EN 1991-4 1.5 and 3.3). Judged here from
the velocity field, per face of the hopper wall (a flat bottom: of the bottom outside
the outlet):

- the face's speed: its own slip velocity on a friction wall (the plug-in's
  ``bulkFrictionWall``, the wall patch's U), the speed of the cell next to it on a
  no-slip wall (where the solid shears in the wall cells);
- its section's mean velocity: the volume-weighted mean of -U_z over the face's cell
  layer (the discharge through the section over its area);
- the face slides when its speed is more than :data:`SLIDE_FRACTION` of that mean.

Mass flow: every face slides; funnel flow: some do not. ``stagnant_fraction`` is the share
of the judged wall's length in the section (slant length) that does not slide. The flow
channel's boundary: in each cell layer whose cell at the wall moves at no more than that
share of the mean, the radius where the cells' speed, from the axis outwards, falls below
it (linear in the speed ratio between the two cell centres around the crossing).

Jenike's limit (:func:`foam_bulk.model.arching.critical_outlet`, Arnold & McLean's
approximation): evaluated with the model's own delta (its steady-state circle at Jenike's
critical consolidation of the outlet; the same number as ``foam-bulk study
--stability``'s) and the case's wall; a flat bottom is funnel flow by definition; the
plane hopper's limit is not evaluated.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from foam_bulk.case.geometry import SiloGeometry
from foam_bulk.model.arching import DELTA_MAX_DEG, ArchingResult, critical_outlet
from foam_bulk.model.material import Material
from foam_bulk.post.loads import CellArrays, WallArrays, cell_layers, face_geometry

__all__ = [
    "SLIDE_FRACTION",
    "FlowPattern",
    "JenikeFlow",
    "face_lengths",
    "flow_numbers",
    "flow_pattern",
    "jenike_flow",
    "layer_velocity",
]

Array = NDArray[np.float64]
Mask = NDArray[np.bool_]

#: a wall face slides when it moves at more than this share of its section's mean velocity
SLIDE_FRACTION = 0.01


@dataclass(frozen=True)
class FlowPattern:
    """The flow pattern of a write, and the speed ratios it is judged by."""

    pattern: str | None  # "mass", "funnel"; None: the velocity field cannot tell
    stagnant_fraction: float | None
    face_ratio: Array  # per wall patch face: speed over its section's mean (NaN: none)
    judged: Mask  # per wall patch face: part of the hopper wall (a flat bottom's bottom)
    cell_ratio: Array  # per cell: speed over its layer's mean downward velocity
    channel: list[list[float]] | None  # [z, r] of the flow channel's boundary [m]
    notes: list[str] = field(default_factory=list)

    @property
    def stagnant(self) -> Mask:
        """Per wall patch face: judged and not sliding."""
        return self.judged & np.isfinite(self.face_ratio) & (self.face_ratio <= SLIDE_FRACTION)


def layer_velocity(cells: CellArrays) -> tuple[NDArray[np.int64], Array]:
    """Each cell's layer and each layer's mean downward velocity -U_z [m/s] (by volume)."""
    inverse, layers, _notes = cell_layers(cells)
    n = len(layers)
    vol = np.bincount(inverse, weights=cells.volume, minlength=n)
    down = np.bincount(inverse, weights=-cells.U[:, 2] * cells.volume, minlength=n)
    with np.errstate(invalid="ignore", divide="ignore"):
        return inverse, np.where(vol > 0, down / np.where(vol > 0, vol, 1.0), np.nan)


def _ratio(speed: Array, mean: Array) -> Array:
    """speed over a positive, finite mean (NaN elsewhere)."""
    ok = np.isfinite(mean) & (mean > 0) & np.isfinite(speed)
    return np.where(ok, speed / np.where(ok, mean, 1.0), np.nan)


def face_lengths(points: Array, faces: NDArray[np.int64]) -> Array:
    """Each polygon's length in the section: the largest distance between two of its
    points in the (distance from the axis, z) plane [m]."""
    out, i = [], 0
    while i < len(faces):
        n = int(faces[i])
        p = points[faces[i + 1: i + 1 + n]]
        rz = np.column_stack([np.hypot(p[:, 0], p[:, 1]), p[:, 2]])
        out.append(float(np.max(np.linalg.norm(rz[:, None, :] - rz[None, :, :], axis=2))))
        i += n + 1
    return np.asarray(out, dtype=float)


def _judged(wall: WallArrays, silo: SiloGeometry) -> tuple[Mask, Array]:
    """The hopper wall's faces (a flat bottom's bottom faces), and all faces' centres."""
    centres, normals = face_geometry(wall.points, wall.faces)
    n = normals.copy()
    n[:, 1] = 0.0
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
    side = np.abs(n[:, 2]) < 0.99
    if silo.flat_bottom:
        return ~side, centres
    return side & (centres[:, 2] < silo.hopper_height - 1e-9), centres


def _face_speed(cells: CellArrays, wall: WallArrays, kind: str) -> Array | None:
    """The faces' speed: the slip of a friction wall, else the wall cells' (None: unknown)."""
    if kind == "friction" and wall.U is not None:
        return np.asarray(np.linalg.norm(wall.U, axis=1), dtype=float)
    if wall.owner is None:
        return None
    return np.asarray(np.linalg.norm(cells.U[wall.owner], axis=1), dtype=float)


def _crossing(r: Array, ratio: Array, fraction: float) -> float | None:
    """From the wall (the largest r) inwards, where the ratio rises above ``fraction``."""
    if not math.isfinite(ratio[-1]) or ratio[-1] > fraction:
        return None
    k = len(r) - 1
    while k > 0 and (not math.isfinite(ratio[k - 1]) or ratio[k - 1] <= fraction):
        k -= 1
    if k == 0:
        return 0.0  # the whole layer rests
    inner, outer = ratio[k - 1], ratio[k]
    w = (inner - fraction) / (inner - outer) if inner > outer else 0.0
    return float(r[k - 1] + w * (r[k] - r[k - 1]))


def channel_boundary(cells: CellArrays, layer: NDArray[np.int64], ratio: Array,
                     fraction: float = SLIDE_FRACTION) -> list[list[float]] | None:
    """[z, r] of the flow channel's boundary per cell layer (None: no stagnant wall cell)."""
    if cells.centres is None:
        return None
    r_all = np.hypot(cells.centres[:, 0], cells.centres[:, 1])
    out = []
    for k in np.unique(layer):
        members = np.flatnonzero(layer == k)
        order = members[np.argsort(r_all[members])]
        r = _crossing(r_all[order], ratio[order], fraction)
        if r is not None:
            z = 0.5 * (float(cells.z_min[order].min()) + float(cells.z_max[order].max()))
            out.append([z, r])
    return sorted(out) or None


def flow_pattern(cells: CellArrays, wall: WallArrays, silo: SiloGeometry, wall_kind: str,
                 fraction: float = SLIDE_FRACTION) -> FlowPattern:
    """Mass or funnel flow of a written time (see the module)."""
    layer, mean = layer_velocity(cells)
    cell_ratio = _ratio(np.linalg.norm(cells.U, axis=1), mean[layer])
    judged, _centres = _judged(wall, silo)
    speed = _face_speed(cells, wall, wall_kind)
    nan = np.full(len(judged), np.nan)
    if speed is None or wall.owner is None:
        return FlowPattern(None, None, nan, judged, cell_ratio, None,
                           ["the wall patch's cells are unknown: no flow pattern"])
    face_ratio = _ratio(speed, mean[layer[wall.owner]])
    channel = channel_boundary(cells, layer, cell_ratio, fraction)
    ratios = face_ratio[judged]
    if not judged.any():
        return FlowPattern(None, None, face_ratio, judged, cell_ratio, channel,
                           ["no hopper wall faces: no flow pattern"])
    if not np.isfinite(ratios).all():
        bad = int((~np.isfinite(ratios)).sum())
        return FlowPattern(None, None, face_ratio, judged, cell_ratio, channel,
                           [f"{bad} hopper wall faces have no finite speed or section "
                            "velocity: no flow pattern"])
    lengths = face_lengths(wall.points, wall.faces)[judged]
    resting = ratios <= fraction
    share = float(lengths[resting].sum() / lengths.sum()) if lengths.sum() > 0 else math.nan
    return FlowPattern("funnel" if resting.any() else "mass", share, face_ratio, judged,
                       cell_ratio, channel)


# --------------------------------------------------------------------------- Jenike


@dataclass(frozen=True)
class JenikeFlow:
    """Jenike's mass-flow limit of the case's hopper and what it rests on."""

    limit_deg: float | None
    delta_deg: float | None
    delta_source: str | None
    wall_friction_deg: float | None
    pattern: str | None  # "mass", "funnel"; None: not evaluated
    note: str = ""


def _delta_source(res: ArchingResult) -> str:
    h = res.hopper
    assert h is not None
    cap = (f" (capped at {DELTA_MAX_DEG:g} deg: the circle reaches into tension)"
           if h.delta_deg >= DELTA_MAX_DEG - 1e-9 else "")
    if res.sigma1_crit_Pa is not None:
        return (f"the model's steady-state circle (sec 4) at Jenike's critical consolidation "
                f"of the outlet, sigma1 = {res.sigma1_crit_Pa:.4g} Pa{cap}")
    if res.verdict.startswith("flows (cohesionless"):
        return f"the model's steady-state circle (sec 4) at sigma1 = 1 kPa{cap} (cohesionless)"
    return (f"the model's steady-state circle (sec 4) at sigma1 = 2 kPa{cap}: no critical "
            "consolidation (the outlet arches at any size)")


def jenike_flow(material: Material | None, rho_b: float, silo: SiloGeometry,
                wall_mu: float | None, wall_adhesion_Pa: float = 0.0) -> JenikeFlow:
    """Jenike's mass-flow limit of the hopper; ``wall_mu`` None: a no-slip wall (the
    model's own wall yield locus)."""
    if silo.flat_bottom:
        return JenikeFlow(None, None, None, None, "funnel",
                          "a flat bottom runs in funnel flow (Jenike; EN 1991-4 3.3)")
    if material is None:
        return JenikeFlow(None, None, None, None, None, "no material in scene.json")
    res = critical_outlet(material, rho_b, silo.hopper_half_angle_deg, silo.outlet_diameter,
                          shape=silo.shape, wall_mu=wall_mu, wall_adhesion_Pa=wall_adhesion_Pa)
    h = res.hopper
    if h is None:
        return JenikeFlow(None, None, None, None, None, res.verdict)
    lim = h.mass_flow_limit_deg
    note = "" if lim is not None else "Jenike's mass-flow limit of a plane hopper is not evaluated"
    pattern = None if lim is None else ("mass" if silo.hopper_half_angle_deg <= lim else "funnel")
    return JenikeFlow(lim, h.delta_deg, _delta_source(res), h.wall_friction_deg, pattern, note)


def flow_numbers(fp: FlowPattern, jen: JenikeFlow) -> dict[str, Any]:
    """report.json's keys of the flow pattern."""
    agree = None if fp.pattern is None or jen.pattern is None else fp.pattern == jen.pattern
    return {
        "flow_pattern": fp.pattern,
        "flow_slide_fraction": SLIDE_FRACTION,
        "stagnant_hopper_wall_fraction": fp.stagnant_fraction,
        "flow_channel_boundary_m": fp.channel,
        "flow_pattern_jenike": jen.pattern,
        "flow_pattern_agrees_with_jenike": agree,
        "jenike_mass_flow_limit_deg": jen.limit_deg,
        "jenike_delta_deg": jen.delta_deg,
        "jenike_delta_source": jen.delta_source,
        "jenike_wall_friction_deg": jen.wall_friction_deg,
    }
