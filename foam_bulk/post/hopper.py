"""EN 1991-4 section 6 for the report: the hopper's wall loads beside the simulated ones.

The formulas are :mod:`foam_bulk.model.en1991_hopper`'s; this module picks their values
and evaluates them on the case's hopper wall faces:

- **characteristic values**, EN 1991-4 Table 3.1, largest hopper pressures: K lower
  (K_m/a_K), the hopper wall's mu lower (mu_m/a_mu), phi_i upper on discharge (a_phi
  phi_im), with K_m, mu_m, a_K, a_mu as the shaft's curves take them
  (:func:`foam_bulk.model.en1991.en1991_parameters`) and phi_im, a_phi from the named
  Annex E solid, else the material's fitted phi_i and the table's ``default`` row's a_phi;
  ``p_vft = C_b p_vf`` (6.2) with EN's p_vf (5.3) at the transition (K, mu lower);
- **the model-consistent variant**: the same discharge formula with the simulated solid
  and wall (phi_i of the material, eq 11; mu_h the wall law's tau_w/sigma_n at p_vft;
  K_m = 1.1 (1 - sin phi_i), which only decides steep or shallow) and the simulation's
  own section-mean vertical stress at the transition as p_vft (its mean over the D/4
  above the transition: the section averages of single cell layers at the corner
  oscillate from layer to layer);
- **geometry**: x is the height above the cone's (wedge's) virtual apex, r_o/tan beta
  below the outlet; h_h = R/tan beta (apex to transition); S = 2 for the axisymmetric
  silo, 1 for the plane one;
- **a flat bottom** (less than 5 deg to the horizontal, EN 1991-4 6.1.1): p_vft = C_b p_vf
  on the bottom (6.2; the slender silo's, uniform: for squat and intermediate silos EN
  1991-4 6.2.3 adds a share that is not drawn).

The hopper's **mean normal stress** is the height-weighted mean over the hopper wall below
the switch band (the D/4 below the transition, at most the upper half of the hopper), of
the simulation and of the model-consistent EN curve on the same faces: the switch peak
and band are reported apart (:mod:`foam_bulk.post.loads`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from foam_bulk.case.geometry import SiloGeometry
from foam_bulk.model import en1991
from foam_bulk.model.en1991_hopper import (
    BOTTOM_LOAD_MAGNIFIER,
    FILLING_B,
    HopperLoads,
    hopper_loads,
)
from foam_bulk.model.janssen import GRAVITY, WallLaw
from foam_bulk.post.loads import SWITCH_ZONE_DIAMETERS, Bands, WallFaces, band_mean
from foam_bulk.post.numbers_hopper import En1991HopperNumbers, HopperModelNumbers

__all__ = ["FLAT_BOTTOM_DEG", "HopperReport", "apex_offset_m", "hopper_report"]

Array = NDArray[np.float64]

#: EN 1991-4 6.1.1: a bottom less than 5 deg to the horizontal is flat
FLAT_BOTTOM_DEG = 85.0


@dataclass(frozen=True)
class HopperReport:
    """EN 1991-4's hopper loads of a case and the simulated hopper's mean beside them."""

    record: En1991HopperNumbers | None
    en: HopperLoads | None  # characteristic; None: a flat bottom, or no EN curves
    model: HopperLoads | None  # model-consistent
    apex_offset_m: float  # the virtual apex below the outlet
    p_nf_Pa: Array | None  # per wall face (NaN on the shaft)
    p_ne_Pa: Array | None
    model_p_ne_Pa: Array | None
    model_p_nf_Pa: Array | None
    mean_Pa: float | None
    ratio: float | None
    heights_m: list[float] | None

    def x_m(self, z_m: Array) -> Array:
        """Height above the apex of the heights z above the outlet."""
        return np.asarray(z_m, dtype=float) + self.apex_offset_m


def apex_offset_m(silo: SiloGeometry) -> float:
    """The hopper's virtual apex below the outlet, r_o/tan beta [m] (0: flat bottom)."""
    if silo.hopper_half_angle_deg >= 90.0:
        return 0.0
    return silo.outlet_radius / math.tan(math.radians(silo.hopper_half_angle_deg))


def _flat(silo: SiloGeometry) -> bool:
    return silo.hopper_half_angle_deg > FLAT_BOTTOM_DEG


def _phi_i(en: en1991.En1991Parameters, phi_i_material: float) -> tuple[float, str]:
    """phi_i upper, a_phi phi_im (EN 1991-4 4.2.2, Table 3.1), and where it came from."""
    if en.material is not None:
        row = en1991.annex_e_material(en.material)
        return row.a_phi * row.phi_im_deg, (f"upper a_phi phi_im = {row.a_phi:g} x "
                                            f"{row.phi_im_deg:g} deg, EN 1991-4 Annex E, "
                                            f"{row.name!r}")
    row = en1991.annex_e_material("default", where="the Annex E table's row")
    return row.a_phi * phi_i_material, (
        f"upper a_phi phi_i = {row.a_phi:g} x {phi_i_material:.4g} deg: the material's "
        "fitted phi_i, a_phi of EN 1991-4 Annex E 'default' (no [wall] en1991_material)")


