"""The numbers of ``foam-bulk report`` for a filling case: the silo at rest beside Janssen
with K = lambda and EN 1991-4's filling loads.

:func:`build_filling_report` takes a case read by
:func:`foam_bulk.post.filling_read.read_filling` and assembles the same
:class:`~foam_bulk.post.report.Report` as a discharge's (report.json's keys, load_case
"filling"), with the references of the bed at rest:

- Janssen with K = lambda (the lambda-meter's ratio at rest, eq 9) on the case's Coulomb
  wall tau_w = a_w + mu_w sigma_n (:func:`foam_bulk.model.janssen.filling_wall_law`): the
  section-mean vertical stress, the wall normal stress K sigma_v and the wall shear;
- the lateral pressure ratio: the wall normal stress over the section-mean vertical stress
  at the same height, the median over the shaft one diameter away from either end;
- EN 1991-4 with K_m = 1.1 lambda (Annex C: K = 1.1 K_o) where the scene gives no K, and
  its hopper filling loads p_nf (section 6, :func:`foam_bulk.model.en1991_hopper
  .hopper_loads`) from EN's characteristic p_vf at the transition and, model-consistent,
  from the simulation's own (K = lambda, the wall's mu).
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from foam_bulk.case.geometry import SiloGeometry
from foam_bulk.errors import ReportError, SceneError
from foam_bulk.model import en1991
from foam_bulk.model.beverloo import beverloo
from foam_bulk.model.janssen import GRAVITY, WallLaw, filling_wall_law, shaft_stress
from foam_bulk.model.material import phi_i_of_tan_phi_beta
from foam_bulk.post.filling_read import FillingFields
from foam_bulk.post.filling_text import filling_verdict
from foam_bulk.post.hopper import hopper_report
from foam_bulk.post.loads import (
    Bands,
    WallFaces,
    section_bands,
    wall_face_stresses,
    wall_profile,
)
from foam_bulk.post.notes import read_notes
from foam_bulk.post.numbers import (
    JanssenNumbers,
    Profiles,
    ReportNumbers,
    SectionProfile,
    WallProfile,
)
from foam_bulk.post.reader import CaseData
from foam_bulk.post.references import (
    Options,
    References,
    beverloo_numbers,
    bulk_density,
    check_options,
    drucker_prager,
    en1991_numbers,
    silo_geometry,
)
from foam_bulk.post.report import Report, _loads, _run_numbers, _shaft, _wall

__all__ = ["ANNEX_C_FACTOR", "build_filling_report", "filling_profiles", "lateral_ratio",
           "rest_ratio"]

Array = NDArray[np.float64]

#: EN 1991-4 Annex C (C.1): the lateral pressure ratio from K_o, K = 1.1 K_o
ANNEX_C_FACTOR = 1.1


def rest_ratio(data: CaseData) -> float:
    """lambda of the case's material (scene.json), the lateral ratio at rest (eq 9)."""
    comp = data.scene.get("material", {}).get("compaction") or {}
    lam = comp.get("lambda", data.scene.get("janssen", {}).get("K"))
    if lam is None or not 0 < float(lam) < 1:
        msg = (f"{data.case}/scene.json: material.compaction.lambda = {lam!r}: expected the "
               "lambda-meter's ratio in (0, 1) (make-case --load-case filling records it)")
        raise ReportError(msg)
    return float(lam)


def lateral_ratio(silo: SiloGeometry, wall: WallFaces, bands: Bands) -> float | None:
    """The median over the shaft's wall faces one diameter away from either end of the wall
    normal stress over the section-mean vertical stress at their height (None: no such
    face)."""
    z_t = silo.hopper_height if not silo.flat_bottom else 0.0
    zw, sn = wall.height_m, wall.normal_stress_Pa
    band = (wall.part == "shaft") & (zw > z_t + silo.diameter) & (zw < silo.height - silo.diameter)
    if not band.any():
        return None
    sv = np.interp(zw[band], bands.height_m, bands.vertical_stress_Pa)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = sn[band] / sv
    ratio = ratio[np.isfinite(ratio)]
    return float(np.median(ratio)) if ratio.size else None


