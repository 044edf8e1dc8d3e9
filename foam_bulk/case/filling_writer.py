"""Write a filling scene ([load] case = "filling") as a bulkStressFoam case.

The same mesh as the discharge (system/blockMeshDict), and the filled silo's own
dictionaries from ``templates/`` (``*.bulkStressFoam``, ``0/D``,
``constant/bulkStressProperties``, ``Allrun.bulkStressFoam``): controlDict with
``application bulkStressFoam`` and no plug-in library, the solver's iteration controls in
fvSolution's ``bulkStress``, the material's coefficients (eqs 3, 5, 6, 9, 10), the Coulomb
wall, the free surface and the closed gate. :func:`foam_bulk.case.writer.write_case` calls
it; like every case writing, it starts no process.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from foam_bulk.case.settings import Scene
from foam_bulk.case.writer import (
    Entries,
    Progress,
    block_mesh,
    field_boundaries,
    fill_template,
    tidy_fields,
    whole_number,
    write_extras,
)
from foam_bulk.errors import SceneError
from foam_bulk.model.janssen import GRAVITY
from foam_bulk.openfoam import FILLING_SOLVER, solver_bin_dir

__all__ = ["bulk_stress_properties", "write_filling"]

_SUFFIX = f".{FILLING_SOLVER}"


def bulk_stress_properties(scene: Scene) -> dict[str, float]:
    """constant/bulkStressProperties: the scene's bulk density and its material's
    coefficients (the interface of bulkElastoPlasticLaw)."""
    m, dp = scene.material, scene.material.drucker_prager
    if m.compaction is None:
        msg = f"{scene.material_path}: no compaction: expected lambda for the filling case"
        raise SceneError(msg)
    return {
        "rhoB": scene.rho_b,
        "lambda": m.compaction.lambda_,
        "rhoS": m.rho_s,
        "Gamma": dp.Gamma,
        "tanPhiBeta": dp.tan_phi_beta,
        "d0": dp.d0,
        "md": dp.md,
        "rhoBLambda": m.compaction.rho_b_lambda,
        "rhoB0": dp.rho_b0,
        "p0": m.p0,
    }


def _control(scene: Scene) -> dict[str, Any]:
    s = scene.solver
    return {"endTime": whole_number(s.end_time), "writeInterval": whole_number(s.write_interval)}


def _solution(scene: Scene) -> dict[tuple[str, ...], Any]:
    tol = scene.solver.tolerance
    return {("bulkStress", "tolerance"): tol, ("bulkStress", "plasticTolerance"): tol}


def _displacement(scene: Scene) -> dict[tuple[str, ...], Any]:
    """0/D: the Coulomb wall's friction and adhesion, the wedge's or slab's patches."""
    fill = scene.filling
    if fill is None:
        msg = "a filling case needs the scene's filling settings"
        raise SceneError(msg)
    return {**field_boundaries(scene), ("boundaryField", "wall", "mu"): fill.mu,
            ("boundaryField", "wall", "adhesion"): fill.adhesion}


def write_filling(scene: Scene, case: Path, say: Progress) -> list[str]:
    """The files of the filling case ``case`` (a directory being written); their names."""
    bm = block_mesh(scene)
    written: list[str] = []

    def fill(template: str, rel: str, entries: Entries) -> None:
        say(f"writing {rel}")
        fill_template(template, case / rel, entries)
        written.append(rel)

    n = scene.solver.processors
    fill("system/blockMeshDict", "system/blockMeshDict", bm.as_dict())
    fill(f"system/controlDict{_SUFFIX}", "system/controlDict", _control(scene))
    fill(f"system/fvSchemes{_SUFFIX}", "system/fvSchemes", {})
    fill(f"system/fvSolution{_SUFFIX}", "system/fvSolution", _solution(scene))
    fill("system/decomposeParDict", "system/decomposeParDict",
         {"numberOfSubdomains": n, ("coeffs", "n"): [1, 1, n]})
    fill("constant/bulkStressProperties", "constant/bulkStressProperties",
         bulk_stress_properties(scene))
    fill("constant/g", "constant/g", {"value": [0.0, 0.0, -GRAVITY]})
    fill("0/D", "0/D", _displacement(scene))
    tidy_fields(case, ["0/D"])
    extra = {"solver": str(solver_bin_dir() / FILLING_SOLVER)}
    return written + write_extras(scene, case, say, bm, extra, allrun=f"Allrun{_SUFFIX}")
