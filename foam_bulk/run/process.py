"""One OpenFOAM process with its log: started, watched line by line, stopped cleanly.

:func:`run_stage` starts a binary with :func:`foam_bulk.openfoam.run_env` in its own
session, keeps its whole output in ``CASE/log.<stage>`` and feeds every line to a
:class:`~foam_bulk.run.log.LogState`. A ``poll`` callback may raise :class:`StopRun`; the
process is then sent :data:`STOP_SIGNAL` (controlDict's ``stopAtWriteNowSignal``: the solver
writes its current state and ends) and terminated only if it has not ended after a grace
time. A KeyboardInterrupt (Ctrl-C, or an :class:`Interrupted` raised by the signal
handlers of ``foam-bulk run``) stops it the same way and is raised again once it has ended.
"""

from __future__ import annotations

import codecs
import os
import queue
import signal
import subprocess
import threading
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TextIO

from foam_bulk.errors import RunError
from foam_bulk.openfoam import require_binary, run_env
from foam_bulk.run.log import LogState

__all__ = [
    "SELF_STOP_WAIT",
    "STOP_SIGNAL",
    "Interrupted",
    "StageFailure",
    "StopRun",
    "interrupt_name",
    "interrupt_signal",
    "run_stage",
]

#: the signal that makes the solver write and stop (controlDict's stopAtWriteNowSignal)
STOP_SIGNAL = signal.SIGUSR2
#: how long a solver that stops itself on convergence may take to do so before it is sent
#: the stop signal [s]
SELF_STOP_WAIT = 10.0
#: how often ``poll`` is called when the log is quiet [s]
POLL_EVERY = 0.5
#: how long the output's reader waits after each read [s]: the solver's lines gather in the
#: pipe and are taken in batches. A discharge writes about two thousand lines a second;
#: batched, watching 11.6 s of its solver's CPU time takes 0.8 s, a thread wake-up per line
#: 1.6 s (measured), and a stalled solver is still stopped within a few iterations
READ_PAUSE = 0.01


class StageFailure(RunError):
    """A stage failed; ``reason`` is the one line, ``lines`` the log lines that show why."""

    def __init__(self, reason: str, lines: Sequence[str], stage: str) -> None:
        self.reason = reason
        self.lines = list(lines)
        self.stage = stage
        super().__init__("\n".join([reason, *self.lines]))


class Interrupted(KeyboardInterrupt):
    """A stop asked for from outside: ``signum`` is the signal (SIGINT for Ctrl-C)."""

    def __init__(self, message: str = "", signum: int = signal.SIGINT) -> None:
        super().__init__(message)
        self.signum = signum


def interrupt_signal(exc: BaseException) -> int:
    """The signal of an interrupt: an :class:`Interrupted`'s, else SIGINT (Ctrl-C)."""
    return int(getattr(exc, "signum", signal.SIGINT))


def interrupt_name(signum: int) -> str:
    """How a run.json reason names the signal: Ctrl-C for SIGINT, else its name."""
    return "Ctrl-C" if signum == signal.SIGINT else signal.Signals(signum).name


class StopRun(Exception):
    """Raised by a stage's ``poll`` to stop its process cleanly: ``status`` is what the run
    ends as (converged, failed, time-limit), ``reason`` the one line that says why."""

    def __init__(self, reason: str, status: str, *, solver_stops: bool = False) -> None:
        super().__init__(reason)
        self.reason = reason
        self.status = status
        #: the solver ends by itself (its runTimeControl): signal it only if it does not
        self.solver_stops = solver_stops


