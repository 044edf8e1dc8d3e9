"""The reference values a report sets beside the simulation, from the case's scene.

- model-consistent Janssen (:func:`foam_bulk.model.janssen.wall_law`): the model's normal
  stress is the isotropic p, so K = 1; a no-slip wall makes the material yield in shear at
  the wall, tau_w = q0/sqrt(3) with q0 from the cone (eq 3) and d from eq 6; this gives
  ``sigma(z) = (rho_b g A/U - c_w)/k (1 - exp(-k z U/A))`` with the wall's cohesion
  c_w and slope k (see :mod:`foam_bulk.model.janssen`), evaluated at the transition's depth;
- EN 1991-4 (:mod:`foam_bulk.model.en1991`) with the scene's K and mu or those of a named
  Annex E solid, with the case's rho_b as unit weight so both describe the same solid;
- Beverloo's discharge rate ``W = C rho_b sqrt(g) (D_o - k d)^(5/2)``, C = 0.58, k = 1.5.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from foam_bulk._util import did_you_mean
from foam_bulk.case.geometry import SiloGeometry
from foam_bulk.errors import ReportError, SceneError
from foam_bulk.model import en1991
from foam_bulk.model.beverloo import BEVERLOO_C, BEVERLOO_K, Beverloo, beverloo, rose_tanaka_factor
from foam_bulk.model.janssen import GRAVITY, WallLaw, wall_law
from foam_bulk.model.material import (
    DruckerPrager,
    Material,
    p_of_rho_b,
    phi_i_of_tan_phi_beta,
)
from foam_bulk.post.numbers import (
    BeverlooNumbers,
    En1991AtTransition,
    En1991Numbers,
    JanssenNumbers,
    LoadCase,
)
from foam_bulk.post.reader import CaseData

__all__ = [
    "Options",
    "References",
    "bulk_density",
    "check_options",
    "drucker_prager",
    "material_of",
    "references",
    "silo_geometry",
]


@dataclass
class Options:
    """What the command line may add to the scene (each None: from the scene)."""

    en1991_material: str | None = None
    wall_class: str | None = None
    en1991_K: float | None = None
    en1991_mu: float | None = None
    particle_size_m: float | None = None


@dataclass(frozen=True)
class References:
    """The wall law of model-consistent Janssen, EN 1991-4's parameters, Beverloo."""

    law: WallLaw | None
    wall_type: str
    state: str
    en: en1991.En1991Parameters | None
    beverloo: Beverloo


def silo_geometry(data: CaseData) -> SiloGeometry:
    """The silo of scene.json's ``values.silo``."""
    try:
        return SiloGeometry(
            shape=data.value("silo", "shape", "axisymmetric"),
            diameter=float(data.value("silo", "diameter")),
            height=float(data.value("silo", "height")),
            hopper_half_angle_deg=float(data.value("silo", "hopper_half_angle_deg")),
            outlet_diameter=float(data.value("silo", "outlet_diameter")),
            transition_radius=float(data.value("silo", "transition_radius", 0.0)),
        )
    except (TypeError, ValueError):
        msg = f"{data.case}/scene.json: values.silo incomplete: expected diameter, height, " \
              "hopper_half_angle_deg and outlet_diameter in m and deg"
        raise ReportError(msg) from None


def bulk_density(data: CaseData) -> float:
    """rho_b [kg/m3] of the scene (values.material.bulk_density, else janssen.rho_b)."""
    rho_b = data.value("material", "bulk_density")
    if rho_b is None:
        rho_b = data.scene.get("janssen", {}).get("rho_b")
    if rho_b is None or not float(rho_b) > 0:
        msg = f"{data.case}/scene.json: values.material.bulk_density = {rho_b!r}: " \
              "expected the bulk density in kg/m3"
        raise ReportError(msg)
    return float(rho_b)


