"""The files of a study: study.csv, study.json and pareto.png of a matrix; the CSV and the
machine description that the stability map shares."""

from __future__ import annotations

import csv
import io
import math
import os
import platform
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from foam_bulk._util import write_json_atomic, write_text_atomic
from foam_bulk.study.axes import Axis
from foam_bulk.study.cases import StudySetup
from foam_bulk.study.classify import SHAFT_KEYS, CaseResult

if TYPE_CHECKING:
    from foam_bulk.study.analysis import MatrixAnalysis

__all__ = ["FLOW_KEYS", "SCHEMA", "csv_text", "machine_info", "matrix_rows", "write_matrix"]

SCHEMA = "foam-bulk/study/1"
#: report.json's flow pattern and hopper numbers in each row of study.csv and stability.csv
FLOW_KEYS = ("flow_pattern", "stagnant_hopper_wall_fraction", "flow_pattern_jenike",
             "jenike_mass_flow_limit_deg", "flow_pattern_agrees_with_jenike",
             "hopper_mean_normal_ratio_to_en1991_model")
#: report.json's numbers in each row of study.csv
ROW_NUMBERS = ("max_shaft_vertical_stress_Pa", "janssen_model_consistent_max_vertical_stress_Pa",
               "ratio_to_janssen", *SHAFT_KEYS, "mass_flow_rate_kg_s", "mass_flow_rate_kg_m_s",
               *FLOW_KEYS)


def machine_info() -> dict[str, Any]:
    """The CPU, cores and platform, for the records of measured times."""
    cpu = platform.processor() or ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {"cpu": cpu, "cores": os.cpu_count(), "platform": platform.platform(),
            "python": platform.python_version()}


def _num(x: Any) -> Any:
    if isinstance(x, float):
        return "" if not math.isfinite(x) else f"{x:.6g}"
    return "" if x is None else x


def csv_text(rows: Sequence[Mapping[str, Any]]) -> str:
    """Rows as CSV, the first row's keys as the header; floats to 6 digits, None empty."""
    if not rows:
        return ""
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=list(rows[0]), lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: _num(v) for k, v in row.items()})
    return buf.getvalue()


def _analysis_columns(r: CaseResult, analysis: MatrixAnalysis | None,
                      cheap: Mapping[str, list[str]]) -> dict[str, Any]:
    g = analysis.group_of(r.spec.name) if analysis is not None else None
    c = g.convergence if g is not None else None
    err = analysis.errors.get(r.spec.name, {}) if analysis is not None else {}
    return {
        "group_richardson": None if c is None else c.extrapolated,
        "group_order": None if c is None else c.order,
        "group_gci_fine": None if c is None else c.gci_fine,
        "group_convergence": "" if g is None else g.reason,
        "error_vs_group_richardson": err.get("error_vs_group_richardson"),
        "error": err.get("error"),
        "error_vs_best": err.get("error_vs_best"),
        "pareto": analysis is not None and analysis.setting_of(r.spec.name) in analysis.pareto,
        "cheapest_within": " ".join(cheap.get(r.spec.name, [])),
    }


def matrix_rows(results: Sequence[CaseResult], axes: Sequence[Axis],
                analysis: MatrixAnalysis | None) -> list[dict[str, Any]]:
    """The rows of study.csv: a case's settings, run, numbers, flow and analysis."""
    cheap: dict[str, list[str]] = {}
    if analysis is not None:
        for tag, name in analysis.cheapest.items():
            for case in [] if name is None else analysis.cases_of(name):
                cheap.setdefault(case, []).append(tag)
    rows = []
    for r in results:
        row: dict[str, Any] = {"case": r.spec.name, "mesh": r.spec.get("mesh.level", ""),
                               "cells": r.cells}
        for a in axes:
            if a.key != "mesh.level":
                row[a.key] = r.spec.get(a.key)
        row.update({
            "classification": r.classification,
            "status": r.status,
            "converged": r.converged,
            "iterations": r.iterations,
            "wall_time_s": r.wall_time_s,
        })
        for k in ROW_NUMBERS:
            row[k] = r.numbers.get(k)
        row["flowing_fraction"] = None if r.flow is None else r.flow.flowing_fraction
        row["yielded_fraction"] = None if r.flow is None else r.flow.yielded_fraction
        row.update(_analysis_columns(r, analysis, cheap))
        row["reused"] = r.reused
        row["reason"] = r.reason
        rows.append(row)
    return rows


def write_matrix(setup: StudySetup, results: list[CaseResult], axes: Sequence[Axis],
                 analysis: MatrixAnalysis | None, quantity: str, complete: bool
                 ) -> dict[str, Path]:
    """study.csv, study.json and (with an analysis) pareto.png; their paths."""
    files = {"csv": setup.dir / "study.csv", "json": setup.dir / "study.json"}
    rows = matrix_rows(results, axes, analysis)
    write_text_atomic(files["csv"], csv_text(rows))
    if analysis is not None and results:
        from foam_bulk.study.plots import pareto_plot

        files["pareto"] = pareto_plot(results, analysis, setup.dir / "pareto.png")
    options = setup.options
    doc = {
        "schema": SCHEMA,
        "kind": "matrix",
        "complete": complete,
        "scene": str(setup.scene_path),
        "axes": [{"key": a.key, "values": list(a.values), "from": a.flag} for a in axes],
        "quantity": quantity,
        "options": options.as_json(),
        "machine": machine_info(),
        "timing_note": (f"wall times are run.json's (all stages), measured with {options.jobs}"
                        f" case(s) at once and {options.np} process(es) each"),
        "cases": rows,
        "analysis": None if analysis is None else analysis.as_json(),
        "files": {k: str(v) for k, v in files.items()},
    }
    write_json_atomic(files["json"], doc)
    return files