def run_stage(
    case: Path,
    name: str,
    argv: Sequence[str],
    *,
    append: bool = False,
    on_line: Callable[[str, LogState], None] | None = None,
    state: LogState | None = None,
    poll: Callable[[LogState], None] | None = None,
    env: dict[str, str] | None = None,
) -> LogState:
    """Run one OpenFOAM process in ``case``, its output in ``log.<name>``; fail clearly.

    Raises :class:`StageFailure` on a non-zero exit, a FATAL ERROR in the log (whatever
    the exit status) or a floating-point exception. ``on_line`` sees every line,
    ``poll`` is called once per iteration and at least every half second and may raise
    :class:`StopRun` to stop the process cleanly (the stop signal, then terminate after a
    grace time); the StopRun is raised again once the process has ended.
    """
    state = state or LogState()
    env = dict(env or run_env())
    env["PWD"] = str(case)  # else OpenFOAM warns "PWD is not the cwd()" in every trace line
    cmd = [require_binary(argv[0]), *argv[1:]]
    with open(case / f"log.{name}", "a" if append else "w", encoding="utf-8") as log:
        if append:
            log.write(f"\n// foam-bulk run: continued, {time.strftime('%Y-%m-%d %H:%M:%S')}\n")
        proc = subprocess.Popen(
            cmd,
            cwd=case,
            env=env,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
            errors="replace",
            bufsize=1,
            # signals of the terminal reach foam-bulk only, which stops the solver cleanly
            start_new_session=True,
        )
        watch = _Watch(proc, log, state, on_line, poll)
        watch.run()
    state.finish()
    _judge_end(name, state, proc.returncode, watch)
    return state


class _Watch:
    """Reads a running process's output into its log and its LogState; stops it cleanly."""

    def __init__(
        self,
        proc: subprocess.Popen[str],
        log: TextIO,
        state: LogState,
        on_line: Callable[[str, LogState], None] | None,
        poll: Callable[[LogState], None] | None,
    ) -> None:
        self.proc, self.log, self.state = proc, log, state
        self.on_line, self.poll = on_line, poll
        self.lines: queue.Queue[list[str] | None] = queue.Queue()
        assert proc.stdout is not None
        self.reader = threading.Thread(target=_reader, args=(proc.stdout, self.lines), daemon=True)
        self.reader.start()
        self.stop: StopRun | None = None
        self.stop_sent_at: float | None = None
        self.wait_until: float | None = None
        #: terminated after the grace time: the exit status is ours, not the solver's
        self.terminated = False
        self.polled = time.monotonic()

    def run(self) -> None:
        interrupted = False
        try:
            self._loop()
        except KeyboardInterrupt:
            interrupted = True
            self._send_stop()
            try:
                self._drain(_grace(self.state))
            except KeyboardInterrupt:
                _kill(self.proc)
            raise
        finally:
            if self.proc.poll() is None and not interrupted:
                _terminate(self.proc)
            self.proc.wait()
            self.reader.join(timeout=5)
            self.log.flush()

    def _loop(self) -> None:
        while True:
            try:
                batch = self.lines.get(timeout=POLL_EVERY)
            except queue.Empty:
                batch = []
            if batch is None:
                return
            for line in batch:
                self._judge(self._take(line))
            if not batch:
                self._judge(False)

    def _judge(self, completed: bool) -> None:
        """Poll once per iteration (and on NaN at once), and every half second."""
        now = time.monotonic()
        due = completed or self.state.nan_field is not None or now - self.polled >= POLL_EVERY
        if self.stop is None and self.poll is not None and due:
            self.polled = now
            self._poll(now)
        self._escalate(now)

    def _take(self, line: str) -> bool:
        self.log.write(line)
        completed = self.state.feed(line)
        if self.on_line is not None:
            self.on_line(line, self.state)
        return completed

    def _poll(self, now: float) -> None:
        assert self.poll is not None
        try:
            self.poll(self.state)
        except StopRun as s:
            self.stop = s
            if s.solver_stops:
                self.wait_until = now + SELF_STOP_WAIT
            else:
                self._send_stop()

    def _escalate(self, now: float) -> None:
        """The stop signal to a solver that did not stop itself; terminate after the grace."""
        if self.wait_until is not None and self.stop_sent_at is None and now > self.wait_until:
            self._send_stop()
        if (
            self.stop_sent_at is not None
            and not self.terminated
            and time.monotonic() - self.stop_sent_at > _grace(self.state)
        ):
            _terminate(self.proc)
            self.terminated = True

    def _send_stop(self) -> None:
        if self.proc.poll() is None:
            try:
                self.proc.send_signal(STOP_SIGNAL)
            except ProcessLookupError:
                pass
        self.stop_sent_at = time.monotonic()

    def _drain(self, grace: float) -> None:
        """After the stop signal: keep the log until the solver has written and ended."""
        deadline = time.monotonic() + grace
        while time.monotonic() < deadline:
            try:
                batch = self.lines.get(timeout=POLL_EVERY)
            except queue.Empty:
                continue
            if batch is None:
                break
            for line in batch:
                self.log.write(line)
                self.state.feed(line)
        if self.proc.poll() is None:
            _terminate(self.proc)


