"""The words of a filling report: the verdict, report.md's numbers and definitions.

The silo at rest (bulkStressFoam) beside Janssen with K = lambda, the lateral pressure
ratio, the hopper's corner (singular for a rigid wall: its peak is not a design value) and
EN 1991-4's filling loads with K = 1.1 lambda (Annex C).
"""

from __future__ import annotations

import math
from typing import Any

from foam_bulk.case.geometry import SiloGeometry
from foam_bulk.post.numbers import ReportNumbers
from foam_bulk.post.verdict import finite

__all__ = ["JANSSEN_TOLERANCE", "LATERAL_TOLERANCE", "definitions", "filling_rows",
           "filling_verdict", "hopper_lines"]

#: the agreement with Janssen (K = lambda) the verdict calls "within"
JANSSEN_TOLERANCE = 0.05
#: the same for the lateral pressure ratio against lambda
LATERAL_TOLERANCE = 0.10


def _kpa(x: float | None) -> str:
    return "n/a" if x is None or not math.isfinite(x) else f"{x / 1e3:.3g} kPa"


def _z(z: float | None) -> str:
    return "z = n/a" if z is None or not math.isfinite(z) else f"z = {z:.2f} m"


def _convergence(n: ReportNumbers) -> str:
    if n.converged:
        return f"The filled silo is at rest: {n.run_reason}."
    if n.status == "finished":
        return (f"NOT at rest ({n.run_reason}): the numbers are those of the last write, "
                "not the model's answer.")
    return (f"NOT converged ({n.status}: {n.run_reason}): the numbers are those of the write "
            f"at {n.time:g}, not the model's answer.")


def _within(ratio: float, tol: float) -> str:
    return f"{100 * (ratio - 1):+.1f} %, {'within' if abs(ratio - 1) <= tol else 'outside'} " \
           f"{100 * tol:g} %"


def _shaft(n: ReportNumbers) -> list[str]:
    out = []
    sn, sj, lam = (n.max_shaft_wall_normal_stress_Pa,
                   n.janssen_filling_max_wall_normal_stress_Pa, n.janssen_filling_K)
    jm = n.janssen_model_consistent
    if sn is not None and sj and lam and finite(sn) and finite(sj):
        law = (f"tau_w = {jm.wall_cohesion_Pa:.4g} Pa + {jm.wall_slope:.3f} sigma_n"
               if jm is not None else "the wall's friction")
        out.append(f"The shaft's largest wall normal stress is {_kpa(sn)} at "
                   f"{_z(n.max_shaft_wall_normal_stress_height_m)}, {sn / sj:.3f} times "
                   f"Janssen's with K = lambda = {lam:.4g} and the wall's {law}, {_kpa(sj)} "
                   f"({_within(sn / sj, JANSSEN_TOLERANCE)}).")
    k = n.shaft_lateral_pressure_ratio
    if finite(k) and k is not None and lam:
        out.append(f"The lateral pressure ratio (wall sigma_n over the section-mean sigma_v, "
                   f"median over the shaft one diameter from either end) is {k:.4f}; lambda "
                   f"is {lam:.4f} ({_within(k / lam, LATERAL_TOLERANCE)}).")
    ratio = n.ratio_to_janssen
    if ratio is not None and math.isfinite(ratio):
        out.append(f"The shaft's largest section-mean vertical stress is "
                   f"{_kpa(n.max_shaft_vertical_stress_Pa)} at "
                   f"{_z(n.max_shaft_vertical_stress_height_m)}, {ratio:.3f} times Janssen's "
                   f"{_kpa(n.janssen_model_consistent_max_vertical_stress_Pa)}.")
    mob = n.shaft_wall_friction_mobilised
    if mob is not None and math.isfinite(mob):
        state = "slides on it (full friction, as Janssen assumes)" if abs(mob - 1) <= 0.05 \
            else "sticks below it in part (less friction than Janssen assumes)"
        out.append(f"The shaft's wall shear stress is {100 * mob:.0f} % of the wall's yield "
                   f"locus (median): the bed {state}.")
    return out