def _en1991(data: CaseData, options: Options, dp: dict[str, float], lam: float,
            mu_wall: float | None) -> en1991.En1991Parameters:
    """EN 1991-4's parameters with K_m = 1.1 lambda (Annex C) unless K is given."""
    material = options.en1991_material or data.value("wall", "en1991_material")
    wall_class = options.wall_class or data.value("wall", "wall_class", "D2")
    k = options.en1991_K if options.en1991_K is not None else data.value("wall", "en1991_K")
    mu = options.en1991_mu if options.en1991_mu is not None else data.value("wall", "en1991_mu")
    from_wall = mu is None and material is None and mu_wall is not None
    phi_i = math.degrees(phi_i_of_tan_phi_beta(dp["tan_phi_beta"]))
    try:
        params = en1991.en1991_parameters(
            material, str(wall_class), K=ANNEX_C_FACTOR * lam if k is None else float(k),
            mu=mu_wall if from_wall else (None if mu is None else float(mu)), phi_i_deg=phi_i)
    except (SceneError, TypeError, ValueError) as exc:
        raise ReportError(str(exc)) from None
    if k is None:
        params.sources["K_m"] = (f"EN 1991-4 Annex C (C.1): K = 1.1 K_o with K_o = lambda = "
                                 f"{lam:.4g}, the material's lambda-meter (eq 9)")
    if from_wall:
        params.sources["mu_m"] = "the simulated Coulomb wall's mu (0/D)"
    return params


def _janssen(lam: float, law: WallLaw, rho_b: float, a_u: float) -> JanssenNumbers:
    return JanssenNumbers(
        K=lam, wall_cohesion_Pa=law.cohesion, wall_slope=law.slope / lam, hydraulic_ratio_m=a_u,
        asymptote_Pa=(rho_b * GRAVITY * a_u - law.cohesion) / law.slope if law.slope > 0
        else None, wall_type="friction", state="rest",
        law="tau_w = adhesion + mu_w sigma_n, sigma_n = K sigma_v with K = lambda (the bed at "
            "rest); asymptote_Pa is sigma_v's")


def _filling_keys(silo: SiloGeometry, wall: WallFaces, bands: Bands, lam: float, law: WallLaw,
                  rho_b: float) -> dict[str, Any]:
    shaft = wall.part == "shaft"
    sn = np.where(shaft, wall.normal_stress_Pa, -np.inf)
    k = int(np.argmax(sn)) if shaft.any() else None
    h_s = silo.shaft_height if not silo.flat_bottom else silo.height
    return {
        "load_case": "filling",
        "max_shaft_wall_normal_stress_Pa": None if k is None else float(sn[k]),
        "max_shaft_wall_normal_stress_height_m": None if k is None else float(wall.height_m[k]),
        "shaft_lateral_pressure_ratio": lateral_ratio(silo, wall, bands),
        "janssen_filling_K": lam,
        "janssen_filling_max_wall_normal_stress_Pa":
            lam * shaft_stress(h_s, rho_b, silo.hydraulic_ratio, law),
    }


