"""The numbers of ``foam-bulk report``: a read case's loads beside their references.

:func:`build_report` takes a case read by :func:`foam_bulk.post.reader.read_case`, computes
its loads (:mod:`foam_bulk.post.loads`) and the references (:mod:`foam_bulk.post.references`)
and assembles them as a typed :class:`~foam_bulk.post.numbers.ReportNumbers` (report.json)
with the verdict (:mod:`foam_bulk.post.verdict`). For a run that did not converge, the
loads of an earlier write are compared with the last (:data:`STATIONARY_CHANGE`), which
tells a residual floor with stresses that no longer move from a run still on its way.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from foam_bulk._util import write_json_atomic
from foam_bulk.case.geometry import SiloGeometry
from foam_bulk.case.scene import default_value
from foam_bulk.errors import ReportError
from foam_bulk.model import en1991
from foam_bulk.model.beverloo import Beverloo
from foam_bulk.model.janssen import GRAVITY, WallLaw, shaft_stress, shaft_stress_profile
from foam_bulk.post.flow_pattern import FlowPattern, JenikeFlow, flow_numbers
from foam_bulk.post.gravity_discharge import discharge_keys
from foam_bulk.post.hopper import HopperReport
from foam_bulk.post.hopper_report import hopper_and_flow
from foam_bulk.post.loads import (
    STATIONARY_CHANGE,
    STATIONARY_MIN_STEPS,
    SWITCH_ZONE_DIAMETERS,
    Bands,
    BottomFaces,
    Loads,
    WallFaces,
    argmax_finite,
    band_mean,
    cell_stresses,
    flux_factor,
    interp_at,
    loads_of,
    non_finite_counts,
    section_bands,
    switch_zone_top,
    wall_face_stresses,
    wall_profile,
    write_change,
)
from foam_bulk.post.notes import cells_per_length, diverged_at, model_notes, read_notes
from foam_bulk.post.numbers import (
    SCHEMA,
    ReportNumbers,
    WriteChange,
)
from foam_bulk.post.profiles import profiles
from foam_bulk.post.reader import CaseData, Fields, Residuals, read_case, solver_step
from foam_bulk.post.references import (
    Options,
    References,
    beverloo_numbers,
    bulk_density,
    drucker_prager,
    en1991_numbers,
    janssen_numbers,
    references,
    silo_geometry,
)
from foam_bulk.post.series import series_numbers
from foam_bulk.post.verdict import change_label, verdict

__all__ = [
    "SCHEMA",
    "STATIONARY_CHANGE",
    "STATIONARY_MIN_STEPS",
    "SWITCH_ZONE_DIAMETERS",
    "CaseData",
    "Options",
    "Report",
    "Residuals",
    "band_mean",
    "build_report",
    "change_label",
    "read_case",
    "save_json",
    "switch_zone_top",
]

Array = NDArray[np.float64]


@dataclass
class Report:
    """Everything the report shows: the numbers (report.json) and what they came from."""

    data: CaseData
    silo: SiloGeometry
    rho_b: float
    wall_faces: WallFaces  # per wall face (shaft and hopper)
    bottom_faces: BottomFaces  # flat bottom faces (empty with a hopper)
    bands: Bands  # section averages per height band
    refs: References
    numbers: ReportNumbers
    hopper: HopperReport | None = None  # EN 1991-4 section 6 and the hopper's means
    flow: FlowPattern | None = None  # mass or funnel flow, from the velocity field
    jenike: JenikeFlow | None = None  # Jenike's mass-flow limit

    @property
    def janssen_wall(self) -> WallLaw | None:
        return self.refs.law

    @property
    def en_params(self) -> en1991.En1991Parameters | None:
        return self.refs.en

    @property
    def beverloo(self) -> Beverloo:
        return self.refs.beverloo

    @property
    def residuals(self) -> Residuals | None:
        return self.data.residuals

    @property
    def notes(self) -> list[str]:
        return self.numbers.notes

    @property
    def verdict(self) -> list[str]:
        return self.numbers.verdict

    @property
    def transition_height_m(self) -> float:
        return self.silo.hopper_height if not self.silo.flat_bottom else 0.0

    @property
    def switch_zone_m(self) -> tuple[float, float]:
        """Heights of the switch zone's bottom (the transition) and top [m]."""
        return self.transition_height_m, switch_zone_top(self.silo)

    def en1991_loads(self, depth_m: Array) -> en1991.ShaftLoads | None:
        return _en1991_loads(self.refs, self.rho_b, self.silo, depth_m)

    def model_janssen(self, depth_m: Array) -> Array | None:
        return _model_janssen(self.refs, self.rho_b, self.silo, depth_m)

    def as_json(self) -> dict[str, Any]:
        return self.numbers.as_json()


