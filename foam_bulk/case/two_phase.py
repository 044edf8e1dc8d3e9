"""Powder and air together ([solver] name = "interFoam"): the scene's checks and the case.

interFoam solves the powder and the air as two incompressible phases with a sharp
interface (VOF, MULES): alpha.powder is the powder's volume fraction. The powder's
viscosity is the plug-in's (``transportModel DruckerPragerCap`` in the phase's
dictionary); inside a mixture the plug-in takes the effective pressure p - rho_air gh as
its p (the air's hydrostatic pressure pushes on the grains from all sides and presses none
together), floors it at pMin where powder meets air and weights the yield stress with
alpha (docs/two-phase.md). The air is Newtonian ([air] density and viscosity).

The silo starts full of powder at rest (alpha 1, p_rgh 0 with gh = 0 at the top:
constant/hRef is the silo's height); the top is the atmosphere (air enters where the
powder leaves); the outlet is the scene's feeder or free outlet (:mod:`foam_bulk.case.discharge`).
:func:`write_two_phase` writes the case; like every case writing it starts no process.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from foam_bulk.case.derive import Draft
from foam_bulk.case.discharge import discharge_fields
from foam_bulk.case.rheology import rheology_drop
from foam_bulk.case.schema import Setting
from foam_bulk.case.settings import AirSettings, Scene
from foam_bulk.errors import SceneError
from foam_bulk.model.janssen import GRAVITY
from foam_bulk.openfoam import CONVERGENCE_OBJECT, TWO_PHASE_SOLVER, plugin_library

Progress = Callable[[str], None]

__all__ = ["PHASE", "air_settings", "check_two_phase", "phase_transport", "two_phase_fields",
           "write_two_phase"]

#: the powder phase's name (alpha.powder, the transportProperties dictionary)
PHASE = "powder"
_COEFFS = (PHASE, "DruckerPragerCapCoeffs")
#: interFoam's under-relaxation of p_rgh and U in outer iterations ([solver] p_relax,
#: u_relax not given): without SIMPLEC the pimpleFoam values (1, 0.9) diverge
P_RELAX = 0.3
U_RELAX = 0.7


def air_settings(d: Draft) -> AirSettings | None:
    """[air] of an interFoam scene; for one phase None, its [air] keys dropped (noted when
    given)."""
    if d.values["solver.name"] != TWO_PHASE_SOLVER:
        for key in ("density", "viscosity"):
            if d.given(f"air.{key}"):
                d.notes.append(f'[air] {key} is not used: [solver] name = '
                               f'"{d.values["solver.name"]}" has no air (it needs '
                               f'"{TWO_PHASE_SOLVER}")')
            d.records.pop(f"air.{key}", None)
        return None
    return AirSettings(density=d.values["air.density"], viscosity=d.values["air.viscosity"])


def check_two_phase(d: Draft) -> None:
    """What an interFoam scene cannot do: a filling state as its start; no mesh sequence
    (a transient start from the full silo has no coarse solution to map). A friction wall
    works: bulkFrictionWall takes the powder's effective pressure in a mixture."""
    if d.values["solver.name"] != TWO_PHASE_SOLVER:
        return
    if d.values["load.initial_state"] is not None:
        msg = (f"{d.where('load.initial_state')} with [solver] name = "
               f'"{TWO_PHASE_SOLVER}": expected none (the powder starts at rest, full)')
        raise SceneError(msg)
    _relaxation(d)
    if d.values["solver.mesh_sequence"]:
        d.records["solver.mesh_sequence"] = Setting(
            False, "", f"{TWO_PHASE_SOLVER}: a transient run from the full silo at rest "
            "(no coarser level to start from)")
        d.values["solver.mesh_sequence"] = False


def _relaxation(d: Draft) -> None:
    """p_rgh and U under-relaxed in the outer iterations (interFoam has no SIMPLEC: with
    p_relax 1 and u_relax 0.9 the flat silo's first step diverges, measured)."""
    if d.values["solver.outer_correctors"] == 1:
        return
    for key, value in (("p_relax", P_RELAX), ("u_relax", U_RELAX)):
        if not d.given(f"solver.{key}"):
            d.values[f"solver.{key}"] = value
            d.records[f"solver.{key}"] = Setting(
                value, "-", f"{TWO_PHASE_SOLVER} default: its outer iterations have no "
                "SIMPLEC, so p_rgh and U are under-relaxed as in SIMPLE")