def build_filling_report(data: CaseData, extra: FillingFields,
                         options: Options | None = None) -> Report:
    """All numbers and profiles of a read filling case."""
    options = options or Options()
    check_options(options)
    silo, rho_b, dp = silo_geometry(data), bulk_density(data), drucker_prager(data)
    z_t = silo.hopper_height if not silo.flat_bottom else 0.0
    lam, wall = rest_ratio(data), data.wall_condition
    mu = wall.mu if wall.mu is not None else 0.0
    law = filling_wall_law(mu, wall.adhesion_Pa, lam)
    with np.errstate(over="ignore", invalid="ignore"):
        wall_faces, bottom = wall_profile(data.fields.wall_arrays, 1.0, z_t)
        data.wall.cell_data["tau_w_Pa"] = wall_face_stresses(data.fields.wall_arrays, 1.0)[3]
        bands = replace(section_bands(data.fields.cells, 1.0, extra.vertical_stress_Pa),
                        notes=[])
    run = _run_numbers(data)
    notes = [*data.notes, *read_notes(data, run["non_finite_values"])]
    en = _en1991(data, options, dp, lam, wall.mu)
    bev = beverloo(rho_b, silo.outlet_diameter, None, shape=silo.shape,
                   flat_bottom=silo.flat_bottom, cohesion_Pa=dp["d0"])
    refs = References(law, "friction", "rest", en, bev)
    loads = _loads(data, silo, wall_faces, bands)
    h_s = silo.shaft_height if not silo.flat_bottom else silo.height
    en_n = en1991_numbers(en, rho_b, silo, h_s)
    phi_i = math.degrees(phi_i_of_tan_phi_beta(dp["tan_phi_beta"]))
    hop = hopper_report(en, en_n.at_transition.p_vf_Pa, silo, rho_b, phi_i,
                        WallLaw(wall.adhesion_Pa, mu), bands, wall_faces, rest_K=lam)
    en_n = replace(en_n, hopper="EN 1991-4 section 6 on filling: en1991_hopper, "
                   "profiles.wall.en1991_p_nf_Pa" if hop.model else "no hopper")
    numbers = ReportNumbers(
        **run, bulk_density_kg_m3=rho_b, **_shaft(silo, bands, loads, law, rho_b),
        janssen_en1991_max_vertical_stress_Pa=en_n.at_transition.p_vf_Pa,
        **_wall(wall_faces, loads, WallLaw(wall.adhesion_Pa, mu), z_t),
        cells_per_length_scale=None, change_since_previous_write=None, outlet="closed",
        mass_flow_rate_kg_s=None, mass_flow_rate_kg_m_s=None, inflow_rate_kg_s=None,
        beverloo_mass_flow_rate_kg_s=None, beverloo=beverloo_numbers(bev, silo),
        janssen_model_consistent=_janssen(lam, law, rho_b, silo.hydraulic_ratio),
        en1991=en_n, en1991_hopper=hop.record, notes=notes,
        **_filling_keys(silo, wall_faces, bands, lam, law, rho_b))
    rep = Report(data, silo, rho_b, wall_faces, bottom, bands, refs, numbers, hopper=hop)
    rep.numbers = replace(numbers, profiles=filling_profiles(rep))
    rep.numbers = replace(rep.numbers, verdict=filling_verdict(rep.numbers, silo, extra))
    return rep


def _in(where: NDArray[np.bool_], arr: Array | None) -> Array | None:
    return None if arr is None else np.where(where, arr, np.nan)


def filling_profiles(rep: Report) -> Profiles:
    """Per wall face and per cell layer, with Janssen (K = lambda) and EN 1991-4 there."""
    wf, bands, silo, n = rep.wall_faces, rep.bands, rep.silo, rep.numbers
    shaft, lam, law = wf.part == "shaft", n.janssen_filling_K or 1.0, rep.janssen_wall
    depth_w = silo.height - wf.height_m
    sv_w, en_w = rep.model_janssen(depth_w), rep.en1991_loads(depth_w)
    hop = rep.hopper
    wall = WallProfile(
        height_m=wf.height_m, radius_m=wf.radius_m, part=list(wf.part),
        normal_stress_Pa=wf.normal_stress_Pa, shear_stress_Pa=wf.shear_stress_Pa,
        janssen_model_consistent_normal_Pa=None if sv_w is None else _in(shaft, lam * sv_w),
        janssen_model_consistent_shear_Pa=None if sv_w is None or law is None
        else _in(shaft, law.cohesion + law.slope * sv_w),
        **{f"en1991_{k}_Pa": None if en_w is None else _in(shaft, getattr(en_w, k))
           for k in ("p_hf", "p_he", "p_wf", "p_we")},
        en1991_p_nf_Pa=None if hop is None else hop.p_nf_Pa,
        hopper_en1991_model_p_nf_Pa=None if hop is None else hop.model_p_nf_Pa)
    depth_b = silo.height - bands.height_m
    layer = bands.z_min >= rep.transition_height_m - 1e-9
    en_b = rep.en1991_loads(depth_b)
    section = SectionProfile(
        height_m=bands.height_m, depth_m=depth_b, band_bottom_m=bands.z_min,
        band_top_m=bands.z_max, vertical_stress_Pa=bands.vertical_stress_Pa,
        pressure_Pa=bands.pressure_Pa,
        janssen_model_consistent_Pa=_in(layer, rep.model_janssen(depth_b)),
        en1991_p_vf_Pa=None if en_b is None else _in(layer, en_b.p_vf))
    return Profiles(wall, section, None)
