"""Run a case: blockMesh, checkMesh, the solver (serial or MPI), with failures made obvious.

The stages are OpenFOAM processes run by :func:`foam_bulk.run.process.run_stage`, each
with its whole output in ``CASE/log.<stage>``: blockMesh and checkMesh (a failed check
stops the run), the case's coarser mesh levels first (``CASE/sequence``), with ``np > 1``
decomposePar, ``mpirun -np N solver -parallel`` and reconstructPar, else the solver.

The solver's log is read as it is written (:mod:`foam_bulk.run.log`). The run stops, with
a one-line reason and the log lines that show why, on a non-zero exit, ``FOAM FATAL`` even
with exit 0, NaN or a floating-point exception, divergence, a stall or ``max_time``. A
converged case stops by itself (controlDict's runTimeControl at the run's tolerance), so
it ends at the same iteration however loaded the machine is; every other stop is clean too
(the stop signal of controlDict, SIGUSR2: the solver writes and ends). Ctrl-C (or an
:class:`~foam_bulk.run.process.Interrupted` for another signal) does the same and is then
raised again. docs/run.md has the criteria and their thresholds.

A column collapse stops at rest (:mod:`foam_bulk.run.rest`), a gravity discharge once the
silo is empty (:mod:`foam_bulk.run.discharge`): both watch a function object's rows.
Every run writes ``CASE/run.json``. Running never reads result fields; that is the
report's business.
"""

from __future__ import annotations

import os
import shutil
import signal
import time
from collections import deque
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

from foam_bulk._util import write_json_atomic
from foam_bulk.case.scene import LEVELS, default_value
from foam_bulk.errors import RunError
from foam_bulk.openfoam import JUDGED_FIELDS, SEQUENCE_DIR, judged_fields, solver_binary
from foam_bulk.run.case_files import clean as clean_case
from foam_bulk.run.case_files import (
    removed_text,
    results_present,
    set_convergence,
    set_decomposition,
)
from foam_bulk.run.discharge import EmptyWatch
from foam_bulk.run.filling import initial_state_of, map_filling_state, not_at_rest
from foam_bulk.run.log import SETTLE, LogState, is_time_line
from foam_bulk.run.process import (
    STOP_SIGNAL,
    Interrupted,
    StageFailure,
    StopRun,
    interrupt_name,
    interrupt_signal,
    run_stage,
)
from foam_bulk.run.rest import RestWatch
from foam_bulk.run.result import (
    Progress,
    ProgressCallback,
    RunResult,
    converged_reason,
    residual_text,
    stalled_reason,
)
from foam_bulk.run.settings import MIN_CELLS_PER_PROCESS, RunSettings, check_start

__all__ = ["JUDGED_FIELDS", "MIN_CELLS_PER_PROCESS", "STALL_LEVEL", "STOP_SIGNAL", "Interrupted",
           "LogState", "Progress", "RunResult", "StageFailure", "StopRun", "results_present",
           "run_case", "run_stage"]

#: mesh levels, coarse first (the names make-case gives CASE/sequence/LEVEL)
_LEVEL_ORDER = {name: i for i, name in enumerate(LEVELS)}
#: the fields mapped from a coarser level: the rest the solver and plug-in compute
_MAPPED = ("U", "p")
#: a floor of the judged residuals is a stall only below this level: the default tolerance,
#: at which a run with the scene's defaults counts as converged
STALL_LEVEL = float(default_value("solver.tolerance"))
_BLOCKS_HINT = "the blocks: debug/blocks.txt (readable) and debug/blocks.vtk (ParaView)"