def drucker_prager(data: CaseData) -> dict[str, float]:
    """The material's Drucker-Prager parameters of scene.json (a material without a cap has
    no R0 and GammaR: left out)."""
    dp = data.scene.get("material", {}).get("drucker_prager")
    if not isinstance(dp, Mapping):
        msg = f"{data.case}/scene.json: no material.drucker_prager: expected make-case's record"
        raise ReportError(msg)
    return {k: float(v) for k, v in dp.items() if v is not None}


def material_of(data: CaseData, dp: Mapping[str, float]) -> Material | None:
    """The material of scene.json's record (None: rho_s or p0 missing)."""
    mat = data.scene.get("material", {})
    try:
        return Material(rho_s=float(mat["rho_s"]), p0=float(mat.get("p0", 1000.0)),
                        drucker_prager=DruckerPrager(
                            dp["tan_phi_beta"], dp["d0"], dp["md"], dp["rho_b0"],
                            dp["Gamma"], dp.get("R0"), dp.get("GammaR")))
    except (KeyError, TypeError, ValueError):
        return None


def check_options(options: Options) -> None:
    """A ReportError naming the command-line option whose value cannot be used."""
    for flag, value in (("--particle-size", options.particle_size_m),
                        ("--en1991-K", options.en1991_K), ("--en1991-mu", options.en1991_mu)):
        if value is not None and not (math.isfinite(value) and value > 0):
            msg = f"{flag} {value:g}: expected a positive number" + (
                " (a particle size in m)" if flag == "--particle-size" else "")
            raise ReportError(msg)
    name = options.en1991_material
    if name is not None:
        names = {k.lower(): k for k in en1991.annex_e_table()}
        if name.strip().lower() not in names:
            msg = f"--en1991-material {name}: not a solid of EN 1991-4 Annex E, Table E.1"
            raise ReportError(f"{msg}\n{did_you_mean(name.strip().lower(), names)}")


def _particle_size(data: CaseData, options: Options) -> float | None:
    if options.particle_size_m is not None:
        return options.particle_size_m
    value = data.value("material", "particle_size")
    if value is None:
        mat = data.scene.get("material", {})
        value = mat.get("particle_size_m") if isinstance(mat, Mapping) else None
    return None if value is None else float(value)


def _wall_law(data: CaseData, rho_b: float, dp: Mapping[str, float], state: str,
              notes: list[str]) -> WallLaw | None:
    wall = data.wall_condition
    p_e = None
    if state != "critical":
        mat = data.scene.get("material", {})
        p_e = float(p_of_rho_b(rho_b, dp["rho_b0"], float(mat.get("rho_s", math.nan)),
                               dp["Gamma"], float(mat.get("p0", 1000.0))))
    try:
        return wall_law(wall.kind, tan_phi_beta=dp["tan_phi_beta"], d0=dp["d0"], md=dp["md"],
                        state=state, p_e=p_e, mu=wall.mu, adhesion_Pa=wall.adhesion_Pa)
    except ValueError as exc:
        notes.append(str(exc))
        return None


def _en1991(data: CaseData, options: Options, dp: Mapping[str, float],
            notes: list[str]) -> en1991.En1991Parameters | None:
    material = options.en1991_material or data.value("wall", "en1991_material")
    wall_class = options.wall_class or data.value("wall", "wall_class", "D2")
    k = options.en1991_K if options.en1991_K is not None else data.value("wall", "en1991_K")
    mu = options.en1991_mu if options.en1991_mu is not None else data.value("wall", "en1991_mu")
    from_wall = False
    if mu is None and material is None:
        wall = data.wall_condition
        if wall.kind == "friction" and wall.mu is not None:
            mu, from_wall = wall.mu, True  # the simulated wall's friction: the same wall
    phi_i = math.degrees(phi_i_of_tan_phi_beta(dp["tan_phi_beta"]))
    try:
        params = en1991.en1991_parameters(
            material, str(wall_class), K=None if k is None else float(k),
            mu=None if mu is None else float(mu), phi_i_deg=phi_i)
        if from_wall:
            params.sources["mu_m"] = "the simulated friction wall's mu (0/U)"
        return params
    except SceneError as exc:
        raise ReportError(str(exc)) from None
    except (TypeError, ValueError) as exc:
        notes.append(f"EN 1991-4 curves left out: {exc}")
        return None


