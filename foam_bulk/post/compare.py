"""Filling and discharge of one silo side by side: ``foam-bulk report CASE --compare OTHER``.

One of the two cases is a filling case (the silo at rest), the other a discharge of the same
silo. The reported case's report.json gets ``discharge_to_filling_ratio``: the shaft's wall
normal stress of the discharge over the filling's, the ratio of their largest values and a
profile at the reported case's shaft wall faces (the other case's interpolated there),
beside EN 1991-4's discharge factor C_h (5.2.2.1). Its report folder gets
``compare_wall_stress.png`` and ``compare_vertical_stress.png``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from numpy.typing import NDArray

from foam_bulk._util import save_figure
from foam_bulk.errors import ReportError
from foam_bulk.model.en1991 import DISCHARGE_CH
from foam_bulk.post.filling import build_filling_report
from foam_bulk.post.filling_read import load_case_of, read_filling
from foam_bulk.post.loads import switch_zone_top
from foam_bulk.post.numbers import LoadCaseComparison, ReportNumbers
from foam_bulk.post.plots import _depth_axis, _finite, _transition
from foam_bulk.post.reader import read_case
from foam_bulk.post.references import Options
from foam_bulk.post.report import Report, build_report

__all__ = ["COMPARE_PLOTS", "Comparison", "compare_lines", "compare_report", "ratio_numbers"]

COMPARE_PLOTS = ("compare_wall_stress.png", "compare_vertical_stress.png")
_KPA = 1e-3
_DPI = 120

Array = NDArray[np.float64]


def _report_of(case: Path, options: Options | None) -> Report:
    """The other case's report (numbers only, nothing written)."""
    if not (case / "scene.json").is_file():
        msg = f"--compare {case}: no scene.json: expected a case of foam-bulk make-case"
        raise ReportError(msg)
    if load_case_of(case) == "filling":
        return build_filling_report(*read_filling(case), options)
    return build_report(read_case(case, previous=False), options)


def _shaft(rep: Report) -> tuple[Array, Array]:
    wf = rep.wall_faces
    shaft = (wf.part == "shaft") & np.isfinite(wf.normal_stress_Pa)
    return wf.height_m[shaft], wf.normal_stress_Pa[shaft]


def ratio_numbers(reported: Report, filling: Report, discharge: Report) -> LoadCaseComparison:
    """Discharge over filling of the shaft's wall normal stress, at the reported case's
    shaft faces (the largest of the profile from the switch zone's top, D/4 above the
    transition, where the corner's singular faces end, to D below the top, where both
    stresses vanish)."""
    z, _sn = _shaft(reported)
    zf, snf = _shaft(filling)
    zd, snd = _shaft(discharge)
    if not (len(zf) and len(zd)):
        msg = "--compare: a case without shaft wall faces: expected two cases of one silo"
        raise ReportError(msg)
    f, d = np.interp(z, zf, snf), np.interp(z, zd, snd)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(f > 0, d / f, np.nan)
    silo = reported.silo
    band = (z >= switch_zone_top(silo)) & (z <= silo.height - silo.diameter) & np.isfinite(ratio)
    return LoadCaseComparison(
        filling_case=str(filling.data.case), discharge_case=str(discharge.data.case),
        of_largest=float(snd.max() / snf.max()) if snf.max() > 0 else math.nan,
        largest=float(ratio[band].max()) if band.any() else math.nan, C_h=DISCHARGE_CH,
        height_m=z, filling_normal_stress_Pa=f, discharge_normal_stress_Pa=d, ratio=ratio)


@dataclass
class Comparison:
    """The reported case beside the other: their reports and the numbers."""

    filling: Report
    discharge: Report
    numbers: LoadCaseComparison

    def plot(self, out_dir: Path) -> list[Path]:
        """compare_wall_stress.png and compare_vertical_stress.png in ``out_dir``."""
        figs = (_wall_figure(self), _vertical_figure(self))
        return [save_figure(fig, out_dir / name, dpi=_DPI)
                for name, fig in zip(COMPARE_PLOTS, figs, strict=True)]


def compare_report(rep: Report, other: Path, options: Options | None = None) -> Comparison:
    """Read ``other``, check that one case is filling and one discharge of the same silo,
    and put ``discharge_to_filling_ratio`` into ``rep``'s numbers."""
    if not other.is_dir():
        msg = f"--compare {other}: no such case directory"
        raise ReportError(msg)
    second = _report_of(other.resolve(), options)
    cases = {rep.numbers.load_case: rep, second.numbers.load_case: second}
    if set(cases) != {"filling", "discharge"}:
        msg = (f"--compare {other}: both cases are {rep.numbers.load_case} cases: expected one "
               "filling (make-case --load-case filling) and one discharge case")
        raise ReportError(msg)
    a, b = rep.silo, second.silo
    if not all(math.isclose(x, y, rel_tol=1e-9) for x, y in (
            (a.diameter, b.diameter), (a.height, b.height),
            (a.hopper_half_angle_deg, b.hopper_half_angle_deg),
            (a.outlet_diameter, b.outlet_diameter))) or a.shape != b.shape:
        msg = f"--compare {other}: another silo ({b}): expected the reported case's ({a})"
        raise ReportError(msg)
    numbers = ratio_numbers(rep, cases["filling"], cases["discharge"])
    rep.numbers = replace(rep.numbers, discharge_to_filling_ratio=numbers)
    return Comparison(cases["filling"], cases["discharge"], numbers)


