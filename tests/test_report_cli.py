"""foam-bulk report's and export's command-line checks and the report directory's
replacement (no OpenFOAM: each is refused before a case is read, or needs none)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from foam_bulk.cli import main
from foam_bulk.errors import ReportError
from foam_bulk.post.export import export_format
from foam_bulk.post.output import staged_directory


def _one_line_error(capsys: pytest.CaptureFixture[str]) -> list[str]:
    err = capsys.readouterr().err.strip().splitlines()
    assert err and err[0].startswith("foam-bulk "), err
    assert not any("Traceback" in line for line in err), err
    return err


def test_a_misspelt_en1991_material_names_the_option(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["report", str(tmp_path), "--en1991-material", "cemnt"]) == 2
    first, *hints = _one_line_error(capsys)
    assert first == ("foam-bulk report: error: --en1991-material cemnt: not a solid of "
                     "EN 1991-4 Annex E, Table E.1")
    assert hints == ["  did you mean 'cement'?"]
    assert "[wall]" not in first


@pytest.mark.parametrize(("flag", "value"), [("--particle-size", "-1"),
                                             ("--particle-size", "0"),
                                             ("--particle-size", "nan"),
                                             ("--en1991-K", "-0.5"),
                                             ("--en1991-mu", "inf")])
def test_a_size_or_coefficient_that_is_not_positive_is_refused(
        tmp_path: Path, capsys: pytest.CaptureFixture[str], flag: str, value: str) -> None:
    assert main(["report", str(tmp_path), flag, value]) == 2
    (first,) = _one_line_error(capsys)
    assert first.startswith(f"foam-bulk report: error: {flag} {float(value):g}: "
                            "expected a positive number")


def test_report_to_an_existing_file_names_o_and_keeps_the_file(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    target = tmp_path / "notes.txt"
    target.write_text("keep me")
    assert main(["report", str(tmp_path / "any-case"), "-o", str(target)]) == 2
    (first,) = _one_line_error(capsys)
    assert first == (f"foam-bulk report: error: -o {target}: is a file: expected a directory "
                     "for the report (an existing file is never overwritten)")
    assert target.read_text() == "keep me"


def test_time_and_latest_finite_exclude_each_other(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as stop:
        main(["report", "case", "--time", "5", "--latest-finite"])
    assert stop.value.code == 2
    assert "not allowed with argument" in capsys.readouterr().err


@pytest.mark.parametrize(("fmt", "output", "expected"), [
    (None, None, "vtu"), ("xdmf", None, "xdmf"), (None, "x.vtk", "vtk"),
    (None, "x.XDMF", "xdmf"), ("vtu", "a/b.vtu", "vtu")])
def test_the_export_format_follows_the_suffix(fmt: str | None, output: str | None,
                                              expected: str) -> None:
    assert export_format(fmt, Path(output) if output else None) == expected


@pytest.mark.parametrize(("fmt", "output", "message"), [
    ("vtu", "x.xdmf", r"^-o x\.xdmf and --format vtu: the suffix \.xdmf is not vtu$"),
    (None, "x.vtp", r"^-o x\.vtp: suffix \.vtp: expected \.vtu, \.vtk or \.xdmf"),
    (None, "x", r"^-o x: suffix \(none\)")])
def test_a_suffix_that_does_not_match_is_refused(fmt: str | None, output: str,
                                                 message: str) -> None:
    with pytest.raises(ReportError, match=message):
        export_format(fmt, Path(output))


def test_export_cli_refuses_a_mismatch_before_reading(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["export", str(tmp_path), "-o", str(tmp_path / "x.vtk"), "--format",
                 "xdmf"]) == 2
    (first,) = _one_line_error(capsys)
    assert "the suffix .vtk is not xdmf" in first
    assert not (tmp_path / "x.vtk").exists()


def test_a_report_directory_is_replaced_whole(tmp_path: Path) -> None:
    out = tmp_path / "report"
    out.mkdir()
    (out / "report.md").write_text("old report")
    (out / "case-100.vtu").write_text("an export")
    before = os.stat(out).st_ino
    with staged_directory(out) as tmp:
        assert tmp.parent == out.parent and tmp != out
        (tmp / "report.md").write_text("new report")
        assert (out / "report.md").read_text() == "old report"  # untouched until done
    assert (out / "report.md").read_text() == "new report"
    assert (out / "case-100.vtu").read_text() == "an export"  # other files are kept
    assert os.stat(out).st_ino != before  # a new directory took the old one's place
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report"]  # nothing left over


def test_a_failed_report_leaves_the_old_one(tmp_path: Path) -> None:
    out = tmp_path / "report"
    out.mkdir()
    (out / "report.md").write_text("old report")
    with pytest.raises(RuntimeError, match="plotting failed"), staged_directory(out) as tmp:
        (tmp / "report.md").write_text("half")
        raise RuntimeError("plotting failed")
    assert [p.name for p in out.iterdir()] == ["report.md"]
    assert (out / "report.md").read_text() == "old report"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report"]


def test_a_new_report_directory_gets_the_umask_mode(tmp_path: Path) -> None:
    out = tmp_path / "fresh" / "report"
    with staged_directory(out) as tmp:
        (tmp / "report.json").write_text("{}")
    umask = os.umask(0)
    os.umask(umask)
    assert out.is_dir() and (out.stat().st_mode & 0o777) == (0o777 & ~umask)