def references(data: CaseData, silo: SiloGeometry, rho_b: float, dp: Mapping[str, float],
               options: Options, notes: list[str]) -> References:
    """The case's reference values (notes get what had to be left out)."""
    check_options(options)
    state = str(data.value("model", "state", "critical"))
    law = _wall_law(data, rho_b, dp, state, notes)
    en = _en1991(data, options, dp, notes)
    bev = beverloo(rho_b, silo.outlet_diameter, _particle_size(data, options), shape=silo.shape,
                   flat_bottom=silo.flat_bottom, cohesion_Pa=dp["d0"])
    return References(law, data.wall_condition.kind, state, en, bev)


def janssen_numbers(refs: References, rho_b: float, a_u: float) -> JanssenNumbers | None:
    law = refs.law
    if law is None:
        return None
    return JanssenNumbers(
        K=1.0,
        wall_cohesion_Pa=law.cohesion,
        wall_slope=law.slope,
        hydraulic_ratio_m=a_u,
        asymptote_Pa=(rho_b * GRAVITY * a_u - law.cohesion) / law.slope
        if law.slope > 0 else None,
        wall_type=refs.wall_type,
        state=refs.state,
        law="tau_w = q0/sqrt(3), q0 = d + p tan(phi_beta) (eq 3), d = d0 + md p_e (eq 6)"
        if refs.wall_type == "noSlip" else "tau_w = adhesion + mu_w p",
    )


def en1991_numbers(en: en1991.En1991Parameters, rho_b: float, silo: SiloGeometry,
                   h_s: float) -> En1991Numbers:
    """EN 1991-4's record, its loads at the shaft's bottom (depth h_s [m])."""
    at = en1991.shaft_loads(np.array([h_s]), rho_b * GRAVITY, en, silo.hydraulic_ratio)
    return En1991Numbers(
        material=en.material,
        wall_class=en.wall_class,
        K_m=en.K_m,
        mu_m=en.mu_m,
        a_K=en.a_K,
        a_mu=en.a_mu,
        sources=en.sources,
        load_cases={k: LoadCase(c.K, c.mu, c.description) for k, c in en.load_cases().items()},
        C_h=en1991.DISCHARGE_CH,
        C_w=en1991.DISCHARGE_CW,
        unit_weight_N_m3=rho_b * GRAVITY,
        unit_weight_note="the case's rho_b g, so that both describe the same solid",
        table_unit_weight_kN_m3=list(en.gamma_range_kN_m3) if en.gamma_range_kN_m3 else None,
        slenderness=en1991.slenderness_class(h_s, silo.diameter),
        at_transition=En1991AtTransition(
            p_hf_Pa=float(at.p_hf[0]), p_he_Pa=float(at.p_he[0]), p_wf_Pa=float(at.p_wf[0]),
            p_we_Pa=float(at.p_we[0]), p_vf_Pa=float(at.p_vf[0])),
        hopper="EN 1991-4 section 6 (hopper loads): en1991_hopper",
    )


def beverloo_numbers(bev: Beverloo, silo: SiloGeometry) -> BeverlooNumbers:
    factor = rose_tanaka_factor(silo.hopper_half_angle_deg)
    w = bev.mass_flow_rate_kg_s
    return BeverlooNumbers(C=BEVERLOO_C, k=BEVERLOO_K, particle_size_m=bev.particle_size_m,
                           outlet_diameter_m=silo.outlet_diameter, hopper_factor=factor,
                           hopper_mass_flow_rate_kg_s=None if w is None else w * factor,
                           valid=bev.valid, notes=bev.notes)
