"""The equations of the seed paper's model: a Drucker-Prager cone with a compressive cap.

Pure functions of plain numbers for the paper's equations 2-14 and the Mohr-circle
construction of its sec 4, each citing its equation: the flow rule (eq 2), the cone and
the cap (eqs 3, 4), the steady-state density (eq 5), the hardening of the cohesion and of
the cap (eqs 6, 7), the Jenike-Drucker-Prager conversions (eqs 8, 11, 12) and the
lambda-meter (eqs 9, 10, 13, 14). :class:`foam_bulk.model.material.Material` is built on
them.

Units are SI throughout: stresses and pressures in Pa, densities in kg/m3, angles in rad.
``p`` is the mean (hydrostatic) solid stress, ``q`` the equivalent (von Mises) shear
stress, ``p_e`` the mean stress at steady-state flow that belongs to the current bulk
density. The vectorised functions accept a float or a float numpy array and return the
same kind.
"""

from __future__ import annotations

import math
from typing import TypeVar, cast

import numpy as np
from numpy.typing import NDArray

from foam_bulk.errors import FitError

__all__ = [
    "SIGMA3_RATIO",
    "Real",
    "apparent_viscosity",
    "c_of_d",
    "c_of_fc",
    "cap_R",
    "cap_R_through",
    "cohesion_d",
    "confined_lateral_ratio",
    "d_of_c",
    "fc_of_c",
    "mohr_circle_tangent",
    "p_e_of_principal",
    "p_lambda_of_sigma_v",
    "p_of_rho_b",
    "phi_i_of_tan_phi_beta",
    "q0_cone_cap",
    "q_lambda_of",
    "rho_b_of_p",
    "tan_phi_beta_of_phi_i",
]

#: sigma3 = SIGMA3_RATIO (sigma1 + sigma2)/2 at steady-state flow (Nowak's assumption, sec 4)
SIGMA3_RATIO = 0.65

Real = TypeVar("Real", float, NDArray[np.float64])


def rho_b_of_p(p: Real, rho_b_ref: float, rho_s: float, Gamma: float, p0: float) -> Real:
    """Bulk density [kg/m3] at mean stress ``p`` [Pa].

    eq 5 (steady-state flow: ``p = p_e``, ``rho_b_ref = rho_b0``) and eq 10 (uniaxial
    compaction: ``p = p_lambda``, ``rho_b_ref = rho_b_lambda``):
    ``rho_b = rho_b_ref + rho_s Gamma ln(p/p0)``; ``rho_s`` particle density [kg/m3],
    ``Gamma`` [-], ``p0`` reference pressure [Pa].
    """
    return cast(Real, rho_b_ref + rho_s * Gamma * np.log(np.divide(p, p0)))


def p_of_rho_b(rho_b: Real, rho_b_ref: float, rho_s: float, Gamma: float, p0: float) -> Real:
    """Mean stress [Pa] at which the bulk density is ``rho_b`` [kg/m3]: eq 5 / eq 10 inverted.

    ``p = p0 exp((rho_b - rho_b_ref)/(rho_s Gamma))``; ``Gamma`` must not be 0.
    """
    return cast(Real, p0 * np.exp((rho_b - rho_b_ref) / (rho_s * Gamma)))


def cohesion_d(p_e: Real, d0: float, md: float) -> Real:
    """Equivalent cohesion d [Pa] at steady-state pressure ``p_e`` [Pa]: eq 6, ``d0 + md p_e``."""
    return cast(Real, d0 + md * p_e)


def cap_R(p_e: Real, R0: float, GammaR: float, p0: float) -> Real:
    """Cap parameter R [-] at ``p_e`` [Pa]: eq 7, ``R0 + GammaR ln(p_e/p0)``."""
    return cast(Real, R0 + GammaR * np.log(np.divide(p_e, p0)))


def fc_of_c(c: float, phi_i: float) -> float:
    """Uniaxial compressive strength fc [Pa] from the yield locus' intercept c [Pa]: eq 8.

    ``c = (1 - sin phi_i)/(2 cos phi_i) fc``; ``phi_i`` [rad] the yield locus' slope angle.
    """
    return 2.0 * math.cos(phi_i) * c / (1.0 - math.sin(phi_i))


def c_of_fc(fc: float, phi_i: float) -> float:
    """Cohesion c [Pa] from fc [Pa]: eq 8."""
    return (1.0 - math.sin(phi_i)) / (2.0 * math.cos(phi_i)) * fc


