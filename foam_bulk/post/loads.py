"""The loads of a written time, from plain arrays (no file is read here).

Units: the solver's ``p``, ``nu`` and ``wallShearStress`` are kinematic; every stress here
is multiplied by the bulk density rho_b and is in Pa, compressive positive. The model's
Cauchy stress is ``sigma = rho_b (-p I + 2 nu D)`` (eq 2 gives nu), so:

- wall normal stress ``sigma_n = rho_b (p - n.s)``, wall shear stress ``tau_w = rho_b
  s.t``, with ``s = n . 2 nu D`` the wallShearStress field (OpenFOAM v1912:
  ``(-Sf/|Sf|) & devReff``), ``n`` the wall's outward normal and ``t`` the wall's
  tangent in the section pointing up: tau_w > 0 when the material drags the wall down;
- vertical stress ``sigma_zz = rho_b (p - 2 nu dUz/dz)`` per cell, averaged over the
  cells of a height band weighted by volume (in a wedge a cell's volume is proportional
  to its radius, so this is the average over the circular cross section).

Heights z are above the outlet (the lowest point of the mesh).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from foam_bulk.case.geometry import SiloGeometry

__all__ = [
    "STATIONARY_CHANGE",
    "STATIONARY_MIN_STEPS",
    "SWITCH_ZONE_DIAMETERS",
    "Bands",
    "BottomFaces",
    "CellArrays",
    "Loads",
    "WallArrays",
    "WallFaces",
    "argmax_finite",
    "band_mean",
    "cell_layers",
    "face_geometry",
    "flux_factor",
    "interp_at",
    "loads_of",
    "non_finite_counts",
    "section_bands",
    "switch_zone_top",
    "wall_face_stresses",
    "wall_profile",
    "write_change",
]

#: height of the switch zone above the shaft-hopper transition (a rounded one: above the
#: top of the rounding), in shaft diameters: there the hopper's passive state disturbs the
#: shaft's (up to +7 % on the section's vertical stress at phi_i = 40 deg), so Janssen is
#: compared above it as well; also the half-width of the switch band
SWITCH_ZONE_DIAMETERS = 0.25
#: a run that did not converge is called stationary when none of its loads (the wall
#: normal stress profile, relative L2; the shaft's largest vertical stress, the switch peak
#: and band) changed by more than this between its last two writes (phi_i 40 on the
#: extra-fine mesh stalls at a p residual of 1e-4 while they move by 0.02-0.4 %)
STATIONARY_CHANGE = 0.01
#: ... over at least this many iterations (simpleFoam) or time steps (pimpleFoam) between
#: the two writes: over fewer a slow drift looks stationary
STATIONARY_MIN_STEPS = {"simpleFoam": 100, "pimpleFoam": 10, "interFoam": 10}

Array = NDArray[np.float64]


@dataclass(frozen=True)
class CellArrays:
    """The cells of one written time (kinematic fields, as the solver writes them)."""

    p: Array  # m2/s2
    U: Array  # m/s, (n, 3)
    nu: Array | None  # m2/s (None: not written)
    dwdz: Array | None  # dUz/dz [1/s] (with nu)
    volume: Array  # m3
    z_min: Array  # m, each cell's lowest and highest point
    z_max: Array
    points: Array  # the mesh's points [m], (n, 3)
    centres: Array | None = None  # the cells' centres [m], (n, 3)


@dataclass(frozen=True)
class WallArrays:
    """The wall patch's faces (VTK polygons) and their kinematic fields."""

    points: Array
    faces: NDArray[np.int64]  # VTK's flat face list: n, i0, ..., n, ...
    p: Array
    wall_shear_stress: Array  # (n, 3)
    U: Array | None = None  # the faces' velocity [m/s] (a friction wall's slip), (n, 3)
    owner: NDArray[np.int64] | None = None  # the cell next to each face


@dataclass(frozen=True)
class WallFaces:
    """The side wall's faces (shaft and hopper), ascending in height."""

    height_m: Array
    radius_m: Array
    part: NDArray[np.str_]  # "shaft" or "hopper"
    normal_stress_Pa: Array
    shear_stress_Pa: Array
    index: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    # ^ each face's index in the wall patch


@dataclass(frozen=True)
class BottomFaces:
    """A flat bottom's faces, ascending in radius (empty with a hopper)."""

    radius_m: Array
    normal_stress_Pa: Array
    shear_stress_Pa: Array
    index: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, dtype=np.int64))


