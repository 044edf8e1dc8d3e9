"""Beverloo's discharge rate of a cohesionless solid through a circular orifice.

``W = C rho_b sqrt(g) (D_o - k d)^(5/2)`` (Beverloo, Leniger and van de Velde, Chem. Eng.
Sci. 15, 1961), with C = 0.58 and k = 1.5, and the conditions it was found under; and Rose
and Tanaka's factor for a hopper steeper than a flat bottom's stagnant zone.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from foam_bulk.model.janssen import GRAVITY

__all__ = ["BEVERLOO_C", "BEVERLOO_D_MIN_M", "BEVERLOO_K", "STAGNANT_ZONE_DEG", "Beverloo",
           "beverloo", "rose_tanaka_factor"]

BEVERLOO_C = 0.58
BEVERLOO_K = 1.5
#: Beverloo's correlation was fitted to particles larger than this [m]
BEVERLOO_D_MIN_M = 0.4e-3
#: the angle of a flat bottom's stagnant zone to the horizontal [deg], Rose and Tanaka's
#: beta where it is not measured
STAGNANT_ZONE_DEG = 45.0


@dataclass(frozen=True)
class Beverloo:
    """Beverloo's discharge rate and whether its conditions hold."""

    mass_flow_rate_kg_s: float | None
    particle_size_m: float | None
    valid: bool
    notes: list[str]


def beverloo(rho_b: float, outlet_diameter_m: float, particle_size_m: float | None, *,
             shape: str = "axisymmetric", flat_bottom: bool = True, cohesion_Pa: float = 0.0,
             c: float = BEVERLOO_C, k: float = BEVERLOO_K) -> Beverloo:
    """``W = C rho_b sqrt(g) (D_o - k d)^(5/2)`` [kg/s] (Beverloo, Leniger and van de Velde
    1961), with the conditions it was found under checked."""
    notes: list[str] = []
    if shape != "axisymmetric":
        notes.append("a slot outlet: Beverloo's C = 0.58 is for a circular orifice")
        return Beverloo(None, particle_size_m, False, notes)
    if particle_size_m is None:
        notes.append("no particle size: give [material] particle_size (m) in the scene, "
                     "or --particle-size")
        return Beverloo(None, None, False, notes)
    d = particle_size_m
    if outlet_diameter_m - k * d <= 0:
        notes.append(f"outlet {outlet_diameter_m:g} m not wider than k d = {k * d:.3g} m")
        return Beverloo(0.0, d, False, notes)
    w = c * rho_b * math.sqrt(GRAVITY) * (outlet_diameter_m - k * d) ** 2.5
    if outlet_diameter_m < 6 * d:
        notes.append(f"outlet {outlet_diameter_m:g} m < 6 particle sizes: arching, "
                     "the correlation does not hold")
    if d < BEVERLOO_D_MIN_M:
        notes.append(f"particle size {d * 1e3:.3g} mm < 0.4 mm: the interstitial air slows a "
                     "fine powder's discharge, Beverloo overestimates it")
    if cohesion_Pa > 0:
        notes.append(f"cohesive material (d0 = {cohesion_Pa:.4g} Pa): Beverloo is for "
                     "cohesionless solids; a cohesive powder may arch or flow erratically")
    if not flat_bottom:
        notes.append("Beverloo is for a flat-bottomed silo; a hopper steeper than its "
                     "stagnant zone discharges faster (Rose and Tanaka's hopper_factor)")
    return Beverloo(w, d, not notes, notes)


def rose_tanaka_factor(hopper_half_angle_deg: float,
                       stagnant_zone_deg: float = STAGNANT_ZONE_DEG) -> float:
    """Rose and Tanaka's factor on a flat bottom's rate for a conical hopper of half-angle
    theta: ``(tan theta tan beta)^-0.35`` where theta < 90 deg - beta (the hopper steeper
    than the stagnant zone, beta to the horizontal), else 1 (Rose and Tanaka, The Engineer
    208, 1959; Nedderman, Statics and Kinematics of Granular Materials, 1992, ch. 10)."""
    if not 0.0 < hopper_half_angle_deg <= 90.0 or not 0.0 < stagnant_zone_deg < 90.0:
        msg = (f"hopper half-angle {hopper_half_angle_deg!r} deg or stagnant zone "
               f"{stagnant_zone_deg!r} deg: expected (0, 90] and (0, 90)")
        raise ValueError(msg)
    if hopper_half_angle_deg >= 90.0 - stagnant_zone_deg:
        return 1.0
    product = math.tan(math.radians(hopper_half_angle_deg)) * math.tan(
        math.radians(stagnant_zone_deg))
    return float(product ** -0.35)