def tan_phi_beta_of_phi_i(phi_i: float) -> float:
    """Drucker-Prager cone slope tan(phi_beta) [-] from phi_i [rad] (plane strain): eq 11."""
    s = math.sin(phi_i)
    return math.sqrt(3.0) * s / math.sqrt(1.0 + s * s / 3.0)


def phi_i_of_tan_phi_beta(tan_phi_beta: float) -> float:
    """phi_i [rad] from tan(phi_beta): eq 11 inverted, ``sin phi_i = t/sqrt(3 - t^2/3)``.

    ``tan_phi_beta`` must lie in [0, 1.5) (phi_i in [0, 90 deg)).
    """
    t = tan_phi_beta
    if not 0.0 <= t < 1.5:
        msg = f"tan_phi_beta = {t:g} is outside [0, 1.5); expected the value of eq 11"
        raise FitError(msg)
    return math.asin(t / math.sqrt(3.0 - t * t / 3.0))


def d_of_c(c: float, phi_i: float) -> float:
    """Equivalent cohesion d [Pa] from the yield locus' intercept c [Pa] (plane strain): eq 12."""
    s = math.sin(phi_i)
    return math.sqrt(3.0) * math.cos(phi_i) / math.sqrt(1.0 + s * s / 3.0) * c


def c_of_d(d: float, phi_i: float) -> float:
    """Yield locus intercept c [Pa] from the equivalent cohesion d [Pa]: eq 12 inverted."""
    s = math.sin(phi_i)
    return d * math.sqrt(1.0 + s * s / 3.0) / (math.sqrt(3.0) * math.cos(phi_i))


def cap_R_through(p_lambda: float, q_lambda: float, p_e: float, d: float,
                  tan_phi_beta: float) -> float:
    """Cap parameter R [-] of the cap at ``p_e`` through the point (p_lambda, q_lambda): eq 13.

    ``R^2 = (p_lambda - p_e)^2 / ((d + p_e tan phi_beta)^2 - q_lambda^2)``; all stresses in
    Pa. Raises :class:`FitError` if ``q_lambda >= d + p_e tan phi_beta`` (no such cap).
    """
    a = d + p_e * tan_phi_beta
    if not q_lambda < a:
        msg = (f"q_lambda = {q_lambda:.6g} Pa >= d + p_e tan(phi_beta) = {a:.6g} Pa "
               f"(p_lambda = {p_lambda:.6g} Pa, p_e = {p_e:.6g} Pa); "
               "expected the compaction point below the cone's apex of the cap (eq 13)")
        raise FitError(msg)
    return math.sqrt((p_lambda - p_e) ** 2 / (a * a - q_lambda * q_lambda))


def p_lambda_of_sigma_v(sigma_v: Real, lambda_: float) -> Real:
    """Mean stress [Pa] in uniaxial compaction: ``sigma_v (1 + 2 lambda)/3`` (with eq 9)."""
    return cast(Real, sigma_v * (1.0 + 2.0 * lambda_) / 3.0)


def q_lambda_of(p_lambda: Real, lambda_: float) -> Real:
    """Equivalent shear stress [Pa] in uniaxial compaction: eq 14, ``3 p (1-l)/(1+2 l)``."""
    return cast(Real, 3.0 * p_lambda * (1.0 - lambda_) / (1.0 + 2.0 * lambda_))


def confined_lateral_ratio(sigma_v: float, lambda_: float, tan_phi_beta: float, d0: float,
                           md: float, pe_over_p: float) -> float:
    """sigma_h/sigma_v [-] of a bed at rest in confined compaction at ``sigma_v`` [Pa]:
    lambda (eq 9) while the K_o state lies inside the cone, else the cone's (eq 3 with
    eq 6, p_e = pe_over_p p, the radial return at fixed p): sigma_v - sigma_h = q0 =
    d0 + t p with t = tan(phi_beta) + md pe_over_p and p = (sigma_v + 2 sigma_h)/3, so
    sigma_h = (sigma_v (3 - t) - 3 d0)/(3 + 2 t)."""
    if not sigma_v > 0:
        return lambda_
    t = tan_phi_beta + md * pe_over_p
    cone = (sigma_v * (3.0 - t) - 3.0 * d0) / (3.0 + 2.0 * t)
    return max(lambda_, cone / sigma_v)


def p_e_of_principal(sigma1: float, sigma2: float) -> float:
    """Mean stress p_e [Pa] at steady-state flow from the Mohr circle's sigma1, sigma2 [Pa].

    sec 4: ``sigma3 = 0.65 (sigma1 + sigma2)/2`` and ``p_e = (sigma1 + sigma2 + sigma3)/3``.
    """
    sigma3 = SIGMA3_RATIO * (sigma1 + sigma2) / 2.0
    return (sigma1 + sigma2 + sigma3) / 3.0