@dataclass(frozen=True)
class Bands:
    """Section averages per height band of cells (a layer of the mesh)."""

    z_min: Array
    z_max: Array
    height_m: Array
    vertical_stress_Pa: Array
    pressure_Pa: Array  # rho_b p
    notes: list[str] = field(default_factory=list)


@dataclass(frozen=True)
class CellStresses:
    """Per cell, in SI: the vertical stress, rho_b p and the speed."""

    sigma_zz_Pa: Array
    p_Pa: Array
    speed_m_s: Array


def non_finite_counts(cells: CellArrays, wall: WallArrays) -> dict[str, int]:
    """How many cells or wall faces hold NaN or Inf, per field (only the fields with any)."""
    arrays = {"p": cells.p, "U": cells.U, "nu": cells.nu, "wall p": wall.p,
              "wallShearStress": wall.wall_shear_stress}
    out = {}
    for name, values in arrays.items():
        if values is None:
            continue
        bad = ~np.isfinite(values)
        count = int((bad.any(axis=1) if bad.ndim > 1 else bad).sum())
        if count:
            out[name] = count
    return out


def argmax_finite(values: Array, where: NDArray[np.bool_] | None = None) -> int | None:
    """The index of the largest finite value (among ``where``); None if there is none."""
    ok = np.isfinite(values) if where is None else np.isfinite(values) & where
    if not ok.any():
        return None
    return int(np.argmax(np.where(ok, values, -np.inf)))


def face_geometry(points: Array, faces: NDArray[np.int64]) -> tuple[Array, Array]:
    """Area centroids and unit normals (point order: OpenFOAM's outward) of polygons."""
    centres, normals = [], []
    i = 0
    while i < len(faces):
        n = int(faces[i])
        ids = faces[i + 1 : i + 1 + n]
        i += n + 1
        p = points[ids]
        a = np.zeros(3)
        c = np.zeros(3)
        for j in range(1, n - 1):
            cross = np.cross(p[j] - p[0], p[j + 1] - p[0]) / 2
            area = float(np.linalg.norm(cross))
            a += cross
            c += area * (p[0] + p[j] + p[j + 1]) / 3
        total = float(np.linalg.norm(a))
        weights = sum(
            float(np.linalg.norm(np.cross(p[j] - p[0], p[j + 1] - p[0]) / 2))
            for j in range(1, n - 1)
        )
        centres.append(c / weights if weights > 0 else p.mean(axis=0))
        normals.append(a / total if total > 0 else np.zeros(3))
    return np.array(centres), np.array(normals)


def _section_frame(normals: Array) -> tuple[Array, Array]:
    """The outward normal and the upward tangent in the section (x-z plane)."""
    n = normals.copy()
    n[:, 1] = 0.0  # the wedge's faces straddle y = 0
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
    # outward: away from the axis (x > 0) on side walls, downwards on a flat bottom
    flip = np.where(np.abs(n[:, 0]) > 1e-6, n[:, 0] < 0, n[:, 2] > 0)
    n[flip] *= -1.0
    t_up = np.column_stack([-n[:, 2], np.zeros(len(n)), n[:, 0]])  # rotated: points upwards
    flip_t = np.where(np.abs(n[:, 0]) > 1e-6, t_up[:, 2] < 0, t_up[:, 0] < 0)
    t_up[flip_t] *= -1.0
    return n, t_up


def wall_face_stresses(wall: WallArrays, rho_b: float) -> tuple[Array, Array, Array, Array]:
    """Per wall face in the patch's order: centre (x, y, z) [m], section normal, normal
    stress sigma_n and shear stress tau_w [Pa]."""
    centres, normals = face_geometry(wall.points, wall.faces)
    n, t_up = _section_frame(normals)
    s = wall.wall_shear_stress
    sigma_n = rho_b * (wall.p - np.einsum("ij,ij->i", s, n))
    tau = rho_b * np.einsum("ij,ij->i", s, t_up)
    return centres, n, sigma_n, tau


