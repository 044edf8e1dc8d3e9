"""foam-bulk report and export on a run that diverged (a real one, made and run here).

The scene is test_run's over-relaxed SIMPLE (no nu relaxation, p and U relaxation 1),
which blows up within some 15 iterations and stops by a floating-point exception near
iteration 115; it writes every 5 iterations, so the early writes are sane and the late
ones hold values beyond the 32-bit range VTK's reader reads them in (Inf there).
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from foamlib import FoamFieldFile
from pngs import assert_real_png
from scenes import MINIMAL_SCENE

from foam_bulk.case.scene import load_scene
from foam_bulk.case.writer import write_case
from foam_bulk.cli import main
from foam_bulk.errors import RunError
from foam_bulk.openfoam import plugin_library
from foam_bulk.post.export import export_case
from foam_bulk.run.runner import run_case

DIVERGING = (
    "[model]\nnu_relax = 1.0\neta = 100.0\nnu_max = 10.0\n[outlet]\ntype = 'free'\n"
    "[solver]\nconsistent = false\np_relax = 1.0\nu_relax = 1.0\n"
    "divergence_window = 1000\niterations = 400\nwrite_interval = 5\n"
)
FLOAT32_MAX = float(np.finfo(np.float32).max)


@pytest.fixture(scope="module")
def diverged(tmp_path_factory: pytest.TempPathFactory) -> Path:
    assert plugin_library().exists(), f"{plugin_library()} missing: run 'make plugin'"
    root = tmp_path_factory.mktemp("diverged")
    scene = root / "diverged.toml"
    scene.write_text(MINIMAL_SCENE + "\n" + DIVERGING)
    case = write_case(load_scene(scene), root / "diverged").case
    with pytest.raises(RunError, match=r"floating-point exception|NaN or Inf|diverging"):
        run_case(case)
    return case


def _run(case: Path) -> dict[str, Any]:
    return dict(json.loads((case / "run.json").read_text()))


def _writes(case: Path) -> list[str]:
    return sorted((d.name for d in case.iterdir() if d.name.isdigit() and d.name != "0"),
                  key=int)


def _in_range(case: Path, name: str) -> bool:
    """p and U of a write finite and within the 32-bit range (read here with foamlib)."""
    return all(bool((np.abs(np.asarray(FoamFieldFile(case / name / f).internal_field,
                                       dtype=float)) < FLOAT32_MAX).all()) for f in ("p", "U"))


@pytest.mark.openfoam
def test_a_diverged_run_is_reported_as_such(diverged: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    run = _run(diverged)
    at = int(re.findall(r"iteration (\d+)", run["reason"])[-1])
    assert main(["report", str(diverged)]) == 0
    out = capsys.readouterr()
    assert "Traceback" not in out.err and "Error" not in out.err, out.err
    assert f"DIVERGED at iteration {at}" in out.out
    folder = diverged / "report"
    rep = json.loads((folder / "report.json").read_text())
    assert rep["diverged_at_iteration"] == at and rep["converged"] is False
    assert rep["verdict"][0].startswith(f"DIVERGED at iteration {at} ({run['reason']})")
    assert "--latest-finite" in rep["verdict"][0]
    last = _writes(diverged)[-1]
    assert rep["time"] == float(last) and not _in_range(diverged, last)
    assert rep["non_finite_values"]["p"] == 480  # every cell beyond the 32-bit range
    assert any("NaN or Inf at" in note for note in rep["notes"])
    for key in ("max_shaft_vertical_stress_Pa", "switch_stress_peak_Pa"):
        assert rep[key] is None, key  # no finite number: null, not a made-up one
    for name in ("wall_stress.png", "vertical_stress.png", "residuals.png", "section.png"):
        assert_real_png(folder / name)
    md = (folder / "report.md").read_text()
    assert f"DIVERGED at iteration {at}" in md
    assert not re.search(r"\b(nan|inf) ?(kPa|Pa|m\b|%)", md)  # no number printed as nan
    # written completely: the report directory alone, no staging directory left beside it
    assert not [p for p in diverged.iterdir() if p.name.startswith(".report")]


@pytest.mark.openfoam
def test_an_earlier_write_by_time_or_the_latest_finite(
        diverged: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    writes = _writes(diverged)
    assert main(["report", str(diverged), "--time", "7", "--no-render"]) == 2
    (err,) = capsys.readouterr().err.strip().splitlines()
    assert err.startswith("foam-bulk report: error: --time 7: not a written time of "
                          "diverged; written: 5, 10, 15")
    assert main(["report", str(diverged), "--time", "10", "--no-render",
                 "-o", str(tmp_path / "t10")]) == 0
    rep = json.loads((tmp_path / "t10" / "report.json").read_text())
    assert (rep["time"], rep["last_written_time"]) == (10.0, float(writes[-1]))
    assert any("the write at 10 is reported, not the run's last" in n for n in rep["notes"])
    assert main(["report", str(diverged), "--latest-finite", "--no-render",
                 "-o", str(tmp_path / "finite")]) == 0
    rep = json.loads((tmp_path / "finite" / "report.json").read_text())
    chosen = f"{rep['time']:g}"
    later = writes[writes.index(chosen) + 1:]
    assert _in_range(diverged, chosen) and later and not any(
        _in_range(diverged, w) for w in later)
    assert rep["non_finite_values"] == {}
    assert rep["max_shaft_vertical_stress_Pa"] is not None
    assert rep["verdict"][0].startswith("DIVERGED at iteration")
    assert f"the write at {chosen}, not the run's last ({writes[-1]})" in rep["verdict"][0]
    # export reads the same writes
    res = export_case(diverged, "vtu", tmp_path / "finite.vtu", latest_finite=True)
    assert f"{res.time:g}" == chosen
    res = export_case(diverged, None, tmp_path / "ten.vtu", time="10")
    assert res.time == 10.0 and res.wall.is_file()
