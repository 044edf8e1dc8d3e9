"""The signals that stop a command cleanly, for run and study alike.

SIGINT (Ctrl-C), SIGTERM (kill, a batch system's time limit) and SIGHUP (a closed terminal
or ssh connection) each raise :class:`foam_bulk.run.process.Interrupted`, a
KeyboardInterrupt that the runner answers by stopping the solver cleanly (it writes the
current state and run.json), whatever the process inherited: a job started with ``&`` from
a script has SIGINT ignored. Only a SIGHUP ignored by ``nohup`` stays ignored: the command
was asked to outlive its terminal. The solvers run in their own session, so the terminal's
signals reach foam-bulk alone. The exit status is 128 + the signal, as a shell reports it.
"""

from __future__ import annotations

import signal
from collections.abc import Iterator
from contextlib import contextmanager
from types import FrameType

from foam_bulk.run.process import Interrupted, interrupt_signal

__all__ = ["STOP_SIGNALS", "exit_code", "stop_on_signals"]

#: the signals that stop a command cleanly
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


def _interrupt(signum: int, _frame: FrameType | None) -> None:
    raise Interrupted(f"interrupted by {signal.Signals(signum).name}", signum)


@contextmanager
def stop_on_signals() -> Iterator[None]:
    """While the block runs, each of :data:`STOP_SIGNALS` raises Interrupted (see above)."""
    previous = {}
    for sig in STOP_SIGNALS:
        if sig == signal.SIGHUP and signal.getsignal(sig) == signal.SIG_IGN:
            continue
        previous[sig] = signal.signal(sig, _interrupt)
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def exit_code(exc: BaseException) -> int:
    """128 + the signal of an interrupt (130 for Ctrl-C)."""
    return 128 + interrupt_signal(exc)
