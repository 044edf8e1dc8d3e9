"""The profiles of report.json (``profiles``): per wall face, per cell layer, per face of a
flat bottom; the conventions of :mod:`foam_bulk.post.numbers`."""

# ruff: noqa: RUF009  (record.key is dataclasses.field with the unit and description)
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from foam_bulk.post.record import Record, key

__all__ = ["BottomProfile", "Profiles", "SectionProfile", "WallProfile"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class WallProfile(Record):
    """Per face of the side wall (shaft and hopper), ascending in height."""

    height_m: Array = key("m", "the face's height z above the outlet")
    radius_m: Array = key("m", "the face's distance from the axis")
    part: list[str] = key("", "shaft or hopper")
    normal_stress_Pa: Array = key("Pa", "sigma_n = rho_b (p - n.s) (a filling report: the wall "
                                  "condition's sigmaN)")
    shear_stress_Pa: Array = key("Pa", "tau_w = rho_b s.t (> 0: the solid drags the wall down; "
                                 "filling: the wall's traction on the solid, upward)")
    janssen_model_consistent_normal_Pa: Array | None = key(
        "Pa", "model-consistent Janssen sigma_n in the shaft (discharge: K = 1, sigma; filling: "
        "K = lambda, K sigma_v; null in the hopper)", omit_none=True)
    janssen_model_consistent_shear_Pa: Array | None = key(
        "Pa", "its wall shear stress c_w + k sigma", omit_none=True)
    en1991_p_hf_Pa: Array | None = key("Pa", "EN 1991-4 filling p_hf", omit_none=True)
    en1991_p_he_Pa: Array | None = key("Pa", "EN 1991-4 discharge p_he", omit_none=True)
    en1991_p_wf_Pa: Array | None = key("Pa", "EN 1991-4 filling p_wf", omit_none=True)
    en1991_p_we_Pa: Array | None = key("Pa", "EN 1991-4 discharge p_we", omit_none=True)
    en1991_p_nf_Pa: Array | None = key(
        "Pa", "EN 1991-4 hopper filling p_nf (6.3.2; null on shaft faces)", omit_none=True,
        default=None)
    en1991_p_ne_Pa: Array | None = key(
        "Pa", "EN 1991-4 hopper discharge p_ne (6.3.3; null on shaft faces)", omit_none=True,
        default=None)
    hopper_en1991_model_p_ne_Pa: Array | None = key(
        "Pa", "p_ne with the simulated solid, wall and p_vft (en1991_hopper.model; null on "
        "shaft faces)", omit_none=True, default=None)
    hopper_en1991_model_p_nf_Pa: Array | None = key(
        "Pa", "a filling report: p_nf with the simulated solid, wall and p_vft "
        "(en1991_hopper.model; null on shaft faces)", omit_none=True, default=None)
    slide_ratio: Array | None = key(
        "-", "the face's speed (friction wall: its slip; no-slip: its cell's) over its "
        "section's mean downward velocity", omit_none=True, default=None)


@dataclass(frozen=True)
class SectionProfile(Record):
    """Per layer of cells (a height band), ascending in height."""

    height_m: Array = key("m", "the band's middle height z above the outlet")
    depth_m: Array = key("m", "its depth below the top of the fill (silo height - z)")
    band_bottom_m: Array = key("m", "the band's lowest z")
    band_top_m: Array = key("m", "the band's highest z")
    vertical_stress_Pa: Array = key("Pa", "volume-weighted mean of rho_b (p - 2 nu dUz/dz) "
                                    "(a filling report: of -sigma_zz)")
    pressure_Pa: Array = key("Pa", "volume-weighted mean of rho_b p (filling: of p)")
    janssen_model_consistent_Pa: Array | None = key(
        "Pa", "model-consistent Janssen in the shaft (null in the hopper)", omit_none=True)
    en1991_p_vf_Pa: Array | None = key("Pa", "EN 1991-4 p_vf in the shaft", omit_none=True)


@dataclass(frozen=True)
class BottomProfile(Record):
    """Per face of a flat bottom, ascending in radius."""

    radius_m: Array = key("m", "the face's distance from the axis")
    normal_stress_Pa: Array = key("Pa", "sigma_n on the bottom")
    shear_stress_Pa: Array = key("Pa", "tau_w on the bottom (> 0: outwards)")
    en1991_p_vft_Pa: Array | None = key(
        "Pa", "EN 1991-4 (6.2) p_vft = C_b p_vf on the flat bottom", omit_none=True,
        default=None)
    slide_ratio: Array | None = key(
        "-", "the face's speed over its section's mean downward velocity", omit_none=True,
        default=None)


@dataclass(frozen=True)
class Profiles(Record):
    """The profiles behind the headline numbers."""

    wall: WallProfile = key("", "per wall face")
    section: SectionProfile = key("", "per cell layer")
    bottom: BottomProfile | None = key("", "a flat bottom's faces", omit_none=True)
