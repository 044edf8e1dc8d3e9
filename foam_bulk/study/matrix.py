"""The speed-accuracy matrix of a scene (:func:`run_matrix`).

Every combination of the axes (mesh levels, nuMax values, any scene key given with
``--vary``) is a case ``STUDY/cases/NAME`` (:mod:`foam_bulk.study.execute`), reused when its
record matches (:mod:`foam_bulk.study.cache`); the matrix is analysed by
:func:`foam_bulk.study.analysis.analyse_matrix` and written by
:func:`foam_bulk.study.output.write_matrix`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from foam_bulk.errors import FoamBulkError, SceneError, StudyError
from foam_bulk.study.analysis import QUANTITY, MatrixAnalysis, analyse_matrix
from foam_bulk.study.axes import Axis, matrix_specs
from foam_bulk.study.cases import RunOptions, StudySetup
from foam_bulk.study.classify import CaseResult
from foam_bulk.study.execute import Executor, StudyCallback, StudyEvent
from foam_bulk.study.output import write_matrix

__all__ = ["MatrixStudy", "run_matrix"]


@dataclass
class MatrixStudy:
    """A finished (or interrupted) matrix study and the files it wrote."""

    results: list[CaseResult]
    analysis: MatrixAnalysis | None
    files: dict[str, Path]
    complete: bool


def _write_partial(setup: StudySetup, results: list[CaseResult], axes: Sequence[Axis],
                   quantity: str) -> None:
    """The files of an interrupted study, from the cases that finished."""
    try:
        analysis = (analyse_matrix(results, axes, quantity, setup.options.creep_fraction)
                    if results else None)
    except FoamBulkError:
        analysis = None
    write_matrix(setup, results, axes, analysis, quantity, complete=False)


def run_matrix(scene: Path | str, out_dir: Path | str, axes: Sequence[Axis], *,
               options: RunOptions | None = None, quantity: str = QUANTITY,
               progress: StudyCallback | None = None) -> MatrixStudy:
    """Run (or resume) the matrix of ``axes`` and write study.csv, study.json, pareto.png.

    Every combination is checked by :func:`foam_bulk.case.scene.load_scene` before anything
    runs (an impossible value stops the study with its scene error). On Ctrl-C (or a
    KeyboardInterrupt from ``progress``) the running case is stopped cleanly, the files are
    written from what has finished (``complete: false``) and KeyboardInterrupt is raised.
    """
    options = options or RunOptions()
    if options.jobs < 1 or options.np < 1:
        msg = f"--jobs {options.jobs}, --np {options.np}: expected >= 1"
        raise StudyError(msg)
    setup = StudySetup(Path(scene), Path(out_dir), options)
    executor = Executor(setup, progress)
    specs = matrix_specs(axes)
    for spec in specs:  # refuse impossible combinations before running anything
        try:
            setup.scene_for(spec)
        except SceneError as exc:
            msg = f"case {spec.name}: {exc}"
            raise StudyError(msg) from None
    executor.say(StudyEvent("plan", total=len(specs),
                            message=f"{len(specs)} cases in {setup.dir / 'cases'}"))
    try:
        results = executor.execute(specs)
    except KeyboardInterrupt:
        _write_partial(setup, executor.finished(specs), axes, quantity)
        raise
    analysis = analyse_matrix(results, axes, quantity, options.creep_fraction)
    files = write_matrix(setup, results, axes, analysis, quantity, complete=True)
    executor.say(StudyEvent("write", message=", ".join(str(p) for p in files.values())))
    return MatrixStudy(results, analysis, files, True)
