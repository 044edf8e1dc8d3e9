"""foam-bulk: bulk-solid flow in silos with OpenFOAM, from the tests a powder lab runs.

The public API, one function per stage; the stages hand over through files::

    import foam_bulk as fb

    fit = fb.fit_material(fb.read_shear_csv("shear.csv"),
                          fb.read_compaction_csv("lambda.csv"), rho_s=1400.0)
    # ... write fit.material with fb.material_to_json, or use foam-bulk fit
    scene = fb.load_scene("cases/paper-silo/scene.toml")
    case = fb.write_case(scene, "demo/silo").case
    fb.run_case(case)
    report = fb.build_report(fb.read_case(case))
    print(report.numbers.ratio_to_janssen)

Names are imported when first used, so ``import foam_bulk`` stays light.
"""

from __future__ import annotations

import importlib
from typing import Any

from foam_bulk.errors import (
    CaseExistsError,
    CompactionDataError,
    FitError,
    FoamBulkError,
    ReportError,
    RunError,
    SceneError,
    ShearDataError,
    StudyError,
    ToolchainError,
)

__version__ = "0.1.0"

#: public name -> the module that defines it
_API = {
    "fit_material": "foam_bulk.fitting.fit",
    "read_shear_csv": "foam_bulk.fitting.lab_data",
    "read_compaction_csv": "foam_bulk.fitting.lab_data",
    "load_material": "foam_bulk.model.material",
    "material_to_json": "foam_bulk.model.material",
    "load_scene": "foam_bulk.case.scene",
    "write_case": "foam_bulk.case.writer",
    "run_case": "foam_bulk.run.runner",
    "read_case": "foam_bulk.post.reader",
    "build_report": "foam_bulk.post.report",
    "write_report": "foam_bulk.post.markdown",
    "export_case": "foam_bulk.post.export",
    "run_study": "foam_bulk.study.matrix",
    "run_stability": "foam_bulk.study.stability",
}
#: names whose function in its module has another name
_ALIASES = {"run_study": "run_matrix"}

__all__ = [
    "CaseExistsError",
    "CompactionDataError",
    "FitError",
    "FoamBulkError",
    "ReportError",
    "RunError",
    "SceneError",
    "ShearDataError",
    "StudyError",
    "ToolchainError",
    "__version__",
    *_API,
]


def __getattr__(name: str) -> Any:
    module = _API.get(name)
    if module is None:
        msg = f"module 'foam_bulk' has no attribute {name!r}"
        raise AttributeError(msg)
    value = getattr(importlib.import_module(module), _ALIASES.get(name, name))
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
