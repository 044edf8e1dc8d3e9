"""Janssen's shaft stresses for the model of the seed paper, as estimates for a scene.

The CFD model's normal stress is the isotropic pressure p (the viscous part adds only
deviatoric stress, which vanishes in the plug that moves down the shaft), so in the shaft
sigma_v = sigma_h = p (K = 1). At a no-slip wall the material yields in shear, so the
wall shear stress is the material's shear strength q0/sqrt(3) with q0 from the cone
(eq 3), tau_w = (d + p tan(phi_beta))/sqrt(3). With d = d0 + md p_e (eq 6):

- state critical (p_e = p): tau_w = c_w + k p with c_w = d0/sqrt(3),
  k = (tan(phi_beta) + md)/sqrt(3);
- state density or history (p_e fixed by the bulk density, eq 5): c_w = d/sqrt(3),
  k = tan(phi_beta)/sqrt(3).

The force balance of a slice, A dsigma/dz = rho_b g A - U tau_w, gives (depth z below
the top, A/U = D/4 for a round shaft, B/2 for a slot):

    sigma(z) = (rho_b g A/U - c_w)/k * (1 - exp(-k z U/A))          (Janssen 1895)

A friction wall (bulkFrictionWall) has its own yield locus instead, tau_w = adhesion +
mu_w p. :func:`wall_law` is that choice, for the scene's estimates (the bulk density,
whether the cap matters) and for the report's model-consistent reference alike.

:class:`ModelShaft` couples Janssen with eq 5: the bulk density that is eq 5's at
Janssen's mean shaft pressure (:meth:`ModelShaft.bulk_density`, a fixed point).

The filled silo at rest (the load case filling, bulkStressFoam) is a solid whose lateral
ratio is the lambda-meter's, K = lambda (eq 9: K_o = nu/(1 - nu) = lambda), on a Coulomb
wall tau_w = a_w + mu_w sigma_n with sigma_n = K sigma_v (:func:`filling_wall_law`: the
same slice balance with c_w = a_w, k = mu_w K). Its bulk density is the compaction
density of eq 10 at the mean stress of confined compaction, p_lambda = (1 + 2 lambda)
sigma_v/3, with sigma_v Janssen's mean over the shaft: :class:`FilledShaft`, the same
fixed point with eq 10 in place of eq 5.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from foam_bulk.errors import FitError
from foam_bulk.model.drucker_prager import p_lambda_of_sigma_v, p_of_rho_b, rho_b_of_p

__all__ = [
    "GRAVITY",
    "FilledShaft",
    "JanssenEstimate",
    "ModelShaft",
    "WallLaw",
    "estimate",
    "filling_wall_law",
    "shaft_stress",
    "shaft_stress_profile",
    "wall_law",
]

GRAVITY = 9.81  # m/s2


@dataclass(frozen=True)
class WallLaw:
    """Wall shear stress tau_w = cohesion + slope * p [Pa] of the shaft's wall."""

    cohesion: float  # Pa
    slope: float  # -


@dataclass(frozen=True)
class JanssenEstimate:
    """Janssen's vertical stress in the shaft [Pa] for one bulk density."""

    rho_b: float  # kg/m3
    shaft_height: float  # m
    hydraulic_ratio: float  # A/U, m
    wall: WallLaw
    asymptote: float  # Pa, the stress deep in an infinitely tall shaft
    sigma_max: float  # Pa, at the bottom of the shaft
    sigma_mean: float  # Pa, averaged over the shaft's height


def wall_law(
    wall_type: str,
    *,
    tan_phi_beta: float,
    d0: float,
    md: float,
    state: str,
    p_e: float | None = None,
    mu: float | None = None,
    adhesion_Pa: float = 0.0,
) -> WallLaw:
    """The wall shear stress of the model's wall condition, tau_w = c_w + k p [Pa].

    ``noSlip``: the material yields in shear at the wall, tau_w = q0/sqrt(3) on the cone
    (eq 3) with d = d0 + md p_e (eq 6): in state ``critical`` (p_e = p) c_w = d0/sqrt(3),
    k = (tan phi_beta + md)/sqrt(3); otherwise p_e is fixed by the bulk density (eq 5) and
    c_w = (d0 + md p_e)/sqrt(3), k = tan phi_beta/sqrt(3). ``friction``: the wall's yield
    locus tau_w = adhesion + mu p. Raises ValueError for any other wall.
    """
    root3 = math.sqrt(3.0)
    if wall_type == "noSlip":
        if state == "critical" or p_e is None:
            return WallLaw(d0 / root3, (tan_phi_beta + md) / root3)
        return WallLaw((d0 + md * p_e) / root3, tan_phi_beta / root3)
    if wall_type == "friction" and mu is not None:
        return WallLaw(adhesion_Pa, mu)
    msg = f"[wall] type = {wall_type!r}: no model-consistent Janssen for this wall condition"
    raise ValueError(msg)


