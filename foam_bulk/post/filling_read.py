"""Reading a finished filling case (bulkStressFoam, the silo at rest) for the report.

The same records as a discharge (``scene.json``, ``run.json`` or the log), the mesh's cells
and wall faces through pyvista's OpenFOAM reader (geometry only), and the solver's own
fields with foamlib, in Pa: ``sigma`` (Cauchy, tension positive), ``p`` (compressive
positive) and, in ``D``'s wall entry, ``sigmaN`` (the wall normal stress, compressive
positive) and ``traction`` (the wall's tangential traction on the material).

They are handed on as a :class:`~foam_bulk.post.reader.CaseData` whose arrays hold
stresses in Pa (the report multiplies them by 1, not by rho_b): the cells' ``p`` is the
solver's p, the wall's ``p`` is sigmaN and its ``wall_shear_stress`` the traction (which
has no normal component, so :func:`foam_bulk.post.loads.wall_face_stresses` gives sigma_n
and tau_w unchanged); nothing flows (U = 0, no fluxes). :class:`FillingFields` adds the
vertical stress -sigma_zz and the yielded cells.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from foam_bulk.errors import ReportError
from foam_bulk.openfoam import FILLING_JUDGED_FIELDS, FILLING_SOLVER
from foam_bulk.post.foam_fields import cell_values
from foam_bulk.post.loads import CellArrays, WallArrays
from foam_bulk.post.reader import CaseData, Fields, WallCondition, _blocks, _scene
from foam_bulk.post.residuals import read_residuals
from foam_bulk.post.times import choose_time
from foam_bulk.run.log import read_log

__all__ = ["FillingFields", "load_case_of", "read_filling"]

Array = NDArray[np.float64]

#: OpenFOAM's order of a symmTensor's components: xx xy xz yy yz zz
_ZZ = 5


@dataclass(frozen=True)
class FillingFields:
    """The cells' vertical stress and yielded flag of a filling write."""

    vertical_stress_Pa: Array  # -sigma_zz, compressive positive
    yielded: Array  # 1 on the cone


