"""``foam-bulk report``: wall stresses and vertical stress of a finished silo case against
Janssen and EN 1991-4, with plots, a rendering and report.md in ``CASE/report/``."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from foam_bulk.model.en1991 import WALL_CLASSES
from foam_bulk.post.markdown import write_report
from foam_bulk.post.numbers import ReportNumbers
from foam_bulk.post.references import Options
from foam_bulk.post.verdict import change_label

__all__ = ["add_arguments", "add_time_arguments", "headline", "run"]


def add_time_arguments(parser: argparse.ArgumentParser) -> None:
    """--time and --latest-finite: which written time to read (report and export)."""
    which = parser.add_mutually_exclusive_group()
    which.add_argument("--time", metavar="T",
                       help="a written time to read instead of the latest (e.g. 400)")
    which.add_argument("--latest-finite", action="store_true",
                       help="the latest write whose p and U are finite (a diverged run)")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("case", type=Path, help="a finished case (foam-bulk make-case and run)")
    parser.add_argument("-o", "--output", type=Path, metavar="DIR",
                        help="report directory (default: CASE/report), replaced when complete")
    add_time_arguments(parser)
    parser.add_argument("--en1991-material", metavar="NAME",
                        help="EN 1991-4 Annex E solid, e.g. cement (default: the scene's "
                             "[wall] en1991_material)")
    parser.add_argument("--wall-class", choices=WALL_CLASSES,
                        help="EN 1991-4 wall class (default: the scene's, else D2)")
    parser.add_argument("--en1991-K", dest="en1991_K", type=float, metavar="K",
                        help="lateral pressure ratio K_m for the EN 1991-4 curves")
    parser.add_argument("--en1991-mu", dest="en1991_mu", type=float, metavar="MU",
                        help="wall friction coefficient mu_m for the EN 1991-4 curves")
    parser.add_argument("--particle-size", type=float, metavar="M",
                        help="particle size [m] for Beverloo (default: the scene's "
                             "[material] particle_size)")
    parser.add_argument("-q", "--quiet", action="store_true",
                        help="print only errors, not the summary")
    parser.add_argument("--series", type=Path, nargs="+", metavar="CASE",
                        help="the same scene on other mesh levels (finished cases): the "
                             "switch band's Richardson extrapolation and GCI across them "
                             "(default: the case's own coarser levels in CASE/sequence)")
    parser.add_argument("--no-render", action="store_true",
                        help="leave out the pyvista rendering (plots and numbers only)")
    parser.add_argument("--compare", type=Path, metavar="OTHER_CASE",
                        help="a case of the other load case (filling or discharge) of the same "
                             "silo: both in one wall-stress and one vertical-stress figure, and "
                             "the discharge-to-filling ratio in report.json")


def _kpa(value: float | None) -> str:
    return "n/a" if value is None or not math.isfinite(value) else f"{value / 1e3:.4g} kPa"


def _pct(value: float | None, sign: str = "") -> str:
    return "n/a" if value is None or not math.isfinite(value) else f"{100 * value:{sign}.2f} %"


def _run_line(n: ReportNumbers) -> str:
    text = (f"converged: {'yes' if n.converged else 'NO'} ({n.status}), "
            f"{n.iterations} iterations, {n.cells} cells")
    if n.diverged_at_iteration is not None:
        text += f"; DIVERGED at iteration {n.diverged_at_iteration}"
    if not n.is_last_write:
        text += f"; the write at {n.time:g} (the run's last: {n.last_written_time:g})"
    bad = sum(n.non_finite_values.values())
    return text + (f"; {bad} NaN/Inf cell or face values left out" if bad else "")


def _flow_line(n: ReportNumbers, rate: float) -> str:
    bev = n.beverloo_mass_flow_rate_kg_s
    shown = f"{rate:.4g} kg/s" if math.isfinite(rate) else "n/a"
    if n.outlet == "feeder":
        return (f"mass flow {shown}, imposed by the feeder outlet (not a prediction); "
                "Beverloo's free-outflow capacity "
                + (f"{bev:.4g} kg/s" if bev is not None else "n/a"))
    where = " through the free outlet" if n.outlet == "free" else ""
    text = (f"mass flow {shown}{where}; Beverloo "
            + (f"{bev:.4g} kg/s" if bev is not None else "n/a"))
    if n.discharge_steady is None:
        return text
    share = 100 * (n.mass_discharged_fraction or 0.0)
    if not n.discharge_steady:
        return f"{text}; NOT STEADY (not averaged); {share:.1f} % discharged"
    t0, t1 = n.mass_flow_rate_steady_s or (math.nan, math.nan)
    ratio = n.ratio_to_beverloo
    hopper = n.beverloo.hopper_factor
    hopper_text = (f" ({ratio / hopper:.3g} of it times Rose and Tanaka's hopper factor "
                   f"{hopper:.3g})"
                   if ratio is not None and hopper is not None and hopper > 1.0 else "")
    return (f"{text}; steady from {t0:.3g} to {t1:.3g} s"
            + (f", {ratio:.3g} of Beverloo{hopper_text}" if ratio is not None else "")
            + f"; {share:.1f} % discharged")


def _gci(n: ReportNumbers) -> str:
    """The switch band's GCI across its refinement series, for the headline."""
    s = n.switch_band_series
    if s is None:
        return ""
    if n.switch_band_gci is None:
        return f"; {'/'.join(s.levels)}: {s.convergence}, no GCI"
    return (f"; GCI {_pct(n.switch_band_gci)} across {'/'.join(s.levels)}, extrapolated "
            f"{_kpa(n.switch_band_extrapolated_Pa)}")