def shaft_stress(depth: float, rho_b: float, hydraulic_ratio: float, wall: WallLaw) -> float:
    """Janssen's vertical stress [Pa] at ``depth`` m below the top of the fill."""
    drive = rho_b * GRAVITY * hydraulic_ratio - wall.cohesion
    if drive <= 0:
        return 0.0
    if wall.slope <= 0:
        return drive * depth / hydraulic_ratio
    return drive / wall.slope * (1 - math.exp(-wall.slope * depth / hydraulic_ratio))


def shaft_stress_profile(depth_m: NDArray[np.float64], rho_b: float, hydraulic_ratio: float,
                         wall: WallLaw) -> NDArray[np.float64]:
    """:func:`shaft_stress` [Pa] at each depth (negative depths count as 0)."""
    return np.array([shaft_stress(float(z), rho_b, hydraulic_ratio, wall)
                     for z in np.maximum(depth_m, 0.0)])


def estimate(
    rho_b: float, shaft_height: float, hydraulic_ratio: float, wall: WallLaw
) -> JanssenEstimate:
    """Largest and mean vertical stress of a shaft ``shaft_height`` m tall."""
    drive = rho_b * GRAVITY * hydraulic_ratio - wall.cohesion
    h, a = shaft_height, hydraulic_ratio
    if drive <= 0:
        return JanssenEstimate(rho_b, h, a, wall, 0.0, 0.0, 0.0)
    if wall.slope <= 0:
        top = drive * h / a
        return JanssenEstimate(rho_b, h, a, wall, math.inf, top, top / 2)
    asym = drive / wall.slope
    x = wall.slope * h / a
    sigma_max = asym * (1 - math.exp(-x))
    sigma_mean = asym * (1 - (1 - math.exp(-x)) / x)
    return JanssenEstimate(rho_b, h, a, wall, asym, sigma_max, sigma_mean)


def _fixed_point(step: Callable[[float], float], start: float, iterations: int) -> float:
    """rho = step(rho) from ``start``, to a relative change of 1e-10 (at most ``iterations``
    steps): the bulk density at Janssen's stress of that density."""
    rho = start
    for _ in range(iterations):
        new = step(rho)
        converged = abs(new - rho) <= 1e-10 * rho
        rho = new
        if converged:
            break
    return rho


@dataclass(frozen=True)
class ModelShaft:
    """A shaft filled with the model's material: Janssen with the model's wall law.

    Sizes in m (``hydraulic_ratio`` A/U), the material's eq 5 (``rho_b0`` kg/m3, ``rho_s``
    kg/m3, ``Gamma``, ``p0`` Pa) and eq 3, 6 (``tan_phi_beta``, ``d0`` Pa, ``md``), its
    ``state`` and the wall (:func:`wall_law`'s ``wall_type``, ``mu``, ``adhesion_Pa``).
    """

    shaft_height: float
    hydraulic_ratio: float
    rho_b0: float
    rho_s: float
    Gamma: float
    p0: float
    tan_phi_beta: float
    d0: float
    md: float
    state: str
    wall_type: str = "noSlip"
    mu: float | None = None
    adhesion_Pa: float = 0.0

    def p_e(self, rho_b: float) -> float:
        """p_e [Pa] of a bulk density [kg/m3]: eq 5 inverted."""
        return float(p_of_rho_b(rho_b, self.rho_b0, self.rho_s, self.Gamma, self.p0))

    def estimate(self, rho_b: float) -> JanssenEstimate:
        """Janssen at ``rho_b`` [kg/m3], the wall law's p_e from eq 5 unless state critical."""
        p_e = None if self.state == "critical" else self.p_e(rho_b)
        law = wall_law(self.wall_type, tan_phi_beta=self.tan_phi_beta, d0=self.d0, md=self.md,
                       state=self.state, p_e=p_e, mu=self.mu, adhesion_Pa=self.adhesion_Pa)
        return estimate(rho_b, self.shaft_height, self.hydraulic_ratio, law)

    def bulk_density(self, iterations: int = 200) -> float:
        """The bulk density [kg/m3] that is eq 5's at Janssen's mean shaft pressure.

        Fixed-point iteration from rho_b0, to a relative change of 1e-10 (at most
        ``iterations`` steps). Raises :class:`FitError` when the cohesion carries the
        shaft's weight (Janssen's pressure is 0) or eq 5 gives no positive density.
        """
        def step(rho: float) -> float:
            est = self.estimate(rho)
            if est.sigma_mean <= 0:
                msg = (f"the cohesion d0 = {self.d0:g} Pa carries the shaft's weight "
                       f"(Janssen's pressure is 0 at rho_b = {rho:.4g} kg/m3), "
                       "so eq 5 gives no bulk density")
                raise FitError(msg)
            new = float(rho_b_of_p(est.sigma_mean, self.rho_b0, self.rho_s, self.Gamma,
                                   self.p0))
            if new <= 0:
                msg = (f"eq 5 at Janssen's mean shaft pressure {est.sigma_mean:.4g} Pa gives "
                       f"rho_b = {new:.4g} kg/m3: expected > 0")
                raise FitError(msg)
            return new

        return _fixed_point(step, self.rho_b0, iterations)


