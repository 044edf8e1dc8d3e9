"""What a run reports: :class:`Progress` while it runs, :class:`RunResult` (run.json) at its end."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from foam_bulk.openfoam import FILLING_SOLVER, JUDGED_FIELDS
from foam_bulk.run.log import STALL_FACTOR, LogState

__all__ = [
    "Progress",
    "ProgressCallback",
    "RunResult",
    "converged_reason",
    "residual_text",
    "stalled_reason",
]


@dataclass
class Progress:
    """What the run is doing, for a progress bar (sent by :func:`run_case`)."""

    stage: str
    iteration: int = 0  # iterations (time steps) done in this run
    time: float = 0.0  # solver time of the last iteration
    start_time: float = 0.0
    end_time: float = 0.0
    residuals: dict[str, float] = field(default_factory=dict)  # judged initial residuals
    elapsed_s: float = 0.0  # wall time of the whole run so far
    remaining_s: float | None = None  # estimate for the solver to reach end_time
    message: str = ""

    @property
    def fraction(self) -> float:
        span = self.end_time - self.start_time
        return 0.0 if span <= 0 else min(1.0, max(0.0, (self.time - self.start_time) / span))


@dataclass
class RunResult:
    """The content of run.json."""

    converged: bool
    status: str  # converged | finished | discharged | stalled | failed | time-limit | interrupted
    reason: str
    iterations: int
    wall_time_s: float
    final_residuals: dict[str, float]
    last_time: float | None
    np: int
    solver: str
    tolerance: float
    stages: list[dict[str, Any]]
    last_lines: list[str]
    #: the iteration at which the residuals met the tolerance; ``iterations`` is where the
    #: solver stopped after the stop signal (later on a loaded machine, more so in parallel)
    converged_at: int | None = None
    #: pimpleFoam with outer iterations: total, largest per step, steps whose outer loop
    #: ended at nOuterCorrectors without meeting its tolerance (None for other solvers)
    outer_iterations: dict[str, int] | None = None
    #: the residuals the run was judged on (bulkStressFoam: equilibrium and plastic)
    judged_fields: tuple[str, ...] = JUDGED_FIELDS

    def as_json(self) -> dict[str, Any]:
        return {
            "converged": self.converged,
            "status": self.status,
            "reason": self.reason,
            "iterations": self.iterations,
            "converged_at_iteration": self.converged_at,
            "outer_iterations": self.outer_iterations,
            "wall_time_s": round(self.wall_time_s, 3),
            "final_residuals": dict(self.final_residuals),
            "judged_fields": list(self.judged_fields),
            "tolerance": self.tolerance,
            "last_time": self.last_time,
            "np": self.np,
            "solver": self.solver,
            "stages": self.stages,
            "last_lines": self.last_lines,
        }


ProgressCallback = Callable[[Progress], None]


def residual_text(residuals: Mapping[str, float],
                  fields: tuple[str, ...] = JUDGED_FIELDS) -> str:
    return ", ".join(f"{k} {residuals[k]:.3g}" for k in fields if k in residuals)


def converged_reason(app: str, state: LogState, tol: float) -> str:
    res = residual_text(state.last_complete, state.judged)
    if app == FILLING_SOLVER:
        return (f"converged at iteration {state.iteration}: the bed is at rest ({res} < "
                f"{tol:g}, {app}'s own stop)")
    if app == "simpleFoam":
        return f"converged at iteration {state.iteration}: {res} < {tol:g}"
    # a transient run: the step's first residuals measure the change over the step
    return (
        f"steady at time step {state.iteration} (t = {state.time or 0:g} s): the step changes "
        f"{res} < {tol:g}"
    )


def stalled_reason(app: str, s: LogState, tol: float, level: float) -> str:
    """Where the residuals stalled, since when, and a tolerance they meet there."""
    # the power of ten above every residual on the floor
    looser = 10.0 ** (math.floor(math.log10(s.floor_max)) + 1) if s.floor_max > 0 else level
    return (
        f"{app}: stalled at iteration {s.iteration}: no {STALL_FACTOR:g}-fold new low of the "
        f"judged residuals since iteration {s.low_at} ({s.low or 0:.3g}): "
        f"{s.completed - s.low_at} iterations within {s.floor_min:.3g} to {s.floor_max:.3g} "
        f"(now {residual_text(s.last_complete, s.judged)}), below {level:g} but above the "
        "tolerance "
        f"{tol:g}; the state is written; a looser --tolerance, such as {looser:g}, is met"
    )
