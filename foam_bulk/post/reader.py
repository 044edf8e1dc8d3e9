"""Reading a finished silo case for the report: every file ``foam-bulk report`` reads.

- ``scene.json`` (every value make-case used) and the scene's ``scene.toml``;
- ``run.json`` (converged, iterations, wall time), judged from the solver's log
  (:func:`foam_bulk.run.log.read_log`) when it is missing;
- a written time's cells (``p``, ``U``, ``nu`` and the gradient of ``U``) and wall faces
  (``p``, ``wallShearStress``) through pyvista's OpenFOAM reader (``case.foam``), the
  outlet's and the top's face fluxes ``phi`` with foamlib;
- the wall condition the solver used (``0/U``) and the residual history
  (:mod:`foam_bulk.post.residuals`: ``postProcessing/solverInfo``, else the log).

Everything is handed on as plain data (:class:`CaseData`, numpy arrays); nothing here
computes a stress. The time directories are foamlib's :class:`~foamlib.FoamCase`'s.
"""

from __future__ import annotations

import json
import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from foam_bulk.case.scene import default_value
from foam_bulk.errors import ReportError
from foam_bulk.post.foam_fields import fill_missing, patch_owners, quiet_vtk
from foam_bulk.post.loads import STATIONARY_MIN_STEPS, CellArrays, WallArrays
from foam_bulk.post.residuals import Residuals, read_residuals
from foam_bulk.post.times import choose_time, previous_write, written_times
from foam_bulk.post.two_phase import effective_kinematic, is_two_phase
from foam_bulk.run.log import read_log

__all__ = [
    "CaseData",
    "Fields",
    "Residuals",
    "WallCondition",
    "read_case",
    "read_fields",
    "read_residuals",
    "solver_step",
]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class WallCondition:
    """The wall condition the solver used: ``noSlip`` or ``friction`` (mu, adhesion [Pa])."""

    kind: str
    mu: float | None = None
    adhesion_Pa: float = 0.0
    normal_stress: str = "pressure"  # the friction acts on p, or on p - 2 nu D_nn (total)


@dataclass
class Fields:
    """One written time: the pyvista meshes and the arrays the loads are computed from."""

    time: float
    internal: Any  # pyvista.UnstructuredGrid with the cell fields
    wall: Any  # pyvista.PolyData, the wall patch's faces
    cells: CellArrays
    wall_arrays: WallArrays


@dataclass
class CaseData:
    """A finished case as read from disk."""

    case: Path
    time_name: str
    time: float
    scene: dict[str, Any]
    scene_toml: dict[str, Any]
    run: dict[str, Any]
    run_source: str
    fields: Fields
    outlet_flux_m3_s: float  # through the mesh's outlet patch (outflow > 0)
    top_flux_m3_s: float  # through the top patch (inflow > 0)
    wall_condition: WallCondition
    residuals: Residuals | None
    notes: list[str] = field(default_factory=list)
    previous: Fields | None = None  # the earlier write a stationarity check compares with
    written: list[float] = field(default_factory=list)  # every written time after 0

    @property
    def internal(self) -> Any:
        return self.fields.internal

    @property
    def wall(self) -> Any:
        return self.fields.wall

    @property
    def previous_time(self) -> float | None:
        return None if self.previous is None else self.previous.time

    def value(self, section: str, key: str, default: Any = None) -> Any:
        """A value of scene.json's ``values`` (else scene.toml's, else ``default``)."""
        entry = self.scene.get("values", {}).get(section, {}).get(key)
        if isinstance(entry, Mapping) and "value" in entry:
            return entry["value"]
        raw = self.scene_toml.get(section, {})
        if isinstance(raw, Mapping) and key in raw:
            return raw[key]
        return default

    def solver(self) -> str:
        return str(self.value("solver", "name", "simpleFoam"))

    @property
    def last_written_time(self) -> float:
        return self.written[-1] if self.written else self.time

    def converged_write(self) -> bool:
        """The run converged and this is its last write (its converged state)."""
        return bool(self.run.get("converged", False)) and self.time == self.last_written_time


