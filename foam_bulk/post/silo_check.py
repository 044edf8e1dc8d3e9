"""How well a finished silo run agrees with the model-consistent Janssen solution.

Reads ``CASE/report/report.json`` (written by ``foam-bulk report``) and compares the
section-averaged vertical stress of the shaft with the model-consistent Janssen profile
(K = 1, the wall law in use, cohesion included): at the largest value (the report's
``ratio_to_janssen``) and along the shaft away from its ends, where neither the top
surface nor the shaft-hopper transition disturbs the Janssen state. The band left out
at each end is one shaft diameter (hydraulic ratio times 4): the switch at the
transition is a corner of the wall, and its stress peak converges only on meshes that
resolve the nonlocal length well (about 10 cells per l; README), so the plateau leaves it out.

Two runs (meshes, settings) compare through their wall profiles: :func:`wall_profile_change`
gives the relative L2 change of the wall normal and shear stresses over the shaft and over
the hopper outside a band of SWITCH_BAND_DIAMETERS shaft diameters either side of the
transition, and the change of the band's mean normal stress (:func:`switch_band_mean`).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from foam_bulk.errors import ReportError
from foam_bulk.post.loads import SWITCH_ZONE_DIAMETERS, band_mean
from foam_bulk.post.numbers import ReportNumbers, WallProfile

__all__ = [
    "ShaftAgreement",
    "WallProfileChange",
    "shaft_agreement",
    "switch_band_mean",
    "wall_profile_change",
]

#: half-width of the band about the shaft-hopper transition over which the switch stress
#: is averaged, in shaft diameters: a length fixed in metres, so that it converges with the
#: mesh where the peak at the corner does not (the report's switch zone)
SWITCH_BAND_DIAMETERS = SWITCH_ZONE_DIAMETERS


@dataclass(frozen=True)
class ShaftAgreement:
    """Shaft stresses of a run against the model-consistent Janssen solution."""

    converged: bool
    cells: int
    iterations: int
    wall_time_s: float
    max_vertical_stress_Pa: float
    janssen_max_vertical_stress_Pa: float
    ratio_max: float  # largest shaft value over Janssen at the transition
    ratio_above_switch: float | None  # the same above the switch zone, Janssen at its depth
    plateau_worst_deviation: float  # largest |sigma/sigma_J - 1| away from the ends
    plateau_mean_ratio: float  # mean sigma/sigma_J away from the ends
    switch_stress_peak_Pa: float
    switch_stress_band_Pa: float  # mean wall normal stress within SWITCH_BAND of the transition
    #: not converged, but the report found its loads stationary (change_since_previous_write)
    stationary: bool = False


@dataclass(frozen=True)
class WallProfileChange:
    """How much the wall stress profile of a run differs from a reference run.

    Relative L2 differences, ||a - b|| / ||b|| over height, of the wall normal and shear
    stresses, separately for the shaft and the hopper wall outside the switch band
    (SWITCH_BAND_DIAMETERS D either side of the transition), and the change of the mean
    normal stress inside that band.
    """

    shaft_normal: float
    shaft_shear: float
    hopper_normal: float
    hopper_shear: float
    switch_band: float  # (band mean of the run) / (band mean of the reference) - 1


def _read_json(path: Path, hint: str) -> dict[str, Any]:
    try:
        data: dict[str, Any] = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        msg = f"{path}: not found; {hint}"
        raise ReportError(msg) from None
    return data


def _report(case: Path | str) -> ReportNumbers:
    """CASE/report/report.json, typed."""
    path = Path(case) / "report" / "report.json"
    obj = _read_json(path, f"run 'foam-bulk report {case}' first")
    try:
        return ReportNumbers.from_json(obj)
    except ReportError as exc:
        msg = f"{path}: {exc}"
        raise ReportError(msg) from None


def _wall(case: Path | str) -> tuple[WallProfile, float, float]:
    """The report's wall profile, the transition height [m] and the shaft diameter [m]."""
    report = _report(case)
    if report.profiles is None:
        msg = f"{case}/report/report.json: no profiles"
        raise ReportError(msg)
    return report.profiles.wall, report.transition_height_m, _shaft_width(case)


def _shaft_width(case: Path | str) -> float:
    """The shaft's width from scene.json [m]: D = 4 A/U (round), B = 2 A/U (slot)."""
    scene = _read_json(Path(case) / "scene.json", "not a foam-bulk case (no scene.json)")
    plane = scene["values"]["silo"]["shape"]["value"] == "plane"
    return float(scene["janssen"]["hydraulic_ratio_m"]) * (2 if plane else 4)


