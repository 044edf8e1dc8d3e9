"""Write ``CASE/report/``: report.json, the plots, the rendering and report.md.

Post-processing reads the case and writes only into its report directory: no dictionary
is written, no OpenFOAM utility is started.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from foam_bulk._util import write_text_atomic
from foam_bulk.errors import ReportError
from foam_bulk.post.compare import compare_lines, compare_report
from foam_bulk.post.discharge_plots import discharge_pictures
from foam_bulk.post.filling_read import load_case_of
from foam_bulk.post.numbers import En1991Numbers, ReportNumbers, WriteChange
from foam_bulk.post.output import check_directory, staged_directory
from foam_bulk.post.plots import plot_report
from foam_bulk.post.reader import read_case
from foam_bulk.post.references import Options, check_options
from foam_bulk.post.render import render_section
from foam_bulk.post.report import Report, build_report, save_json
from foam_bulk.post.verdict import change_label

__all__ = ["ReportFiles", "markdown", "write_report"]


@dataclass(frozen=True)
class ReportFiles:
    """What :func:`write_report` wrote, and the report itself."""

    directory: Path
    json: Path
    markdown: Path
    images: list[Path]
    report: Report


def _num(x: Any, scale: float = 1.0, unit: str = "", digits: int = 4) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "n/a"
    return f"{x * scale:.{digits}g}{(' ' + unit) if unit else ''}"


def _ratio(x: Any) -> str:
    """A ratio to three decimals (0.998, 1.000: .3g would print 1)."""
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "n/a"
    return f"{x:.3f}"


def _change_rows(change: WriteChange | None) -> list[tuple[str, str]]:
    """A run that did not converge: how much its loads changed over its last writes."""
    if not change:
        return []
    pct = [f"{_num(v, 100, '%', 2)}" for v in
           (change.wall_normal_stress_rel_L2, change.max_shaft_vertical_stress_rel,
            change.switch_stress_peak_rel, change.switch_band_mean_normal_stress_rel)]
    return [(f"change since the write at {_num(change.previous_time)}: wall sigma_n (L2) / "
             "shaft's largest sigma_v / switch peak / switch band",
             " / ".join(pct) + f" ({change_label(change)})")]


def _number_rows(n: ReportNumbers) -> list[tuple[str, str]]:
    """The headline numbers of the table in report.md."""
    kpa = 1e-3
    rows: list[tuple[str, str]] = [
        ("converged", f"{'yes' if n.converged else 'no'} ({n.status})"
         + (f", DIVERGED at iteration {n.diverged_at_iteration}"
            if n.diverged_at_iteration is not None else "")),
        ("reported write (the run's last)", f"{n.time:g} ({n.last_written_time or n.time:g})"),
        *_change_rows(n.change_since_previous_write),
        ("iterations / cells / wall time",
         f"{_num(n.iterations)} / {n.cells} / {_num(n.wall_time_s, unit='s', digits=3)}"),
        ("bulk density rho_b", _num(n.bulk_density_kg_m3, unit="kg/m3")),
        ("largest section-averaged vertical stress in the shaft",
         f"{_num(n.max_shaft_vertical_stress_Pa, kpa, 'kPa')} at z = "
         f"{_num(n.max_shaft_vertical_stress_height_m, unit='m', digits=3)} above the outlet"),
        ("Janssen, model-consistent (K = 1, cohesion included), at the transition",
         _num(n.janssen_model_consistent_max_vertical_stress_Pa, kpa, "kPa")),
        ("ratio to Janssen", _ratio(n.ratio_to_janssen)),
        ("the same above the switch zone (D/4 above the transition), at its depth",
         f"{_num(n.max_shaft_vertical_stress_above_switch_Pa, kpa, 'kPa')}, ratio "
         f"{_ratio(n.ratio_to_janssen_above_switch)}"),
        ("share of the shaft's weight carried by the wall (Janssen)",
         f"{_num(n.wall_carried_weight_fraction, 100, '%', 3)} "
         f"({_num(n.janssen_wall_carried_weight_fraction, 100, '%', 3)})"),
        ("EN 1991-4 vertical stress p_vf (filling) at the transition",
         _num(n.janssen_en1991_max_vertical_stress_Pa, kpa, "kPa")),
        ("wall normal stress at the transition",
         _num(n.transition_wall_normal_stress_Pa, kpa, "kPa")),
        ("switch-stress peak (within D/2 of the transition; converged only with about 10 "
         "cells per nonlocal length l, this mesh: " + _num(n.cells_per_length_scale, digits=2)
         + ")",
         f"{_num(n.switch_stress_peak_Pa, kpa, 'kPa')} at z = "
         f"{_num(n.switch_stress_peak_height_m, unit='m', digits=3)} above the outlet"),
        ("switch band: mean wall normal stress within D/4 of the transition (converges "
         "with the mesh: the switch load to design with)",
         _num(n.switch_band_mean_normal_stress_Pa, kpa, "kPa")),
        ("largest wall normal stress",
         f"{_num(n.max_wall_normal_stress_Pa, kpa, 'kPa')} at z = "
         f"{_num(n.max_wall_normal_stress_height_m, unit='m', digits=3)} above the outlet"),
        ("largest wall shear stress", _num(n.max_wall_shear_stress_Pa, kpa, "kPa")),
        ("shaft's wall shear over the model's wall strength (median; Janssen: 1)",
         _num(n.shaft_wall_friction_mobilised, digits=3)),
    ]
    return rows + _discharge_rows(n)


def _discharge_rows(n: ReportNumbers) -> list[tuple[str, str]]:
    feeder = n.outlet == "feeder"
    if n.mass_flow_rate_kg_s is not None:
        rows = [("mass flow rate through the outlet (inflow at the top)" + (
                 ": imposed by the feeder outlet, not a prediction" if feeder
                 else ": free outlet, the model's prediction"),
                 f"{_num(n.mass_flow_rate_kg_s, unit='kg/s')} "
                 f"({_num(n.inflow_rate_kg_s, unit='kg/s')})")]
    else:
        rows = [("mass flow rate per metre of slot",
                 _num(n.mass_flow_rate_kg_m_s, unit="kg/(m s)"))]
    bev = n.beverloo
    bev_text = _num(n.beverloo_mass_flow_rate_kg_s, unit="kg/s")
    if bev.particle_size_m is not None:
        bev_text += f" (d = {_num(bev.particle_size_m, 1e3, 'mm', 3)})"
    if bev.hopper_factor is not None and bev.hopper_factor > 1.0:
        bev_text += (f"; times Rose and Tanaka's hopper factor {bev.hopper_factor:.3g}: "
                     f"{_num(bev.hopper_mass_flow_rate_kg_s, unit='kg/s')}")
    if not bev.valid:
        bev_text += "; conditions not met: " + "; ".join(bev.notes)
    rows.append(("Beverloo's free-outflow capacity of the outlet (C = 0.58, k = 1.5)",
                 bev_text))
    return rows


def _en1991_lines(en: En1991Numbers | None) -> list[str]:
    if not en:
        return []
    kpa = 1e-3
    lines = ["## EN 1991-4", ""]
    lines.append(
        f"Solid: {en.material or 'none named (K_m from phi_i, factors of the default row)'}"
        f", wall class {en.wall_class}; K_m = {en.K_m:.3g}, mu_m = {en.mu_m:.3g}, "
        f"a_K = {en.a_K:.3g}, a_mu = {en.a_mu:.3g}; unit weight rho_b g = "
        f"{en.unit_weight_N_m3 / 1e3:.3g} kN/m3 (the case's"
        + (f"; the table gives {en.table_unit_weight_kN_m3[0]:g}-"
           f"{en.table_unit_weight_kN_m3[1]:g} kN/m3" if en.table_unit_weight_kN_m3
           else "") + f"); {en.slenderness} silo.")
    lines += ["", "| load (Table 3.1) | K | mu | at the transition |", "|---|---|---|---|"]
    at = en.at_transition
    lc = en.load_cases
    lines.append(f"| wall normal, filling p_hf / discharge p_he | {lc['wall_normal'].K:.3g} "
                 f"| {lc['wall_normal'].mu:.3g} | {at.p_hf_Pa * kpa:.4g} / "
                 f"{at.p_he_Pa * kpa:.4g} kPa |")
    lines.append(f"| wall friction, filling p_wf / discharge p_we | "
                 f"{lc['wall_friction'].K:.3g} | {lc['wall_friction'].mu:.3g} | "
                 f"{at.p_wf_Pa * kpa:.4g} / {at.p_we_Pa * kpa:.4g} kPa |")
    lines.append(f"| vertical stress p_vf | {lc['vertical'].K:.3g} | "
                 f"{lc['vertical'].mu:.3g} | {at.p_vf_Pa * kpa:.4g} kPa |")
    return [*lines, ""]


def _hopper_lines(n: ReportNumbers) -> list[str]:
    """EN 1991-4 section 6 (the hopper, a flat bottom) and the flow pattern."""
    h, kpa = n.en1991_hopper, 1e-3
    lines = []
    if h is not None:
        lines += ["## EN 1991-4: the hopper (section 6)", "",
                  f"{h.bottom.capitalize()}" + ("" if h.bottom == "flat bottom" else
                  f" ({'cone' if h.S == 2 else 'wedge'}, beta = {h.beta_deg:g} deg, "
                  f"h_h = {_num(h.h_h_m, unit='m', digits=3)} apex to transition)")
                  + f"; p_vft = C_b p_vf = {h.C_b:g} x {_num(h.p_vf_Pa, kpa, 'kPa')}.", "",
                  "| value | EN 1991-4 (Table 3.1) | model-consistent | source (EN) |",
                  "|---|---|---|---|"]
        m = h.model
        for name, en_v, m_v, src in (
                ("K", h.K, None if m is None else m.K, h.sources.get("K", "")),
                ("mu_h (mu_heff)", h.mu_h, None if m is None else m.mu_h,
                 h.sources.get("mu_h", "")),
                ("phi_i [deg]", h.phi_i_deg, None if m is None else m.phi_i_deg,
                 h.sources.get("phi_i", "")),
                ("F_f / F_e", None, None, ""),
                ("p_vft [kPa]", h.p_vft_Pa * kpa, None if m is None else m.p_vft_Pa * kpa,
                 h.sources.get("p_vf", ""))):
            if name.startswith("F_f"):
                lines.append(f"| F_f / F_e | {_num(h.F_f, digits=3)} / {_num(h.F_e, digits=3)}"
                             f" | - / {_num(None if m is None else m.F_e, digits=3)} | "
                             "6.3.2, 6.3.3 (shallow: 6.4) |")
                continue
            lines.append(f"| {name} | {_num(en_v, digits=3)} | {_num(m_v, digits=3)} | {src} |")
        lines += ["", *[f"- {x}" for x in h.notes]] if h.notes else []
        lines.append("")
    if n.flow_pattern is not None:
        lines += ["## Flow pattern", "",
                  f"From the velocity field: **{n.flow_pattern} flow**, "
                  f"{_num(n.stagnant_hopper_wall_fraction, 100, '%', 3)} of the hopper wall "
                  "stagnant; Jenike: "
                  + (f"mass-flow limit {_num(n.jenike_mass_flow_limit_deg, digits=3)} deg "
                     f"(delta {_num(n.jenike_delta_deg, digits=3)} deg: "
                     f"{n.jenike_delta_source}), " if n.jenike_mass_flow_limit_deg is not None
                     else "") + f"{n.flow_pattern_jenike or 'not evaluated'}"
                  + ("" if n.flow_pattern_agrees_with_jenike is None else
                     (" (they agree)." if n.flow_pattern_agrees_with_jenike
                      else " (they disagree).")), ""]
    return lines


_CAPTIONS = {
    "wall_stress.png": "Wall normal and shear stress against height",
    "vertical_stress.png": "Section-averaged vertical stress against height",
    "residuals.png": "Residual history of the run",
    "section.png": "Vertical stress and speed in the mirrored section",
    "compare_wall_stress.png": "Filling and discharge: wall stresses",
    "compare_vertical_stress.png": "Filling and discharge: vertical stress",
    "discharge_history.png": "Gravity discharge: mass flow rate and fill level against time",
    "discharge_fill.png": "Gravity discharge: the powder in the section at several times",
    "discharge.gif": "Gravity discharge: the emptying silo",
}

def _wall_law_text(n: ReportNumbers) -> str:
    """The wall law of the case's wall, as the model-consistent Janssen uses it."""
    law = n.janssen_model_consistent
    if law is None:
        return "no wall law (the model-consistent Janssen curves are left out)"
    if law.wall_type == "noSlip":
        return (f"a no-slip wall, where the solid yields in shear: tau_w = q0/sqrt(3) with q0 "
                f"from eq 3 and d from eq 6, here tau_w = {law.wall_cohesion_Pa:.4g} Pa + "
                f"{law.wall_slope:.3f} sigma")
    return (f"the case's friction wall (bulkFrictionWall): tau_w = adhesion + mu sigma_n, "
            f"here {law.wall_cohesion_Pa:.4g} Pa + {law.wall_slope:.3f} sigma")