def _characteristic(en: en1991.En1991Parameters, phi_i_material: float, p_vf: float
                    ) -> tuple[float, float, float, dict[str, str]]:
    """K, mu_h, phi_i of the largest hopper pressures (Table 3.1) and their sources."""
    vertical = en.load_cases()["vertical"]
    phi, phi_src = _phi_i(en, phi_i_material)
    sources = {
        "K": f"lower K_m/a_K = {en.K_m:.4g}/{en.a_K:g} (Table 3.1, largest hopper "
             f"pressures); K_m: {en.sources.get('K_m', '')}",
        "mu_h": f"lower mu_m/a_mu = {en.mu_m:.4g}/{en.a_mu:g}, the shaft's wall; mu_m: "
                f"{en.sources.get('mu_m', '')}",
        "phi_i": phi_src,
        "p_vf": f"EN 1991-4 (5.3) at the transition's depth, K and mu lower: "
                f"{p_vf:.4g} Pa",
        "C_b": "EN 1991-4 6.1.2(3): 1.0, a solid without dynamic behaviour",
        "b": "EN 1991-4 6.3.2: 0.2",
        "S": "2 for the axisymmetric silo's cone, 1 for the plane silo's wedge",
    }
    return vertical.K, vertical.mu, min(phi, 89.0), sources


def transition_vertical_stress(bands: Bands, silo: SiloGeometry) -> float:
    """The section-mean vertical stress at the transition: the mean of the layers'
    profile over the D/4 above it (NaN if there is none)."""
    z_t = silo.hopper_height
    finite = np.isfinite(bands.vertical_stress_Pa)
    if not finite.any():
        return math.nan
    return band_mean(bands.height_m[finite], bands.vertical_stress_Pa[finite], z_t,
                     z_t + SWITCH_ZONE_DIAMETERS * silo.diameter)


def _model(law: WallLaw | None, phi_i: float, p_vft: float, silo: SiloGeometry,
           gamma: float, rest_K: float | None = None) -> HopperLoads | None:
    """EN 1991-4's formulas with the simulated solid, wall and p_vft (``rest_K``: the bed
    at rest's lateral ratio, lambda, in place of K_m)."""
    if law is None or not (math.isfinite(p_vft) and p_vft > 0):
        return None
    mu = (law.cohesion + law.slope * p_vft) / p_vft
    k_m = en1991.k_of_phi_im(phi_i) if rest_K is None else rest_K
    sources = {
        "K": f"K_m = 1.1 (1 - sin phi_i) = {k_m:.4g} (EN 1991-4 4.2.2), only in (6.1)"
        if rest_K is None else f"lambda = {k_m:.4g}, the lateral ratio at rest (eq 9), only "
        "in (6.1)",
        "mu_h": "the simulated wall's law tau_w/sigma_n at p_vft "
                f"({law.cohesion:.4g} Pa + {law.slope:.4g} sigma_n)",
        "phi_i": f"the material's phi_i = {phi_i:.4g} deg (eq 11)",
        "p_vft": "the simulation's section-mean vertical stress over the D/4 above the "
                 "transition",
    }
    return hopper_loads(beta_deg=silo.hopper_half_angle_deg, S=_shape(silo), K=k_m,
                        mu_h=mu, phi_i_deg=phi_i, p_vf_Pa=p_vft,
                        h_h_m=silo.radius / math.tan(math.radians(silo.hopper_half_angle_deg)),
                        unit_weight_N_m3=gamma, C_b=1.0, sources=sources)


def _shape(silo: SiloGeometry) -> int:
    return 2 if silo.shape == "axisymmetric" else 1


def _model_record(m: HopperLoads) -> HopperModelNumbers:
    return HopperModelNumbers(steep=m.steep, K=m.K, mu_h=m.mu_h, mu_heff=m.mu_heff,
                              phi_i_deg=m.phi_i_deg, F_f=m.F_f, n_f=m.n_f,
                              F_e=m.F_e, n_e=m.n_e,
                              p_vft_Pa=m.p_vft_Pa, sources=dict(m.sources))


