"""The forward model: chosen material parameters -> what a powder lab would measure.

Shear-test yield loci and lambda-meter load steps that the cone-cap model
(:mod:`foam_bulk.model.drucker_prager`) predicts, for synthetic data sets
(``cases/example-powder/make_data.py``, the fit's recovery tests and benchmarks), and the
cap parameter R that the model implies (eqs 5, 6, 10, 13, 14).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from foam_bulk.errors import FitError
from foam_bulk.model.drucker_prager import (
    SIGMA3_RATIO,
    c_of_d,
    cohesion_d,
    p_lambda_of_sigma_v,
    phi_i_of_tan_phi_beta,
    rho_b_of_p,
)

__all__ = [
    "SyntheticLocus",
    "model_cap_R",
    "p_e_for_preshear",
    "synthesise_lambda_test",
    "synthesise_loci",
]


@dataclass(frozen=True)
class SyntheticLocus:
    """One yield locus as the model predicts it (stresses in Pa, rho_b in kg/m3)."""

    name: str
    p_e: float
    phi_i: float  #: [rad]
    c: float
    d: float
    sigma1: float
    sigma2: float
    rho_b: float
    sigma_pre: float
    tau_pre: float
    shear: tuple[tuple[float, float], ...]  #: (sigma, tau) of the shear points


def _circle_geometry(p_e: float, tan_phi_beta: float, d0: float, md: float
                     ) -> tuple[float, float, float, float]:
    """(phi_i, c, centre, radius) of the steady-state Mohr circle at p_e."""
    phi = phi_i_of_tan_phi_beta(tan_phi_beta)
    d = cohesion_d(p_e, d0, md)
    c = c_of_d(d, phi)  # eq 12
    centre = 3.0 * p_e / (2.0 * (1.0 + SIGMA3_RATIO / 2.0))  # sec 4: p_e from sigma1+sigma2
    radius = centre * math.sin(phi) + c * math.cos(phi)  # tangent to tau = tan(phi) s + c
    return phi, c, centre, radius


def p_e_for_preshear(sigma_pre: float, tan_phi_beta: float, d0: float, md: float,
                     preshear_offset_deg: float = 10.0) -> float:
    """The p_e [Pa] whose pre-shear point (see :func:`synthesise_loci`) is at sigma_pre [Pa].

    sigma_pre is linear in p_e, so this is exact.
    """
    phi = phi_i_of_tan_phi_beta(tan_phi_beta)
    theta = math.pi / 2.0 + phi - math.radians(preshear_offset_deg)
    k = math.sqrt(1.0 + math.sin(phi) ** 2 / 3.0) / (math.sqrt(3.0) * math.cos(phi))  # c = k d
    alpha = 3.0 / (2.0 * (1.0 + SIGMA3_RATIO / 2.0))
    ct = math.cos(theta)
    return (sigma_pre - k * math.cos(phi) * ct * d0) / (
        alpha * (1.0 + math.sin(phi) * ct) + k * math.cos(phi) * ct * md)


def synthesise_loci(p_e: Sequence[float], *, tan_phi_beta: float, d0: float, md: float,
                    rho_b0: float, Gamma: float, rho_s: float, p0: float,
                    shear_fractions: Sequence[float] = (0.2, 0.4, 0.6, 0.8),
                    preshear_offset_deg: float = 10.0) -> list[SyntheticLocus]:
    """Yield loci the model predicts at the steady-state pressures ``p_e`` [Pa].

    Per locus: phi_i from tan_phi_beta (eq 11 inverted), d from eq 6, c from eq 12, the
    steady-state Mohr circle with centre (sigma1 + sigma2)/2 = p_e 3/(2 (1 + 0.65/2)) (sec 4)
    tangent to the yield locus; the pre-shear point on that circle ``preshear_offset_deg``
    past the tangent point towards larger sigma (0 = at the tangent point); shear points on
    the yield locus at ``shear_fractions`` of sigma_pre; rho_b from eq 5.
    """
    if not 0.0 <= preshear_offset_deg < 90.0:
        msg = f"preshear_offset_deg = {preshear_offset_deg:g}; expected a value in [0, 90)"
        raise FitError(msg)
    out = []
    for i, pe in enumerate(p_e):
        phi, c, centre, radius = _circle_geometry(pe, tan_phi_beta, d0, md)
        theta = math.pi / 2.0 + phi - math.radians(preshear_offset_deg)
        sigma_pre = centre + radius * math.cos(theta)
        tau_pre = radius * math.sin(theta)
        shear = tuple((f * sigma_pre, math.tan(phi) * f * sigma_pre + c) for f in shear_fractions)
        out.append(SyntheticLocus(
            name=str(i + 1), p_e=pe, phi_i=phi, c=c, d=cohesion_d(pe, d0, md),
            sigma1=centre + radius, sigma2=centre - radius,
            rho_b=rho_b_of_p(pe, rho_b0, rho_s, Gamma, p0),
            sigma_pre=sigma_pre, tau_pre=tau_pre, shear=shear))
    return out


def synthesise_lambda_test(sigma_v: Sequence[float], *, lambda_: float, rho_b_lambda: float,
                           rho_s: float, Gamma: float, p0: float
                           ) -> list[tuple[float, float, float]]:
    """Lambda-meter load steps ``(sigma_v, sigma_h, rho_b)`` the model predicts (eqs 9, 10)."""
    rows = []
    for sv in sigma_v:
        p_lam = p_lambda_of_sigma_v(sv, lambda_)
        rows.append((sv, lambda_ * sv, rho_b_of_p(p_lam, rho_b_lambda, rho_s, Gamma, p0)))
    return rows


def model_cap_R(p_e: float, *, tan_phi_beta: float, d0: float, md: float, rho_b0: float,
                Gamma: float, rho_s: float, lambda_: float, rho_b_lambda: float) -> float:
    """The cap parameter R [-] the model implies at p_e [Pa] (eqs 5, 6, 10, 13, 14).

    Closed form: at the steady-state density of p_e, eq 10 gives ``p_lambda = K p_e`` with
    ``K = exp((rho_b0 - rho_b_lambda)/(rho_s Gamma))`` (p0 cancels), and eq 13 with eq 14
    gives ``R = (K - 1) p_e / sqrt((d + p_e tan phi_beta)^2 - (k K p_e)^2)`` with
    ``k = 3 (1 - lambda)/(1 + 2 lambda)``. This is of the form of eq 7 only when d0 = 0
    (R is then constant): with cohesion, eq 7 is itself an approximation.
    """
    K = math.exp((rho_b0 - rho_b_lambda) / (rho_s * Gamma))
    k = 3.0 * (1.0 - lambda_) / (1.0 + 2.0 * lambda_)
    apex = cohesion_d(p_e, d0, md) + p_e * tan_phi_beta
    den = apex * apex - (k * K * p_e) ** 2
    if den <= 0.0:
        msg = (f"p_e = {p_e:.6g} Pa: q_lambda = {k * K * p_e:.6g} Pa >= d + p_e tan(phi_beta) "
               f"= {apex:.6g} Pa; expected a cap through the compaction point (eq 13)")
        raise FitError(msg)
    return abs(K - 1.0) * p_e / math.sqrt(den)