def wall_profile(wall: WallArrays, rho_b: float, z_t: float) -> tuple[WallFaces, BottomFaces]:
    """Normal and shear stress [Pa] of the side wall's faces (below ``z_t`` [m]: hopper)
    and of a flat bottom's."""
    centres, n, sigma_n, tau = wall_face_stresses(wall, rho_b)
    z, r = centres[:, 2], centres[:, 0]
    side = np.abs(n[:, 2]) < 0.99
    bottom = ~side
    order = np.argsort(z[side])
    faces = WallFaces(
        height_m=z[side][order],
        radius_m=r[side][order],
        part=np.where(z[side] >= z_t - 1e-9, "shaft", "hopper")[order],
        normal_stress_Pa=sigma_n[side][order],
        shear_stress_Pa=tau[side][order],
        index=np.flatnonzero(side)[order],
    )
    ob = np.argsort(r[bottom])
    return faces, BottomFaces(r[bottom][ob], sigma_n[bottom][ob], tau[bottom][ob],
                              np.flatnonzero(bottom)[ob])


def cell_stresses(cells: CellArrays, rho_b: float) -> CellStresses:
    """Each cell's vertical stress rho_b (p - 2 nu dUz/dz) (rho_b p without nu)."""
    if cells.nu is not None and cells.dwdz is not None:
        sigma = rho_b * (cells.p - 2.0 * cells.nu * cells.dwdz)
    else:
        sigma = rho_b * cells.p
    return CellStresses(sigma, rho_b * cells.p, np.linalg.norm(cells.U, axis=1))


def cell_layers(cells: CellArrays) -> tuple[NDArray[np.int64], Array, list[str]]:
    """Each cell's layer (a band of equal lowest and highest z; bins of the median cell
    height if the cells are not in layers), the layers' [z_min, z_max] and a note."""
    zmin, zmax = cells.z_min, cells.z_max
    key = np.round(np.column_stack([zmin, zmax]), 9)
    unique, found = np.unique(key, axis=0, return_inverse=True)
    bands_k = np.asarray(unique, dtype=float)
    inverse = np.asarray(found, dtype=np.int64).ravel()
    if bool(np.all(bands_k[1:, 0] >= bands_k[:-1, 1] - 1e-9)):
        return inverse, bands_k, []
    dz = float(np.median(zmax - zmin))
    z_c = (zmin + zmax) / 2
    edges = np.arange(zmin.min(), zmax.max() + dz, dz)
    inverse = np.clip(np.digitize(z_c, edges) - 1, 0, len(edges) - 2).astype(np.int64)
    return inverse, np.column_stack([edges[:-1], edges[1:]]), [
        f"cells not in layers: section averages over bins {dz:.3g} m high"]


def section_bands(cells: CellArrays, rho_b: float, sigma: Array) -> Bands:
    """Volume-weighted averages of the vertical stress ``sigma`` and rho_b p over each
    layer of cells (:func:`cell_layers`)."""
    notes = [] if cells.nu is not None else [
        "no nu field written: the vertical stress is rho_b p (no viscous part)"]
    inverse, bands_k, layer_notes = cell_layers(cells)
    notes += layer_notes
    n_b = len(bands_k)
    vol = np.bincount(inverse, weights=cells.volume, minlength=n_b)
    keep = vol > 0
    sig = np.bincount(inverse, weights=sigma * cells.volume, minlength=n_b)
    pre = np.bincount(inverse, weights=rho_b * cells.p * cells.volume, minlength=n_b)
    return Bands(
        z_min=bands_k[keep, 0],
        z_max=bands_k[keep, 1],
        height_m=bands_k[keep].mean(axis=1),
        vertical_stress_Pa=sig[keep] / vol[keep],
        pressure_Pa=pre[keep] / vol[keep],
        notes=notes,
    )


def flux_factor(points: Array, shape: str) -> tuple[float, str]:
    """Mesh flux -> full silo: 2 pi / sin(wedge angle) (kg/s), or 1/thickness (kg/s per m).

    The wedge's faces are planar: its outlet is a triangle of area r^2 sin(angle)/2, not
    the sector's r^2 angle/2, so the full circle's pi r^2 is 2 pi / sin(angle) of it."""
    if shape == "axisymmetric":
        off = points[:, 0] > 1e-9 * max(float(points[:, 0].max()), 1e-300)
        theta = np.arctan2(points[off, 1], points[off, 0])
        angle = float(theta.max() - theta.min())
        return 2 * math.pi / math.sin(angle), "kg/s"
    thickness = float(points[:, 1].max() - points[:, 1].min())
    return 1.0 / thickness, "kg/(s m)"


