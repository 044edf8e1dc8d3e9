"""The filled silo in a run: how a bulkStressFoam run ends, and a discharge that starts from
a filling case's state.

bulkStressFoam judges itself (its equilibrium and plastic residuals, docs/filling.md): it
ends with "converged in N iterations" (exit 0), or at its endTime with "not converged"
(exit 2): the bed did not reach rest, which is a finished run, not a failure.

A discharge whose scene has ``[load] initial_state`` (state history) starts from the
filling's consolidation: the filling case's latest p [Pa] becomes the discharge's initial
p_e. :func:`pe_source` writes the source mapFields reads (``CASE/initial_state``: the
filling's mesh and its p renamed pe); the runner maps it onto ``0/pe``.
"""

from __future__ import annotations

import json
import shutil
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from foamlib import FoamCase, FoamFile

from foam_bulk.errors import RunError
from foam_bulk.openfoam import FILLING_JUDGED_FIELDS
from foam_bulk.run.log import LogState
from foam_bulk.run.result import residual_text

__all__ = ["PE_SOURCE", "check_initial_state", "initial_state_of", "map_filling_state",
           "not_at_rest", "pe_source"]

#: the source case of the mapped p_e, inside the discharge case
PE_SOURCE = "initial_state"


def not_at_rest(state: LogState, end_time: float, tol: float) -> str:
    """run.json's reason of a bulkStressFoam run that reached its endTime (exit 2)."""
    res = residual_text(state.final_residuals, FILLING_JUDGED_FIELDS)
    return (f"not converged: the bed did not reach rest by the end time {end_time:g} "
            f"({state.iteration} iterations; {res}; tolerance {tol:g}); the last iteration "
            "is written; make the case again with more [solver] iterations (make-case "
            "--iterations N --force)")


def initial_state_of(case: Path) -> Path | None:
    """The filling case of the case's scene.json ``[load] initial_state`` (None: none)."""
    try:
        scene = json.loads((case / "scene.json").read_text(encoding="utf-8"))
        value = scene["values"]["load"]["initial_state"]["value"]
    except (OSError, ValueError, KeyError, TypeError):
        return None
    return Path(str(value)) if value else None


def check_initial_state(case: Path) -> None:
    """A RunError before anything runs when the case's [load] initial_state is no filling
    case at rest."""
    filling = initial_state_of(case)
    if filling is not None:
        _latest_p(filling)


def _latest_p(filling: Path) -> Path:
    """The filling case's latest written p, of a run that converged."""
    where = f"[load] initial_state {filling}"
    try:
        run = json.loads((filling / "run.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        run = {}
    if not run.get("converged"):
        status = run.get("status", "not run")
        msg = (f"{where}: the filling case has no converged state (run.json status: {status}): "
               f"expected a filled silo at rest")
        hint = f"run it first: foam-bulk run {filling}"
        raise RunError(f"{msg}\n{hint}")
    times = [t for t in FoamCase(filling) if t.time > 0 and "p" in t]
    if not times or not (filling / "constant" / "polyMesh" / "faces").is_file():
        msg = f"{where}: no written p or no mesh: expected the filling run's results"
        raise RunError(msg)
    return times[-1].path / "p"


def pe_source(case: Path, filling: Path) -> Path:
    """``CASE/initial_state``: the filling case's mesh and its latest p [Pa] as the field pe,
    for mapFields (made again for every run)."""
    p = _latest_p(filling)
    src = case / PE_SOURCE
    shutil.rmtree(src, ignore_errors=True)
    shutil.copytree(filling / "system", src / "system")
    shutil.copytree(filling / "constant" / "polyMesh", src / "constant" / "polyMesh")
    time_dir = src / p.parent.name
    time_dir.mkdir(parents=True)
    shutil.copyfile(p, time_dir / "pe")
    with FoamFile(time_dir / "pe") as f:
        f.object_ = "pe"
    (src / "README").write_text(
        f"The filling case {filling}: its p at time {p.parent.name} [Pa] as pe, which\n"
        "foam-bulk run maps onto this case's 0/pe (the discharge's initial p_e).\n",
        encoding="utf-8")
    return src


def map_filling_state(case: Path, filling: Path,
                      stage: Callable[[str, Sequence[str]], Any]) -> None:
    """The filling case's p [Pa] onto ``case``'s 0/pe, the discharge's initial p_e (its own
    0/ kept as 0.orig); ``stage`` runs mapFields (the runner's stage)."""
    zero, orig = case / "0", case / "0.orig"
    if not (zero / "pe").is_file():
        msg = (f"{zero / 'pe'}: missing: expected make-case's field for [load] initial_state "
               f"{filling}")
        raise RunError(msg)
    if not orig.is_dir():
        shutil.copytree(zero, orig)
    source = pe_source(case, filling)
    stage("mapFields.initial_state",
          ["mapFields", str(source), "-consistent", "-sourceTime", "latestTime"])