def q0_cone_cap(p: Real, p_e: float | NDArray[np.float64], tan_phi_beta: float,
                d: float | NDArray[np.float64], R: float | NDArray[np.float64]) -> Real:
    """Static equivalent yield stress q0 [Pa] at mean stress ``p`` [Pa]: eqs 3 and 4.

    Cone (eq 3) ``q0 = d + p tan(phi_beta)`` for ``p <= p_e``, never below 0 (in tension
    only the cohesion or less is left); cap (eq 4)
    ``q0 = sqrt(R^2 (d + p_e tan(phi_beta))^2 - (p - p_e)^2)/R`` for ``p > p_e``, 0 at and
    beyond the cap's end ``p_e + R (d + p_e tan(phi_beta))`` (never NaN). Independent of how
    p_e is known: pass p_e, d (eq 6) and R (eq 7) for the material's state. Broadcasts;
    the result is a float only when all inputs are scalars (pass ``p`` as an array then).
    """
    pa = np.asarray(p, dtype=float)
    pe = np.asarray(p_e, dtype=float)
    da = np.asarray(d, dtype=float)
    ra = np.asarray(R, dtype=float)
    apex = da + pe * tan_phi_beta
    cone = np.maximum(da + pa * tan_phi_beta, 0.0)
    dp = pa - pe
    with np.errstate(divide="ignore", invalid="ignore"):
        cap = np.sqrt(np.maximum(ra * ra * apex * apex - dp * dp, 0.0)) / ra
    out = np.where(pa <= pe, cone, np.where(ra > 0.0, cap, 0.0))
    if out.ndim == 0:
        return cast(Real, float(out))
    return cast(Real, out)


def apparent_viscosity(q0: Real, gamma_dot: Real, *, rho_b: float, eta: float, nu_max: float,
                       gamma_dot_min: float) -> Real:
    """Kinematic apparent viscosity [m2/s] of eq 2, as the plug-in computes it:
    ``min(nu_max, (q0/(sqrt(3) max(gamma_dot, gamma_dot_min)) + eta)/rho_b)``."""
    rate = np.maximum(gamma_dot, gamma_dot_min)
    return cast(Real, np.minimum(nu_max, (q0 / (math.sqrt(3.0) * rate) + eta) / rho_b))


def mohr_circle_tangent(sigma_pre: float, tau_pre: float, tan_phi_i: float,
                        c: float) -> tuple[float, float, bool]:
    """Steady-state Mohr circle of a yield locus (sec 4): ``(sigma1, sigma2, above)``.

    The circle passes through the pre-shear point (sigma_pre, tau_pre) [Pa] and is tangent
    to the linearised yield locus ``tau = tan_phi_i sigma + c`` with the tangent point at
    sigma <= sigma_pre (the smaller of the two candidate circles). If the pre-shear point
    lies above the line no such circle exists; the circle tangent at sigma_pre is returned
    and the flag ``above`` is True. sigma1 and sigma2 give p_e (sec 4,
    :func:`p_e_of_principal`) and fc (eq 8).
    """
    phi = math.atan(tan_phi_i)
    sn, cs = math.sin(phi), math.cos(phi)
    # above the line, beyond rounding (a pre-shear point exactly at the tangent point is fine)
    above = tau_pre - (tan_phi_i * sigma_pre + c) > 1e-12 * (abs(tau_pre) + abs(c))
    if not above:
        # centre s, radius r = s sin(phi) + c cos(phi); (sigma_pre - s)^2 + tau_pre^2 = r^2
        a = cs * cs
        b = -2.0 * (sigma_pre + c * sn * cs)
        cc = sigma_pre * sigma_pre + tau_pre * tau_pre - c * c * cs * cs
        disc = max(b * b - 4.0 * a * cc, 0.0)
        qq = -0.5 * (b - math.sqrt(disc)) if b < 0.0 else -0.5 * (b + math.sqrt(disc))
        roots = sorted(r for r in (qq / a, cc / qq if qq != 0.0 else qq / a))
        s = roots[0]
        r = s * sn + c * cs
        if r > 0.0:
            return s + r, s - r, False
    tau_t = tan_phi_i * sigma_pre + c
    s = sigma_pre + tan_phi_i * tau_t
    r = tau_t / cs
    return s + r, s - r, above