def _record(silo: SiloGeometry, en: HopperLoads | None, model: HopperLoads | None,
            K: float, p_vf: float, gamma: float, sources: dict[str, str]
            ) -> En1991HopperNumbers:
    notes = []
    if en is None:
        notes.append("a flat bottom (less than 5 deg to the horizontal, EN 1991-4 6.1.1): "
                     "p_vft = C_b p_vf on the bottom (6.2), uniform as for a slender silo")
        return En1991HopperNumbers(
            bottom="flat bottom", steep=None, S=_shape(silo), beta_deg=silo.hopper_half_angle_deg,
            mu_h=None, mu_heff=None, K=K, phi_i_deg=None, b=None, C_b=BOTTOM_LOAD_MAGNIFIER,
            F_f=None, F_e=None, n_f=None, n_e=None, eps_deg=None, p_vf_Pa=p_vf,
            p_vft_Pa=BOTTOM_LOAD_MAGNIFIER * p_vf, h_h_m=None, unit_weight_N_m3=gamma,
            sources={k: v for k, v in sources.items() if k in ("K", "p_vf", "C_b")},
            model=None, notes=notes)
    if not en.steep:
        notes.append("a shallow hopper (EN 1991-4 (6.1)): the wall friction is not fully "
                     "mobilised; discharge loads as filling (6.4)")
    return En1991HopperNumbers(
        bottom="steep hopper" if en.steep else "shallow hopper", steep=en.steep, S=en.S,
        beta_deg=en.beta_deg, mu_h=en.mu_h, mu_heff=en.mu_heff, K=en.K,
        phi_i_deg=en.phi_i_deg, b=en.b, C_b=en.C_b, F_f=en.F_f, F_e=en.F_e, n_f=en.n_f,
        n_e=en.n_e, eps_deg=en.eps_deg, p_vf_Pa=en.p_vf_Pa, p_vft_Pa=en.p_vft_Pa,
        h_h_m=en.h_h_m, unit_weight_N_m3=gamma, sources=dict(en.sources),
        model=None if model is None else _model_record(model), notes=notes)


def _on_hopper(wall: WallFaces, loads: HopperLoads | None, offset: float,
               case: Literal["filling", "discharge"], drawn: bool) -> Array | None:
    """The load on each hopper face (NaN on the shaft; all NaN without a hopper curve
    where EN 1991-4's are ``drawn``; None where they are not)."""
    if loads is None:
        return np.full(len(wall.height_m), np.nan) if drawn else None
    hopper = wall.part == "hopper"
    x = np.where(hopper, wall.height_m + offset, loads.h_h_m)
    values = loads.normal_Pa(x, case)
    return np.where(hopper, values, np.nan)


def _means(wall: WallFaces, model_p_ne: Array | None, silo: SiloGeometry
           ) -> tuple[float | None, float | None, list[float] | None]:
    """The hopper's mean normal stress below the switch band, and over the model's."""
    hopper = (wall.part == "hopper") & np.isfinite(wall.normal_stress_Pa)
    if silo.flat_bottom or hopper.sum() < 2:
        return None, None, None
    z_t = silo.hopper_height
    top = min(max(z_t - SWITCH_ZONE_DIAMETERS * silo.diameter, z_t / 2),
              silo.transition_zone[0])
    z, sn = wall.height_m[hopper], wall.normal_stress_Pa[hopper]
    mean = band_mean(z, sn, 0.0, top)
    if not math.isfinite(mean):
        return None, None, None
    heights = [max(0.0, float(z[0])), min(top, float(z[-1]))]
    if model_p_ne is None:
        return mean, None, heights
    ref = band_mean(z, model_p_ne[hopper], 0.0, top)
    return mean, (mean / ref if ref > 0 else None), heights


def hopper_report(en: en1991.En1991Parameters | None, p_vf: float | None, silo: SiloGeometry,
                  rho_b: float, phi_i_material: float, law: WallLaw | None, bands: Bands,
                  wall: WallFaces, rest_K: float | None = None) -> HopperReport:
    """EN 1991-4's hopper (flat bottom) loads of the case and the hopper's means.

    ``en`` and ``p_vf`` (EN's p_vf at the transition) None: no EN curves, only the
    model-consistent variant and the means. ``rest_K``: a bed at rest (a filling report),
    whose model-consistent K is lambda."""
    gamma = rho_b * GRAVITY
    offset = apex_offset_m(silo)
    model = None if _flat(silo) else _model(
        law, phi_i_material, transition_vertical_stress(bands, silo), silo, gamma, rest_K)
    loads, record = None, None
    if en is not None and p_vf is not None:
        K, mu, phi, sources = _characteristic(en, phi_i_material, p_vf)
        if not _flat(silo):
            h_h = silo.radius / math.tan(math.radians(silo.hopper_half_angle_deg))
            loads = hopper_loads(beta_deg=silo.hopper_half_angle_deg, S=_shape(silo), K=K,
                                 mu_h=mu, phi_i_deg=phi, p_vf_Pa=p_vf, h_h_m=h_h,
                                 unit_weight_N_m3=gamma, C_b=BOTTOM_LOAD_MAGNIFIER,
                                 b=FILLING_B, sources=sources)
        record = _record(silo, loads, model, K, p_vf, gamma, sources)
    drawn = record is not None
    model_p_ne = _on_hopper(wall, model, offset, "discharge", drawn)
    mean, ratio, heights = _means(wall, model_p_ne, silo)
    return HopperReport(record, loads, model, offset,
                        _on_hopper(wall, loads, offset, "filling", drawn),
                        _on_hopper(wall, loads, offset, "discharge", drawn), model_p_ne,
                        _on_hopper(wall, model, offset, "filling", drawn), mean, ratio, heights)