def _read_json(path: Path, what: str) -> dict[str, Any]:
    try:
        obj = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise
    except (OSError, json.JSONDecodeError) as exc:
        msg = f"{path}: cannot read {what}: {exc}"
        raise ReportError(msg) from None
    if not isinstance(obj, dict):
        msg = f"{path}: {what} is {type(obj).__name__}: expected a JSON object"
        raise ReportError(msg)
    return obj


def _run_from_log(case: Path, scene: Mapping[str, Any]) -> dict[str, Any]:
    """run.json's main keys judged from the solver's log (a case run by Allrun)."""
    values = scene.get("values", {}).get("solver", {})
    solver = values.get("name", {}).get("value", default_value("solver.name"))
    tol = values.get("tolerance", {}).get("value", default_value("solver.tolerance"))
    log = case / f"log.{solver}"
    if not log.is_file():
        return {"converged": False, "status": "unknown", "iterations": None,
                "wall_time_s": None, "reason": "no run.json and no log: unknown"}
    state = read_log(log)
    converged = state.converged(float(tol))
    return {
        "converged": converged,
        "status": "converged" if converged else "finished",
        "iterations": state.iteration,
        "wall_time_s": state.clock_time_s,
        "reason": f"judged from log.{solver} (no run.json): "
        + ("residuals below" if converged else "residuals not below") + f" {tol:g}",
        "final_residuals": state.final_residuals,
    }


def _patch_flux(case: Path, time_name: str, patch: str) -> float:
    """Sum of the face fluxes phi [m3/s] of a patch in the mesh (not the full silo)."""
    from foamlib import FoamFieldFile, FoamFile

    path = case / time_name / "phi"
    if not path.is_file():
        msg = f"{path}: no face fluxes phi at the latest time: expected the solver's output"
        raise ReportError(msg)
    try:
        entry: Any = FoamFieldFile(path).boundary_field[patch]
        value = entry.get("value", 0.0)
        arr = np.atleast_1d(np.asarray(value, dtype=float))
        if arr.size == 1:  # uniform: times the patch's faces
            boundary: Any = FoamFile(case / "constant" / "polyMesh" / "boundary")[None]
            n = next(int(d["nFaces"]) for name, d in boundary if name == patch)
            return float(arr[0]) * n
        return float(arr.sum())
    except KeyError:
        msg = f"{path}: no patch {patch!r} in boundaryField"
        raise ReportError(msg) from None
    except (ValueError, TypeError, StopIteration) as exc:
        msg = f"{path}: cannot read the {patch} fluxes: {exc}"
        raise ReportError(msg) from None


def _scene(case: Path) -> tuple[dict[str, Any], dict[str, Any]]:
    """scene.json and the scene.toml it names (empty if unreadable)."""
    try:
        scene = _read_json(case / "scene.json", "the scene record")
    except FileNotFoundError:
        msg = f"{case}: no scene.json: expected a case written by foam-bulk make-case"
        raise ReportError(msg) from None
    toml_path = Path(str(scene.get("scene", "")))
    scene_toml: dict[str, Any] = {}
    if toml_path.is_file():
        try:
            scene_toml = tomllib.loads(toml_path.read_text(encoding="utf-8"))
        except (OSError, tomllib.TOMLDecodeError):
            scene_toml = {}
    return scene, scene_toml


def _run(case: Path, scene: Mapping[str, Any], notes: list[str]) -> tuple[dict[str, Any], str]:
    """run.json (else the run judged from the log, with a note) and where it came from."""
    try:
        return _read_json(case / "run.json", "the run record"), "run.json"
    except FileNotFoundError:
        run = _run_from_log(case, scene)
        notes.append(f"no run.json: {run['reason']}")
        return run, "log"


