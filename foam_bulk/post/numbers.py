"""report.json as typed records: :class:`ReportNumbers` and the records it holds.

Every key of report.json is a field here, with its unit and a one-line description
(:func:`foam_bulk.post.record.key`): report.json is :meth:`ReportNumbers.as_json`,
:meth:`ReportNumbers.from_json` reads it back typed, its ``units`` key and
docs/report.md's key table (:mod:`foam_bulk.post.docs`) are made from the fields.

Conventions: stresses in Pa, compressive positive; heights z in m above the outlet (the
mesh's lowest point); depths in m below the top of the fill. A ``float`` field is NaN
where the run gave no finite number (null in JSON); ``float | None`` is None where the
quantity does not apply (no transition, no particle size, a slot silo's kg/s).

A :class:`ReportNumbers` is also a read-only mapping of report.json's keys (but
``schema``) to their values (``numbers["ratio_to_janssen"]``; a record as its JSON object),
for readers that still look keys up by name.
"""

# ruff: noqa: RUF009  (record.key is dataclasses.field with the unit and description)
from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from foam_bulk.post.column_numbers import ColumnNumbers
from foam_bulk.post.loads import STATIONARY_CHANGE, SWITCH_ZONE_DIAMETERS
from foam_bulk.post.record import Record, key

__all__ = [
    "SCHEMA",
    "BeverlooNumbers",
    "BottomProfile",
    "En1991AtTransition",
    "En1991Numbers",
    "JanssenNumbers",
    "LoadCase",
    "LoadCaseComparison",
    "Profiles",
    "ReportNumbers",
    "SectionProfile",
    "WallProfile",
    "WriteChange",
]

SCHEMA = "foam-bulk/report/1"

Array = NDArray[np.float64]


def _pa(doc: str, **kw: Any) -> Any:
    return key("Pa", doc, listed=True, **kw)


def _m(doc: str, **kw: Any) -> Any:
    return key("m", doc, listed=True, **kw)


@dataclass(frozen=True)
class WriteChange(Record):
    """How much the loads of a run that did not converge changed between two writes."""

    previous_time: float = key("iteration or s", "the earlier write compared with")
    interval: float = key("iterations or s", "the latest write's time minus previous_time")
    steps: int = key("-", "iterations (simpleFoam) or time steps (pimpleFoam) between them")
    wall_normal_stress_rel_L2: float | None = key(
        "-", "relative L2 change of the wall normal stress profile")
    max_shaft_vertical_stress_rel: float | None = key(
        "-", "relative change of the shaft's largest section-averaged vertical stress")
    switch_stress_peak_rel: float | None = key("-", "relative change of the switch peak")
    switch_band_mean_normal_stress_rel: float | None = key(
        "-", "relative change of the switch band's mean (null for a flat bottom)")
    stationary: bool = key("-", "every change within threshold over at least min_steps")
    threshold: float = key("-", "the largest change that counts as stationary")
    min_steps: int = key("-", "the fewest steps between the writes that can tell")


@dataclass(frozen=True)
class BeverlooNumbers(Record):
    """Beverloo's discharge rate and whether its conditions hold."""

    C: float = key("-", "Beverloo's discharge coefficient")
    k: float = key("-", "Beverloo's particle-size factor")
    particle_size_m: float | None = key("m", "the particle size d (null: none given)")
    outlet_diameter_m: float = key("m", "the outlet's diameter (a slot's width)")
    valid: bool = key("-", "all of Beverloo's conditions hold")
    notes: list[str] = key("", "each condition that does not hold")


@dataclass(frozen=True)
class JanssenNumbers(Record):
    """The model-consistent Janssen solution (K = 1, the case's wall law)."""

    K: float = key("-", "lateral pressure ratio: 1, the model's normal stress is isotropic")
    wall_cohesion_Pa: float = key("Pa", "c_w of the wall law tau_w = c_w + k sigma_n")
    wall_slope: float = key("-", "k of the wall law")
    hydraulic_ratio_m: float = key("m", "A/U of the shaft")
    asymptote_Pa: float | None = key("Pa", "(rho_b g A/U - c_w)/k, the limit deep down")
    wall_type: str = key("", "noSlip or friction: the wall condition the solver used")
    state: str = key("", "the model's [model] state (critical, density, history)")
    law: str = key("", "the wall law in words")


@dataclass(frozen=True)
class LoadCase(Record):
    """K and mu of one EN 1991-4 load (Table 3.1)."""

    K: float = key("-", "characteristic lateral pressure ratio")
    mu: float = key("-", "characteristic wall friction coefficient")
    description: str = key("", "which extremes of K and mu")