def _hopper(n: ReportNumbers, silo: SiloGeometry) -> list[str]:
    if silo.flat_bottom:
        return [f"The largest wall normal stress is {_kpa(n.max_wall_normal_stress_Pa)} at "
                f"{_z(n.max_wall_normal_stress_height_m)} (flat bottom)."]
    text = (f"In the hopper the largest wall normal stress is "
            f"{_kpa(n.max_wall_normal_stress_Pa)} at {_z(n.max_wall_normal_stress_height_m)}"
            f"; at the transition {_kpa(n.transition_wall_normal_stress_Pa)}, the mean over "
            f"D/4 either side {_kpa(n.switch_band_mean_normal_stress_Pa)}. The peak sits at "
            "the rigid wall's corner, where the stress is singular: it grows with the mesh "
            "and is not a design value (docs/filling.md)")
    hop = n.en1991_hopper
    if hop and hop.F_f is not None and hop.model is not None:
        model = hop.model
        text += (f"; EN 1991-4's filling p_nf at the transition is "
                 f"{_kpa(hop.F_f * hop.p_vft_Pa)} (EN's p_vf), "
                 f"{_kpa(model.F_f * model.p_vft_Pa)} from the simulation's p_vf "
                 f"{_kpa(model.p_vft_Pa)} ({hop.bottom})")
    return [text + "."]


def _codes(n: ReportNumbers) -> list[str]:
    en = n.en1991
    if not en:
        return []
    at = en.at_transition
    return [f"EN 1991-4 (K_m = {en.K_m:.3g}: {en.sources.get('K_m', '')}; mu_m = "
            f"{en.mu_m:.3g}, wall {en.wall_class}) at the transition: filling p_hf "
            f"{_kpa(at.p_hf_Pa)}, discharge p_he {_kpa(at.p_he_Pa)} (C_h = {en.C_h:g}); "
            f"vertical p_vf {_kpa(at.p_vf_Pa)}."]


def filling_verdict(n: ReportNumbers, silo: SiloGeometry, extra: Any) -> list[str]:
    """A few sentences a silo engineer reads first (``extra``: the FillingFields)."""
    out = [_convergence(n)]
    out += _shaft(n) + _hopper(n, silo) + _codes(n)
    yielded = round(float(extra.yielded.sum())) if extra is not None else None
    if yielded is not None:
        out.append(f"{yielded} of {n.cells} cells are on the cone (eq 3): "
                   + ("the bed is elastic everywhere." if yielded == 0 else
                      "they yield where wall shear adds to the K_o state (near the wall and "
                      "the transition)."))
    return out


def _num(x: Any, scale: float = 1.0, unit: str = "", digits: int = 4) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "n/a"
    return f"{x * scale:.{digits}g}{(' ' + unit) if unit else ''}"