def run_case(
    case: Path | str,
    *,
    np: int | None = None,
    max_time: float | None = None,
    tolerance: float | None = None,
    divergence_window: int | None = None,
    resume: bool = False,
    clean: bool = False,
    progress: ProgressCallback | None = None,
    initial_state: Path | None = None,
) -> RunResult:
    """Mesh and run ``case``; write ``CASE/run.json``; see the module docstring.

    A case with coarser levels in ``CASE/sequence`` (``[solver] mesh_sequence``) first runs
    each of them, coarse to fine, each starting from the one before, and then starts from
    the finest: its latest U and p mapped onto this mesh (``mapFields -consistent``), the
    case's own 0/ kept as 0.orig. ``initial_state`` names such a case directly.

    Returns the result of a run that converged, reached its end time or stalled; raises
    :class:`RunError` (after writing run.json) when it failed or hit ``max_time``, and
    :class:`~foam_bulk.run.process.Interrupted` (a KeyboardInterrupt) after a clean stop on
    Ctrl-C or another interrupt. ``np`` defaults to the scene's ``[solver] processors``.
    ``resume`` goes on from the latest written time; ``clean`` removes earlier results (and
    CASE/report) first; the two exclude each other.
    """
    if resume and clean:
        msg = "--continue and --clean: expected one of them (--clean removes what --continue uses)"
        raise RunError(msg)
    settings = RunSettings.of(Path(case).resolve(), np, tolerance, divergence_window, max_time)
    run = _Run(settings, progress)
    if clean:
        removed = clean_case(run.case)
        if removed:
            run.say(Progress(stage="clean", elapsed_s=run.elapsed(),
                             message=f"removed {removed_text(removed)}"))
    check_start(run.case, resume)
    try:
        argv = run.prepare(resume, initial_state)
    except StageFailure as exc:
        r = run.result("failed", exc.reason, exc.lines)
        raise RunError("\n".join([r.reason, *r.last_lines])) from None
    except KeyboardInterrupt as exc:
        run.signum = interrupt_signal(exc)
        reason = f"interrupted ({interrupt_name(run.signum)}) in {run.stages[-1]['name']}"
        r = run.result("interrupted", reason, [])
        raise Interrupted(r.reason, run.signum) from None
    status, reason, lines = run.solve(argv, resume)
    if run.np > 1 and results_present(run.case):
        status, reason, lines = run.reconstruct(status, reason, lines)
    final = run.result(status, reason, lines)
    if status == "interrupted":
        raise Interrupted(final.reason, run.signum)
    if status in ("failed", "time-limit"):
        raise RunError("\n".join([final.reason, *final.last_lines]))
    return final