def filling_wall_law(mu: float, adhesion_Pa: float, K: float) -> WallLaw:
    """The Coulomb wall of the bed at rest in terms of the vertical stress: tau_w = a_w +
    mu_w sigma_n with sigma_n = K sigma_v, so c_w = a_w and k = mu_w K (EN 1991-4 (5.2)
    with adhesion)."""
    return WallLaw(adhesion_Pa, mu * K)


@dataclass(frozen=True)
class FilledShaft:
    """A shaft filled with the material at rest: Janssen with K = lambda on a Coulomb wall.

    Sizes in m (``hydraulic_ratio`` A/U), the lambda-meter's ``lambda_`` (eq 9) and
    compaction law (eq 10: ``rho_b_lambda`` kg/m3 at ``p0`` Pa, ``rho_s`` kg/m3,
    ``Gamma``), the wall's ``mu`` = tan(phi_w) and ``adhesion_Pa``.
    """

    shaft_height: float
    hydraulic_ratio: float
    lambda_: float
    rho_b_lambda: float
    rho_s: float
    Gamma: float
    p0: float
    mu: float
    adhesion_Pa: float = 0.0

    @property
    def K(self) -> float:
        """The lateral pressure ratio at rest: lambda (eq 9)."""
        return self.lambda_

    @property
    def law(self) -> WallLaw:
        """tau_w = a_w + mu_w K sigma_v (:func:`filling_wall_law`)."""
        return filling_wall_law(self.mu, self.adhesion_Pa, self.K)

    def estimate(self, rho_b: float) -> JanssenEstimate:
        """Janssen's vertical stress with K = lambda at ``rho_b`` [kg/m3]."""
        return estimate(rho_b, self.shaft_height, self.hydraulic_ratio, self.law)

    def max_wall_normal_stress(self, rho_b: float) -> float:
        """K sigma_v at the shaft's bottom [Pa]: the largest wall normal stress."""
        return self.K * self.estimate(rho_b).sigma_max

    def compaction_density(self, sigma_v: float) -> float:
        """Eq 10 at p_lambda = (1 + 2 lambda) sigma_v/3 [kg/m3] (sigma_v [Pa])."""
        p_lambda = float(p_lambda_of_sigma_v(sigma_v, self.lambda_))
        return float(rho_b_of_p(p_lambda, self.rho_b_lambda, self.rho_s, self.Gamma, self.p0))

    def bulk_density(self, iterations: int = 200) -> float:
        """The bulk density [kg/m3] that is eq 10's at Janssen's mean vertical stress.

        Fixed-point iteration from rho_b_lambda, to a relative change of 1e-10 (at most
        ``iterations`` steps). Raises :class:`FitError` when the adhesion carries the
        shaft's weight (Janssen's stress is 0) or eq 10 gives no positive density.
        """
        def step(rho: float) -> float:
            est = self.estimate(rho)
            if est.sigma_mean <= 0:
                msg = (f"the wall adhesion {self.adhesion_Pa:g} Pa carries the shaft's weight "
                       f"(Janssen's stress is 0 at rho_b = {rho:.4g} kg/m3), so eq 10 gives "
                       "no bulk density")
                raise FitError(msg)
            new = self.compaction_density(est.sigma_mean)
            if new <= 0:
                msg = (f"eq 10 at Janssen's mean vertical stress {est.sigma_mean:.4g} Pa gives "
                       f"rho_b = {new:.4g} kg/m3: expected > 0")
                raise FitError(msg)
            return new

        return _fixed_point(step, self.rho_b_lambda, iterations)
