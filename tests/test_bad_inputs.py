"""The corpus of bad inputs (tests/data/bad-inputs): make-case's scenes and the options of
make-case, run, report and export. Each gets one line naming the file, key or option and
what was expected, exit status 2, no traceback, and nothing the user had is changed."""

from __future__ import annotations

import hashlib
import shutil
from pathlib import Path

import pytest
from scenes import PAPER

from foam_bulk.cli import main

CORPUS = Path(__file__).parent / "data" / "bad-inputs"
SCENES = sorted((CORPUS / "make-case").glob("*.toml"))


def _options() -> list[tuple[str, str, str]]:
    rows = []
    for line in (CORPUS / "options.txt").read_text().splitlines():
        if line.strip() and not line.startswith("#"):
            command, args, expect = (part.strip() for part in line.split("|"))
            rows.append((command, args, expect))
    return rows


def _fingerprint(path: Path) -> dict[str, str]:
    if path.is_file():
        return {".": hashlib.sha256(path.read_bytes()).hexdigest()}
    return {str(p.relative_to(path)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(path.rglob("*")) if p.is_file()}


def _error(capsys: pytest.CaptureFixture[str], command: str) -> tuple[str, str]:
    """The first line of the error and all of it (a hint may follow, indented)."""
    err = capsys.readouterr().err
    assert "Traceback" not in err, err
    first = err.splitlines()[0] if err else ""
    assert first.startswith(f"foam-bulk {command}: error:"), err
    assert all(ln.startswith("  ") for ln in err.splitlines()[1:]), err
    return first, err


@pytest.mark.parametrize("scene", SCENES, ids=lambda p: p.stem)
def test_bad_scene(scene: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    expect = scene.read_text().splitlines()[0].removeprefix("# expect:").strip()
    out = tmp_path / "case"
    assert main(["make-case", str(scene), "-o", str(out), "-q"]) == 2
    line, err = _error(capsys, "make-case")
    assert expect in err, err
    assert scene.name in line or "--" in line, line  # names the file (or the option)
    assert not out.exists()


@pytest.fixture(scope="module")
def converged(tmp_path_factory: pytest.TempPathFactory) -> Path:
    case = tmp_path_factory.mktemp("bad") / "case"
    assert main(["make-case", str(PAPER), "-o", str(case), "-q"]) == 0
    assert main(["run", str(case), "-q"]) == 0
    assert main(["report", str(case), "--no-render"]) == 0
    return case


@pytest.mark.openfoam
@pytest.mark.parametrize(("command", "args", "expect"), _options(),
                         ids=[f"{c} {a}" for c, a, _ in _options()])
def test_bad_option(command: str, args: str, expect: str, converged: Path, tmp_path: Path,
                    capsys: pytest.CaptureFixture[str]) -> None:
    case = tmp_path / "case"
    shutil.copytree(converged, case)
    file = tmp_path / "notes.txt"
    file.write_text("the user's own file\n")
    names = {"CASE": str(case), "FILE": str(file), "SCENE": str(PAPER),
             "OUT": str(tmp_path / "new")}
    argv = [command, *(names.get(a, a).replace("FILE/", f"{file}/") for a in args.split())]
    before = _fingerprint(case), _fingerprint(file)
    capsys.readouterr()
    try:
        rc = main(argv)
    except SystemExit as exc:  # argparse's own errors
        rc = int(exc.code or 0)
    assert rc == 2, argv
    err = capsys.readouterr().err
    assert "Traceback" not in err, err
    for token, value in names.items():
        expect = expect.replace(token, value)
    assert expect in err, err
    assert (_fingerprint(case), _fingerprint(file)) == before  # nothing changed
    assert not (tmp_path / "new").exists()