def _en1991_loads(refs: References, rho_b: float, silo: SiloGeometry, depth_m: Array
                  ) -> en1991.ShaftLoads | None:
    if refs.en is None:
        return None
    return en1991.shaft_loads(depth_m, rho_b * GRAVITY, refs.en, silo.hydraulic_ratio)


def _model_janssen(refs: References, rho_b: float, silo: SiloGeometry, depth_m: Array
                   ) -> Array | None:
    if refs.law is None:
        return None
    return shaft_stress_profile(depth_m, rho_b, silo.hydraulic_ratio, refs.law)


def _loads(data: CaseData, silo: SiloGeometry, wall: WallFaces, bands: Bands) -> Loads:
    loads = loads_of(silo, wall, bands)
    if loads is None:
        z_t = silo.hopper_height if not silo.flat_bottom else 0.0
        msg = f"{data.case}: no cell layer above the transition at z = {z_t:.4g} m"
        raise ReportError(msg)
    return loads


def _shaft(silo: SiloGeometry, bands: Bands, loads: Loads, law: WallLaw | None,
           rho_b: float) -> dict[str, Any]:
    """The shaft's largest section-averaged vertical stress against Janssen, also above the
    switch zone (where the hopper no longer disturbs the Janssen state, against Janssen at
    that depth)."""
    z_t = silo.hopper_height if not silo.flat_bottom else 0.0
    h_s = silo.shaft_height if not silo.flat_bottom else silo.height
    a_u = silo.hydraulic_ratio
    mc_max = shaft_stress(h_s, rho_b, a_u, law) if law is not None else None
    in_shaft = bands.z_min >= z_t - 1e-9
    above = in_shaft & (bands.z_min >= switch_zone_top(silo) - 1e-9)
    i_above = int(np.argmax(np.where(above, bands.vertical_stress_Pa, -np.inf)))
    max_above = float(bands.vertical_stress_Pa[i_above]) if above.any() else None
    mc_above = None
    if max_above is not None and law is not None:
        mc_above = shaft_stress(h_s - float(bands.height_m[i_above]) + z_t, rho_b, a_u, law)
    weight = rho_b * GRAVITY * h_s  # the shaft's weight over its cross section
    return {
        "shaft_height_m": h_s,
        "transition_height_m": z_t,
        "switch_zone_top_m": switch_zone_top(silo),
        "max_shaft_vertical_stress_Pa": loads.max_shaft,
        "max_shaft_vertical_stress_height_m": float(bands.height_m[loads.i_max])
        if math.isfinite(loads.max_shaft) else math.nan,
        "janssen_model_consistent_max_vertical_stress_Pa": mc_max,
        "ratio_to_janssen": loads.max_shaft / mc_max if mc_max else None,
        "max_shaft_vertical_stress_above_switch_Pa": max_above,
        "max_shaft_vertical_stress_above_switch_height_m": float(bands.height_m[i_above])
        if max_above is not None else None,
        "ratio_to_janssen_above_switch": max_above / mc_above
        if max_above is not None and mc_above else None,
        "wall_carried_weight_fraction": 1.0 - loads.max_shaft / weight,
        "janssen_wall_carried_weight_fraction": None if mc_max is None
        else 1.0 - mc_max / weight,
    }


def _finite_max(values: Array) -> float:
    finite = values[np.isfinite(values)]
    return float(finite.max()) if finite.size else math.nan


