"""foam-bulk run stops cleanly on SIGINT, SIGTERM and SIGHUP whatever it inherited, and its
progress survives a terminal or pipe that has gone."""

from __future__ import annotations

import fcntl
import os
import select
import signal
import subprocess
import sys
import termios
import threading
from collections.abc import Callable
from pathlib import Path

import pytest
from run_helpers import ENDLESS, make, run_json, times, wait_for_iterations

from foam_bulk.cli.run import ProgressPrinter, exit_code
from foam_bulk.run.process import Interrupted
from foam_bulk.run.runner import Progress

#: the iterations the solver has done when the signal is sent
BEFORE_SIGNAL = 50


def _start(case: Path, preexec: Callable[[], None] | None = None) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, "-m", "foam_bulk.cli", "run", str(case)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=preexec,
    )


def _ignore_sigint() -> None:
    # what a job started with `&` from a script (or `make test &`) inherits
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _assert_stopped_cleanly(case: Path, sig: int) -> None:
    data = run_json(case)
    assert data["status"] == "interrupted" and data["converged"] is False
    name = "Ctrl-C" if sig == signal.SIGINT else signal.Signals(sig).name
    assert data["reason"].startswith(f"interrupted ({name}) at iteration ")
    assert data["iterations"] >= BEFORE_SIGNAL
    last = f"{times(case)[-1]:g}"
    assert float(last) >= BEFORE_SIGNAL and float(last) == data["last_time"]
    for f in ("U", "p", "phi"):
        assert (case / last / f).is_file()
    assert (case / "log.simpleFoam").read_text().strip().splitlines()[-1] == "End"


@pytest.mark.openfoam
@pytest.mark.parametrize(
    ("sig", "preexec"),
    [
        (signal.SIGINT, None),
        (signal.SIGTERM, None),
        (signal.SIGHUP, None),
        (signal.SIGINT, _ignore_sigint),
    ],
    ids=["SIGINT", "SIGTERM", "SIGHUP", "SIGINT-inherited-ignored"],
)
def test_signal_stops_cleanly_and_keeps_what_was_written(
    tmp_path: Path, sig: int, preexec: Callable[[], None] | None
) -> None:
    case = make(tmp_path, ENDLESS)
    proc = _start(case, preexec)
    wait_for_iterations(case, proc, BEFORE_SIGNAL)
    proc.send_signal(sig)
    _out, err = proc.communicate(timeout=90)
    assert proc.returncode == 128 + sig, err
    name = "Ctrl-C" if sig == signal.SIGINT else signal.Signals(sig).name
    assert f"run: interrupted ({name}) at iteration" in err
    _assert_stopped_cleanly(case, sig)


@pytest.mark.openfoam
def test_nohup_keeps_sighup_ignored(tmp_path: Path) -> None:
    """``nohup foam-bulk run``: the run was asked to outlive its terminal; SIGTERM still
    stops it."""
    case = make(tmp_path, ENDLESS)
    proc = _start(case, lambda: signal.signal(signal.SIGHUP, signal.SIG_IGN))
    wait_for_iterations(case, proc, BEFORE_SIGNAL)
    proc.send_signal(signal.SIGHUP)
    at_hangup = (case / "log.simpleFoam").read_text().count("\nTime = ")
    wait_for_iterations(case, proc, at_hangup + 20)  # still running
    proc.send_signal(signal.SIGTERM)
    _out, err = proc.communicate(timeout=90)
    assert proc.returncode == 128 + signal.SIGTERM, err
    _assert_stopped_cleanly(case, signal.SIGTERM)


@pytest.mark.openfoam
def test_closed_terminal_stops_cleanly(tmp_path: Path) -> None:
    """A terminal that closes (ssh gone): the kernel's SIGHUP, then EIO on every write to
    it; the solver, in a session of its own, is stopped with the stop signal and writes."""
    case = make(tmp_path, ENDLESS)
    master, terminal = os.openpty()

    def controlling_terminal() -> None:  # in the new session: the pty is its terminal
        fcntl.ioctl(0, termios.TIOCSCTTY, 0)

    proc = subprocess.Popen(
        [sys.executable, "-m", "foam_bulk.cli", "run", str(case)],
        stdin=terminal,
        stdout=terminal,
        stderr=terminal,
        start_new_session=True,
        preexec_fn=controlling_terminal,
        text=True,
    )
    os.close(terminal)
    shown: list[bytes] = []
    reading = threading.Event()
    reading.set()

    def read_terminal() -> None:  # a terminal that is read, as a user's is
        while reading.is_set():
            if select.select([master], [], [], 0.1)[0]:
                try:
                    shown.append(os.read(master, 65536))
                except OSError:
                    return

    reader = threading.Thread(target=read_terminal)
    reader.start()
    try:
        wait_for_iterations(case, proc, BEFORE_SIGNAL)
    finally:
        reading.clear()
        reader.join()
        os.close(master)  # the hang-up
    assert proc.wait(timeout=90) == 128 + signal.SIGHUP
    assert b"simpleFoam [" in b"".join(shown)  # the progress was drawn on the terminal
    _assert_stopped_cleanly(case, signal.SIGHUP)


def test_progress_survives_a_closed_pipe() -> None:
    """EPIPE on the progress stream ends the drawing, not the run; later writes (and the
    flush at exit) go to /dev/null."""
    read_end, write_end = os.pipe()
    os.close(read_end)
    with os.fdopen(write_end, "w") as stream:
        printer = ProgressPrinter(stream, every_s=0.0)
        for i in range(3):
            printer(Progress(stage="simpleFoam", iteration=i + 1, time=i + 1, end_time=10))
        printer.close()
        assert os.path.samefile(f"/proc/self/fd/{write_end}", os.devnull)


def test_exit_codes_of_interrupts() -> None:
    assert exit_code(KeyboardInterrupt()) == 130
    assert exit_code(Interrupted("", signal.SIGTERM)) == 143
    assert exit_code(Interrupted("", signal.SIGHUP)) == 129
