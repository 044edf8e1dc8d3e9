"""Reading the residual history of a run: ``postProcessing/solverInfo``, else the log."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from foam_bulk.run.log import read_log

__all__ = ["Residuals", "read_residuals"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Residuals:
    """Initial residuals per iteration (or time) of each solved component."""

    time: Array
    initial: dict[str, Array]
    source: str


def _solver_info_rows(case: Path) -> dict[float, dict[str, float]]:
    """Initial residuals per time of postProcessing/solverInfo/*/solverInfo*.dat."""
    rows: dict[float, dict[str, float]] = {}
    files = sorted((case / "postProcessing" / "solverInfo").glob("*/solverInfo*.dat"),
                   key=lambda p: _float_or(p.parent.name, math.inf))
    for path in files:
        header: list[str] = []
        for line in path.read_text(encoding="utf-8", errors="replace").splitlines():
            if line.startswith("#"):
                words = line[1:].split()
                if words and words[0] == "Time":
                    header = words
                continue
            parts = line.split()
            if not header or len(parts) != len(header):
                continue
            t = _float_or(parts[0], math.nan)
            if not math.isfinite(t):
                continue
            rows[t] = {name[: -len("_initial")]: _float_or(text, math.nan)
                       for name, text in zip(header[1:], parts[1:], strict=True)
                       if name.endswith("_initial")}
    return rows


def read_residuals(case: Path, solver: str = "simpleFoam") -> Residuals | None:
    """The residual history: postProcessing/solverInfo/*/solverInfo.dat, else log.SOLVER."""
    rows = _solver_info_rows(case)
    source = "postProcessing/solverInfo"
    if not rows:
        log = case / f"log.{solver}"
        if not log.is_file():
            return None
        source = f"log.{solver}"
        for t_now, residuals in read_log(log, record=True).rows:
            if t_now is not None:
                rows[t_now] = residuals
    if not rows:
        return None
    times = sorted(rows)
    names = sorted({k for r in rows.values() for k in r})
    initial = {k: np.array([rows[t].get(k, math.nan) for t in times]) for k in names}
    return Residuals(np.array(times), initial, source)


def _float_or(text: str, default: float) -> float:
    try:
        return float(text)
    except ValueError:
        return default