def _wall(wall: WallFaces, loads: Loads, law: WallLaw | None, z_t: float) -> dict[str, Any]:
    """The wall's loads: at the transition, the switch peak and band, the largest; how
    far the shaft's wall is from yield (tau_w over the wall law at the simulated sigma_n).
    Faces with non-finite stresses (a diverged run) are passed over."""
    zw, sn, tw = wall.height_m, wall.normal_stress_Pa, wall.shear_stress_Pa
    j, k_max = loads.j_peak, argmax_finite(sn)
    mobilised = None
    shaft = wall.part == "shaft"
    if law is not None and shaft.any():
        strength = law.cohesion + law.slope * np.maximum(sn[shaft], 0.0)
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            ratio = tw[shaft] / np.maximum(strength, 1e-300)
        ratio = ratio[np.isfinite(ratio)]
        mobilised = float(np.median(ratio)) if ratio.size else math.nan
    return {
        "transition_wall_normal_stress_Pa": interp_at(zw, sn, z_t),
        "switch_stress_peak_Pa": float(sn[j]),
        "switch_stress_peak_height_m": float(zw[j]) if math.isfinite(sn[j]) else math.nan,
        "switch_band_mean_normal_stress_Pa": loads.band if math.isfinite(loads.band) else None,
        "max_wall_normal_stress_Pa": math.nan if k_max is None else float(sn[k_max]),
        "max_wall_normal_stress_height_m": math.nan if k_max is None else float(zw[k_max]),
        "max_wall_shear_stress_Pa": _finite_max(tw),
        "shaft_wall_friction_mobilised": mobilised,
    }


def _discharge(data: CaseData, silo: SiloGeometry, rho_b: float, refs: References
               ) -> dict[str, Any]:
    factor, unit = flux_factor(data.fields.cells.points, silo.shape)
    out_rate = data.outlet_flux_m3_s * factor * rho_b
    in_rate = data.top_flux_m3_s * factor * rho_b
    return {
        "outlet": str(data.value("outlet", "type", default_value("outlet.type"))),
        "mass_flow_rate_kg_s": out_rate if unit == "kg/s" else None,
        "mass_flow_rate_kg_m_s": out_rate if unit != "kg/s" else None,
        "inflow_rate_kg_s": in_rate if unit == "kg/s" else None,
        "beverloo_mass_flow_rate_kg_s": refs.beverloo.mass_flow_rate_kg_s,
        "beverloo": beverloo_numbers(refs.beverloo, silo),
    }


def _write_loads(fields: Fields, silo: SiloGeometry, rho_b: float
                 ) -> tuple[WallFaces, BottomFaces, Bands]:
    z_t = silo.hopper_height if not silo.flat_bottom else 0.0
    wall, bottom = wall_profile(fields.wall_arrays, rho_b, z_t)
    sigma = cell_stresses(fields.cells, rho_b).sigma_zz_Pa
    return wall, bottom, section_bands(fields.cells, rho_b, sigma)


def _change(data: CaseData, silo: SiloGeometry, rho_b: float, latest: Loads,
            wall: WallFaces) -> WriteChange | None:
    """How much the loads changed from the earlier write (None: none, or another mesh)."""
    if data.previous is None:
        return None
    with np.errstate(over="ignore", invalid="ignore"):
        wall0, _bottom, bands0 = _write_loads(data.previous, silo, rho_b)
        loads0 = _loads(data, silo, wall0, bands0)
        changes = write_change(latest, wall.normal_stress_Pa, loads0, wall0.normal_stress_Pa)
    if changes is None:
        return None
    known = [abs(v) for v in changes.values() if v is not None]
    interval = data.time - data.previous.time
    step, min_steps = solver_step(data)
    steps = round(interval / step)
    return WriteChange(
        previous_time=data.previous.time, interval=interval, steps=steps, **changes,
        stationary=bool(known) and steps >= min_steps
        and all(math.isfinite(v) and v <= STATIONARY_CHANGE for v in known),
        threshold=STATIONARY_CHANGE, min_steps=min_steps)


def _attach_fields(data: CaseData, rho_b: float) -> None:
    """The cells' vertical stress, rho_b p and speed, the wall faces' sigma_n and tau_w
    [Pa], for the rendering and the export."""
    stresses = cell_stresses(data.fields.cells, rho_b)
    grid = data.internal
    grid.cell_data["sigma_zz_Pa"] = stresses.sigma_zz_Pa
    grid.cell_data["p_Pa"] = stresses.p_Pa
    grid.cell_data["U_magnitude_m_s"] = stresses.speed_m_s
    _centres, _n, sigma_n, tau = wall_face_stresses(data.fields.wall_arrays, rho_b)
    data.wall.cell_data["sigma_n_Pa"] = sigma_n
    data.wall.cell_data["tau_w_Pa"] = tau