def _definitions(n: ReportNumbers) -> str:
    return (
        "Stresses are compressive positive, in Pa: the solver's kinematic p, nu and "
        "wallShearStress times rho_b. Wall normal stress rho_b (p - n.s) and wall shear "
        "stress rho_b s.t with s the wallShearStress field, n the outward normal, t the "
        "wall's upward tangent (> 0: the solid drags the wall down). Vertical stress "
        "rho_b (p - 2 nu dUz/dz) averaged over the cells of each layer (volume-weighted). "
        "z is the height above the outlet (the silo's lowest point); a depth is measured "
        "below the top of the fill (the silo's height minus z). Model-consistent Janssen: "
        "K = 1 (the model's normal stress is the isotropic p) and the wall law of "
        f"{_wall_law_text(n)}. All profiles are in report.json.")


def markdown(rep: Report, images: list[Path]) -> str:
    """report.md: the verdict, the headline numbers, the pictures, the notes."""
    lines = [f"# Silo report: {rep.data.case.name}", ""]
    lines += ["## Verdict", ""] + [f"- {v}" for v in rep.verdict] + [""]
    lines += ["## Numbers", "", "| quantity | value |", "|---|---|"]
    lines += [f"| {a} | {b} |" for a, b in _number_rows(rep.numbers)] + [""]
    lines += _en1991_lines(rep.numbers.en1991)
    lines += _hopper_lines(rep.numbers)
    lines += compare_lines(rep.numbers)
    lines += ["## Pictures", ""]
    for img in images:
        lines += [f"![{_CAPTIONS.get(img.name, img.stem)}]({img.name})", ""]
    if rep.notes:
        lines += ["## Notes", ""] + [f"- {note}" for note in rep.notes] + [""]
    lines += ["## Definitions", "", _definitions(rep.numbers), ""]
    return "\n".join(lines)


