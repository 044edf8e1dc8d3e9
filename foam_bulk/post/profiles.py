"""report.json's profiles: per wall face and per cell layer, with the shaft's references."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from foam_bulk.post.numbers import BottomProfile, Profiles, SectionProfile, WallProfile

if TYPE_CHECKING:
    from foam_bulk.post.report import Report

__all__ = ["profiles"]

Array = NDArray[np.float64]


def profiles(rep: Report) -> Profiles:
    """Per wall face and per cell layer, with the reference curves of the shaft there."""
    wf, bands, silo = rep.wall_faces, rep.bands, rep.silo
    shaft = wf.part == "shaft"
    depth_w = silo.height - wf.height_m
    mj_w, en_w = rep.model_janssen(depth_w), rep.en1991_loads(depth_w)
    law = rep.janssen_wall

    def in_shaft(where: NDArray[np.bool_], arr: Array | None) -> Array | None:
        return None if arr is None else np.where(where, arr, np.nan)

    wall = WallProfile(
        height_m=wf.height_m, radius_m=wf.radius_m, part=list(wf.part),
        normal_stress_Pa=wf.normal_stress_Pa, shear_stress_Pa=wf.shear_stress_Pa,
        janssen_model_consistent_normal_Pa=in_shaft(shaft, mj_w),
        janssen_model_consistent_shear_Pa=None if mj_w is None or law is None
        else in_shaft(shaft, law.cohesion + law.slope * mj_w),
        **{f"en1991_{k}_Pa": None if en_w is None else in_shaft(shaft, getattr(en_w, k))
           for k in ("p_hf", "p_he", "p_wf", "p_we")},
        **_hopper_profiles(rep))
    depth_b = silo.height - bands.height_m
    layer = bands.z_min >= rep.transition_height_m - 1e-9
    en_b = rep.en1991_loads(depth_b)
    section = SectionProfile(
        height_m=bands.height_m, depth_m=depth_b, band_bottom_m=bands.z_min,
        band_top_m=bands.z_max, vertical_stress_Pa=bands.vertical_stress_Pa,
        pressure_Pa=bands.pressure_Pa,
        janssen_model_consistent_Pa=in_shaft(layer, rep.model_janssen(depth_b)),
        en1991_p_vf_Pa=None if en_b is None else in_shaft(layer, en_b.p_vf))
    b = rep.bottom_faces
    bottom = BottomProfile(b.radius_m, b.normal_stress_Pa, b.shear_stress_Pa,
                           **_bottom_profiles(rep)) if len(b.radius_m) else None
    return Profiles(wall, section, bottom)


def _slide(rep: Report, index: NDArray[np.int64]) -> Array | None:
    """The faces' speed over their section's mean (None: no flow pattern)."""
    flow = rep.flow
    if flow is None or len(flow.face_ratio) == 0 or not np.isfinite(flow.face_ratio).any():
        return None
    return np.asarray(flow.face_ratio[index], dtype=float)


def _hopper_profiles(rep: Report) -> dict[str, Array | None]:
    """EN 1991-4's hopper loads per wall face (NaN on the shaft) and the slide ratio."""
    hop = rep.hopper
    return {
        "en1991_p_nf_Pa": None if hop is None else hop.p_nf_Pa,
        "en1991_p_ne_Pa": None if hop is None else hop.p_ne_Pa,
        "hopper_en1991_model_p_ne_Pa": None if hop is None else hop.model_p_ne_Pa,
        "slide_ratio": _slide(rep, rep.wall_faces.index),
    }


def _bottom_profiles(rep: Report) -> dict[str, Array | None]:
    """A flat bottom's EN 1991-4 p_vft (6.2) and slide ratio."""
    rec = None if rep.hopper is None else rep.hopper.record
    n = len(rep.bottom_faces.radius_m)
    flat = rec is not None and rec.bottom == "flat bottom"
    return {"en1991_p_vft_Pa": np.full(n, rec.p_vft_Pa) if flat and rec is not None else None,
            "slide_ratio": _slide(rep, rep.bottom_faces.index)}