def read_case(case: Path | str, *, time: str | None = None, latest_finite: bool = False,
              previous: bool = True) -> CaseData:
    """Read the finished case ``case``: scene.json, run.json and a written time (the
    latest; ``time``: that one; ``latest_finite``: the latest with finite p and U). With
    ``previous``, a report that is not of a converged run's last write also gets the earlier
    write to compare with (:func:`foam_bulk.post.times.previous_write`)."""
    case = Path(case).resolve()
    if not case.is_dir():
        msg = f"{case}: no such case directory"
        raise ReportError(msg)
    scene, scene_toml = _scene(case)
    notes: list[str] = []
    run, run_source = _run(case, scene, notes)
    times = written_times(case)
    if not times:
        msg = f"{case}: no results (no time directory after 0 with U and p)"
        hint = f"run the case first: foam-bulk run {case}"
        raise ReportError(f"{msg}\n{hint}")
    t, time_name = choose_time(case, times, time, latest_finite)
    data = CaseData(
        case=case, time_name=time_name, time=t, scene=scene, scene_toml=scene_toml,
        run=run, run_source=run_source, fields=read_fields(case, t, time_name),
        outlet_flux_m3_s=_patch_flux(case, time_name, "outlet"),
        top_flux_m3_s=-_patch_flux(case, time_name, "top"),
        wall_condition=WallCondition("noSlip"), residuals=None, notes=notes,
        written=[w for w, _ in times],
    )
    data.wall_condition = _wall_condition(data)
    data.residuals = read_residuals(case, data.solver())
    if previous and not data.converged_write():
        earlier = previous_write(data.time, [w for w, _ in times if w < t],
                                 *solver_step(data), _write_interval(data))
        names = dict(times)
        data.previous = None if earlier is None else read_fields(case, earlier, names[earlier])
    return data


def _write_interval(data: CaseData) -> float:
    try:
        return float(data.value("solver", "write_interval", 0.0) or 0.0)
    except (TypeError, ValueError):
        return 0.0


def solver_step(data: CaseData) -> tuple[float, int]:
    """The solver's step (1 iteration for simpleFoam, else [solver] delta_t [s]) and the
    steps a stationarity check needs (STATIONARY_MIN_STEPS)."""
    solver = data.solver()
    min_steps = STATIONARY_MIN_STEPS.get(solver, STATIONARY_MIN_STEPS["simpleFoam"])
    if solver == "simpleFoam":
        return 1.0, min_steps
    try:
        step = float(data.value("solver", "delta_t", 0.0) or 0.0)
    except (TypeError, ValueError):
        step = 0.0
    return step if step > 0 else 1.0, min_steps


def _blocks(case: Path, time: float) -> tuple[Any, Any]:
    """The internal mesh and the wall patch at ``time`` (pyvista's OpenFOAM reader)."""
    import pyvista as pv

    foam = case / "case.foam"
    name = foam if foam.is_file() else case / "system" / "controlDict"
    try:  # a field VTK cannot parse (NaN in ASCII) is left out, then read with foamlib
        with pv.vtk_verbosity("off"), quiet_vtk():
            reader = pv.POpenFOAMReader(str(name))
            reader.cell_to_point_creation = False
            reader.disable_all_patch_arrays()
            reader.enable_patch_array("internalMesh")
            reader.enable_patch_array("patch/wall")
            reader.set_active_time_value(time)
            blocks = reader.read()
    except Exception as exc:  # VTK raises plain errors; name the case
        msg = f"{name}: the OpenFOAM reader failed at time {time:g}: {exc}"
        raise ReportError(msg) from None
    internal = blocks["internalMesh"] if "internalMesh" in blocks.keys() else None
    boundary = blocks["boundary"] if "boundary" in blocks.keys() else None
    return internal, boundary


def read_fields(case: Path, time: float, name: str | None = None) -> Fields:
    """The cells and the wall faces of the write at ``time`` (directory ``name``)."""
    internal, boundary = _blocks(case, time)
    if internal is None or internal.n_cells == 0:
        msg = f"{case}: no internal mesh (constant/polyMesh): expected blockMesh's output"
        raise ReportError(msg)
    if boundary is None or "wall" not in boundary.keys():
        msg = f"{case}: no patch 'wall' in the mesh: expected make-case's patches"
        raise ReportError(msg)
    wall: Any = boundary["wall"]
    fill_missing(case, name or f"{time:g}", internal, wall)
    if is_two_phase(case):  # p [Pa] with the air's weight: as the single-phase p
        effective_kinematic(case, internal, wall)
    for f in ("p", "U"):
        if f not in internal.cell_data:
            msg = f"{case}/{time:g}: no field {f!r}: expected the solver's output"
            raise ReportError(msg)
    if "wallShearStress" not in wall.cell_data:
        msg = f"{case}/{time:g}: no wallShearStress on the wall patch"
        hint = (f"the controlDict's wallShearStress function object writes it; or run "
                f"'simpleFoam -postProcess -func wallShearStress -latestTime' in {case}")
        raise ReportError(f"{msg}\n{hint}")
    return Fields(time, internal, wall, _cell_arrays(internal),
                  _wall_arrays(wall, patch_owners(case, "wall")))