def compare_lines(n: ReportNumbers) -> list[str]:
    """report.md's section on the comparison (none without one)."""
    c = n.discharge_to_filling_ratio
    if c is None:
        return []
    return ["## Filling and discharge", "",
            f"Filling {c.filling_case}, discharge {c.discharge_case}: the shaft's largest wall "
            f"normal stress of the discharge is {c.of_largest:.3f} times the filling's; "
            f"height by height the ratio reaches {c.largest:.3f} (from D/4 above the transition "
            f"to one diameter below the top); EN 1991-4's discharge factor C_h is {c.C_h:g} "
            "(compare_wall_stress.png, profile in report.json). Deep in a tall shaft both "
            "approach Janssen's limit rho_b g A/(U mu) whatever K, so the largest values are "
            "alike; higher up the discharge's K = 1 against the filling's K = lambda makes its "
            "wall stress larger.", ""]


def _lam(rep: Report) -> float:
    return rep.numbers.janssen_filling_K or 1.0


def _cases(ax: Axes, cmp: Comparison, values: str) -> None:
    for rep, colour, label in ((cmp.filling, "C0", "filling (at rest)"),
                               (cmp.discharge, "C3", "discharge")):
        if values == "vertical":
            x, z, _n = _finite(rep.bands.vertical_stress_Pa * _KPA, rep.bands.height_m)
        else:
            wf = rep.wall_faces
            arr = wf.normal_stress_Pa if values == "normal" else wf.shear_stress_Pa
            x, z, _n = _finite(arr * _KPA, wf.height_m)
        ax.plot(x, z, "o-" if rep is cmp.filling else "s-", color=colour, ms=3, lw=1.2,
                label=f"{label}: {rep.data.case.name}")


def _references(ax: Axes, cmp: Comparison, kind: str) -> None:
    f, d = cmp.filling, cmp.discharge
    z_s = np.linspace(f.transition_height_m, f.silo.height, 200)
    depth = f.silo.height - z_s
    k_f = _lam(f) if kind == "normal" else 1.0
    for rep, k, ls, label in ((f, k_f, "-", f"Janssen, K = λ = {_lam(f):.3g}"),
                              (d, 1.0, "--", "Janssen, model-consistent discharge (K = 1)")):
        sv = rep.model_janssen(depth)
        if sv is not None:
            ax.plot(k * sv * _KPA, z_s, ls, color="0.2", lw=1.2, label=label)
    en = f.en1991_loads(depth)
    if en is not None:
        if kind == "normal":
            ax.plot(en.p_hf * _KPA, z_s, ":", color="C1", lw=1.5,
                    label="EN 1991-4 filling p$_{hf}$ (K$_m$ = 1.1 λ)")
            ax.plot(en.p_he * _KPA, z_s, "-.", color="C1", lw=1.5,
                    label=f"EN 1991-4 discharge p$_{{he}}$ = {DISCHARGE_CH:g} p$_{{hf}}$")
        else:
            ax.plot(en.p_vf * _KPA, z_s, ":", color="C1", lw=1.5, label="EN 1991-4 p$_{vf}$")


def _frame(ax: Axes, rep: Report, xlabel: str) -> None:
    _transition(ax, rep)
    ax.set_ylim(0.0, rep.silo.height)
    ax.set_xlim(min(0.0, ax.get_xlim()[0]), None)
    ax.set_xlabel(xlabel)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")


def _wall_figure(cmp: Comparison) -> Figure:
    fig = Figure(figsize=(12.0, 7.2), layout="constrained")
    ax_n, ax_t = fig.subplots(1, 2, sharey=True)
    _cases(ax_n, cmp, "normal")
    _references(ax_n, cmp, "normal")
    _cases(ax_t, cmp, "shear")
    _frame(ax_n, cmp.filling, "wall normal stress σ$_n$ [kPa]")
    _frame(ax_t, cmp.filling, "wall shear stress τ$_w$ [kPa]")
    ax_n.set_ylabel("height above the outlet z [m]")
    _depth_axis(ax_t, cmp.filling)
    c = cmp.numbers
    fig.suptitle(f"Filling and discharge of one silo: discharge/filling of the shaft's wall "
                 f"normal stress {c.of_largest:.3f} (largest values), up to {c.largest:.3f} "
                 f"height by height; EN 1991-4 C$_h$ = {c.C_h:g}", fontsize=11)
    return fig


def _vertical_figure(cmp: Comparison) -> Figure:
    fig = Figure(figsize=(8.6, 7.2), layout="constrained")
    ax = fig.subplots()
    _cases(ax, cmp, "vertical")
    _references(ax, cmp, "vertical")
    _frame(ax, cmp.filling, "section-mean vertical stress [kPa]")
    ax.set_ylabel("height above the outlet z [m]")
    _depth_axis(ax, cmp.filling)
    ax.set_title("Section-mean vertical stress: filling (at rest) and discharge", fontsize=10)
    return fig