def _run_numbers(data: CaseData) -> dict[str, Any]:
    run = data.run
    return {"case": str(data.case), "time": data.time,
            "last_written_time": data.last_written_time,
            "converged": data.converged_write(), "status": run.get("status"),
            "run_reason": run.get("reason"), "run_record": data.run_source,
            "iterations": run.get("iterations"), "diverged_at_iteration": diverged_at(run),
            "cells": int(data.internal.n_cells),
            "non_finite_values": non_finite_counts(data.fields.cells, data.fields.wall_arrays),
            "wall_time_s": run.get("wall_time_s")}


def build_report(data: CaseData, options: Options | None = None,
                 series: list[Path] | None = None) -> Report:
    """All numbers and profiles of a read case; the switch band's Richardson across
    ``series`` (the same scene on other meshes), else across CASE/sequence's levels."""
    options = options or Options()
    silo, rho_b, dp = silo_geometry(data), bulk_density(data), drucker_prager(data)
    z_t = silo.hopper_height if not silo.flat_bottom else 0.0
    with np.errstate(over="ignore", invalid="ignore"):  # a diverged run's huge fields
        wall_faces, bottom_faces, bands = _write_loads(data.fields, silo, rho_b)
        _attach_fields(data, rho_b)
    run = _run_numbers(data)
    notes = [*data.notes, *read_notes(data, run["non_finite_values"]), *bands.notes,
             *model_notes(data, silo)]
    refs = references(data, silo, rho_b, dp, options, notes)
    loads = _loads(data, silo, wall_faces, bands)
    h_s = silo.shaft_height if not silo.flat_bottom else silo.height
    en = None if refs.en is None else en1991_numbers(refs.en, rho_b, silo, h_s)
    if en is not None and en.slenderness != "slender":
        notes.append(f"the silo is {en.slenderness} by EN 1991-4 1.5; "
                     "the slender-silo formulas 5.1-5.6 are drawn")
    hop, flow, jen = hopper_and_flow(data, silo, rho_b, dp, refs, en, bands, wall_faces)
    notes += flow.notes + ([jen.note] if jen.note else [])
    data.internal.cell_data["speed_ratio"] = flow.cell_ratio  # the stagnant zone's cells
    numbers = ReportNumbers(
        **run, bulk_density_kg_m3=rho_b,
        **_shaft(silo, bands, loads, refs.law, rho_b),
        janssen_en1991_max_vertical_stress_Pa=None if en is None else en.at_transition.p_vf_Pa,
        **_wall(wall_faces, loads, refs.law, z_t),
        cells_per_length_scale=cells_per_length(data, silo),
        change_since_previous_write=None if run["converged"]
        else _change(data, silo, rho_b, loads, wall_faces),
        **_discharge(data, silo, rho_b, refs),
        janssen_model_consistent=janssen_numbers(refs, rho_b, silo.hydraulic_ratio),
        en1991=en, en1991_hopper=hop.record, hopper_mean_normal_stress_Pa=hop.mean_Pa,
        hopper_mean_normal_ratio_to_en1991_model=hop.ratio,
        hopper_mean_heights_m=hop.heights_m, **flow_numbers(flow, jen), notes=notes)
    dis, dis_notes = discharge_keys(data, silo.shape, rho_b, refs.beverloo.mass_flow_rate_kg_s)
    numbers = replace(numbers, **dis, notes=[*numbers.notes, *dis_notes])
    rep = Report(data, silo, rho_b, wall_faces, bottom_faces, bands, refs, numbers, hop,
                 flow, jen)
    rep.numbers = replace(numbers, profiles=profiles(rep))
    across, more = series_numbers(data, series)
    rep.numbers = replace(rep.numbers, **across, notes=[*rep.numbers.notes, *more])
    rep.numbers = replace(rep.numbers, verdict=verdict(rep.numbers, silo, data.solver()))
    return rep


def save_json(rep: Report, path: Path) -> None:
    """Write report.json (atomically)."""
    write_json_atomic(path, rep.as_json())