@dataclass(frozen=True)
class En1991AtTransition(Record):
    """EN 1991-4's slender-silo loads at the shaft's bottom (the transition)."""

    p_hf_Pa: float = key("Pa", "filling, wall normal pressure")
    p_he_Pa: float = key("Pa", "discharge, wall normal pressure (C_h p_hf)")
    p_wf_Pa: float = key("Pa", "filling, wall friction traction")
    p_we_Pa: float = key("Pa", "discharge, wall friction traction (C_w p_wf)")
    p_vf_Pa: float = key("Pa", "filling, vertical stress")


@dataclass(frozen=True)
class En1991Numbers(Record):
    """EN 1991-4's parameters, load cases and loads at the transition."""

    material: str | None = key("", "the Annex E solid (null: none named)")
    wall_class: str = key("", "D1, D2 or D3")
    K_m: float = key("-", "mean lateral pressure ratio")
    mu_m: float = key("-", "mean wall friction coefficient")
    a_K: float = key("-", "conversion factor of K")
    a_mu: float = key("-", "conversion factor of mu")
    sources: dict[str, str] = key("", "where each of K_m, mu_m, a_K, a_mu came from")
    load_cases: dict[str, LoadCase] = key("", "wall_normal, wall_friction, vertical")
    C_h: float = key("-", "discharge factor of the normal pressure")
    C_w: float = key("-", "discharge factor of the wall friction")
    unit_weight_N_m3: float = key("N/m3", "gamma = the case's rho_b g")
    unit_weight_note: str = key("", "why gamma is the case's")
    table_unit_weight_kN_m3: list[float] | None = key("kN/m3", "Annex E's range of gamma")
    slenderness: str = key("", "slender, intermediate, squat or retaining (EN 1991-4 1.5)")
    at_transition: En1991AtTransition = key("", "the loads at the shaft's bottom")
    hopper: str = key("", "EN 1991-4's hopper loads are not drawn")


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
        "Pa", "EN 1991-4 6.3.2 filling p_nf on the hopper wall, from EN's characteristic p_vf "
        "at the transition (null in the shaft)", omit_none=True, default=None)
    en1991_p_nf_model_consistent_Pa: Array | None = key(
        "Pa", "the same from the simulation's own vertical stress at the transition (a "
        "filling report: K = lambda, the wall's mu; null in the shaft)", omit_none=True,
        default=None)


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
class LoadCaseComparison(Record):
    """Filling and discharge of one silo side by side (foam-bulk report --compare)."""

    filling_case: str = key("", "the filling case (bulkStressFoam)")
    discharge_case: str = key("", "the discharge case")
    of_largest: float = key(
        "-", "the discharge's largest shaft wall normal stress over the filling's")
    largest: float = key(
        "-", "the largest of the ratio profile, from D/4 above the transition (the corner's "
        "faces are singular) to one diameter below the top (where both stresses vanish)")
    C_h: float = key("-", "EN 1991-4's discharge factor of a slender silo (5.2.2.1)")
    height_m: Array = key("m", "the shaft's wall faces of the reported case, z")
    filling_normal_stress_Pa: Array = key("Pa", "the filling's wall sigma_n there")
    discharge_normal_stress_Pa: Array = key("Pa", "the discharge's wall sigma_n there")
    ratio: Array = key("-", "discharge over filling at each height (null where the "
                       "filling's sigma_n is not positive)")


@dataclass(frozen=True)
class BottomProfile(Record):
    """Per face of a flat bottom, ascending in radius."""

    radius_m: Array = key("m", "the face's distance from the axis")
    normal_stress_Pa: Array = key("Pa", "sigma_n on the bottom")
    shear_stress_Pa: Array = key("Pa", "tau_w on the bottom (> 0: outwards)")


@dataclass(frozen=True)
class Profiles(Record):
    """The profiles behind the headline numbers."""

    wall: WallProfile = key("", "per wall face")
    section: SectionProfile = key("", "per cell layer")
    bottom: BottomProfile | None = key("", "a flat bottom's faces", omit_none=True)


_ABOVE = (f"the largest shaft stress at least {SWITCH_ZONE_DIAMETERS:g} D above the "
          "transition, or above its rounding, over Janssen at its depth")
_MOBILISED = ("median over the shaft's wall faces of tau_w / (c_w + k sigma_n), the model's "
              "wall law at the simulated sigma_n; Janssen assumes 1")
_CHANGE = ("relative changes (-) of the loads from an earlier write (previous_time, "
           f"interval: iterations or s) to the latest; stationary: all within "
           f"{STATIONARY_CHANGE:g}; null for a converged run or one write")