def write_report(case: Path | str, options: Options | None = None,
                 out_dir: Path | str | None = None, *, render: bool = True,
                 time: str | None = None, latest_finite: bool = False,
                 out_option: str = "", compare: Path | str | None = None,
                 series: list[Path] | None = None) -> ReportFiles:
    """Read ``case`` (the write at ``time``, the latest finite one, else the latest) and
    write its report into ``out_dir`` (default ``CASE/report``).

    The report is written into a temporary directory that replaces ``out_dir`` once
    complete: a failure leaves the old report as it was, never a half-written one; the
    old directory's other files (an export) are kept. ``out_option`` names the option
    that gave ``out_dir``, for the message if it is a file. A filling case ([load] case =
    "filling") gets its own report (:mod:`foam_bulk.post.filling_output`); ``compare``
    names a case of the other load case, drawn beside it (:mod:`foam_bulk.post.compare`).
    ``series``: the same scene on other meshes for the switch band's GCI (default:
    CASE/sequence's levels).
    """
    if load_case_of(case) == "filling":
        if series is not None:
            msg = (f"--series: {case} is a filling case: the switch band's refinement "
                   "series is a discharge's (expected a discharge case)")
            raise ReportError(msg)
        from foam_bulk.post.filling_output import write_filling_report  # it builds on this

        return write_filling_report(case, options, out_dir, time=time,
                                    latest_finite=latest_finite, out_option=out_option,
                                    compare=compare)
    check_options(options or Options())
    out = Path(out_dir) if out_dir is not None else Path(case).resolve() / "report"
    check_directory(out, out_option)
    data = read_case(case, time=time, latest_finite=latest_finite)
    rep = build_report(data, options, series)
    other = None if compare is None else compare_report(rep, Path(compare), options)
    with staged_directory(out, out_option) as tmp:
        images = plot_report(rep, tmp)
        if render:
            images.append(render_section(rep, tmp))
        if other is not None:
            images += other.plot(tmp)
        images += discharge_pictures(rep.numbers, rep.data.case, rep.data.internal, tmp)
        save_json(rep, tmp / "report.json")
        write_text_atomic(tmp / "report.md", markdown(rep, images))
    return ReportFiles(directory=out, json=out / "report.json", markdown=out / "report.md",
                       images=[out / img.name for img in images], report=rep)