def _cell_arrays(grid: Any) -> CellArrays:
    """The cells' fields, volumes and height ranges (dUz/dz from pyvista's gradient)."""
    nu = dwdz = None
    if "nu" in grid.cell_data:
        nu = np.asarray(grid.cell_data["nu"], dtype=float)
        grad = grid.compute_derivative(scalars="U", preference="cell", gradient="gradU")
        dwdz = np.asarray(grad.cell_data["gradU"], dtype=float)[:, 8]
    volume = np.asarray(grid.compute_cell_sizes(length=False, area=False, volume=True)
                        .cell_data["Volume"], dtype=float)
    offsets = np.asarray(grid.cell_offsets if hasattr(grid, "cell_offsets") else grid.offset)
    conn = np.asarray(grid.cell_connectivity)
    z = np.asarray(grid.points[:, 2], dtype=float)[conn]
    starts = offsets[:-1]
    return CellArrays(
        p=np.asarray(grid.cell_data["p"], dtype=float),
        U=np.asarray(grid.cell_data["U"], dtype=float),
        nu=nu, dwdz=dwdz, volume=volume,
        z_min=np.minimum.reduceat(z, starts), z_max=np.maximum.reduceat(z, starts),
        points=np.asarray(grid.points, dtype=float),
        centres=np.asarray(grid.cell_centers().points, dtype=float),
    )


def _wall_arrays(poly: Any, owner: NDArray[np.int64] | None) -> WallArrays:
    """The wall patch's arrays; the owner cells only if there is one per face."""
    u = poly.cell_data["U"] if "U" in poly.cell_data else None
    return WallArrays(
        points=np.asarray(poly.points, dtype=float),
        faces=np.asarray(poly.faces),
        p=np.asarray(poly.cell_data["p"], dtype=float),
        wall_shear_stress=np.asarray(poly.cell_data["wallShearStress"], dtype=float),
        U=None if u is None else np.asarray(u, dtype=float),
        owner=owner if owner is not None and len(owner) == poly.n_cells else None,
    )


def _wall_condition(data: CaseData) -> WallCondition:
    """The wall condition the solver used: read from ``0/U`` (the plug-in's
    ``bulkFrictionWall`` with ``mu`` and ``adhesion``), else from the scene's ``[wall]``
    (``type``, ``friction_angle_deg`` or ``mu``, ``adhesion``)."""
    from foamlib import FoamFile

    wall_type = str(data.value("wall", "type", "noSlip"))
    try:
        entry: Any = FoamFile(data.case / "0" / "U")["boundaryField", "wall"]
        of_type = str(entry.get("type", ""))
        if of_type == "bulkFrictionWall":
            return WallCondition("friction", float(entry["mu"]),
                                 float(entry.get("adhesion", 0.0)),
                                 str(entry.get("normalStress", "pressure")))
        if of_type in ("noSlip", "fixedValue") and wall_type in ("noSlip", "fixedValue"):
            return WallCondition("noSlip")
    except (OSError, KeyError, TypeError, ValueError):
        pass
    if wall_type in ("friction", "bulkFrictionWall"):
        mu: float | None = None
        angle = data.value("wall", "friction_angle_deg")
        value = data.value("wall", "mu", data.value("wall", "friction_coefficient"))
        if angle is not None:
            mu = math.tan(math.radians(float(angle)))
        elif value is not None:
            mu = float(value)
        adhesion = float(data.value("wall", "adhesion", data.value("wall", "adhesion_Pa", 0.0)))
        return WallCondition("friction", mu, adhesion)
    return WallCondition(wall_type)
