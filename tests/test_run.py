"""foam-bulk run: real runs of generated cases, each failure mode with its reason, MPI."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from foamlib import FoamFieldFile, FoamFile
from run_helpers import (
    DIVERGING,
    ENDLESS,
    SILO,
    feed,
    iteration,
    make,
    run_json,
    solve,
    times,
    wait_for_iterations,
)
from scenes import PAPER

from foam_bulk.cli import main
from foam_bulk.cli.run import format_progress
from foam_bulk.errors import RunError
from foam_bulk.openfoam import (
    MALLOC_ENV,
    TWO_PHASE_JUDGED_FIELDS,
    plugin_library,
    project_root,
    run_env,
    stop_at_write_now,
)
from foam_bulk.run.runner import LogState, Progress, StageFailure, run_case, run_stage

# ----------------------------------------------------------------- log judging (no OpenFOAM)


def _two_phase_log(times: list[float], residuals: list[float]) -> LogState:
    """An interFoam log: p_rgh, Ux, Uz judged, ``times`` its Time lines."""
    s = LogState(judged=TWO_PHASE_JUDGED_FIELDS, keep=40)
    for t, r in zip(times, residuals, strict=True):
        feed(s, [f"Time = {t:.6g}\n", solve("Ux", r), solve("Uz", r), solve("p_rgh", r)])
    return s


def test_two_phase_growth_diverges_only_with_a_falling_step() -> None:
    """A flow coming to rest grows its normalised residuals with its step steady or rising
    (no divergence); a blow-up shrinks the adaptive step as its speeds rise."""
    grown = [1e-3] * 10 + [0.5] * 11  # 500-fold, a lasting trend
    rising = [1e-3 * (k + 1) + 1e-5 * k * k for k in range(21)]
    assert _two_phase_log(rising, grown).diverging(20) is None
    steady = [1e-3 * (k + 1) for k in range(21)]
    assert _two_phase_log(steady, grown).diverging(20) is None
    falling, t = [], 0.0
    for k in range(21):
        t += 1e-3 if k < 10 else 1e-4
        falling.append(t)
    grew = _two_phase_log(falling, grown).diverging(20)
    assert grew is not None and "the time step 0.001 -> 0.0001 s" in grew, grew
    # a one-phase (simpleFoam) log keeps the residual rule alone
    one = LogState(keep=40)
    for k, r in enumerate(grown, start=1):
        feed(one, iteration(k, r, r, r, r))
    assert one.diverging(19) is not None


def test_convergence_is_judged_on_p_ux_uz_not_uy() -> None:
    s = LogState()
    feed(s, iteration(1, 1.0, 0.0, 0.0, 1.0))
    feed(s, iteration(2, 5e-5, 5e-5, 0.3, 5e-5))
    assert not s.converged(1e-4)  # one iteration below is not enough
    feed(s, iteration(3, 4e-5, 4e-5, 0.3, 4e-5))
    feed(s, ["Time = 4\n"])  # closes iteration 3
    assert s.converged(1e-4)  # Uy = 0.3 stalls and does not count
    # iteration 4 has solved nothing yet: the final residuals are iteration 3's
    assert s.final_residuals == {"Ux": 4e-5, "Uy": 0.3, "Uz": 4e-5, "p": 4e-5}


def test_growth_nan_and_fatal_are_seen() -> None:
    s = LogState(keep=20)
    for t in range(1, 12):  # the 11th Time line closes the 10th iteration
        feed(s, iteration(t, 0.9, 0.9, 0.9, 0.9, cont=10.0**t))
    assert s.diverging(10) is not None and "continuity error" in str(s.diverging(10))
    # the same 1000-fold trend at the level of a run close to its solution is a transient
    small = LogState(keep=20)
    for t in range(1, 12):
        feed(small, iteration(t, 1e-4, 1e-4, 1e-4, 1e-4, cont=1e-9 * 2.0**t))
    assert small.diverging(10) is None
    spike = LogState(keep=20)
    for t in range(1, 12):
        feed(spike, iteration(t, 1e-3 if t != 9 else 1.0, 1e-3, 0.1, 1e-3))
    assert spike.diverging(10) is None  # one spike is not a trend
    n = LogState()
    feed(n, [*iteration(1, 0.5, 0.1, 0.1, 0.1)[:5], solve("p", 0.98, float("nan"))])
    assert n.nan_field == "p residual"
    f = LogState()
    feed(f, ["Time = 1\n", "\n", "--> FOAM FATAL IO ERROR: \n", "keyword x is undefined\n"])
    assert f.fatal and f.meaningful_lines()[1] == "keyword x is undefined"


def test_progress_line() -> None:
    p = Progress(
        stage="simpleFoam",
        iteration=500,
        time=500,
        start_time=1,
        end_time=2000,
        residuals={"p": 1.5e-3, "Ux": 2e-4, "Uz": 3e-4},
        elapsed_s=75,
        remaining_s=125,
    )
    line = format_progress(p)
    assert line.startswith("simpleFoam [#####")
    assert "25%" in line and "iteration 500" in line and "p 1.50e-03" in line
    assert "1 min 15 s" in line and "~2 min 05 s left" in line
    assert (
        format_progress(Progress(stage="blockMesh", message="blockMesh")) == "blockMesh: blockMesh"
    )


# ----------------------------------------------------------------- real runs


@pytest.mark.openfoam
def test_paper_silo_runs_to_convergence(tmp_path: Path) -> None:
    case = tmp_path / "paper"
    assert main(["make-case", str(PAPER), "-o", str(case), "-q"]) == 0
    seen: list[Progress] = []
    result = run_case(case, progress=seen.append)
    data = run_json(case)
    assert data["converged"] is True and data["status"] == "converged"
    assert set(data) >= {"converged", "iterations", "wall_time_s", "final_residuals", "reason"}
    assert 10 < data["iterations"] < 2000
    # the solver's own convergence control stopped it at that iteration (no stop signal)
    assert data["converged_at_iteration"] == data["iterations"]
    assert f"converged at iteration {data['converged_at_iteration']}:" in data["reason"]
    log = (case / "log.simpleFoam").read_text()
    assert "Stopping calculation" in log and "Uz condition satisfied" in log
    assert data["judged_fields"] == ["p", "Ux", "Uz"]
    assert all(data["final_residuals"][k] < 1e-4 for k in ("p", "Ux", "Uz"))
    assert "Uy" in data["final_residuals"]  # reported, not judged
    assert [s["name"] for s in data["stages"]] == ["blockMesh", "checkMesh", "simpleFoam"]
    assert result.converged and result.iterations == data["iterations"]
    assert "converged at iteration" in data["reason"]
    # the clean stop wrote the last state, with the plug-in's and the wall's fields
    last = f"{times(case)[-1]:g}"
    assert float(last) == data["last_time"]
    for f in ("U", "p", "nu", "q0", "yielded", "wallShearStress"):
        assert (case / last / f).is_file(), f
    assert (case / "postProcessing" / "axis" / last / "axis_p.xy").is_file()
    assert (case / "log.simpleFoam").read_text().count("\nTime = ") == data["iterations"]
    # progress: every stage, then iterations with residuals and a time estimate
    assert [p.stage for p in seen[:3]] == ["blockMesh", "checkMesh", "simpleFoam"]
    last_progress = seen[-1]
    assert last_progress.iteration > 0 and set(last_progress.residuals) == {"p", "Ux", "Uz"}
    assert any(p.remaining_s is not None for p in seen)


@pytest.mark.openfoam
def test_allrun_stops_at_convergence_and_run_sets_the_tolerance(tmp_path: Path) -> None:
    """The case stops by itself once p, Ux and Uz are below the tolerance (by hand, with
    Allrun, too), and ``run --tolerance`` moves that point: same iterations every time."""
    case = make(tmp_path)
    env = {**os.environ, "FOAM_BULK_LIB": str(plugin_library().parent)}
    subprocess.run(["bash", "Allrun"], cwd=case, env=env, check=True, capture_output=True)
    log = (case / "log.simpleFoam").read_text()
    by_hand = log.count("\nTime = ")
    assert "Stopping calculation" in log and 10 < by_hand < 2000
    first = run_case(case, clean=True)
    assert first.converged and first.iterations == first.converged_at == by_hand
    looser = run_case(case, clean=True, tolerance=1e-3)
    assert looser.converged and looser.iterations == looser.converged_at < by_hand
    with FoamFile(case / "system" / "controlDict") as cd:
        assert cd["functions", "converged", "conditions", "Uz", "value"] == pytest.approx(1e-3)


@pytest.mark.openfoam
def test_slot_silo_bounded_run_and_existing_results(tmp_path: Path) -> None:
    text = SILO.replace("[silo]", '[silo]\nshape = "plane"').replace("20.0", "30.0")
    case = make(tmp_path, "[solver]\niterations = 40\ntolerance = 1e-12\n", text=text)
    result = run_case(case)
    assert result.status == "finished" and not result.converged and result.iterations == 40
    assert "reached the end time 40 without converging" in result.reason
    assert (case / "40" / "U").is_file()
    with pytest.raises(RunError, match=r"has results \(latest written time 40\)\nuse --continue"):
        run_case(case)
    FoamFile(case / "system/controlDict")["endTime"] = 48  # a multiple of writeInterval 4
    again = run_case(case, resume=True)
    assert again.iterations == 8 and (case / "48" / "U").is_file()
    assert "continued" in (case / "log.simpleFoam").read_text()
    assert run_case(case, clean=True).iterations == 48


@pytest.mark.openfoam
def test_nonzero_exit(tmp_path: Path) -> None:
    case = make(tmp_path, "[solver]\niterations = 20\n")
    with FoamFile(case / "system/fvSchemes") as f:
        del f["divSchemes", "div(phi,U)"]
    with pytest.raises(RunError) as err:
        run_case(case)
    first, *lines = str(err.value).splitlines()
    assert first == "simpleFoam: FOAM FATAL ERROR in log.simpleFoam (exit status 1)"
    assert any("div(phi,U)" in ln for ln in lines)
    data = run_json(case)
    assert data["status"] == "failed" and data["converged"] is False
    assert data["reason"] == first


@pytest.mark.openfoam
def test_killed_solver(tmp_path: Path) -> None:
    case = make(tmp_path, ENDLESS)
    proc = subprocess.Popen(
        [sys.executable, "-m", "foam_bulk.cli", "run", str(case), "-q"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    solver = wait_for_iterations(case, proc, 20)
    os.kill(solver, signal.SIGKILL)
    _out, err = proc.communicate(timeout=60)
    assert proc.returncode == 2
    assert "foam-bulk run: error: simpleFoam: killed by signal 9, see log.simpleFoam" in err
    assert run_json(case)["status"] == "failed"


@pytest.mark.openfoam
def test_fatal_error_with_exit_status_0(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # A solver's -postProcess pass that cannot load the plug-in prints FATAL and exits 0.
    case = make(tmp_path)
    run_stage(case, "blockMesh", ["blockMesh"])
    empty = tmp_path / "nolib"
    empty.mkdir()
    monkeypatch.setenv("FOAM_BULK_LIB", str(empty))
    argv = ["simpleFoam", "-postProcess", "-func", "wallShearStress"]
    with pytest.raises(StageFailure) as err:
        run_stage(case, "postProcess", argv)
    assert err.value.reason == (
        "postProcess: FOAM FATAL ERROR in log.postProcess although it exited with status 0"
    )
    assert any("Unknown viscosityModel type DruckerPragerCap" in ln for ln in err.value.lines)


@pytest.mark.openfoam
def test_nan_residuals(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("FOAM_SIGFPE", "false")  # let NaN through into the residuals
    case = make(tmp_path, DIVERGING + "divergence_window = 1000\niterations = 400\n")
    with pytest.raises(RunError, match=r"^simpleFoam: NaN or Inf in the \w+ (residual|error)"):
        run_case(case)
    assert run_json(case)["status"] == "failed"


@pytest.mark.openfoam
def test_floating_point_exception(tmp_path: Path) -> None:
    case = make(tmp_path, DIVERGING + "divergence_window = 1000\niterations = 400\n")
    with pytest.raises(RunError) as err:
        run_case(case)
    first, *lines = str(err.value).splitlines()
    assert first.startswith("simpleFoam: floating-point exception (NaN or overflow) at iteration")
    assert any("sigFpe::sigHandler" in ln for ln in lines)
    assert not any("PWD is not the cwd" in ln for ln in lines)


@pytest.mark.openfoam
def test_growing_residuals(tmp_path: Path) -> None:
    case = make(tmp_path, DIVERGING + "divergence_window = 10\niterations = 400\n")
    with pytest.raises(
        RunError, match=r"^simpleFoam: diverging, continuity error .* over the last 10"
    ):
        run_case(case)
    data = run_json(case)
    assert data["status"] == "failed" and data["iterations"] < 40
    assert times(case)[-1] > 0  # stopped cleanly: the diverging state is written to look at


@pytest.mark.openfoam
def test_max_time(tmp_path: Path) -> None:
    case = make(tmp_path, ENDLESS)
    t0 = time.monotonic()
    with pytest.raises(RunError, match=r"^time limit --max-time 2 s reached at iteration"):
        run_case(case, max_time=2.0)
    assert time.monotonic() - t0 < 15
    data = run_json(case)
    assert data["status"] == "time-limit" and data["iterations"] > 10
    last = f"{times(case)[-1]:g}"
    assert float(last) == data["last_time"] and (case / last / "U").is_file()


@pytest.mark.openfoam
def test_parallel_agrees_with_serial(tmp_path: Path) -> None:
    """Both run to convergence (the scene's tolerance); the converged states agree."""
    serial = make(tmp_path, name="serial")
    parallel = make(tmp_path, name="parallel")
    rs = run_case(serial)
    result = run_case(parallel, np=2)
    assert rs.converged and result.converged
    # the iterations at which each met the tolerance (the solver stops a little later,
    # later still on a loaded machine: the stop signal goes through mpirun)
    assert rs.converged_at is not None and result.converged_at is not None
    assert rs.converged_at <= rs.iterations and result.converged_at <= result.iterations
    assert result.np == 2
    assert abs(result.converged_at - rs.converged_at) <= 0.1 * rs.converged_at
    data = run_json(parallel)
    names = [s["name"] for s in data["stages"]]
    assert names == ["blockMesh", "checkMesh", "decomposePar", "simpleFoam", "reconstructPar"]
    assert data["stages"][3]["command"] == "mpirun -np 2 simpleFoam -parallel"
    last_s, last_p = times(serial)[-1], times(parallel)[-1]
    assert (parallel / "processor1" / f"{last_p:g}" / "U").is_file()
    assert FoamFile(parallel / "system/decomposeParDict")["numberOfSubdomains"] == 2
    for name in ("U", "p"):
        a = np.asarray(FoamFieldFile(serial / f"{last_s:g}" / name).internal_field, dtype=float)
        b = np.asarray(FoamFieldFile(parallel / f"{last_p:g}" / name).internal_field, dtype=float)
        assert a.shape == b.shape
        assert np.abs(a - b).max() <= 1e-3 * np.abs(a).max(), name


@pytest.mark.openfoam
def test_bad_mesh_fails_clearly(tmp_path: Path) -> None:
    case = make(tmp_path)
    bm = FoamFile(case / "system/blockMeshDict")
    vertices: list[list[float]] = [[float(x) for x in v] for v in bm["vertices"]]  # type: ignore[union-attr]
    good = [list(v) for v in vertices]
    # the wall's vertices (front and back) by height: the top of the graded zone above the
    # shaft-hopper corner is the last level below the silo's top
    levels = sorted({v[2] for v in vertices if v[0] > 0.45})
    zone_top = [i for i, v in enumerate(vertices) if v[0] > 0.45 and v[2] == levels[-2]]
    top = [i for i, v in enumerate(vertices) if v[0] > 0.45 and v[2] == levels[-1]]
    assert len(zone_top) == len(top) == 2
    # lift the zone's top at the wall to z = 6.9 m: a valid but hopelessly skewed mesh
    for i in zone_top:
        vertices[i][2] = 6.9
    bm["vertices"] = vertices
    with pytest.raises(RunError) as err:
        run_case(case)
    first, *lines = str(err.value).splitlines()
    assert first == "checkMesh: Failed 1 mesh checks. (see log.checkMesh)"
    assert any(ln.lstrip().startswith("***") for ln in lines)
    assert lines[-1].startswith("the blocks: debug/blocks.txt")
    # turned inside out, the block is refused by blockMesh itself
    for i in top:
        good[i][2] = 0.5
    bm["vertices"] = good
    with pytest.raises(RunError, match=r"^blockMesh: FOAM FATAL ERROR") as err:
        run_case(case, clean=True)
    assert "inward-pointing faces" in str(err.value)
    assert run_json(case)["stages"][-1]["name"] == "blockMesh"


@pytest.mark.openfoam
def test_pimple_bounded_run(tmp_path: Path) -> None:
    extra = (
        "[solver]\nname = 'pimpleFoam'\ndelta_t = 1e-5\nend_time = 3e-4\n"
        "write_interval = 1e-4\ntolerance = 1e-12\nouter_correctors = 3\n"
    )
    case = make(tmp_path, extra)
    seen: list[Progress] = []
    result = run_case(case, progress=seen.append)
    assert result.status == "finished" and result.solver == "pimpleFoam"
    assert result.iterations == 30 and result.last_time == pytest.approx(3e-4)
    # three outer iterations a step, none meeting a tolerance of 1e-12
    assert result.outer_iterations == {"total": 90, "max_per_step": 3, "steps_not_converged": 30}
    assert (case / "0.0003" / "U").is_file()
    assert seen[-1].fraction == pytest.approx(1.0) and seen[-1].end_time == pytest.approx(3e-4)


def test_solvers_keep_their_freed_memory(monkeypatch: pytest.MonkeyPatch) -> None:
    """The solver's environment keeps glibc from returning each field temporary to the
    kernel (MALLOC_ENV); a value the user set is kept."""
    for key in MALLOC_ENV:
        monkeypatch.delenv(key, raising=False)
    env = run_env()
    assert {k: env[k] for k in MALLOC_ENV} == MALLOC_ENV
    assert int(env["MALLOC_MMAP_THRESHOLD_"]) >= 2**20  # above a field of 10^4 tensors
    monkeypatch.setenv("MALLOC_TOP_PAD_", "0")
    assert run_env()["MALLOC_TOP_PAD_"] == "0"


def test_a_stop_at_write_now_is_never_seen_half_written(tmp_path: Path) -> None:
    """controlDict's stopAt is set by replacing the file whole: a solver re-reading it at
    run time (as a thread here, as fast as it can) always finds a complete dictionary."""
    system = tmp_path / "system"
    system.mkdir()
    template = project_root() / "cases" / "verification" / "column-collapse" / "system"
    shutil.copyfile(template / "controlDict", system / "controlDict")
    whole = (system / "controlDict").read_text()
    seen: list[str] = []
    done = threading.Event()

    def read() -> None:
        while not done.is_set():
            text = (system / "controlDict").read_text()
            if "endTime" not in text or not text.rstrip().endswith("//"):
                seen.append(text)

    reader = threading.Thread(target=read)
    reader.start()
    try:
        for _ in range(200):
            stop_at_write_now(tmp_path)
    finally:
        done.set()
        reader.join()
    assert seen == []
    assert FoamFile(system / "controlDict")["stopAt"] == "writeNow"
    assert len((system / "controlDict").read_text()) >= len(whole) - 10
    assert sorted(p.name for p in system.iterdir()) == ["controlDict"]  # nothing staged left
