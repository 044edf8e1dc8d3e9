"""foam-bulk run's options: bad values refused in one line before anything runs, --continue
and --clean exclusive, what --clean removes, the exit codes in --help."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest
from run_helpers import make, run_json

from foam_bulk.cli import main
from foam_bulk.errors import RunError
from foam_bulk.run.case_files import clean, removed_text, results_present
from foam_bulk.run.runner import run_case


def _error(capsys: pytest.CaptureFixture[str], argv: list[str]) -> str:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err  # one line
    return err.strip()


@pytest.mark.parametrize(
    ("option", "expected"),
    [
        (["--np", "999"], "--np 999: 480 cells make 0.48 cells per process, expected >= 50 "
                          "(at most 9 processes for this mesh); 999 processes are also more "
                          f"than the {os.cpu_count()} CPUs of this machine"),
        (["--np", "10"], "--np 10: 480 cells make 48 cells per process, expected >= 50"),
        (["--np", "0"], "--np 0: expected >= 1"),
        (["--tolerance", "1.5"], "--tolerance 1.5: expected in (0, 1)"),
        (["--tolerance", "0"], "--tolerance 0: expected in (0, 1)"),
        (["--tolerance", "nan"], "--tolerance nan: expected in (0, 1)"),
        (["--max-time", "0"], "--max-time 0: expected > 0 s"),
        (["--max-time", "-5"], "--max-time -5: expected > 0 s"),
    ],
)
def test_bad_options_are_refused_before_anything_runs(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], option: list[str], expected: str
) -> None:
    case = make(tmp_path)
    err = _error(capsys, ["run", str(case), "-q", *option])
    assert err.startswith(f"foam-bulk run: error: {expected}"), err
    assert not (case / "run.json").exists() and not (case / "log.blockMesh").exists()


def test_continue_and_clean_exclude_each_other(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    case = make(tmp_path)
    (case / "40").mkdir()
    with pytest.raises(SystemExit) as exit_:
        main(["run", str(case), "--continue", "--clean"])
    assert exit_.value.code == 2
    err = capsys.readouterr().err
    assert err.splitlines()[-1] == (
        "foam-bulk run: error: argument --clean: not allowed with argument --continue"
    )
    with pytest.raises(RunError, match=r"^--continue and --clean: expected one of them"):
        run_case(case, resume=True, clean=True)
    assert (case / "40").is_dir()  # nothing removed


def test_help_gives_the_exit_codes(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        main(["run", "--help"])
    out = capsys.readouterr().out
    assert "--tolerance X" in out and "--max-time S" in out and "--np N" in out
    assert "[--continue | --clean]" in out
    for code in ("0    converged", "1    not converged", "2    failed", "130  interrupted"):
        assert code in out
    assert "143 by SIGTERM, 129 by SIGHUP" in out


def test_clean_removes_results_logs_and_the_report(tmp_path: Path) -> None:
    """What a run and a report leave, removed; the case as make-case wrote it, with its own
    0/ back from 0.orig (a start mapped from a coarser mesh)."""
    case = make(tmp_path)
    own_u = (case / "0" / "U").read_text()
    shutil.copytree(case / "0", case / "0.orig")
    (case / "0" / "U").write_text("mapped\n")
    for d in ("40", "80", "processor0/40", "postProcessing/axis/80", "report",
              "constant/polyMesh"):
        (case / d).mkdir(parents=True)
    for f in ("log.blockMesh", "log.simpleFoam", "run.json", "report/report.md"):
        (case / f).write_text("x\n")
    assert results_present(case) == [40.0, 80.0]
    removed = clean(case)
    assert removed_text(removed) == (
        "2 time directories (40 to 80), 2 logs, 0.orig/ (back to 0/), processor0/, "
        "constant/polyMesh/, postProcessing/, run.json, report/"
    )
    assert results_present(case) == []
    assert (case / "0" / "U").read_text() == own_u and not (case / "0.orig").exists()
    for gone in ("40", "80", "processor0", "postProcessing", "report", "run.json",
                 "log.simpleFoam", "constant/polyMesh"):
        assert not (case / gone).exists(), gone
    for kept in ("system/controlDict", "constant/transportProperties", "scene.json",
                 "Allrun", "debug/blocks.txt"):
        assert (case / kept).exists(), kept
    with pytest.raises(RunError, match="not an OpenFOAM case"):
        clean(tmp_path)  # a directory that is no case: nothing removed


@pytest.mark.openfoam
def test_run_clean_says_what_it_removed(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    case = make(tmp_path, "[solver]\niterations = 8\nwrite_interval = 4\ntolerance = 1e-12\n")
    assert main(["run", str(case), "-q"]) == 1  # finished, not converged
    assert run_json(case)["status"] == "finished"
    (case / "report").mkdir()
    (case / "report" / "report.json").write_text("{}\n")
    capsys.readouterr()
    assert main(["run", str(case), "--clean", "-q"]) == 1
    err = capsys.readouterr().err
    assert err.startswith("clean: removed 2 time directories (4 to 8), 3 logs, ")
    assert "report/" in err and "run.json" in err
    assert not (case / "report").exists() and run_json(case)["iterations"] == 8
