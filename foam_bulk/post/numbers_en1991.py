"""report.json's records of EN 1991-4's shaft loads, Beverloo's rate, and of filling against
discharge.

Records of :class:`foam_bulk.post.numbers.ReportNumbers` (which re-exports them).
"""

# ruff: noqa: RUF009  (record.key is dataclasses.field with the unit and description)
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from foam_bulk.post.record import Record, key

__all__ = ["BeverlooNumbers", "En1991AtTransition", "En1991Numbers", "LoadCase",
           "LoadCaseComparison"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class BeverlooNumbers(Record):
    """Beverloo's discharge rate and whether its conditions hold."""

    C: float = key("-", "Beverloo's discharge coefficient")
    k: float = key("-", "Beverloo's particle-size factor")
    particle_size_m: float | None = key("m", "the particle size d (null: none given)")
    outlet_diameter_m: float = key("m", "the outlet's diameter (a slot's width)")
    valid: bool = key("-", "all of Beverloo's conditions hold")
    notes: list[str] = key("", "each condition that does not hold")
    hopper_factor: float | None = key(
        "-", "Rose and Tanaka's (tan theta tan beta)^-0.35: a hopper of half-angle theta "
        "steeper than a flat bottom's stagnant zone (beta = 45 deg to the horizontal) "
        "discharges this much faster; 1 for a flat bottom or a flatter hopper",
        omit_none=True, default=None)
    hopper_mass_flow_rate_kg_s: float | None = key(
        "kg/s", "Beverloo's rate times hopper_factor (absent without Beverloo's)",
        omit_none=True, default=None)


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
    hopper: str = key("", "where EN 1991-4's hopper loads are (en1991_hopper)")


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
