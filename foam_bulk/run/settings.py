"""A run's settings: the arguments of :func:`~foam_bulk.run.runner.run_case`, else the
scene's ``[solver]`` values (scene.json), else the scene's defaults; checked before
anything is run or removed."""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from foam_bulk.case.scene import default_value
from foam_bulk.errors import RunError
from foam_bulk.openfoam import OWN_SOLVERS, plugin_library, solver_binary
from foam_bulk.run.case_files import (
    cell_count,
    needs_plugin,
    read_control,
    results_present,
    scene_settings,
)
from foam_bulk.run.filling import check_initial_state
from foam_bulk.run.log import STALL_ITERATIONS, STALL_WINDOWS

__all__ = ["MIN_CELLS_PER_PROCESS", "RunSettings", "check_start"]

#: fewer cells than this per MPI process is no gain: the processes mostly exchange
#: boundaries
MIN_CELLS_PER_PROCESS = 50


@dataclass(frozen=True)
class RunSettings:
    """What a run of ``case`` does (see :func:`~foam_bulk.run.runner.run_case`)."""

    case: Path
    app: str  # the solver (controlDict's application)
    end_time: float
    np: int
    tolerance: float
    divergence_window: int
    max_time: float | None

    @property
    def stall_after(self) -> int:
        """Iterations without a new low of the residuals that make a stall (run.log)."""
        return max(STALL_ITERATIONS, STALL_WINDOWS * self.divergence_window)

    @classmethod
    def of(cls, case: Path, np: int | None = None, tolerance: float | None = None,
           divergence_window: int | None = None,
           max_time: float | None = None) -> RunSettings:
        """The settings for ``case``; RunError naming the option and value if one is bad."""
        if not case.is_dir():
            msg = f"{case}: no such case directory"
            raise RunError(msg)
        app, end_time, _start = read_control(case)
        scene = scene_settings(case)
        np_ = int(np if np is not None else scene.get("processors", 1))
        _check_processes(case, np_, "--np" if np is not None else "[solver] processors")
        tol = float(tolerance if tolerance is not None
                    else scene.get("tolerance", default_value("solver.tolerance")))
        if not 0 < tol < 1:
            msg = f"--tolerance {tol:g}: expected in (0, 1) (initial residuals)"
            raise RunError(msg)
        if max_time is not None and not max_time > 0:
            msg = f"--max-time {max_time:g}: expected > 0 s"
            raise RunError(msg)
        window = int(divergence_window or scene.get(
            "divergence_window", default_value("solver.divergence_window")))
        if window < 3:
            msg = f"divergence window {window}: expected >= 3 iterations"
            raise RunError(msg)
        return cls(case, app, end_time, np_, tol, window, max_time)


def _check_processes(case: Path, np_: int, option: str) -> None:
    """At least one process, and MIN_CELLS_PER_PROCESS cells for each of them."""
    if np_ < 1:
        msg = f"{option} {np_}: expected >= 1"
        raise RunError(msg)
    cells = cell_count(case)
    if np_ == 1 or cells is None or cells / np_ >= MIN_CELLS_PER_PROCESS:
        return
    cpus = os.cpu_count() or 1
    most = max(1, cells // MIN_CELLS_PER_PROCESS)
    msg = (f"{option} {np_}: {cells} cells make {cells / np_:.3g} cells per process, expected "
           f">= {MIN_CELLS_PER_PROCESS} (at most {most} processes for this mesh)")
    if np_ > cpus:
        msg += f"; {np_} processes are also more than the {cpus} CPUs of this machine"
    raise RunError(msg)


def check_start(case: Path, resume: bool) -> None:
    """No earlier results unless continued; the plug-in built if the case loads it,
    foam-bulk's solver (bulkStressFoam, bulkInterFoam) if it runs it."""
    existing = results_present(case)
    if existing and not resume:
        msg = f"{case}: has results (latest written time {existing[-1]:g})"
        hint = "use --continue to go on from them, or --clean to start again"
        raise RunError(f"{msg}\n{hint}")
    app = read_control(case)[0]
    if app in OWN_SOLVERS:
        solver_binary(app)  # a ToolchainError with the fix: make solver
    if not resume:
        check_initial_state(case)
    if needs_plugin(case) and not plugin_library().is_file():
        msg = f"{plugin_library()}: the viscosity plug-in is not built"
        hint = "run 'make plugin' (or set FOAM_BULK_LIB to the directory that holds it)"
        raise RunError(f"{msg}\n{hint}")
