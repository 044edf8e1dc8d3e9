"""The plug-in on restart: ``foam-bulk run --continue`` goes on as an uninterrupted run.

What a continued run needs of the plug-in beyond U, p and phi: nu as the last iteration
left it (under-relaxed, not eq 2 afresh), and the adaptive relaxation's state (each
cell's factor nuRelaxFactor and last update nuRelaxUpdate, and uniform/nuRelaxation:
whether it has started, the stall detection's lowest update and the count since). The
coarse paper silo (520 cells) on its friction wall runs N + M iterations in one go and,
in a copy, N iterations, a stop, and M more with ``foam-bulk run --continue``.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from foamlib import FoamFieldFile, FoamFile

from foam_bulk.case.scene import load_scene
from foam_bulk.case.writer import write_case
from foam_bulk.cli import main
from foam_bulk.openfoam import project_root
from foam_bulk.run.runner import run_case

PAPER = project_root() / "cases" / "paper-silo" / "scene.toml"
N, M = 60, 60  # iterations before and after the stop


def _case(path: Path, overrides: dict[str, tuple[object, str]], precision: int) -> Path:
    case = write_case(load_scene(PAPER, overrides), path).case
    FoamFile(case / "system" / "controlDict")["writePrecision"] = precision
    return case


def _field(case: Path, time: int, name: str) -> np.ndarray:
    return np.asarray(FoamFieldFile(case / str(time) / name).internal_field, dtype=float)


def _p_residuals(log: Path) -> list[float]:
    text = log.read_text()
    return [float(x) for x in re.findall(r"Solving for p, Initial residual = ([-+0-9.eE]+)", text)]


@pytest.mark.openfoam
@pytest.mark.parametrize("processors", [1, 2])
def test_continued_run_equals_the_uninterrupted_one(tmp_path: Path, processors: int) -> None:
    """With the adaptive relaxation running from the first iteration (nu_relax_stall 0),
    N + M iterations in one go and N, stop, --continue M give the same U, p, nu and
    factors, serial and on 2 processes (reconstructed at the stop, decomposed again to
    go on). Written with 17 digits (a double exactly) they agree to rel 1e-12 (measured:
    bitwise); a plug-in that rebuilt nu from eq 2 and the relaxation afresh on restart
    differed by 1e-3 in U and 2e-2 in nu, and one whose processor patches kept the
    relaxation's boundary value instead of the neighbour cell's by 1e-4 in nu."""
    over: dict[str, tuple[object, str]] = {
        "solver.processors": (processors, "test"),
        "model.nu_relax_stall": (0, "test"),
        "solver.mesh_sequence": (False, "test"),
        "solver.tolerance": (1e-12, "test"),  # no stop on convergence
        "solver.iterations": (N + M, "test"),
        "solver.write_interval": (N, "test"),
    }
    whole = _case(tmp_path / "whole", over, 17)
    assert run_case(whole).iterations == N + M

    split = _case(tmp_path / "split", over, 17)
    FoamFile(split / "system" / "controlDict")["endTime"] = N
    assert run_case(split).status == "finished"
    # the adaptive relaxation runs and has a state worth restoring at the stop
    state = FoamFile(split / str(N) / "uniform" / "nuRelaxation")
    assert state["started"] is True
    assert _field(split, N, "nuRelaxFactor").min() < 0.3  # below nu_relax in some cells
    assert np.abs(_field(split, N, "nuRelaxUpdate")).max() > 0

    FoamFile(split / "system" / "controlDict")["endTime"] = N + M
    # exit status 1: the run reached its end time without converging (to 1e-12)
    assert main(["run", str(split), "--continue", "-q"]) == 1
    assert "continued" in (split / "log.simpleFoam").read_text()

    for name in ("U", "p", "nu", "nuRelaxFactor", "nuRelaxUpdate"):
        a, b = _field(whole, N + M, name), _field(split, N + M, name)
        np.testing.assert_allclose(b, a, rtol=0, atol=1e-12 * np.abs(a).max(), err_msg=name)
    # the iterations after the stop repeat the uninterrupted run's residuals
    np.testing.assert_allclose(
        _p_residuals(split / "log.simpleFoam")[N:], _p_residuals(whole / "log.simpleFoam")[N:],
        rtol=1e-12,
    )


@pytest.mark.openfoam
def test_a_converged_run_continues_without_a_jump(tmp_path: Path) -> None:
    """The paper silo converged (p residual 8e-6), continued for 100 iterations with the
    case's own 8 digits: p's residual stays below 2x its last value (measured 1.4x).
    With nu rebuilt from eq 2 on restart instead of read, it jumped to 4e-3."""
    case = _case(tmp_path / "paper", {"solver.mesh_sequence": (False, "test")}, 8)
    result = run_case(case)
    assert result.converged
    before = _p_residuals(case / "log.simpleFoam")
    last = before[-1]
    assert last < 1e-5
    FoamFile(case / "system" / "controlDict")["endTime"] = int(result.last_time) + 100
    run_case(case, resume=True, tolerance=1e-12)  # no stop on convergence
    after = _p_residuals(case / "log.simpleFoam")[len(before) :]
    assert len(after) >= 100
    assert max(after[:100]) < 2 * last, (last, max(after[:100]))