def band_mean(z: Array, values: Array, lo: float, hi: float) -> float:
    """Height-weighted mean of the piecewise-linear profile values(z) (z ascending) over
    [lo, hi], clipped to the profile's extent."""
    a, b = max(lo, float(z[0])), min(hi, float(z[-1]))
    if not b > a:
        return math.nan
    grid = np.linspace(a, b, 401)
    v = np.interp(grid, z, values)
    return float(np.sum((v[1:] + v[:-1]) * np.diff(grid)) / 2 / (b - a))


def interp_at(z: Array, values: Array, z0: float) -> float:
    """Linear interpolation between the nearest faces below and above z0."""
    if len(z) == 0:
        return math.nan
    below, above = z[z <= z0], z[z > z0]
    if len(below) == 0 or len(above) == 0:
        return float(values[np.argmin(np.abs(z - z0))])
    i = int(np.argmax(np.where(z <= z0, z, -np.inf)))
    j = int(np.argmin(np.where(z > z0, z, np.inf)))
    w = (z0 - z[i]) / (z[j] - z[i])
    return float(values[i] * (1 - w) + values[j] * w)


def switch_zone_top(silo: SiloGeometry) -> float:
    """Top of the switch zone [m]: SWITCH_ZONE_DIAMETERS D above the transition, or above
    the top of a rounded transition (where the shaft's vertical wall begins)."""
    start = silo.transition_zone[1] if not silo.flat_bottom else 0.0
    return start + SWITCH_ZONE_DIAMETERS * silo.diameter


@dataclass(frozen=True)
class Loads:
    """The loads a report compares between two writes."""

    i_max: int  # the band (section) of the shaft's largest vertical stress
    max_shaft: float  # Pa
    band: float  # Pa, the switch band's mean wall normal stress (NaN for a flat bottom)
    j_peak: int  # the wall face of the switch-stress peak (within D/2 of the transition)


def loads_of(silo: SiloGeometry, wall: WallFaces, bands: Bands) -> Loads | None:
    """The shaft's largest section average, the switch band and peak (None: no cell layer
    above the transition). Non-finite values (a diverged run) are passed over; where
    there are only such, the index is that of the first candidate and the load NaN."""
    z_t = silo.hopper_height if not silo.flat_bottom else 0.0
    in_shaft = bands.z_min >= z_t - 1e-9
    if not in_shaft.any():
        return None
    i_max = argmax_finite(bands.vertical_stress_Pa, in_shaft)
    max_shaft = math.nan if i_max is None else float(bands.vertical_stress_Pa[i_max])
    zw, sn = wall.height_m, wall.normal_stress_Pa
    # the switch's load: the mean normal stress over SWITCH_ZONE_DIAMETERS D either side of
    # the transition converges with the mesh where the peak at a sharp corner does not
    half = SWITCH_ZONE_DIAMETERS * silo.diameter
    band = band_mean(zw, sn, z_t - half, z_t + half) if not silo.flat_bottom else math.nan
    near = np.abs(zw - z_t) <= silo.diameter / 2
    if not near.any():
        near = np.ones_like(zw, dtype=bool)
    j = argmax_finite(sn, near)
    return Loads(int(np.flatnonzero(in_shaft)[0]) if i_max is None else i_max, max_shaft,
                 band, int(np.flatnonzero(near)[0]) if j is None else j)


def _rel(a: float, b: float) -> float | None:
    return a / b - 1.0 if b != 0 and math.isfinite(a) and math.isfinite(b) else None


def write_change(latest: Loads, sn: Array, earlier: Loads, sn0: Array
                 ) -> dict[str, float | None] | None:
    """The relative changes of the loads from an earlier write to the latest: L2 of the
    wall normal stress profile ``sn`` against ``sn0``, the shaft's largest vertical stress,
    the switch peak and band (None: the two writes are of different meshes)."""
    if sn.shape != sn0.shape:
        return None
    norm = float(np.linalg.norm(sn))
    return {
        "wall_normal_stress_rel_L2": float(np.linalg.norm(sn - sn0)) / norm if norm > 0
        else None,
        "max_shaft_vertical_stress_rel": _rel(latest.max_shaft, earlier.max_shaft),
        "switch_stress_peak_rel": _rel(float(sn[latest.j_peak]), float(sn0[earlier.j_peak])),
        "switch_band_mean_normal_stress_rel": _rel(latest.band, earlier.band),
    }