def _filling_headline(n: ReportNumbers) -> list[str]:
    sn, sj = n.max_shaft_wall_normal_stress_Pa, n.janssen_filling_max_wall_normal_stress_Pa
    ratio = sn / sj if sn is not None and sj else None
    k = n.shaft_lateral_pressure_ratio
    return [
        f"load case filling (at rest); {_run_line(n)}",
        f"shaft's largest wall normal stress {_kpa(sn)}; Janssen (K = lambda = "
        f"{n.janssen_filling_K or math.nan:.4g}) {_kpa(sj)}; ratio "
        + ("n/a" if ratio is None else f"{ratio:.3f}")
        + "; lateral pressure ratio " + ("n/a" if k is None else f"{k:.4f}"),
        f"shaft's largest vertical stress {_kpa(n.max_shaft_vertical_stress_Pa)}, Janssen "
        f"{_kpa(n.janssen_model_consistent_max_vertical_stress_Pa)}; EN 1991-4 p_vf "
        f"{_kpa(n.janssen_en1991_max_vertical_stress_Pa)}; largest wall normal stress "
        f"{_kpa(n.max_wall_normal_stress_Pa)} (the hopper's corner)",
    ]


def _compare_headline(n: ReportNumbers) -> list[str]:
    c = n.discharge_to_filling_ratio
    if c is None:
        return []
    return [f"discharge/filling, shaft wall normal stress: {c.of_largest:.3f} (largest "
            f"values), up to {c.largest:.3f} by height; EN 1991-4 C_h {c.C_h:g}"]