def _judge_end(name: str, state: LogState, rc: int, watch: _Watch) -> None:
    """Raise what the ended process's log and exit status say: StageFailure, or the
    StopRun it was stopped by; nothing for a clean end."""
    stop = watch.stop
    if stop is not None and stop.status == "failed":
        # NaN or divergence: the first cause, with the lines before any crash it led to
        raise StageFailure(stop.reason, state.lines_before_crash(), name)
    if state.nan_field is not None:
        reason = f"{name}: NaN or Inf in the {state.nan_field} at iteration {state.iteration}"
        raise StageFailure(reason, state.lines_before_crash(), name)
    if stop is not None:
        if state.fatal:
            raise StageFailure(
                f"{name}: FATAL ERROR while stopping", state.meaningful_lines(), name
            )
        if rc != 0 and not watch.terminated:  # not our terminate after the grace time
            raise StageFailure(
                f"{name}: exit status {rc} while stopping", state.meaningful_lines(), name
            )
        raise stop
    if state.fatal:
        reason = f"{name}: FOAM FATAL ERROR in log.{name}"
        reason += f" (exit status {rc})" if rc != 0 else " although it exited with status 0"
        raise StageFailure(reason, state.meaningful_lines(), name)
    if state.fpe:
        at = f" at iteration {state.iteration}" if state.iteration else ""
        reason = f"{name}: floating-point exception (NaN or overflow){at}"
        raise StageFailure(reason, state.meaningful_lines(), name)
    if rc != 0:
        how = f"killed by signal {-rc}" if rc < 0 else f"exit status {rc}"
        raise StageFailure(f"{name}: {how}, see log.{name}", state.meaningful_lines(), name)


def _reader(stream: TextIO, out: queue.Queue[list[str] | None]) -> None:
    """The stream's lines, in the batches that arrived together, then None."""
    fd = stream.fileno()
    decoder = codecs.getincrementaldecoder("utf-8")(errors="replace")
    rest = ""
    while chunk := os.read(fd, 1 << 16):
        *lines, rest = (rest + decoder.decode(chunk)).split("\n")
        if lines:
            out.put([f"{line}\n" for line in lines])
        time.sleep(READ_PAUSE)
    rest += decoder.decode(b"", final=True)
    if rest:
        out.put([rest])
    out.put(None)


def _grace(state: LogState) -> float:
    """How long a solver may take to write and stop after the stop signal [s]: a minute, or
    ten of its iterations if they are slower."""
    per_iteration = state.seconds_per_iteration()
    return max(60.0, 10 * per_iteration) if per_iteration else 60.0


def _terminate(proc: subprocess.Popen[str]) -> None:
    if proc.poll() is None:
        try:
            os.killpg(proc.pid, signal.SIGTERM)
            proc.wait(timeout=10)
        except (ProcessLookupError, subprocess.TimeoutExpired):
            _kill(proc)


def _kill(proc: subprocess.Popen[str]) -> None:
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass

