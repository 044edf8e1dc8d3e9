"""What a case gave and its class: run.json's verdict, report.json's numbers, the flow state.

**Classification** (:func:`classify`), from run.json and the case's fields:

- ``diverged``: the run failed (NaN, floating-point exception, growth, FATAL, a crash),
  with run.json's reason;
- ``not-converged``: it reached its end or its ``--max-time`` without converging;
- ``did-not-flow``: the residuals converged but fewer than :data:`CREEP_FRACTION` of the
  volume flows plastically: a cell flows when its viscosity is below both of its limits,
  nuMax and eq 2's value at the strain-rate floor gammaDotMin
  (:func:`foam_bulk.model.material.apparent_viscosity`); a silo that creeps at nuMax
  everywhere (nothing yields) converges in a few iterations to a state whose discharge
  scales as 1/nuMax: that is not a discharge;
- ``converged``, or in the stability map ``converged-mesh-sensitive`` when the next finer
  mesh changes the quantity by more than the mesh tolerance or does not converge;
- ``refused``: make-case refused the scene (for example a cohesion that carries the
  shaft's weight).
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from foam_bulk.case.scene import default_value
from foam_bulk.errors import FoamBulkError, StudyError
from foam_bulk.model.material import apparent_viscosity
from foam_bulk.run.runner import results_present
from foam_bulk.study.axes import CaseSpec

__all__ = [
    "CLASSES",
    "CREEP_FRACTION",
    "SHAFT_KEYS",
    "CaseResult",
    "FlowState",
    "classify",
    "flow_state",
    "judge_case",
    "shaft_numbers",
]

#: below this volume fraction of plastically flowing cells a converged run did not flow
CREEP_FRACTION = 0.01
#: classification of a run, see :func:`classify`
CLASSES = (
    "converged",
    "converged-mesh-sensitive",
    "did-not-flow",
    "not-converged",
    "diverged",
    "refused",
)
#: the shaft's agreement with Janssen away from its ends (foam_bulk.post.silo_check)
SHAFT_KEYS = ("shaft_plateau_mean_ratio", "shaft_plateau_worst_deviation")


@dataclass(frozen=True)
class FlowState:
    """How much of the silo flows plastically (volume fractions of the cells)."""

    flowing_fraction: float  # viscosity below nuMax and below the gammaDotMin cap
    yielded_fraction: float | None  # the plug-in's yielded field (nu below nuMax)
    nu_max_fraction: float  # at nuMax

    def as_json(self) -> dict[str, Any]:
        return dataclasses.asdict(self)


@dataclass
class CaseResult:
    """What one case gave: run.json's verdict, report.json's numbers, the flow state."""

    spec: CaseSpec
    case_dir: Path
    status: str  # run.json's status, or "refused"
    converged: bool
    reason: str
    iterations: int | None
    wall_time_s: float | None
    cells: int | None
    numbers: dict[str, Any]
    flow: FlowState | None
    classification: str = ""
    reused: bool = False
    report_error: str | None = None
    extra: dict[str, Any] = field(default_factory=dict)

    def value(self, quantity: str) -> float | None:
        v = self.numbers.get(quantity)
        return float(v) if isinstance(v, int | float) and math.isfinite(v) else None

    def as_record(self) -> dict[str, Any]:
        return {
            "name": self.spec.name,
            "settings": [[k, v] for k, v in self.spec.settings],
            "axis": self.spec.axis,
            "case": str(self.case_dir),
            "status": self.status,
            "converged": self.converged,
            "reason": self.reason,
            "iterations": self.iterations,
            "wall_time_s": self.wall_time_s,
            "cells": self.cells,
            "numbers": self.numbers,
            "flow": None if self.flow is None else self.flow.as_json(),
            "classification": self.classification,
            "report_error": self.report_error,
            "extra": self.extra,
        }

    @classmethod
    def from_record(cls, rec: Mapping[str, Any], spec: CaseSpec, case_dir: Path | None = None
                    ) -> CaseResult:
        flow = rec.get("flow")
        return cls(
            spec=spec,
            case_dir=case_dir or Path(rec["case"]),
            status=str(rec["status"]),
            converged=bool(rec["converged"]),
            reason=str(rec["reason"]),
            iterations=rec.get("iterations"),
            wall_time_s=rec.get("wall_time_s"),
            cells=rec.get("cells"),
            numbers=dict(rec.get("numbers") or {}),
            flow=None if not flow else FlowState(**flow),
            classification=str(rec.get("classification", "")),
            reused=True,
            report_error=rec.get("report_error"),
            extra=dict(rec.get("extra") or {}),
        )


def classify(result: CaseResult, creep_fraction: float = CREEP_FRACTION) -> tuple[str, str]:
    """(classification, why) of a case; see the module docstring."""
    if result.status == "refused":
        return "refused", result.reason
    if result.status == "failed":
        return "diverged", result.reason
    if result.status in ("finished", "stalled", "time-limit", "interrupted"):
        return "not-converged", result.reason
    if result.flow is None:
        why = result.report_error or "no fields to judge the flow by"
        return "converged", f"{result.reason}; flow state unknown ({why})"
    f = result.flow.flowing_fraction
    if f < creep_fraction:
        return "did-not-flow", (
            f"residuals converged but only {100 * f:.1f} % of the volume flows plastically "
            f"(< {100 * creep_fraction:g} %): creeping at the viscosity limits, not a discharge")
    return "converged", f"{result.reason}; {100 * f:.0f} % of the volume flows plastically"


def shaft_numbers(case: Path) -> dict[str, float]:
    """The shaft's Janssen plateau of CASE/report/report.json (empty if it has none)."""
    from foam_bulk.post.silo_check import shaft_agreement

    try:
        a = shaft_agreement(case)
    except (FoamBulkError, OSError, KeyError, ValueError, TypeError):
        return {}
    return {SHAFT_KEYS[0]: a.plateau_mean_ratio, SHAFT_KEYS[1]: a.plateau_worst_deviation}


def flow_state(data: Any) -> FlowState:
    """The flow state of a case read by :func:`foam_bulk.post.report.read_case`."""
    grid = data.internal
    sizes = grid.compute_cell_sizes(length=False, area=False, volume=True)
    vol = np.abs(np.asarray(sizes.cell_data["Volume"], dtype=float))
    total = float(vol.sum()) or 1.0
    if "nu" not in grid.cell_data:
        msg = f"{data.case}/{data.time_name}: no field 'nu': expected the plug-in's viscosity"
        raise StudyError(msg)
    nu = np.asarray(grid.cell_data["nu"], dtype=float)
    nu_max = float(data.value("model", "nu_max", default_value("model.nu_max")))
    cap = np.full_like(nu, nu_max)
    if "q0" in grid.cell_data:  # eq 2 at the strain-rate floor: the most a cell's nu can be
        rho_b = data.value("material", "bulk_density")
        if rho_b is None:
            msg = f"{data.case}: scene.json has no material bulk_density: expected kg/m3"
            raise StudyError(msg)
        cap = apparent_viscosity(
            np.asarray(grid.cell_data["q0"], dtype=float), np.zeros_like(nu),
            rho_b=float(rho_b),
            eta=float(data.value("model", "eta", default_value("model.eta"))),
            nu_max=nu_max,
            gamma_dot_min=float(data.value("model", "gamma_dot_min",
                                           default_value("model.gamma_dot_min"))))
    flowing = nu < 0.99 * cap
    yielded = None
    if "yielded" in grid.cell_data:
        y = np.asarray(grid.cell_data["yielded"], dtype=float) > 0.5
        yielded = float(vol[y].sum() / total)
    at_max = nu >= 0.999 * nu_max
    return FlowState(float(vol[flowing].sum() / total), yielded, float(vol[at_max].sum() / total))


def _read_run(case: Path, run_error: str) -> dict[str, Any]:
    """run.json of a case; a failed run's own reason when none was written."""
    try:
        run: dict[str, Any] = json.loads((case / "run.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        run = {"status": "failed", "converged": False,
               "reason": run_error or "no run.json written"}
    return run


def _report(case: Path) -> tuple[dict[str, Any], FlowState | None, str | None]:
    """(numbers, flow state, error) of a run: CASE/report/report.json is written."""
    from foam_bulk.post.report import build_report, read_case, save_json

    if not results_present(case):
        return {}, None, "no results written (no time directory after 0)"
    numbers: dict[str, Any] = {}
    try:
        data = read_case(case)
        rep = build_report(data)
        (case / "report").mkdir(exist_ok=True)
        save_json(rep, case / "report" / "report.json")
        numbers = {k: v for k, v in rep.numbers.items()
                   if isinstance(v, int | float | str | bool) or v is None}
        numbers.update(shaft_numbers(case))
        return numbers, flow_state(data), None
    except Exception as exc:  # a study must not stop on one case's post-processing
        first = str(exc).splitlines()[0] if str(exc) else ""
        return numbers, None, f"{type(exc).__name__}: {first}"


def judge_case(spec: CaseSpec, case: Path, cells: int, creep_fraction: float,
               run_error: str = "") -> CaseResult:
    """The result of a case that has run: run.json, its report and flow state, its class."""
    run = _read_run(case, run_error)
    numbers, flow, report_error = _report(case)
    res = CaseResult(
        spec=spec,
        case_dir=case,
        status=str(run.get("status", "failed")),
        converged=bool(run.get("converged", False)),
        reason=str(run.get("reason", "")),
        iterations=run.get("iterations"),
        wall_time_s=run.get("wall_time_s"),
        cells=cells,
        numbers=numbers,
        flow=flow,
        report_error=report_error,
    )
    res.classification, why = classify(res, creep_fraction)
    res.extra["why"] = why
    return res