def headline(n: ReportNumbers) -> list[str]:
    """The report's headline numbers as lines of text."""
    if n.load_case == "filling":
        return _filling_headline(n) + _compare_headline(n)
    ratio = n.ratio_to_janssen
    lines = [
        _run_line(n),
        f"shaft's largest vertical stress {_kpa(n.max_shaft_vertical_stress_Pa)}; Janssen "
        f"(model-consistent) {_kpa(n.janssen_model_consistent_max_vertical_stress_Pa)}; ratio "
        + ("n/a" if ratio is None or not math.isfinite(ratio) else f"{ratio:.3f}")
        + f"; EN 1991-4 p_vf {_kpa(n.janssen_en1991_max_vertical_stress_Pa)}",
        f"wall normal stress at the transition {_kpa(n.transition_wall_normal_stress_Pa)}, "
        + (f"switch band mean {_kpa(n.switch_band_mean_normal_stress_Pa)} (the load to design "
           f"with{_gci(n)}), " if n.switch_band_mean_normal_stress_Pa is not None else "")
        + f"switch-stress peak {_kpa(n.switch_stress_peak_Pa)}, largest "
        f"{_kpa(n.max_wall_normal_stress_Pa)}",
    ]
    change = n.change_since_previous_write
    if change is not None:
        lines.append(
            f"since the write at {change.previous_time:g}: wall normal stress "
            f"{_pct(change.wall_normal_stress_rel_L2)} (L2), switch band "
            f"{_pct(change.switch_band_mean_normal_stress_rel, '+')}: {change_label(change)}")
    if n.mass_flow_rate_kg_s is not None or n.discharge_steady is not None:
        lines.append(_flow_line(n, n.mass_flow_rate_kg_s or math.nan))
    return lines + _hopper_lines(n) + _compare_headline(n)


def _hopper_lines(n: ReportNumbers) -> list[str]:
    """The hopper's mean against EN 1991-4's model-consistent curve; the flow pattern."""
    lines = []
    ratio = n.hopper_mean_normal_ratio_to_en1991_model
    if n.hopper_mean_normal_stress_Pa is not None:
        lines.append(f"hopper wall mean normal stress {_kpa(n.hopper_mean_normal_stress_Pa)}"
                     + ("" if ratio is None else f", {ratio:.3f} x EN 1991-4's discharge "
                        "p_ne with the simulated solid, wall and p_vft"))
    if n.flow_pattern is not None:
        share = n.stagnant_hopper_wall_fraction
        lim = n.jenike_mass_flow_limit_deg
        lines.append(f"flow pattern: {n.flow_pattern} flow"
                     + ("" if share is None else f" ({100 * share:.0f} % of the hopper wall "
                        "stagnant)") + "; Jenike: " + (n.flow_pattern_jenike or "n/a")
                     + ("" if lim is None else f" (mass-flow limit {lim:.1f} deg)"))
    return lines


def _column(args: argparse.Namespace) -> int:
    """A column collapse's report: runout and height against Lube et al.'s law."""
    from foam_bulk.model.lube import RUNOUT_SOURCES
    from foam_bulk.post.column import write_column_report

    out, n = write_column_report(args.case, args.output)
    if not args.quiet:
        print(f"report: wrote {out} (report.json, profiles.png, runout.png)\n"
              f"  column a = {n.aspect_ratio:.3g} ({n.rheology}), "
              f"{'at rest' if n.at_rest else 'NOT at rest'}: runout {n.runout_m:.4g} m, final "
              f"height {n.final_height_m:.4g} m; {RUNOUT_SOURCES[n.shape]} "
              f"{n.lube_runout_m:.4g} m, ratio {n.runout_ratio_to_lube:.3f}")
        for note in n.notes:
            print(f"  note: {note}")
    return 0


def run(args: argparse.Namespace) -> int:
    from foam_bulk.post.column import is_column_case

    if is_column_case(args.case):
        return _column(args)
    options = Options(
        en1991_material=args.en1991_material,
        wall_class=args.wall_class,
        en1991_K=args.en1991_K,
        en1991_mu=args.en1991_mu,
        particle_size_m=args.particle_size,
    )
    files = write_report(args.case, options, args.output, render=not args.no_render,
                         time=args.time, latest_finite=args.latest_finite,
                         out_option="-o" if args.output is not None else "",
                         compare=args.compare, series=args.series)
    if args.quiet:
        return 0
    print(f"report: wrote {files.directory} (report.md, report.json, "
          f"{len(files.images)} pictures)")
    for line in headline(files.report.numbers):
        print(f"  {line}")
    return 0