def load_case_of(case: Path | str) -> str:
    """The load case of a case's scene.json: discharge (also for an earlier scene.json
    without one) or filling."""
    try:
        scene = json.loads((Path(case) / "scene.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return "discharge"
    load = scene.get("load_case") if isinstance(scene, dict) else None
    return "filling" if load == "filling" else "discharge"


def _written(case: Path) -> list[tuple[float, str]]:
    from foamlib import FoamCase

    return [(t.time, t.name) for t in FoamCase(case) if t.time > 0 and "sigma" in t
            and "D" in t]


def _run_record(case: Path, scene: dict[str, Any], notes: list[str]) -> tuple[dict[str, Any],
                                                                             str]:
    """run.json, else the run judged from log.bulkStressFoam (its own stop)."""
    try:
        run = json.loads((case / "run.json").read_text(encoding="utf-8"))
        if isinstance(run, dict):
            return run, "run.json"
    except (OSError, ValueError):
        pass
    log = case / f"log.{FILLING_SOLVER}"
    if not log.is_file():
        run = {"converged": False, "status": "unknown", "iterations": None,
               "wall_time_s": None, "reason": "no run.json and no log: unknown"}
    else:
        state = read_log(log, judged=FILLING_JUDGED_FIELDS)
        run = {"converged": state.solver_converged,
               "status": "converged" if state.solver_converged else "finished",
               "iterations": state.iteration, "wall_time_s": state.clock_time_s,
               "reason": f"judged from log.{FILLING_SOLVER} (no run.json): "
               + ("converged" if state.solver_converged else "not converged"),
               "final_residuals": state.final_residuals}
    notes.append(f"no run.json: {run['reason']}")
    return run, "log"


def _patch_entry(case: Path, time_name: str, key: str, faces: int) -> Array:
    """An entry of D's wall patch (sigmaN or traction), one value per face."""
    from foamlib import FoamFieldFile

    path = case / time_name / "D"
    try:
        entry: Any = FoamFieldFile(path).boundary_field["wall"]
        arr = np.asarray(entry[key], dtype=float)
    except (OSError, KeyError, TypeError, ValueError) as exc:
        msg = (f"{path}: no {key} on the wall patch ({exc}): expected bulkStressFoam's "
               "bulkCoulombWallDisplacement output")
        raise ReportError(msg) from None
    if arr.ndim == 0 or (arr.ndim == 1 and arr.size == 3 and faces != 3 and key == "traction"):
        arr = np.broadcast_to(arr, (faces, *arr.shape)).copy()
    if arr.shape[0] != faces:
        msg = f"{path}: {arr.shape[0]} {key} values on the wall: expected {faces}"
        raise ReportError(msg)
    return arr


def _wall_condition(case: Path) -> WallCondition:
    """The Coulomb wall of 0/D: mu and adhesion [Pa]."""
    from foamlib import FoamFile

    try:
        entry: Any = FoamFile(case / "0" / "D")["boundaryField", "wall"]
        return WallCondition("friction", float(entry["mu"]), float(entry.get("adhesion", 0.0)))
    except (OSError, KeyError, TypeError, ValueError) as exc:
        msg = f"{case / '0' / 'D'}: no Coulomb wall (mu) on the wall patch: {exc}"
        raise ReportError(msg) from None


def _fields(case: Path, t: float, name: str) -> tuple[Fields, FillingFields]:
    internal, boundary = _blocks(case, t)
    if internal is None or internal.n_cells == 0:
        msg = f"{case}: no internal mesh (constant/polyMesh): expected blockMesh's output"
        raise ReportError(msg)
    if boundary is None or "wall" not in boundary.keys():
        msg = f"{case}: no patch 'wall' in the mesh: expected make-case's patches"
        raise ReportError(msg)
    wall: Any = boundary["wall"]
    n = int(internal.n_cells)
    sigma = cell_values(case, name, "sigma", n)
    p = cell_values(case, name, "p", n)
    yielded = cell_values(case, name, "yielded", n) if (case / name / "yielded").is_file() \
        else np.zeros(n)
    volume = np.asarray(internal.compute_cell_sizes(length=False, area=False, volume=True)
                        .cell_data["Volume"], dtype=float)
    offsets = np.asarray(internal.cell_offsets if hasattr(internal, "cell_offsets")
                         else internal.offset)
    z = np.asarray(internal.points[:, 2], dtype=float)[np.asarray(internal.cell_connectivity)]
    cells = CellArrays(p=p, U=np.zeros((n, 3)), nu=None, dwdz=None, volume=volume,
                       z_min=np.minimum.reduceat(z, offsets[:-1]),
                       z_max=np.maximum.reduceat(z, offsets[:-1]),
                       points=np.asarray(internal.points, dtype=float))
    faces = int(wall.n_cells)
    arrays = WallArrays(points=np.asarray(wall.points, dtype=float), faces=np.asarray(wall.faces),
                        p=_patch_entry(case, name, "sigmaN", faces),
                        wall_shear_stress=_patch_entry(case, name, "traction", faces))
    vertical = -np.asarray(sigma, dtype=float)[:, _ZZ]
    internal.cell_data["sigma_zz_Pa"] = vertical
    wall.cell_data["sigma_n_Pa"] = arrays.p
    return Fields(t, internal, wall, cells, arrays), FillingFields(vertical, yielded)


def read_filling(case: Path | str, *, time: str | None = None
                 ) -> tuple[CaseData, FillingFields]:
    """Read the finished filling case ``case`` at its latest write (``time``: that one)."""
    case = Path(case).resolve()
    if not case.is_dir():
        msg = f"{case}: no such case directory"
        raise ReportError(msg)
    scene, scene_toml = _scene(case)
    notes: list[str] = []
    run, run_source = _run_record(case, scene, notes)
    times = _written(case)
    if not times:
        msg = f"{case}: no results (no time directory after 0 with sigma and D)"
        hint = f"run the case first: foam-bulk run {case}"
        raise ReportError(f"{msg}\n{hint}")
    t, time_name = choose_time(case, times, time, latest_finite=False)
    fields, extra = _fields(case, t, time_name)
    data = CaseData(case=case, time_name=time_name, time=t, scene=scene, scene_toml=scene_toml,
                    run=run, run_source=run_source, fields=fields, outlet_flux_m3_s=0.0,
                    top_flux_m3_s=0.0, wall_condition=_wall_condition(case),
                    residuals=read_residuals(case, FILLING_SOLVER), notes=notes,
                    written=[w for w, _ in times])
    return data, extra
