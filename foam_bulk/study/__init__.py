"""``foam-bulk study``: the speed-accuracy trade of a scene, and its stability map.

- :mod:`~foam_bulk.study.axes`: the axes (``--mesh``, ``--nu-max``, ``--vary``, ``--set``),
  case specs and names;
- :mod:`~foam_bulk.study.cases`: the run options and each case's scene overrides and
  material (phi_i and cohesion changed with :func:`derive_material`);
- :mod:`~foam_bulk.study.classify`: what a case gave (run.json, report.json, the flow
  state) and its class;
- :mod:`~foam_bulk.study.cache`: reuse of finished cases (records and fingerprints);
- :mod:`~foam_bulk.study.execute`: running the cases, jobs at once, progress, cancellation;
- :mod:`~foam_bulk.study.matrix`: the speed-accuracy matrix; its analysis in
  :mod:`~foam_bulk.study.estimates` (Richardson per mesh group, the best estimate of each
  scene point, errors) and :mod:`~foam_bulk.study.analysis` (Pareto front, cheapest within
  1/2/5 %, the recommendation);
- :mod:`~foam_bulk.study.stability`: the stability map and its comparison with Jenike
  (:mod:`~foam_bulk.study.jenike`);
- :mod:`~foam_bulk.study.output`, :mod:`~foam_bulk.study.plots`: the files and pictures;
  :mod:`~foam_bulk.study.richardson`: Richardson extrapolation and the GCI.

Library code: nothing is printed; progress goes to a callback (:class:`StudyEvent`).
"""

from foam_bulk.study.analysis import QUANTITY, MatrixAnalysis, analyse_matrix
from foam_bulk.study.axes import (
    STUDY_KEYS,
    Axis,
    CaseSpec,
    matrix_specs,
    parse_axis,
    parse_set,
    parse_vary,
)
from foam_bulk.study.cases import RunOptions, derive_material
from foam_bulk.study.classify import (
    CLASSES,
    CREEP_FRACTION,
    CaseResult,
    FlowState,
    classify,
    flow_state,
)
from foam_bulk.study.estimates import GroupConvergence, PointEstimate
from foam_bulk.study.execute import StudyCallback, StudyEvent
from foam_bulk.study.matrix import MatrixStudy, run_matrix
from foam_bulk.study.output import machine_info
from foam_bulk.study.stability import (
    MESH_TOLERANCE,
    STABILITY_DEFAULTS,
    StabilityStudy,
    run_stability,
    stability_specs,
)

__all__ = [
    "CLASSES",
    "CREEP_FRACTION",
    "MESH_TOLERANCE",
    "QUANTITY",
    "STABILITY_DEFAULTS",
    "STUDY_KEYS",
    "Axis",
    "CaseResult",
    "CaseSpec",
    "FlowState",
    "GroupConvergence",
    "MatrixAnalysis",
    "MatrixStudy",
    "PointEstimate",
    "RunOptions",
    "StabilityStudy",
    "StudyCallback",
    "StudyEvent",
    "analyse_matrix",
    "classify",
    "derive_material",
    "flow_state",
    "machine_info",
    "matrix_specs",
    "parse_axis",
    "parse_set",
    "parse_vary",
    "run_matrix",
    "run_stability",
    "stability_specs",
]
