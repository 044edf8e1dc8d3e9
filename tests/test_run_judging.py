"""How a run judges its solver's log: a stall, a repeated Time line in parallel, the excerpt
of a FATAL ERROR; each from log fragments and from a real run."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from foamlib import FoamFile
from run_helpers import ENDLESS, UNREACHABLE, feed, iteration, make, run_json, times

from foam_bulk.cli import main
from foam_bulk.errors import RunError
from foam_bulk.run.log import STALL_FACTOR, STALL_ITERATIONS, LogState, fatal_excerpt
from foam_bulk.run.runner import STALL_LEVEL, run_case
from foam_bulk.run.settings import RunSettings

# ----------------------------------------------------------------- stall (no OpenFOAM)


def residuals(state: LogState, values: list[float], start: int = 1) -> None:
    """One iteration per value: p at the value, Ux and Uz a tenth of it."""
    for i, v in enumerate(values):
        feed(state, iteration(start + i, v, v / 10, 0.5, v / 10))


def test_a_floor_far_below_the_tolerance_that_matters_is_a_stall() -> None:
    s = LogState()
    falling = [10 ** (-k / 40) for k in range(320)]  # 1 to 1e-8 in 320 iterations
    residuals(s, falling)
    # the floor: scattered as the silo's (measured 6.6e-9 to 1.4e-8), no new low by
    # STALL_FACTOR once it is reached
    floor = [1e-8 * (1.0 + 0.35 * math.sin(i)) for i in range(STALL_ITERATIONS + 20)]
    residuals(s, floor, start=len(falling) + 1)
    feed(s, ["Time = 99999\n"])
    assert s.low is not None and 6e-9 < s.low < 1.4e-8
    assert len(falling) - 20 < s.low_at <= len(falling) + 10
    assert s.stalled(STALL_ITERATIONS, STALL_LEVEL)
    # not before STALL_ITERATIONS iterations on the floor
    early = LogState()
    residuals(early, falling + floor[: STALL_ITERATIONS - 30])
    feed(early, ["Time = 99999\n"])
    assert not early.stalled(STALL_ITERATIONS, STALL_LEVEL)


def test_a_run_still_improving_slowly_is_no_stall() -> None:
    """Halving every 400 iterations (slower than any converging run measured) is progress."""
    s = LogState()
    for i in range(3000):
        residuals(s, [1e-6 * 0.5 ** (i / 400)], start=i + 1)  # closes iteration i
        assert not s.stalled(STALL_ITERATIONS, STALL_LEVEL), i
    assert s.completed == 2999 and s.low_at > 2999 - 400


def test_a_plateau_far_from_converged_is_no_stall() -> None:
    """A plateau at 3e-3 (measured: the history-state silo sat there for 2900 iterations,
    then fell to a new low) is not a floor below what matters."""
    s = LogState()
    residuals(s, [3e-3 * (1 + 0.5 * math.sin(i)) for i in range(3000)])
    feed(s, ["Time = 99999\n"])
    assert s.completed - s.low_at > 2000
    assert not s.stalled(STALL_ITERATIONS, STALL_LEVEL)


def test_one_spike_below_the_floor_resets_the_count() -> None:
    s = LogState()
    floor = [1e-8] * 400 + [1e-8 / (2 * STALL_FACTOR)] + [1e-8] * 300
    residuals(s, floor)
    feed(s, ["Time = 99999\n"])
    assert s.low_at == 401 and not s.stalled(STALL_ITERATIONS, STALL_LEVEL)


def test_stall_iterations_grow_with_the_divergence_window(tmp_path: Path) -> None:
    case = make(tmp_path)
    assert RunSettings.of(case).stall_after == STALL_ITERATIONS
    assert RunSettings.of(case, divergence_window=300).stall_after == 1500


@pytest.mark.openfoam
def test_unreachable_tolerance_stops_as_stalled(tmp_path: Path) -> None:
    """The silo's residuals reach a floor near 1e-8 after ~450 iterations: a tolerance of
    1e-14 ends as stalled, soon after the floor, with the state written."""
    case = make(tmp_path, UNREACHABLE)
    assert main(["run", str(case), "-q"]) == 1  # not converged
    data = run_json(case)
    assert data["status"] == "stalled" and data["converged"] is False
    reason = data["reason"]
    assert reason.startswith("simpleFoam: stalled at iteration ")
    assert "a looser --tolerance, such as 1e-07, is met" in reason
    since = int(reason.split("since iteration ")[1].split()[0])
    assert since < 800  # the floor (measured: iteration 451)
    # then the solver ends at the next iteration (later on a loaded machine)
    assert STALL_ITERATIONS <= data["iterations"] - since <= STALL_ITERATIONS + 20
    assert all(data["final_residuals"][k] < 1e-7 for k in ("p", "Ux", "Uz"))
    assert times(case)[-1] == data["last_time"] == data["iterations"]
    # the suggested tolerance is met at once from the written state
    again = run_case(case, resume=True, tolerance=1e-7)
    assert again.converged and again.iterations <= 2


# ----------------------------------------------------------------- repeated Time lines


def test_a_repeated_time_line_is_no_new_iteration() -> None:
    """mpirun, forwarding the stop signal, can repeat the log's last line: a Time line."""
    s = LogState()
    for t in (1, 2, 3):
        feed(s, iteration(t, 1e-2 / t, 1e-3, 0.1, 1e-3))
    feed(s, ["Time = 4\n", "mpirun: Forwarding signal 12 to job\n"])
    feed(s, iteration(4, 1e-3, 1e-4, 0.1, 1e-4))  # its own Time = 4 line again
    feed(s, ["End\n"])
    s.finish()
    assert s.iteration == 4 and s.time == 4.0 and s.completed == 4
    assert s.final_residuals["p"] == pytest.approx(1e-3)