def _profile(wall: WallProfile, name: str) -> tuple[np.ndarray, np.ndarray]:
    z = np.asarray(wall.height_m, dtype=float)
    v = np.asarray(getattr(wall, name), dtype=float)
    order = np.argsort(z)
    return z[order], v[order]


def _integral(v: np.ndarray, z: np.ndarray) -> float:
    """Trapezoidal integral of v over z (numpy >= 1.24 has no common name for it)."""
    return float(np.sum((v[1:] + v[:-1]) * np.diff(z)) / 2)


def switch_band_mean(case: Path | str) -> float:
    """Mean wall normal stress [Pa] within SWITCH_BAND_DIAMETERS D of the transition."""
    wall, z_t, diameter = _wall(case)
    z, sn = _profile(wall, "normal_stress_Pa")
    half = SWITCH_BAND_DIAMETERS * diameter
    return band_mean(z, sn, z_t - half, z_t + half)


def _l2_change(za: np.ndarray, va: np.ndarray, zb: np.ndarray, vb: np.ndarray,
               lo: float, hi: float) -> float:
    """||a - b|| / ||b|| over [lo, hi] of two piecewise-linear profiles."""
    lo, hi = max(lo, za[0], zb[0]), min(hi, za[-1], zb[-1])
    if not hi > lo:
        return float("nan")  # no such part of the wall (a flat bottom has no hopper)
    grid = np.linspace(lo, hi, 4001)
    a, b = np.interp(grid, za, va), np.interp(grid, zb, vb)
    norm = float(np.sqrt(_integral(b**2, grid)))
    return float(np.sqrt(_integral((a - b) ** 2, grid))) / max(norm, 1e-300)


def wall_profile_change(case: Path | str, reference: Path | str) -> WallProfileChange:
    """The wall stress profile of ``case`` against that of ``reference`` (see the class).

    Both profiles (face values, piecewise linear in height) are compared on one height
    grid, so meshes of any resolution compare.
    """
    wa, z_t, diameter = _wall(case)
    wb, _, _ = _wall(reference)
    half = SWITCH_BAND_DIAMETERS * diameter
    parts = {"shaft": (z_t + half, np.inf), "hopper": (-np.inf, z_t - half)}
    out: dict[str, float] = {}
    for field, name in (("normal_stress_Pa", "normal"), ("shear_stress_Pa", "shear")):
        za, va = _profile(wa, field)
        zb, vb = _profile(wb, field)
        for part, (lo, hi) in parts.items():
            out[f"{part}_{name}"] = _l2_change(za, va, zb, vb, lo, hi)
    band = switch_band_mean(case) / switch_band_mean(reference) - 1.0
    return WallProfileChange(switch_band=band, **out)


def shaft_agreement(case: Path | str) -> ShaftAgreement:
    """Read ``CASE/report/report.json`` and compare the shaft with Janssen."""
    path = Path(case) / "report" / "report.json"
    report = _report(case)
    section = report.profiles.section if report.profiles is not None else None
    janssen = None if section is None else section.janssen_model_consistent_Pa
    j_max = report.janssen_model_consistent_max_vertical_stress_Pa
    ratio_max = report.ratio_to_janssen
    if section is None or janssen is None or j_max is None or ratio_max is None:
        msg = f"{path}: no model-consistent Janssen profile (no wall law): nothing to compare"
        raise ReportError(msg)
    depth, sigma = section.depth_m, section.vertical_stress_Pa
    diameter = _shaft_width(case)
    keep = (depth > diameter) & (depth < report.shaft_height_m - diameter) & (janssen > 0)
    if not np.any(keep):
        msg = f"{path}: the shaft is shorter than two diameters: no Janssen plateau to compare"
        raise ReportError(msg)
    ratio = sigma[keep] / janssen[keep]
    change = report.change_since_previous_write
    return ShaftAgreement(
        converged=report.converged,
        cells=report.cells,
        iterations=int(report.iterations or 0),
        wall_time_s=float(report.wall_time_s or 0.0),
        max_vertical_stress_Pa=report.max_shaft_vertical_stress_Pa,
        janssen_max_vertical_stress_Pa=j_max,
        ratio_max=ratio_max,
        ratio_above_switch=report.ratio_to_janssen_above_switch,
        plateau_worst_deviation=float(np.abs(ratio - 1).max()),
        plateau_mean_ratio=float(ratio.mean()),
        switch_stress_peak_Pa=report.switch_stress_peak_Pa,
        switch_stress_band_Pa=switch_band_mean(case),
        stationary=change is not None and change.stationary,
    )
