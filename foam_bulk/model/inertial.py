"""The inertial number and the mu(I) friction law, in plain numbers.

GDR MiDi (Eur. Phys. J. E 14, 2004): I = gammaDot d_p / sqrt(p/rho_s), the ratio of the
time a grain takes to fall into a hole under the pressure p to the time of the shear.
Jop, Forterre & Pouliquen (Nature 441, 2006): mu(I) = mu_s + Delta mu/(I0/I + 1), with
Delta mu 0.28 and I0 0.4 for glass beads (their values; the plug-in's defaults). The
plug-in's rheology muI uses the same law (src/DruckerPragerCapViscosity/muIFriction).
"""

from __future__ import annotations

import math

__all__ = ["friction_increase", "inertial_number"]


def inertial_number(gamma_dot: float, particle_size: float, p: float, rho_s: float) -> float:
    """I = gammaDot d_p / sqrt(p/rho_s) (GDR MiDi 2004) [-]; gamma_dot [1/s], particle_size
    [m], p [Pa] > 0, rho_s [kg/m3]."""
    if not (p > 0 and rho_s > 0):
        msg = f"inertial number: p = {p} Pa, rho_s = {rho_s} kg/m3: expected both > 0"
        raise ValueError(msg)
    return gamma_dot * particle_size / math.sqrt(p / rho_s)


def friction_increase(i: float, mu_delta: float, i0: float) -> float:
    """mu(I) - mu_s = Delta mu/(I0/I + 1) (Jop et al. 2006) [-]; 0 at I = 0."""
    return 0.0 if i <= 0 else mu_delta / (i0 / i + 1)
