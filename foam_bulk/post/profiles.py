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
           for k in ("p_hf", "p_he", "p_wf", "p_we")})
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
    bottom = BottomProfile(b.radius_m, b.normal_stress_Pa, b.shear_stress_Pa) \
        if len(b.radius_m) else None
    return Profiles(wall, section, bottom)