def phase_transport(scene: Scene, coeffs: dict[tuple[str, ...], Any]
                    ) -> dict[tuple[str, ...], Any]:
    """transportProperties.interFoam's entries: the plug-in's coefficients (``coeffs``,
    the single-phase DruckerPragerCapCoeffs entries) in the powder phase, rhoB as the
    phase's rho, the air's nu and rho."""
    air = scene.air
    if air is None:
        msg = f"{scene.path}: an interFoam case needs [air]"
        raise SceneError(msg)
    entries = {(*_COEFFS, *k[1:]): v for k, v in coeffs.items() if k[-1] != "rhoB"}
    entries[(PHASE, "rho")] = scene.rho_b
    entries[("air", "nu")] = air.nu
    entries[("air", "rho")] = air.density
    return entries


def two_phase_fields(scene: Scene) -> dict[str, dict[Any, Any]]:
    """The entries of constant/hRef (the silo's top) and, for a free outlet, of its
    fields, controlDict, fvSolution and fvSchemes
    (:func:`foam_bulk.case.discharge.discharge_fields`)."""
    return {**discharge_fields(scene), "constant/hRef": {"value": scene.silo.height}}


def write_two_phase(scene: Scene, case: Path, say: Progress) -> list[str]:
    """The files of the interFoam case ``case`` (a directory being written); their names."""
    from foam_bulk.case import writer as w  # it builds on the writer's dictionaries

    bm = w.block_mesh(scene)
    written: list[str] = []

    def fill(template: str, rel: str, entries: w.Entries, drop: w.Drop | None = None) -> None:
        say(f"writing {rel}")
        w.fill_template(template, case / rel, entries, drop)
        written.append(rel)

    suffix = f".{TWO_PHASE_SOLVER}"
    fill("system/blockMeshDict", "system/blockMeshDict", bm.as_dict())
    control = {k: v for k, v in w.control_entries(scene).items()
               if k != "application" and not (isinstance(k, tuple) and k[1] == CONVERGENCE_OBJECT)}
    control["maxDeltaT"] = control["deltaT"]
    extra = two_phase_fields(scene)
    control.update(extra.get("system/controlDict", {}))
    fill(f"system/controlDict{suffix}", "system/controlDict", control)
    fill(f"system/fvSchemes{suffix}", "system/fvSchemes", extra.get("system/fvSchemes", {}))
    fill(f"system/fvSolution{suffix}", "system/fvSolution",
         {**_solution(scene), **extra.get("system/fvSolution", {})})
    n = scene.solver.processors
    fill("system/decomposeParDict", "system/decomposeParDict",
         {"numberOfSubdomains": n, ("coeffs", "n"): [1, 1, n]})
    drop = rheology_drop(scene.model.rheology, w.cap_drop(scene))
    coeffs = {k: v for k, v in w.transport_entries(scene).items()
              if drop is None or k[-1] not in drop[0]}
    fill(f"constant/transportProperties{suffix}", "constant/transportProperties",
         phase_transport(scene, coeffs), drop)
    fill("constant/turbulenceProperties", "constant/turbulenceProperties", {})
    fill("constant/g", "constant/g", {"value": [0.0, 0.0, -GRAVITY]})
    fill("constant/hRef", "constant/hRef", extra["constant/hRef"])
    boundaries = w.field_boundaries(scene)
    u_entries, _p = w.wall_and_outlet(scene)
    for name, entries in (("U", u_entries), ("p_rgh", {}), (f"alpha.{PHASE}", {})):
        fill(f"0/{name}", f"0/{name}", {**boundaries, **entries, **extra.get(f"0/{name}", {})})
    w.tidy_fields(case, ["0/U", "0/p_rgh", f"0/alpha.{PHASE}"])
    return written + w.write_extras(scene, case, say, bm, {"plugin": str(plugin_library())})


def _solution(scene: Scene) -> dict[tuple[str, ...], Any]:
    """fvSolution's PIMPLE as pimpleFoam's: the outer iterations to the tolerance (PISO with
    3 pressure correctors at outer_correctors 1)."""
    s = scene.solver
    piso = s.outer_correctors == 1
    return {
        ("PIMPLE", "nOuterCorrectors"): s.outer_correctors,
        ("PIMPLE", "nCorrectors"): 3 if piso else 1,
        ("PIMPLE", "nNonOrthogonalCorrectors"): s.non_orthogonal_correctors,
        ("PIMPLE", "residualControl", "p_rgh", "tolerance"): s.tolerance,
        ("relaxationFactors", "fields", '"p_rgh.*"'): s.p_relax,
        ("relaxationFactors", "equations", '"U.*"'): 1.0 if piso else s.u_relax,
    }
