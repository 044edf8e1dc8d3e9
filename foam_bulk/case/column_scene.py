"""A column scene ([column] in place of [silo]) read, checked and resolved.

:func:`load_column` is :func:`foam_bulk.case.resolve.load_scene`'s counterpart for a
granular column collapse (:mod:`foam_bulk.case.column`): the same scene file format and
checks, the material's bulk density at p0 unless given, the rheology decided on the
column's estimate (its free-fall shear rate sqrt(g h0)/h0 against half its weight
rho g h0/2), interFoam with [air]. The silo's sections ([wall], [outlet], [load]) do not
apply and leave scene.json (noted when given).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from foam_bulk.case import two_phase
from foam_bulk.case.column import ColumnGeometry, column_geometry, column_numerics, largest_step
from foam_bulk.case.derive import Draft
from foam_bulk.case.rheology import rheology_settings
from foam_bulk.case.schema import SPEC, Setting
from foam_bulk.case.settings import AirSettings, ModelSettings, SolverSettings
from foam_bulk.case.values import read_toml, scene_values
from foam_bulk.errors import FitError, SceneError
from foam_bulk.model.janssen import GRAVITY
from foam_bulk.model.lube import RUNOUT_LAWS, runout_law
from foam_bulk.model.material import Material, load_material

__all__ = ["ColumnScene", "is_column_scene", "load_column"]

#: the first step and the default write interval of a column [s] (the verified collapse's)
FIRST_STEP = 1e-4
WRITE_INTERVAL = 0.05
_UNUSED = ("wall", "outlet", "load")
_MESH_USED = ("mesh.level", "mesh.cells_radial")


@dataclass(frozen=True)
class ColumnScene:
    """A checked and resolved column scene: what the column's case writer needs."""

    path: Path
    material_path: Path
    material: Material
    geometry: ColumnGeometry
    model: ModelSettings
    solver: SolverSettings
    air: AirSettings
    rho_b: float  # kg/m3
    records: dict[str, Setting]
    notes: list[str]

    @property
    def max_delta_t(self) -> float:
        """controlDict's maxDeltaT [s] (:func:`largest_step`)."""
        return largest_step(self.geometry.dx, self.model.nu_max)

    def as_json(self) -> dict[str, Any]:
        """scene.json: every value with its unit and source, the column and Lube's runout."""
        order = [f"{section}.{key}" for section, keys in SPEC.items() for key in keys]
        values: dict[str, dict[str, Any]] = {}
        for key in sorted(self.records, key=lambda k: order.index(k) if k in order else 0):
            section, name = key.split(".", 1)
            values.setdefault(section, {})[name] = self.records[key].as_json()
        g = self.geometry
        lube = runout_law(g.aspect, g.shape)
        return {
            "schema": "foam-bulk/scene/1", "scene": str(self.path), "values": values,
            "material": {"file": str(self.material_path), "rho_s": self.material.rho_s,
                         "tan_phi_beta": self.material.drucker_prager.tan_phi_beta,
                         "d0": self.material.drucker_prager.d0},
            "load_case": "column", "column": {
                **g.as_json(), "lube_runout_ratio": lube,
                "lube_runout_m": g.r0 * (1 + lube),
                "lube_note": RUNOUT_LAWS[g.shape],
                "max_delta_t_s": self.max_delta_t},
            "rheology": {"value": self.model.rheology.name,
                         "why": self.records["model.rheology"].source},
            "notes": self.notes,
        }


def is_column_scene(path: Path | str) -> bool:
    """The scene file has a [column] (not a [silo])."""
    return "column" in read_toml(Path(path))


