"""What every case of a study shares: the scene, the run options, each case's material and
scene overrides.

A case is the scene with its axes' values as overrides (source ``study KEY``), the ``--set``
values of every case, and a material file: the scene's, or, when a study key changes the
material (phi_i, the cohesion factor), a derived one written to ``STUDY/materials/NAME.json``.
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from foam_bulk._util import write_text_atomic
from foam_bulk.case.scene import Scene, load_scene
from foam_bulk.errors import FitError, StudyError
from foam_bulk.model.material import (
    Material,
    load_material,
    material_to_json,
    tan_phi_beta_of_phi_i,
)
from foam_bulk.study.axes import STUDY_KEYS, CaseSpec
from foam_bulk.study.classify import CREEP_FRACTION

__all__ = ["Overrides", "RunOptions", "StudySetup", "derive_material"]

#: scene overrides: dotted key -> (value, source)
Overrides = dict[str, tuple[Any, str]]


@dataclass(frozen=True)
class RunOptions:
    """How each case runs (the same for every case of a study)."""

    np: int = 1
    jobs: int = 1
    max_time: float | None = None  # s per run
    iterations: int | None = None  # override [solver] iterations
    creep_fraction: float = CREEP_FRACTION
    fixed: tuple[tuple[str, Any], ...] = ()  # scene overrides of every case (--set)

    def as_json(self) -> dict[str, Any]:
        out = dataclasses.asdict(self)
        out["fixed"] = {k: v for k, v in self.fixed}
        return out


def derive_material(material: Material, *, phi_i_deg: float | None = None,
                    cohesion_factor: float | None = None) -> Material:
    """The material with another phi_i (tan phi_beta from eq 11, d0 and md kept) and/or its
    cohesion (d0 and md of eq 6) scaled; the shear test's loci are dropped (they no longer
    describe it) and the change is recorded in its warnings."""
    dp = material.drucker_prager
    notes = []
    if phi_i_deg is not None:
        if not 0.0 < phi_i_deg < 90.0:
            msg = f"material.phi_i_deg = {phi_i_deg:g} deg: expected in (0, 90)"
            raise StudyError(msg)
        dp = dataclasses.replace(dp, tan_phi_beta=tan_phi_beta_of_phi_i(math.radians(phi_i_deg)))
        notes.append(f"phi_i set to {phi_i_deg:g} deg (tan_phi_beta = {dp.tan_phi_beta:.6g}, "
                     "eq 11)")
    if cohesion_factor is not None:
        if not cohesion_factor >= 0.0:
            msg = f"material.cohesion_factor = {cohesion_factor:g}: expected >= 0"
            raise StudyError(msg)
        dp = dataclasses.replace(dp, d0=dp.d0 * cohesion_factor, md=dp.md * cohesion_factor)
        notes.append(f"cohesion scaled by {cohesion_factor:g} (d0 = {dp.d0:.6g} Pa, "
                     f"md = {dp.md:.6g}, eq 6)")
    warnings = (*material.warnings,
                "derived by foam-bulk study: " + "; ".join(notes) + "; the loci were dropped")
    return dataclasses.replace(material, drucker_prager=dp, loci=(), warnings=warnings)


class StudySetup:
    """The scene of a study, its directory and run options; each case's overrides."""

    def __init__(self, scene_path: Path, out_dir: Path, options: RunOptions) -> None:
        self.scene_path = scene_path.resolve()
        self.dir = out_dir.resolve()
        self.options = options
        if not self.scene_path.is_file():
            msg = f"{scene_path}: scene file not found"
            raise StudyError(msg)
        self.base = load_scene(self.scene_path)
        if self.base.load_case != "discharge" or any(k == "load.case" and v != "discharge"
                                                     for k, v in options.fixed):
            msg = (f'{scene_path}: [load] case = "filling": foam-bulk study measures the '
                   "discharge's numerics: expected a discharge scene (the filled silo: "
                   "make-case --load-case filling, run, report; make bench-filling)")
            raise StudyError(msg)
        self.scene_bytes = self.scene_path.read_bytes()

    def case_dir(self, spec: CaseSpec) -> Path:
        return self.dir / "cases" / spec.name

    def material_for(self, spec: CaseSpec) -> Path:
        """The material file of a case: the scene's (or a varied material.file), changed
        by the study keys, written to STUDY/materials/NAME.json when changed."""
        given = spec.get("material.file")
        base = (self.scene_path.parent / given).resolve() if given else self.base.material_path
        phi, coh = spec.get("material.phi_i_deg"), spec.get("material.cohesion_factor")
        if phi is None and coh is None:
            return base
        try:
            material = load_material(base)
        except FitError as exc:
            raise StudyError(str(exc)) from None
        derived = derive_material(material, phi_i_deg=phi, cohesion_factor=coh)
        path = self.dir / "materials" / f"{spec.name}.json"
        text = json.dumps(material_to_json(derived), indent=2) + "\n"
        if not path.is_file() or path.read_text(encoding="utf-8") != text:
            write_text_atomic(path, text)
        return path

    def iterations(self, spec: CaseSpec) -> int | None:
        """The case's iteration bound: --iterations (or the scene's) times its effort."""
        iterations = self.options.iterations
        if spec.effort != 1.0:
            scene_its = self.base.records.get("solver.iterations")
            base = iterations if iterations is not None else (
                None if scene_its is None else int(scene_its.value))
            if base is not None:
                iterations = round(spec.effort * base)
        return iterations

    def overrides(self, spec: CaseSpec, material: Path) -> Overrides:
        """The scene overrides of a case: --set, its axes, its material, its iterations."""
        out: Overrides = {}
        for key, value in (*self.options.fixed, *spec.settings):
            if key in STUDY_KEYS or key == "material.file":
                continue
            out[key] = (value, f"study {key}")
        if material != self.base.material_path or spec.get("material.file"):
            out["material.file"] = (str(material), "study: material")
        iterations = self.iterations(spec)
        if iterations is not None:
            out["solver.iterations"] = (iterations, "study --iterations")
        return out

    def max_time(self, spec: CaseSpec) -> float | None:
        """The case's wall-time bound [s]: --max-time times its effort."""
        t = self.options.max_time
        return None if t is None else t * spec.effort

    def scene_for(self, spec: CaseSpec) -> Scene:
        """The case's scene (raises SceneError when make-case would refuse it)."""
        return load_scene(self.scene_path, self.overrides(spec, self.material_for(spec)))
