"""The case's files a run reads and sets: controlDict, decomposeParDict, the scene's solver
settings, the convergence control; the written times; cleaning the case for a new start.

Time directories are foamlib's :class:`~foamlib.FoamCase` time directories, and a mapped
case's own start is restored from ``0.orig`` with its ``restore_0_dir``.
"""

from __future__ import annotations

import json
import math
import shutil
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from foamlib import FoamCase, FoamFile

from foam_bulk.errors import RunError
from foam_bulk.openfoam import CONVERGENCE_OBJECT, FILLING_SOLVER, PLUGIN_LIBRARY, judged_fields

__all__ = [
    "cell_count",
    "clean",
    "needs_plugin",
    "read_control",
    "removed_text",
    "results_present",
    "scene_settings",
    "set_convergence",
    "set_decomposition",
]

#: what a clean start removes besides the time directories after 0, processor*, log.*
#: and the mesh: the run's record, its function objects' output and the report of them
_RUN_OUTPUTS = ("postProcessing", "run.json", "report")


def results_present(case: Path) -> list[float]:
    """Written times after 0 (serial and in processor0)."""
    times: set[float] = set()
    for directory in (case, case / "processor0"):
        if directory.is_dir():
            times.update(t.time for t in FoamCase(directory) if t.time > 0)
    return sorted(times)


def clean(case: Path) -> list[str]:
    """Remove the mesh, the results, the logs, run.json and the report; restore the case's
    own 0/. Returns what was removed (paths relative to the case, directories with a /).

    CASE/report goes too: its numbers and figures are of the results removed here. foamlib's
    ``FoamCase.clean`` is not used: it runs the case's Allclean with a progress bar on
    stdout, and Allclean removes 0.orig, the case's own start of a mapped case.
    """
    if not (case / "system" / "controlDict").is_file():
        msg = f"{case}: not an OpenFOAM case (no system/controlDict): nothing cleaned"
        raise RunError(msg)
    foam = FoamCase(case)
    removed: list[str] = []
    if (case / "0.orig").is_dir():  # mapped from a coarser level: the case's own start
        foam.restore_0_dir()
        shutil.rmtree(case / "0.orig")
        removed.append("0.orig/ (back to 0/)")
    outputs = [t.path for t in foam if t.time > 0]
    outputs += [*case.glob("processor*"), *case.glob("log.*"), case / "constant" / "polyMesh",
                *(case / name for name in _RUN_OUTPUTS)]
    for path in outputs:
        if path.is_dir():
            shutil.rmtree(path)
            removed.append(f"{path.relative_to(case)}/")
        elif path.exists():
            path.unlink()
            removed.append(str(path.relative_to(case)))
    return removed


def removed_text(removed: list[str]) -> str:
    """What :func:`clean` removed, for one line: time directories and logs counted."""
    times = [r.rstrip("/") for r in removed if _is_time(r.rstrip("/"))]
    logs = [r for r in removed if r.startswith("log.")]
    rest = [r for r in removed if r.rstrip("/") not in times and r not in logs]
    parts = []
    if times:
        span = times[0] if len(times) == 1 else f"{times[0]} to {times[-1]}"
        parts.append(f"{len(times)} time director{'y' if len(times) == 1 else 'ies'} ({span})")
    if logs:
        parts.append(f"{len(logs)} log{'s' if len(logs) > 1 else ''}")
    return ", ".join(parts + rest) or "nothing"


def _is_time(name: str) -> bool:
    try:
        float(name)
    except ValueError:
        return False
    return True


def cell_count(case: Path) -> int | None:
    """Cells of the case's blockMeshDict (the product of each block's cell counts), or
    None if its blocks are not the plain ``hex (8 vertices) (nx ny nz) ...`` form."""
    try:
        blocks = FoamFile(case / "system" / "blockMeshDict").get("blocks")
    except (OSError, ValueError):
        return None
    if not isinstance(blocks, list):
        return None
    total = 0
    for i, entry in enumerate(blocks):
        if entry == "hex" and i + 2 < len(blocks):
            counts = blocks[i + 2]
            if not (isinstance(counts, list) and len(counts) == 3
                    and all(isinstance(n, int) for n in counts)):
                return None
            total += math.prod(int(n) for n in counts if isinstance(n, int))
    return total or None


def scene_settings(case: Path, section: str = "solver") -> dict[str, Any]:
    """The ``[section]`` values of the case's scene.json ({} without one)."""
    path = case / "scene.json"
    if not path.is_file():
        return {}
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        values = data["values"][section]
        return {k: v["value"] for k, v in values.items()}
    except (OSError, ValueError, KeyError, TypeError):
        return {}


def read_control(case: Path) -> tuple[str, float, float]:
    """controlDict's application, endTime and startTime."""
    path = case / "system" / "controlDict"
    if not path.is_file():
        msg = f"{case}: not an OpenFOAM case (no system/controlDict)"
        hint = "make one with 'foam-bulk make-case SCENE.toml -o CASE'"
        raise RunError(f"{msg}\n{hint}")
    cd = FoamFile(path)
    app, end, start = cd.get("application"), cd.get("endTime"), cd.get("startTime", 0)
    if not isinstance(app, str) or not isinstance(end, int | float):
        msg = (
            f"{path}: application = {app!r}, endTime = {end!r}: expected a solver name and a number"
        )
        raise RunError(msg)
    return app, float(end), float(start) if isinstance(start, int | float) else 0.0


def needs_plugin(case: Path) -> bool:
    """controlDict loads the viscosity plug-in."""
    libs = FoamFile(case / "system" / "controlDict").get("libs", [])
    return isinstance(libs, list) and any(PLUGIN_LIBRARY in str(lib) for lib in libs)


def set_decomposition(case: Path, np_: int) -> None:
    """decomposeParDict: ``np_`` slabs along z."""
    path = case / "system" / "decomposeParDict"
    if not path.is_file():
        msg = f"{path}: missing: expected for --np {np_}"
        raise RunError(msg)
    with FoamFile(path) as f:
        f["numberOfSubdomains"] = np_
        f["method"] = "simple"
        f["coeffs"] = {"n": [1, 1, np_], "delta": 0.001}


def set_convergence(case: Path, tolerance: float) -> bool:
    """Set the values of controlDict's convergence control (runTimeControl) to the run's
    tolerance; False if the case has none (the run then stops the solver itself). A
    bulkStressFoam case has its own (fvSolution's bulkStress tolerance and
    plasticTolerance)."""
    if read_control(case)[0] == FILLING_SOLVER:
        with FoamFile(case / "system" / "fvSolution") as fv:
            for key in ("tolerance", "plasticTolerance"):
                if fv.get(("bulkStress", key)) != tolerance:
                    fv[("bulkStress", key)] = tolerance
        return True
    path = case / "system" / "controlDict"
    judged = judged_fields(read_control(case)[0])
    with FoamFile(path) as cd:
        conditions = cd.get(("functions", CONVERGENCE_OBJECT, "conditions"))
        if not isinstance(conditions, Mapping) or set(conditions) != set(judged):
            return False
        for name in judged:
            if cd[("functions", CONVERGENCE_OBJECT, "conditions", name, "value")] != tolerance:
                cd[("functions", CONVERGENCE_OBJECT, "conditions", name, "value")] = tolerance
    return True
