"""Every command answers --help (usage, its options, -q) and -q keeps it quiet."""

from __future__ import annotations

import subprocess
import sys

import pytest

from foam_bulk.cli import COMMANDS, main


@pytest.mark.parametrize("command", list(COMMANDS))
def test_help(command: str, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        main([command, "--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert out.startswith(f"usage: foam-bulk {command}")
    assert "-q, --quiet" in out and "-h, --help" in out


def test_top_level_help_lists_every_command(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert all(command in out for command in COMMANDS)


def test_quiet_toolchain_prints_nothing(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["toolchain", "-q"]) == 0
    assert capsys.readouterr().out == ""


def test_a_command_imports_only_its_own_module() -> None:
    """``foam-bulk run`` must not pay for fit's scipy or report's matplotlib at start-up."""
    code = ("import sys; from foam_bulk.cli import main; main(['toolchain', '-q']); "
            "print(sorted(m for m in ('scipy', 'matplotlib', 'foam_bulk.cli.fit', "
            "'foam_bulk.cli.report') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == "[]"
