"""The verdict's sentences on the hopper: EN 1991-4 section 6 and the flow pattern.

What the hopper carries (EN 1991-4's filling and discharge loads, the simulated hopper's
mean beside the model-consistent discharge curve; a flat bottom's p_vft) and whether the
silo runs in mass or funnel flow (the velocity field against Jenike's limit).
"""

from __future__ import annotations

import math

import numpy as np

from foam_bulk.case.geometry import SiloGeometry
from foam_bulk.post.numbers import ReportNumbers

__all__ = ["flow_sentence", "hopper_sentences"]


def _kpa(x: float | None) -> str:
    return "n/a" if x is None or not math.isfinite(x) else f"{x / 1e3:.3g} kPa"


def _bottom_mean(n: ReportNumbers) -> float | None:
    b = None if n.profiles is None else n.profiles.bottom
    if b is None or not len(b.radius_m):
        return None
    ok = np.isfinite(b.normal_stress_Pa)
    return float(np.mean(b.normal_stress_Pa[ok])) if ok.any() else None


def _flat(n: ReportNumbers) -> str:
    h = n.en1991_hopper
    assert h is not None
    mean = _bottom_mean(n)
    return (f"EN 1991-4 on the flat bottom: p_vft = C_b p_vf = {_kpa(h.p_vft_Pa)} (6.2, "
            f"C_b {h.C_b:g}); the simulated bottom's normal stress averages {_kpa(mean)} "
            "over its faces.")


def hopper_sentences(n: ReportNumbers, silo: SiloGeometry) -> list[str]:
    """EN 1991-4's hopper loads and the simulated hopper's mean against them."""
    h = n.en1991_hopper
    out = []
    if h is not None and h.bottom == "flat bottom":
        out.append(_flat(n))
    elif h is not None and h.F_f is not None and h.F_e is not None:
        shape = "cone" if h.S == 2 else "wedge"
        out.append(
            f"EN 1991-4's hopper loads ({h.bottom}, a {shape}; Table 3.1's K {h.K:.3g}, "
            f"mu_h {h.mu_h or math.nan:.3g}, phi_i {h.phi_i_deg or math.nan:.3g} deg; p_vft "
            f"{_kpa(h.p_vft_Pa)}): at the transition p_nf {_kpa(h.F_f * h.p_vft_Pa)} on "
            f"filling, p_ne {_kpa(h.F_e * h.p_vft_Pa)} on discharge.")
    ratio, mean = n.hopper_mean_normal_ratio_to_en1991_model, n.hopper_mean_normal_stress_Pa
    m = None if h is None else h.model
    if mean is not None and ratio is not None and m is not None and not silo.flat_bottom:
        lo, hi = n.hopper_mean_heights_m or [math.nan, math.nan]
        out.append(
            f"The simulated hopper wall's mean normal stress (z = {lo:.2f}-{hi:.2f} m, below "
            f"the switch band) is {_kpa(mean)}, {ratio:.3f} times EN's discharge curve with "
            f"the simulated solid and wall (phi_i {m.phi_i_deg:.3g} deg, mu_h {m.mu_h:.3g}) "
            f"and the simulation's own vertical stress at the transition (p_vft "
            f"{_kpa(m.p_vft_Pa)}); the switch peak and band are not part of EN's hopper curve.")
    return out


def _slowest(n: ReportNumbers) -> float | None:
    if n.profiles is None:
        return None
    src = n.profiles.bottom if n.profiles.bottom is not None else None
    ratio = src.slide_ratio if src is not None else None
    if ratio is None:
        wall = n.profiles.wall
        if wall.slide_ratio is None:
            return None
        ratio = wall.slide_ratio[np.asarray(wall.part) == "hopper"]
    ratio = ratio[np.isfinite(ratio)]
    return float(ratio.min()) if ratio.size else None


def _jenike(n: ReportNumbers) -> str:
    lim, jp = n.jenike_mass_flow_limit_deg, n.flow_pattern_jenike
    if lim is None:
        return "Jenike: " + ("funnel flow (a flat bottom)" if jp == "funnel"
                             else "mass-flow limit not evaluated (a plane hopper)")
    return (f"Jenike's mass-flow limit for this wall (phi_x {n.jenike_wall_friction_deg:.3g} "
            f"deg) and delta {n.jenike_delta_deg or math.nan:.3g} deg ({n.jenike_delta_source})"
            f" is {lim:.3g} deg: {jp} flow expected")


def flow_sentence(n: ReportNumbers) -> list[str]:
    """Mass or funnel flow, from the velocity field, beside Jenike's limit."""
    if n.flow_pattern is None:
        return []
    frac = n.flow_slide_fraction or 0.01
    wall = "bottom" if n.profiles is not None and n.profiles.bottom is not None else \
        "hopper wall"
    if n.flow_pattern == "mass":
        slow = _slowest(n)
        text = (f"The velocity field shows mass flow: every face of the {wall} slides "
                f"(the slowest at {100 * (slow or math.nan):.3g} % of its section's mean "
                f"velocity, more than {100 * frac:g} %)")
    else:
        share = n.stagnant_hopper_wall_fraction or 0.0
        text = (f"The velocity field shows funnel flow: {100 * share:.0f} % of the {wall}'s "
                f"length does not slide (at most {100 * frac:g} % of its section's mean "
                "velocity): a stagnant zone")
        ch = n.flow_channel_boundary_m
        if ch:
            text += (f", the flow channel's boundary from z = {ch[0][0]:.2f} to "
                     f"{ch[-1][0]:.2f} m (section.png)")
    agree = n.flow_pattern_agrees_with_jenike
    verdict = "" if agree is None else ("; they agree" if agree else "; they DISAGREE")
    return [f"{text}. {_jenike(n)}{verdict}."]
