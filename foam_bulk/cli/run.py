"""``foam-bulk run``: mesh and run a case with a progress bar; failures end in one line."""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path
from typing import TextIO

from foam_bulk._util import duration
from foam_bulk.cli._signals import STOP_SIGNALS, exit_code, stop_on_signals
from foam_bulk.openfoam import FILLING_SOLVER
from foam_bulk.run.runner import Progress, RunResult, run_case

__all__ = [
    "EXIT_CODES",
    "STOP_SIGNALS",
    "ProgressPrinter",
    "add_arguments",
    "exit_code",
    "format_progress",
    "run",
    "stop_on_signals",
]


EXIT_CODES = """\
exit status:
  0    converged; a gravity discharge that ran its course (status discharged: the end
       time, the silo empty, or [outlet] stop_fraction)
  1    not converged: reached the end time, or stalled (run.json: status, reason)
  2    failed (a solver error, NaN, divergence), the --max-time limit, or bad input
  130  interrupted by Ctrl-C (SIGINT); 143 by SIGTERM, 129 by SIGHUP (128 + the signal):
       the solver is stopped cleanly, writing its current state, and run.json is written
"""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.epilog = EXIT_CODES
    parser.formatter_class = argparse.RawDescriptionHelpFormatter
    parser.add_argument("case", type=Path, help="the case directory (from foam-bulk make-case)")
    parser.add_argument("--np", type=int, metavar="N", help="MPI processes (default: the scene's)")
    parser.add_argument(
        "--max-time", type=float, metavar="S", help="stop (writing what there is) after S seconds"
    )
    parser.add_argument(
        "--tolerance",
        type=float,
        metavar="X",
        help="initial residuals of p, Ux, Uz that count as converged, in (0, 1) (a filling "
        "case: bulkStressFoam's equilibrium and plastic residuals)",
    )
    start = parser.add_mutually_exclusive_group()
    start.add_argument(
        "--continue", dest="resume", action="store_true", help="go on from the latest written time"
    )
    start.add_argument(
        "--clean",
        action="store_true",
        help="remove earlier results (times, logs, run.json, CASE/report) first",
    )
    parser.add_argument("-q", "--quiet", action="store_true", help="no progress output")


def format_progress(p: Progress, width: int = 20) -> str:
    """One line: stage, bar, iteration or time, judged residuals, time spent and left."""
    if p.iteration == 0:
        return f"{p.stage}: {p.message}" if p.message else p.stage
    filled = round(p.fraction * width)
    bar = "#" * filled + "-" * (width - filled)
    where = f"iteration {p.iteration}, time {p.time:g}/{p.end_time:g}"
    res = " ".join(f"{k} {v:.2e}" for k, v in p.residuals.items())
    left = f", ~{duration(p.remaining_s)} left" if p.remaining_s is not None else ""
    return (
        f"{p.stage} [{bar}] {100 * p.fraction:3.0f}% {where}  {res}  {duration(p.elapsed_s)}{left}"
    )


class ProgressPrinter:
    """Draws the progress on a terminal (one line, redrawn) or as a line every few seconds.

    A stream that has gone (a closed terminal: EIO; a closed pipe: EPIPE) ends the drawing,
    not the run: the solver is stopped by the hang-up's signal, cleanly, not by an error.
    """

    def __init__(self, stream: TextIO, every_s: float = 10.0, *, quiet: bool = False) -> None:
        self.stream = stream
        self.tty = stream.isatty()
        self.every_s = every_s
        #: only the notices (what --clean removed), no progress
        self.quiet = quiet
        self._last = -math.inf
        self._stage = ""
        self._width = 0

    def __call__(self, p: Progress) -> None:
        if self.quiet and p.stage != "clean":
            return
        line = format_progress(p)
        now = time.monotonic()
        if self.tty:
            if p.stage == self._stage and now - self._last < 0.1:
                return  # redraw at most ten times a second
            self._last = now
            text = "\n" if p.stage != self._stage and self._width else ""
            pad = max(0, self._width - len(line)) if not text else 0
            self._width = len(line)
            text += "\r" + line + " " * pad
        elif p.stage != self._stage or now - self._last >= self.every_s:
            text = line + "\n"
            self._last = now
        else:
            text = ""
        self._stage = p.stage
        if text:
            write(self.stream, text)

    def close(self) -> None:
        if self.tty and self._width:
            write(self.stream, "\n")
        self._width = 0


def write(stream: TextIO, text: str) -> None:
    """Write and flush; a stream that has gone is replaced by /dev/null (so that no later
    write, nor the flush at exit, fails)."""
    try:
        stream.write(text)
        stream.flush()
    except OSError:
        _silence(stream)


def _silence(stream: TextIO) -> None:
    try:
        fd = stream.fileno()
    except (OSError, ValueError):
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, fd)
    finally:
        os.close(devnull)


def run(args: argparse.Namespace) -> int:
    printer = ProgressPrinter(sys.stderr, quiet=args.quiet)
    try:
        with stop_on_signals():
            result = run_case(
                args.case,
                np=args.np,
                max_time=args.max_time,
                tolerance=args.tolerance,
                resume=args.resume,
                clean=args.clean,
                progress=printer,
            )
    except KeyboardInterrupt as exc:
        printer.close()
        write(sys.stderr, f"run: {exc or 'interrupted'}; see {args.case}/run.json\n")
        return exit_code(exc)
    finally:
        printer.close()
    _summary(result, args.case)
    return 0 if result.converged or result.status == "discharged" else 1


def _summary(result: RunResult, case: Path) -> None:
    res = ", ".join(f"{k} {v:.3g}" for k, v in result.final_residuals.items()
                    if k in result.judged_fields)
    done = f"{result.iterations} iterations"
    if result.solver not in ("simpleFoam", FILLING_SOLVER):
        done = f"{result.iterations} time steps to t = {result.last_time or 0:g} s"
    if result.outer_iterations:
        o = result.outer_iterations
        late = f", {o['steps_not_converged']} at the limit" if o["steps_not_converged"] else ""
        done += f" ({o['total']} outer iterations, at most {o['max_per_step']} a step{late})"
    processes = f"process{'es' if result.np > 1 else ''}"
    write(
        sys.stdout,
        f"run: {result.reason}\n  {done} in {duration(result.wall_time_s)} on {result.np} "
        f"{processes}; final residuals {res}; see {case}/run.json\n",
    )