def filling_rows(n: ReportNumbers) -> list[tuple[str, str]]:
    """The headline numbers of report.md's table."""
    kpa = 1e-3
    ratio = (n.max_shaft_wall_normal_stress_Pa or math.nan) / (
        n.janssen_filling_max_wall_normal_stress_Pa or math.nan)
    return [
        ("load case", "filling: the silo at rest (bulkStressFoam)"),
        ("converged (at rest)", f"{'yes' if n.converged else 'no'} ({n.status})"),
        ("iterations / cells / wall time",
         f"{_num(n.iterations)} / {n.cells} / {_num(n.wall_time_s, unit='s', digits=3)}"),
        ("bulk density rho_b (eq 10 at Janssen's mean vertical stress)",
         _num(n.bulk_density_kg_m3, unit="kg/m3")),
        ("largest wall normal stress of the shaft",
         f"{_num(n.max_shaft_wall_normal_stress_Pa, kpa, 'kPa')} at z = "
         f"{_num(n.max_shaft_wall_normal_stress_height_m, unit='m', digits=3)}"),
        ("Janssen, K = lambda, the wall's friction, at the transition (K sigma_v)",
         _num(n.janssen_filling_max_wall_normal_stress_Pa, kpa, "kPa")),
        ("ratio", _num(ratio, digits=4)),
        ("lateral pressure ratio (median, one D from either end) / lambda",
         f"{_num(n.shaft_lateral_pressure_ratio)} / {_num(n.janssen_filling_K)}"),
        ("largest section-mean vertical stress in the shaft / Janssen (K = lambda)",
         f"{_num(n.max_shaft_vertical_stress_Pa, kpa, 'kPa')} / "
         f"{_num(n.janssen_model_consistent_max_vertical_stress_Pa, kpa, 'kPa')}"),
        ("EN 1991-4 p_vf at the transition", _num(n.janssen_en1991_max_vertical_stress_Pa,
                                                  kpa, "kPa")),
        ("wall normal stress at the transition / mean within D/4 of it",
         f"{_num(n.transition_wall_normal_stress_Pa, kpa, 'kPa')} / "
         f"{_num(n.switch_band_mean_normal_stress_Pa, kpa, 'kPa')}"),
        ("largest wall normal stress (the hopper's corner: singular, not a design value)",
         f"{_num(n.max_wall_normal_stress_Pa, kpa, 'kPa')} at z = "
         f"{_num(n.max_wall_normal_stress_height_m, unit='m', digits=3)}"),
        ("largest wall shear stress", _num(n.max_wall_shear_stress_Pa, kpa, "kPa")),
        ("shaft's wall shear over the wall's yield locus (median)",
         _num(n.shaft_wall_friction_mobilised, digits=3)),
    ]


def hopper_lines(n: ReportNumbers) -> list[str]:
    """report.md's lines on EN 1991-4's hopper filling loads."""
    hop = n.en1991_hopper
    if not hop or hop.F_f is None or hop.n_f is None or hop.mu_heff is None:
        return []
    lines = ["", "| EN 1991-4 section 6, filling | K | mu_h | p_vft at the transition | F_f | "
             "n | p_nf at the transition |", "|---|---|---|---|---|---|---|"]
    rows = [("EN's characteristic p_vf", hop.K, hop.mu_heff, hop.p_vft_Pa, hop.F_f, hop.n_f)]
    if hop.model is not None:
        m = hop.model
        rows.append(("the simulation's p_vf (model-consistent)", m.K, m.mu_heff, m.p_vft_Pa,
                     m.F_f, m.n_f))
    for name, k, mu, p_vft, f_f, n_f in rows:
        lines.append(f"| {name} | {k:.3g} | {mu:.3g} | {p_vft / 1e3:.4g} kPa | {f_f:.3g} | "
                     f"{n_f:.3g} | {f_f * p_vft / 1e3:.4g} kPa |")
    return lines


def definitions(n: ReportNumbers) -> str:
    lam = n.janssen_filling_K
    return (
        "The filled silo at rest, bulkStressFoam (docs/filling.md): a solid with Poisson's "
        f"ratio from lambda = {_num(lam)} (eq 9), the eq 10 stiffness, the cone (eq 3) and a "
        "Coulomb wall. Stresses are in Pa, compressive positive: the wall normal stress "
        "sigmaN and the wall's tangential traction on the material (tau_w > 0: the solid "
        "drags the wall down), as the wall condition writes them; the vertical stress "
        "-sigma_zz averaged over each layer of cells (volume-weighted). z is the height above "
        "the outlet (the closed gate). Janssen: K = lambda, tau_w = adhesion + mu sigma_n, "
        "sigma_n = K sigma_v; EN 1991-4 with K_m = 1.1 lambda (Annex C) unless the scene or "
        "--en1991-K gives K. All profiles are in report.json.")