@pytest.mark.openfoam
def test_parallel_stop_counts_the_iterations_of_the_written_time(
    tmp_path: Path,
) -> None:
    case = make(tmp_path, ENDLESS)
    with pytest.raises(RunError, match=r"^time limit --max-time 4 s"):
        run_case(case, np=2, max_time=4.0)
    data = run_json(case)
    assert data["np"] == 2 and data["iterations"] > 5
    assert data["iterations"] == data["last_time"] == times(case)[-1]
    log = (case / "log.simpleFoam").read_text()
    distinct = {ln for ln in log.splitlines() if ln.startswith("Time = ")}
    assert len(distinct) == data["iterations"]


# ----------------------------------------------------------------- FATAL ERROR excerpts


def test_fatal_excerpt_keeps_the_file_line_and_shortens_lists() -> None:
    items = [f"type{i:03d}" for i in range(92)]
    block = [
        "--> FOAM FATAL IO ERROR: ",
        "Unknown patchField type tpye017 for patch type wall",
        "Valid patchField types :",
        "92",
        "(",
        *items,
        ")",
        *[f"note {i}" for i in range(20)],
        "file: /c/0/U.boundaryField.wall from line 24 to line 34.",
        "    From function Foam::fvPatchField<Type>::New(...)",
        "    in file fvPatchFieldNew.C at line 130.",
        "FOAM exiting",
    ]
    out = fatal_excerpt(block, 8)
    assert len(out) == 8
    assert out[:2] == block[:2]
    assert out[2].startswith("Valid patchField types : 92 (type000 type001")
    assert out[2].endswith(" ...)") and len(out[2]) < 130
    assert out[3] == "did you mean 'type017'?"
    assert out[-1] == "file: /c/0/U.boundaryField.wall from line 24 to line 34."
    assert not any("in file" in ln for ln in fatal_excerpt(block, 40))


@pytest.mark.openfoam
def test_bad_patch_type_names_the_file_and_line(tmp_path: Path) -> None:
    case = make(tmp_path)
    with FoamFile(case / "0" / "U") as u:
        u["boundaryField", "wall", "type"] = "bulkFrictionWal"  # a typo
    with pytest.raises(RunError) as err:
        run_case(case)
    first, *lines = str(err.value).splitlines()
    assert first == "simpleFoam: FOAM FATAL ERROR in log.simpleFoam (exit status 1)"
    assert "Unknown patchField type bulkFrictionWal for patch type wall" in lines
    assert "did you mean 'bulkFrictionWall'?" in lines
    listed = [ln for ln in lines if ln.startswith("Valid patchField types : ")]
    assert len(listed) == 1 and listed[0].endswith("...)")
    where = [ln for ln in lines if ln.startswith("file: ")]
    assert len(where) == 1 and where[0].startswith(f"file: {case.resolve()}/0/U.boundaryField.wall")
    assert "line" in where[0]
    assert len(lines) <= 12
    assert run_json(case)["last_lines"] == lines