def load_column(path: Path | str,
                overrides: Mapping[str, tuple[Any, str]] | None = None) -> ColumnScene:
    """Read, check and resolve a column scene (``overrides`` as load_scene's)."""
    path = Path(path)
    values, records = scene_values(path, read_toml(path), overrides or {})
    d = Draft(path.name, values, records)
    column_numerics(d)
    geom = column_geometry(d)
    material_path = (path.parent / values["material.file"]).resolve()
    if not material_path.is_file():
        msg = f"{d.where('material.file')} = {str(material_path)!r}: no such file"
        raise SceneError(f"{msg}\nmake it with 'foam-bulk fit'")
    try:
        material = load_material(material_path)
    except FitError as exc:
        raise SceneError(str(exc)) from None
    records["material.file"] = Setting(str(material_path), "", records["material.file"].source)
    rho_b = _bulk_density(d, material)
    air = two_phase.air_settings(d)
    assert air is not None  # column_numerics set interFoam
    _drop_unused(d)
    return ColumnScene(path=path.resolve(), material_path=material_path, material=material,
                       geometry=geom, model=_model(d, material, geom, rho_b),
                       solver=_solver(d), air=air, rho_b=rho_b, records=records,
                       notes=d.notes)


def _bulk_density(d: Draft, material: Material) -> float:
    given = d.values["material.bulk_density"]
    if given is not None:
        return float(given)
    rho = material.drucker_prager.rho_b0
    d.records["material.bulk_density"] = Setting(
        rho, "kg/m3", f"derived: rho_b0, eq 5 at p0 = {material.p0:g} Pa")
    return rho


def _model(d: Draft, material: Material, geom: ColumnGeometry, rho_b: float) -> ModelSettings:
    """The plug-in's settings: state critical, no cap; the rheology by the column's
    estimate."""
    v = d.values
    if v["model.state"] != "critical" or v["model.cap"] is True:
        d.notes.append("[model] state and cap: a column runs state critical without the cap")
    for key, value in (("model.state", "critical"), ("model.cap", False)):
        d.records[key] = Setting(value, "", "column: p_e = p, no cap (a dry granular "
                                 "column at low pressure)")
    d.records.pop("model.nu_relax_min", None)
    h0 = geom.h0
    rheology = rheology_settings(
        d, material.drucker_prager.tan_phi_beta, material.rho_s, math.sqrt(GRAVITY * h0) / h0,
        rho_b * GRAVITY * h0 / 2, "the free-fall shear rate sqrt(g h0)/h0, half the column's "
        "weight")
    return ModelSettings(
        state="critical", cap=False, eta=v["model.eta"], nu_max=v["model.nu_max"],
        gamma_dot_min=v["model.gamma_dot_min"], p_min=v["model.p_min"],
        nu_relax=v["model.nu_relax"], write_fields=v["model.write_fields"],
        length_scale=v["model.length_scale"] or 0.0, nu_relax_min=v["model.nu_relax"],
        nu_relax_stall=v["model.nu_relax_stall"], rheology=rheology)


def _solver(d: Draft) -> SolverSettings:
    v = d.values
    dt = v["solver.delta_t"] or FIRST_STEP
    interval = v["solver.write_interval"] or WRITE_INTERVAL
    for key, value, why in (("solver.delta_t", dt, "the first step (then maxCo 0.5)"),
                            ("solver.write_interval", interval, "s between writes")):
        if not d.given(key):
            d.records[key] = Setting(value, "s", f"column default: {why}")
    piso = v["solver.outer_correctors"] == 1
    return SolverSettings(
        name="interFoam", end_time=v["solver.end_time"], delta_t=dt, write_interval=interval,
        tolerance=v["solver.tolerance"], consistent=False,
        p_relax=1.0 if piso else v["solver.p_relax"], u_relax=1.0 if piso else v["solver.u_relax"],
        outer_correctors=v["solver.outer_correctors"], processors=1,
        divergence_window=v["solver.divergence_window"], mesh_sequence=False,
        non_orthogonal_correctors=v["solver.non_orthogonal_correctors"])


def _drop_unused(d: Draft) -> None:
    """The silo's keys leave scene.json; the ones the scene gave are noted."""
    dropped = [k for k in d.records if k.split(".", 1)[0] in _UNUSED
               or (k.startswith("mesh.") and k not in _MESH_USED)
               or k in ("solver.iterations", "solver.mesh_sequence", "solver.consistent",
                        "solver.processors")]
    given = [k for k in dropped if d.given(k)]
    for k in dropped:
        d.records.pop(k, None)
    if given:
        d.notes.append(f"{', '.join(given)}: not used by a column (no silo wall or outlet; "
                       "one processor)")