@dataclass(frozen=True, kw_only=True)
class ReportNumbers(Record, Mapping[str, Any]):
    """Everything report.json holds, in its order (see the module). The keys with a
    default may be missing in a report.json of an earlier foam-bulk."""

    case: str = key("", "the case directory")
    load_case: str = key("", "discharge (the flow) or filling (the silo at rest, "
                         "bulkStressFoam)", default="discharge")
    time: float = key("iteration or s", "the written time reported on", listed=True,
                      text="s (pimpleFoam) or iterations (simpleFoam)")
    last_written_time: float | None = key(
        "iteration or s", "the run's last write (time: an earlier one, of --time or "
        "--latest-finite)", default=None)
    converged: bool = key("-", "run.json's verdict: the judged residuals below the tolerance")
    status: str | None = key("", "run.json's status (converged, finished, failed, ...)")
    run_reason: str | None = key("", "run.json's reason in words")
    run_record: str = key("", "run.json, or log (judged from the solver's log)")
    iterations: int | None = key("-", "the run's iterations (time steps)")
    diverged_at_iteration: int | None = key(
        "-", "where the run diverged (NaN, overflow, growing residuals); null: it did not",
        default=None)
    cells: int = key("-", "cells of the mesh")
    non_finite_values: dict[str, int] = key(
        "-", "cells (p, U, nu) or wall faces (wall p, wallShearStress) with NaN or Inf",
        default={})
    wall_time_s: float | None = key("s", "the run's wall time", listed=True)
    bulk_density_kg_m3: float = key("kg/m3", "rho_b, which turns kinematic p into Pa",
                                    listed=True)
    shaft_height_m: float = _m("h_s, from the transition (a flat bottom) to the top")
    transition_height_m: float = _m("z of the shaft-hopper transition (0: a flat bottom)")
    switch_zone_top_m: float = _m(f"z of the switch zone's top ({SWITCH_ZONE_DIAMETERS:g} D "
                                  "above the transition or its rounding)")
    max_shaft_vertical_stress_Pa: float = _pa(
        "largest section-averaged vertical stress in the shaft")
    max_shaft_vertical_stress_height_m: float = _m("its height z")
    janssen_model_consistent_max_vertical_stress_Pa: float | None = _pa(
        "model-consistent Janssen (K = 1, the case's wall law) at the transition's depth")
    ratio_to_janssen: float | None = key("-", "max_shaft_vertical_stress_Pa over it",
                                         listed=True)
    max_shaft_vertical_stress_above_switch_Pa: float | None = _pa(
        "the largest section average above the switch zone")
    max_shaft_vertical_stress_above_switch_height_m: float | None = _m("its height z")
    ratio_to_janssen_above_switch: float | None = key(
        "-", "it over Janssen at its depth", listed=True, text=f"- ({_ABOVE})")
    janssen_en1991_max_vertical_stress_Pa: float | None = _pa(
        "EN 1991-4 p_vf, the filling vertical stress, at the transition")
    wall_carried_weight_fraction: float = key(
        "-", "share of the shaft's weight the wall carries", listed=True,
        text="- (1 - largest shaft stress / (rho_b g h_s))")
    janssen_wall_carried_weight_fraction: float | None = key(
        "-", "the same by Janssen", listed=True)
    transition_wall_normal_stress_Pa: float = _pa("wall normal stress at the transition")
    switch_stress_peak_Pa: float = _pa(
        "largest wall normal stress within D/2 of the transition (trust it only with about "
        "10 cells per nonlocal length l)")
    switch_stress_peak_height_m: float = _m("its height z")
    switch_band_mean_normal_stress_Pa: float | None = _pa(
        f"mean wall normal stress within {SWITCH_ZONE_DIAMETERS:g} D either side of the "
        "transition: the switch load to design with (null: a flat bottom)")
    cells_per_length_scale: float | None = key(
        "-", "cells across the nonlocal length l at the wall: the switch peak converges with "
        "about 10 (null: no length l)", default=None)
    max_wall_normal_stress_Pa: float = _pa("largest wall normal stress anywhere")
    max_wall_normal_stress_height_m: float = _m("its height z")
    max_wall_shear_stress_Pa: float = _pa("largest wall shear stress anywhere")
    shaft_wall_friction_mobilised: float | None = key(
        "-", "how far the shaft's wall is from yield", listed=True, text=f"- ({_MOBILISED})")
    max_shaft_wall_normal_stress_Pa: float | None = _pa(
        "largest wall normal stress of the shaft (a filling report)", default=None)
    max_shaft_wall_normal_stress_height_m: float | None = _m("its height z", default=None)
    shaft_lateral_pressure_ratio: float | None = key(
        "-", "a filling report: the wall normal stress over the section-mean vertical stress, "
        "median over the shaft one diameter away from either end", listed=True, default=None)
    janssen_filling_K: float | None = key(
        "-", "the K of the filling's Janssen: lambda, the lambda-meter's (eq 9)", listed=True,
        default=None)
    janssen_filling_max_wall_normal_stress_Pa: float | None = _pa(
        "Janssen with K = lambda, the wall's friction and adhesion, K sigma_v at the "
        "transition", default=None)
    en1991_hopper: dict[str, Any] | None = key(
        "", "EN 1991-4 section 6's hopper factors and loads (a filling report: filling from "
        "EN's characteristic p_vf and, model_consistent, from the simulation's)",
        omit_none=True, default=None)
    discharge_to_filling_ratio: LoadCaseComparison | None = key(
        "", "report --compare: the shaft's wall normal stress, discharge over filling, beside "
        "EN 1991-4's C_h", omit_none=True, default=None)
    change_since_previous_write: WriteChange | None = key(
        "", "a run that did not converge: how much its loads still changed", listed=True,
        text=_CHANGE)
    outlet: str | None = key("", "feeder (the rate is imposed, not predicted), free (p = 0) or "
                             "closed (a filling report: the gate is shut)",
                             default=None)
    mass_flow_rate_kg_s: float | None = key(
        "kg/s", "through the outlet, full silo (a feeder outlet: the rate it imposes)",
        listed=True, text="kg/s (full silo)")
    mass_flow_rate_kg_m_s: float | None = key(
        "kg/(m s)", "the same of a slot silo, per metre of slot", listed=True,
        text="kg/(m s) (plane silo, per metre of slot length)")
    inflow_rate_kg_s: float | None = key("kg/s", "through the top, full silo", listed=True,
                                         text="kg/s (full silo, through the top)")
    beverloo_mass_flow_rate_kg_s: float | None = key(
        "kg/s", "Beverloo's free-outflow capacity of the outlet", listed=True)
    beverloo: BeverlooNumbers = key("", "Beverloo's coefficients and conditions")
    janssen_model_consistent: JanssenNumbers | None = key("", "the wall law and the asymptote")
    en1991: En1991Numbers | None = key("", "EN 1991-4's parameters and loads", omit_none=True)
    verdict: list[str] = key("", "the sentences report.md starts with", default=[])
    profiles: Profiles | None = key("", "the profiles", listed=True,
                                    text="height_m, depth_m, radius_m in m; *_Pa in Pa",
                                    default=None)
    notes: list[str] = key("", "what the reader should know about the numbers", default=[])
    column: ColumnNumbers | None = key("", "a column collapse ([column]; its report.json: "
                                       "this and the run's keys)", omit_none=True, default=None)
    schema: str = key("", "the report's format: foam-bulk/report/1", default=SCHEMA)

    @property
    def is_last_write(self) -> bool:
        """The reported write is the run's last (unknown in an earlier report: taken so)."""
        return self.last_written_time is None or self.time == self.last_written_time

    # ----------------------------------------------------------------- report.json

    @property
    def units(self) -> dict[str, str]:
        """report.json's ``units``: the unit of each listed key, grouped: time and the run,
        the stresses, the lengths, the mass flow rates, the ratios and the rest."""
        fields = [f for f in self.__dataclass_fields__.values() if f.metadata.get("listed")]

        def group(f: Any) -> int:
            unit = f.metadata["unit"]
            if f.name in ("time", "wall_time_s", "bulk_density_kg_m3"):
                return 0
            return {"Pa": 1, "m": 2}.get(unit, 3 if unit.startswith("kg/") else 4)

        return {f.name: f.metadata["text"] for f in sorted(fields, key=group)}

    def as_json(self) -> dict[str, Any]:
        """report.json: schema, the numbers, units, verdict, profiles, notes."""
        body = super().as_json()
        head = {"schema": body.pop("schema")}
        tail = {k: body.pop(k) for k in ("verdict", "profiles", "notes")}
        return {**head, **body, "units": self.units, **tail}

    def _keys(self) -> list[str]:
        names = [f.name for f in self.__dataclass_fields__.values() if f.name != "schema"
                 and not (f.metadata.get("omit_none") and getattr(self, f.name) is None)]
        at = names.index("verdict")
        return [*names[:at], "units", *names[at:]]

    def __getitem__(self, name: str) -> Any:
        """The value of a key: a number as it is (NaN too), a record as its JSON object."""
        if name == "units":
            return self.units
        if name not in self._keys():
            raise KeyError(name)
        value = getattr(self, name)
        return value.as_json() if isinstance(value, Record) else value

    def __iter__(self) -> Iterator[str]:
        return iter(self._keys())

    def __len__(self) -> int:
        return len(self._keys())
