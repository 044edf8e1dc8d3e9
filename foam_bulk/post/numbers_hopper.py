"""report.json's records of the hopper: EN 1991-4 section 6 and its model-consistent variant.

The keys of the flow pattern and the hopper's means are top-level keys of
:class:`foam_bulk.post.numbers.ReportNumbers` (a study reads them by name); the records
here hold what they are computed from.
"""

# ruff: noqa: RUF009  (record.key is dataclasses.field with the unit and description)
from __future__ import annotations

from dataclasses import dataclass

from foam_bulk.post.record import Record, key

__all__ = ["En1991HopperNumbers", "HopperModelNumbers"]


@dataclass(frozen=True)
class HopperModelNumbers(Record):
    """EN 1991-4's discharge formula with the simulated solid, wall and vertical stress."""

    steep: bool = key("-", "steep by EN 1991-4 (6.1) with K and mu_h below")
    K: float = key("-", "K_m = 1.1 (1 - sin phi_i) of the material's phi_i (only in (6.1))")
    mu_h: float = key("-", "the simulated wall's friction: its wall law's tau_w/sigma_n at "
                           "p_vft")
    mu_heff: float = key("-", "mu_h (steep), the mobilised (1 - K)/(2 tan beta) (shallow)")
    phi_i_deg: float = key("deg", "the material's angle of internal friction (eq 11)")
    F_f: float = key("-", "filling factor p_nf/p_v (6.3.2; shallow: 6.4)")
    n_f: float = key("-", "exponent of p_v(x) on filling")
    F_e: float = key("-", "discharge factor p_ne/p_v (6.3.3; shallow: 6.4)")
    n_e: float = key("-", "exponent of p_v(x) on discharge")
    p_vft_Pa: float = key("Pa", "the simulation's section-mean vertical stress at the "
                                "transition (its mean over the D/4 above it)")
    sources: dict[str, str] = key("", "where each value came from")


@dataclass(frozen=True)
class En1991HopperNumbers(Record):
    """EN 1991-4 section 6: the factors of the hopper's (or flat bottom's) loads."""

    bottom: str = key("", "steep hopper, shallow hopper (EN 1991-4 (6.1)) or flat bottom "
                          "(less than 5 deg to the horizontal)")
    steep: bool | None = key("-", "tan beta < (1 - K)/(2 mu_h), (6.1) (null: flat bottom)")
    S: int = key("-", "2 a conical hopper, 1 a wedge (a plane silo's)")
    beta_deg: float = key("deg", "the hopper's half-angle from the vertical (90: flat)")
    mu_h: float | None = key("-", "hopper wall friction, lower characteristic mu_m/a_mu")
    mu_heff: float | None = key("-", "mu_h (steep), the mobilised (1 - K)/(2 tan beta) "
                                     "(shallow, 6.4)")
    K: float = key("-", "lateral pressure ratio, lower characteristic K_m/a_K")
    phi_i_deg: float | None = key("deg", "angle of internal friction, upper characteristic "
                                         "a_phi phi_im (discharge)")
    b: float | None = key("-", "the empirical coefficient of F_f (6.3.2)")
    C_b: float = key("-", "bottom load magnifier, p_vft = C_b p_vf (6.2)")
    F_f: float | None = key("-", "filling factor p_nf/p_v (6.3.2; shallow: 6.4)")
    F_e: float | None = key("-", "discharge factor p_ne/p_v (6.3.3; shallow: F_f)")
    n_f: float | None = key("-", "exponent of p_v(x) on filling")
    n_e: float | None = key("-", "exponent of p_v(x) on discharge")
    eps_deg: float | None = key("deg", "eps = phi_wh + asin(sin phi_wh/sin phi_i) (steep)")
    p_vf_Pa: float = key("Pa", "EN 1991-4 p_vf (5.3) at the transition (K, mu lower)")
    p_vft_Pa: float = key("Pa", "mean vertical stress at the transition C_b p_vf (6.2)")
    h_h_m: float | None = key("m", "the hopper's apex (virtual, below the outlet) to the "
                                   "transition")
    unit_weight_N_m3: float = key("N/m3", "gamma = the case's rho_b g")
    sources: dict[str, str] = key("", "where each of K, mu_h, phi_i, p_vf, C_b, b came from")
    model: HopperModelNumbers | None = key(
        "", "the same formula with the simulated solid, wall and p_vft (null: flat bottom)")
    notes: list[str] = key("", "what applies and what does not", default=[])