class _Run:
    """One run of a case: its settings, the stages so far, the solver's log state."""

    def __init__(self, settings: RunSettings, progress: ProgressCallback | None) -> None:
        self.settings = settings
        self.case, self.app, self.end_time = settings.case, settings.app, settings.end_time
        self.np, self.tol, self.max_time = settings.np, settings.tolerance, settings.max_time
        self.window = settings.divergence_window
        self.say: ProgressCallback = progress or (lambda _p: None)
        self.t0 = time.monotonic()
        self.stages: list[dict[str, Any]] = []
        self.state = LogState(judged=judged_fields(self.app), keep=max(self.window, SETTLE) + 1)
        self.converged_at: int | None = None
        self.solver_stops = False  # the case's own convergence control ends the solver
        self.recent: deque[tuple[float, float]] = deque(maxlen=30)  # (wall clock, solver time)
        self.signum: int = signal.SIGINT  # the signal of an interrupt
        # a column collapse stops at rest, a gravity discharge once the silo is empty
        self.rest = RestWatch.of(self.case) or EmptyWatch.of(self.case)

    def elapsed(self) -> float:
        return time.monotonic() - self.t0

    def stage(self, name: str, argv: Sequence[str], **kw: Any) -> LogState:
        """Run one stage, recorded in run.json's stages with its wall time."""
        self.say(Progress(stage=name, elapsed_s=self.elapsed(), message=" ".join(argv)))
        s0 = time.monotonic()
        record: dict[str, Any] = {"name": name, "command": " ".join(argv), "log": f"log.{name}"}
        self.stages.append(record)
        try:
            return run_stage(self.case, name, argv, **kw)
        finally:
            record["wall_time_s"] = round(time.monotonic() - s0, 3)

    def result(self, status: str, reason: str, lines: list[str] | None = None) -> RunResult:
        """The run's result, written to run.json."""
        r = RunResult(
            converged=status == "converged",
            status=status,
            reason=reason,
            iterations=self.state.iteration,
            wall_time_s=self.elapsed(),
            final_residuals=self.state.final_residuals,
            last_time=self.state.time,
            np=self.np,
            solver=self.app,
            tolerance=self.tol,
            stages=self.stages,
            last_lines=lines if lines is not None else self.state.meaningful_lines(),
            converged_at=self.converged_at if status == "converged" else None,
            outer_iterations=self.state.outer_summary(),
            judged_fields=self.state.judged,
        )
        write_json_atomic(self.case / "run.json", r.as_json())
        return r

    # ------------------------------------------------------------------ before the solver

    def prepare(self, resume: bool, initial_state: Path | None) -> list[str]:
        """Mesh, the mesh sequence, the mapped start, the decomposition; the solver's argv."""
        if not resume or not (self.case / "constant" / "polyMesh" / "faces").is_file():
            self.mesh()
        if initial_state is None and not resume and (self.case / SEQUENCE_DIR).is_dir():
            initial_state = self.sequence()
        if initial_state is not None and not resume:
            self.map_initial_state(initial_state)
        filling = initial_state_of(self.case)
        if filling is not None and not resume:
            map_filling_state(self.case, filling, self.stage)
        if self.np == 1:
            return [solver_binary(self.app)]  # run.json records the binary that ran
        set_decomposition(self.case, self.np)
        self.stage("decomposePar", ["decomposePar", "-force"] + (["-latestTime"] if resume else []))
        mpi = ["mpirun", "-np", str(self.np)]
        if self.np > (os.cpu_count() or 1):
            mpi.append("--oversubscribe")
        return [*mpi, solver_binary(self.app), "-parallel"]

    def mesh(self) -> None:
        """blockMesh, then checkMesh; a failed check stops the run with the checks' lines."""
        try:
            self.stage("blockMesh", ["blockMesh"])
        except StageFailure as exc:
            if (self.case / "debug" / "blocks.txt").is_file():
                exc.lines.append(_BLOCKS_HINT)
            raise
        failing: list[str] = []  # checkMesh marks failed checks with ***

        def mesh_line(line: str, _s: LogState) -> None:
            if line.lstrip().startswith("***"):
                failing.append(line.rstrip())

        mesh = self.stage("checkMesh", ["checkMesh"], on_line=mesh_line)
        failed = [ln for ln in mesh.tail if "Failed" in ln and "mesh check" in ln]
        if failed:
            raise StageFailure(
                f"checkMesh: {failed[-1].strip()} (see log.checkMesh)",
                [*failing[:10], _BLOCKS_HINT],
                "checkMesh",
            )

    def sequence(self) -> Path | None:
        """Run the case's coarser levels in order; the last one that ran, to start from."""
        levels = sorted(
            (d for d in (self.case / SEQUENCE_DIR).iterdir()
             if (d / "system" / "controlDict").is_file()),
            key=lambda d: _LEVEL_ORDER.get(d.name, len(_LEVEL_ORDER)),
        )
        source: Path | None = None
        for sub in levels:
            s0 = time.monotonic()
            record: dict[str, Any] = {
                "name": f"sequence {sub.name}",
                "command": f"foam-bulk run {sub} --clean",
                "log": f"{SEQUENCE_DIR}/{sub.name}/run.json",
            }
            self.stages.append(record)

            def prefixed(p: Progress, level: str = sub.name) -> None:
                self.say(replace(p, stage=f"{level} mesh: {p.stage}"))

            try:
                r = run_case(sub, np=1, max_time=self.max_time, tolerance=self.tol, clean=True,
                             progress=prefixed, initial_state=source)
                record.update(converged=r.converged, iterations=r.iterations)
                source = sub
            except RunError as exc:
                # a failed level is no start: the next one starts from the one before it
                record.update(converged=False, reason=str(exc).splitlines()[0])
            finally:
                record["wall_time_s"] = round(time.monotonic() - s0, 3)
        return source

    def map_initial_state(self, source: Path) -> None:
        """Map ``source``'s latest U and p onto the case's time 0 (the original kept as
        0.orig)."""
        zero, orig = self.case / "0", self.case / "0.orig"
        if not orig.is_dir():
            shutil.copytree(zero, orig)
        else:  # a rerun: start from the case's own initial state again
            shutil.rmtree(zero)
            shutil.copytree(orig, zero)
        before = {f.name for f in zero.iterdir()}
        self.stage("mapFields",
                   ["mapFields", str(source), "-consistent", "-sourceTime", "latestTime"])
        for f in zero.iterdir():
            if f.name not in before:
                shutil.rmtree(f) if f.is_dir() else f.unlink()
        # mapFields maps every field it finds; only U and p are taken over
        for name in before - set(_MAPPED):
            if (orig / name).is_file():
                shutil.copyfile(orig / name, zero / name)

    # ------------------------------------------------------------------ the solver

    def solve(self, argv: Sequence[str], resume: bool) -> tuple[str, str, list[str] | None]:
        """The solver stage: (status, reason, log lines or None for the log's end)."""
        self.solver_stops = set_convergence(self.case, self.tol)
        state = self.state
        try:
            self.stage(self.app, argv, append=resume, on_line=self.on_line, state=state,
                       poll=self.poll)
        except StopRun as s:
            if s.status == "converged":  # where the solver stopped, as the iterations
                self.converged_at = state.iteration
            return s.status, s.reason, None
        except StageFailure as exc:
            if state.solver_not_converged and not state.fatal:  # bulkStressFoam's exit 2
                return "finished", not_at_rest(state, self.end_time, self.tol), None
            return "failed", exc.reason, exc.lines
        except KeyboardInterrupt as exc:
            self.signum = interrupt_signal(exc)
            reason = (f"interrupted ({interrupt_name(self.signum)}) at iteration "
                      f"{state.iteration}; what was written is kept")
            return "interrupted", reason, None
        if state.converged(self.tol):  # the solver's own convergence control ended it
            self.converged_at = state.iteration
            return "converged", converged_reason(self.app, state, self.tol), None
        ended = self.rest.at_end(self.end_time) if self.rest is not None else None
        if ended is not None:  # a gravity discharge: how far it got
            return ended[0], ended[1], None
        res = residual_text(state.final_residuals, state.judged)
        reason = (f"reached the end time {self.end_time:g} without converging "
                  f"({res}; tolerance {self.tol:g})")
        return "finished", reason, None

    def on_line(self, line: str, s: LogState) -> None:
        """Progress at every new iteration, with an estimate of the time left."""
        if not is_time_line(line):
            return
        now = time.monotonic()
        if s.time is not None:
            self.recent.append((now, s.time))
        remaining = None
        if len(self.recent) >= 2 and s.time is not None:
            (w0, t_0), (w1, t_1) = self.recent[0], self.recent[-1]
            if t_1 > t_0:
                remaining = (self.end_time - t_1) * (w1 - w0) / (t_1 - t_0)
        self.say(
            Progress(
                stage=self.app,
                iteration=s.iteration,
                time=s.time or 0.0,
                start_time=s.first_time or 0.0,
                end_time=self.end_time,
                residuals={k: s.last_complete[k] for k in s.judged if k in s.last_complete},
                elapsed_s=self.elapsed(),
                remaining_s=remaining,
            )
        )

    def poll(self, s: LogState) -> None:
        """Stop the solver (StopRun) on NaN, convergence, divergence or the time limit."""
        app = self.app
        if s.nan_field is not None:
            raise StopRun(
                f"{app}: NaN or Inf in the {s.nan_field} at iteration {s.iteration}", "failed"
            )
        watch = self.rest if self.rest is not None and self.rest.at_rest() else None
        if s.converged(self.tol) or watch is not None:
            status = watch.status if watch is not None else "converged"
            if status == "converged":
                self.converged_at = s.iteration
            why = watch.reason() if watch is not None else converged_reason(app, s, self.tol)
            raise StopRun(why, status, solver_stops=self.solver_stops)
        grew = s.diverging(self.window)
        if grew:
            raise StopRun(
                f"{app}: diverging, {grew} over the last {self.window} iterations "
                f"(iteration {s.iteration})",
                "failed",
            )
        # a two-phase run (p_rgh) is transient: small residuals that stop falling are no stall
        if "p_rgh" not in s.judged and s.stalled(self.settings.stall_after, STALL_LEVEL):
            raise StopRun(stalled_reason(self.app, s, self.tol, STALL_LEVEL), "stalled")
        if self.max_time is not None and self.elapsed() > self.max_time:
            raise StopRun(
                f"time limit --max-time {self.max_time:g} s reached at iteration {s.iteration}",
                "time-limit",
            )

    def reconstruct(self, status: str, reason: str,
                    lines: list[str] | None) -> tuple[str, str, list[str] | None]:
        """reconstructPar of the written times; its failure fails a run that had not."""
        try:
            self.stage("reconstructPar", ["reconstructPar", "-newTimes"])
        except StageFailure as exc:
            if status != "failed":
                return "failed", exc.reason, exc.lines
        except KeyboardInterrupt as exc:
            self.signum = interrupt_signal(exc)
            if status != "interrupted":
                reason = f"interrupted ({interrupt_name(self.signum)}) in reconstructPar"
            return "interrupted", reason, lines
        return status, reason, lines
