"""Helpers of the run tests: scenes that diverge or run until stopped, a case from a scene
text, run.json and the written times, log fragments, waiting for a running solver."""

from __future__ import annotations

import json
import subprocess
import time
from pathlib import Path
from typing import Any

from scenes import MINIMAL_SCENE

from foam_bulk.case.scene import load_scene
from foam_bulk.case.writer import write_case
from foam_bulk.run.log import LogState

SILO = MINIMAL_SCENE

#: over-relaxed SIMPLE without nu relaxation: blows up within ~15 iterations
DIVERGING = (
    "[model]\nnu_relax = 1.0\neta = 100.0\nnu_max = 10.0\n[outlet]\ntype = 'free'\n"
    "[solver]\nconsistent = false\np_relax = 1.0\nu_relax = 1.0\n"
)

#: a tolerance the silo cannot reach: its residuals stall at a floor near 1e-8
UNREACHABLE = "[solver]\niterations = 200000\nwrite_interval = 200000\ntolerance = 1e-14\n"
#: runs until stopped: the tolerance it cannot reach, and a divergence window so long
#: that the stall detection (5 windows without a new low) does not end it on a fast machine
ENDLESS = UNREACHABLE + "divergence_window = 4000\n"


def make(tmp_path: Path, extra: str = "", name: str = "case", text: str = SILO) -> Path:
    scene = tmp_path / f"{name}.toml"
    scene.write_text(text + "\n" + extra)
    return write_case(load_scene(scene), tmp_path / name).case


def run_json(case: Path) -> dict[str, Any]:
    return dict(json.loads((case / "run.json").read_text()))


def times(case: Path) -> list[float]:
    out = []
    for d in case.iterdir():
        try:
            out.append(float(d.name))
        except ValueError:
            pass
    return sorted(out)


def solve(field: str, initial: float, final: float = 1e-9) -> str:
    return (
        f"smoothSolver:  Solving for {field}, Initial residual = {initial}, "
        f"Final residual = {final}, No Iterations 2\n"
    )


def iteration(t: int, p: float, ux: float, uy: float, uz: float, cont: float = 1e-8) -> list[str]:
    return [
        f"Time = {t}\n",
        "\n",
        solve("Ux", ux),
        solve("Uy", uy),
        solve("Uz", uz),
        solve("p", p),
        f"time step continuity errors : sum local = {cont}, global = 1e-12, cumulative = 1e-9\n",
        "ExecutionTime = 0.1 s  ClockTime = 0 s\n",
    ]


def feed(state: LogState, lines: list[str]) -> None:
    for line in lines:
        state.feed(line)


def wait_for_iterations(case: Path, proc: subprocess.Popen[str], n: int) -> int:
    """Wait until the solver has done n iterations; return the solver's pid."""
    log = case / "log.simpleFoam"
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        assert proc.poll() is None, proc.communicate()
        if log.is_file() and log.read_text().count("\nTime = ") >= n:
            children = Path(f"/proc/{proc.pid}/task/{proc.pid}/children").read_text().split()
            for pid in children:
                if Path(f"/proc/{pid}/comm").read_text().strip() == "simpleFoam":
                    return int(pid)
        time.sleep(0.1)
    raise AssertionError("the solver did not start")
