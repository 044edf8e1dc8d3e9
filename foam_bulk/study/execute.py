"""Running the cases of a study: one at a time or ``jobs`` at once, progress, cancellation.

Each case is made with :func:`foam_bulk.case.writer.write_case` (the axes as scene
overrides), run with :func:`foam_bulk.run.runner.run_case` and judged by
:func:`foam_bulk.study.classify.judge_case` (which writes ``CASE/report/report.json``); no
process of foam-bulk itself is started. A case with a matching record is reused
(:mod:`foam_bulk.study.cache`).

Cases run in threads when ``jobs`` > 1. A KeyboardInterrupt (Ctrl-C, or raised by the
progress callback) cancels the study: the running solvers are stopped cleanly by the
runner, cases not yet started are not started, and the interrupt is raised again.
Library code: nothing is printed; progress goes to a callback (:class:`StudyEvent`).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ThreadPoolExecutor, wait
from dataclasses import dataclass

from foam_bulk.case.scene import Scene, load_scene, sequence_scenes
from foam_bulk.case.writer import write_case
from foam_bulk.errors import RunError, SceneError
from foam_bulk.run.runner import Progress, run_case
from foam_bulk.study.axes import CaseSpec
from foam_bulk.study.cache import CaseCache
from foam_bulk.study.cases import Overrides, StudySetup
from foam_bulk.study.classify import CaseResult, classify, judge_case

__all__ = ["Executor", "StudyCallback", "StudyEvent"]


@dataclass(frozen=True)
class StudyEvent:
    """Progress of a study, for the command line (library code never prints)."""

    kind: str  # plan | start | reused | run | done | write
    case: str = ""
    index: int = 0
    total: int = 0
    message: str = ""
    result: CaseResult | None = None
    progress: Progress | None = None


StudyCallback = Callable[[StudyEvent], None]


class Executor:
    """Runs (or reuses) the cases of one study; remembers those that finished."""

    def __init__(self, setup: StudySetup, progress: StudyCallback | None) -> None:
        self.setup = setup
        self.cache = CaseCache(setup)
        self._say = progress
        self.lock = threading.Lock()
        self.cancel = threading.Event()
        self.done: dict[str, CaseResult] = {}

    def say(self, event: StudyEvent) -> None:
        if self._say is not None:
            with self.lock:
                self._say(event)

    # -- one case -------------------------------------------------------------------

    def run_one(self, spec: CaseSpec, index: int, total: int) -> CaseResult:
        """The result of one case: reused from its record, or made, run and judged."""
        if self.cancel.is_set():
            raise KeyboardInterrupt("study interrupted")
        material = self.setup.material_for(spec)
        fp = self.cache.fingerprint(spec, material)
        reused = self.cache.load(spec, fp)
        if reused is not None:
            self._finish(reused, index, total, "reused")
            return reused
        self.say(StudyEvent("start", spec.name, index, total, spec.label()))
        t0 = time.monotonic()
        started = time.time()
        overrides = self.setup.overrides(spec, material)
        try:
            scene = load_scene(self.setup.scene_path, overrides)
        except SceneError as exc:
            res = CaseResult(spec, self.setup.case_dir(spec), "refused", False,
                             str(exc).splitlines()[0], None, None, None, {}, None)
            res.classification, res.reason = classify(res)
        else:
            res = self._run_scene(spec, scene, overrides)
            res.extra["study_wall_time_s"] = round(time.monotonic() - t0, 3)
        # when the case ran (seconds since the epoch): which cases ran at the same time
        res.extra["study_start_epoch_s"] = round(started, 3)
        res.extra["study_end_epoch_s"] = round(time.time(), 3)
        self.cache.save(res, fp)
        self._finish(res, index, total, "done")
        return res

    def _on_progress(self, name: str) -> Callable[[Progress], None]:
        def on_progress(p: Progress) -> None:
            if self.cancel.is_set() and p.iteration > 0:
                raise KeyboardInterrupt("study interrupted")
            self.say(StudyEvent("run", name, progress=p))

        return on_progress

    def _run_scene(self, spec: CaseSpec, scene: Scene, overrides: Overrides) -> CaseResult:
        case = self.setup.case_dir(spec)
        # [solver] mesh_sequence: the coarser levels too (their runs count in the case's time)
        write_case(scene, case, force=case.exists(),
                   sequence=sequence_scenes(self.setup.scene_path, overrides, scene))
        run_error = ""
        try:
            run_case(case, np=self.setup.options.np, max_time=self.setup.max_time(spec),
                     progress=self._on_progress(spec.name))
        except RunError as exc:  # run.json has the status and the reason, if it was written
            run_error = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        return judge_case(spec, case, scene.mesh.total, self.setup.options.creep_fraction,
                          run_error)

    def _finish(self, res: CaseResult, index: int, total: int, kind: str) -> None:
        with self.lock:
            self.done[res.spec.name] = res
        self.say(StudyEvent(kind, res.spec.name, index, total, res.classification, res))

    # -- many cases -----------------------------------------------------------------

    def execute(self, specs: Sequence[CaseSpec], start: int = 0, total: int | None = None
                ) -> list[CaseResult]:
        """The results of ``specs`` in their order; numbered from ``start`` + 1 of ``total``."""
        total = total or len(specs)
        if self.setup.options.jobs <= 1:
            return [self.run_one(s, start + i + 1, total) for i, s in enumerate(specs)]
        results: dict[int, CaseResult] = {}
        with ThreadPoolExecutor(max_workers=self.setup.options.jobs) as pool:
            futures: dict[Future[CaseResult], int] = {
                pool.submit(self.run_one, s, start + i + 1, total): i
                for i, s in enumerate(specs)}
            try:
                pending = set(futures)
                while pending:
                    finished, pending = wait(pending, timeout=0.5, return_when=FIRST_COMPLETED)
                    for f in finished:
                        results[futures[f]] = f.result()
            except BaseException:
                self.cancel.set()
                for f in futures:
                    f.cancel()
                wait(list(futures))
                raise
        return [results[i] for i in range(len(specs))]

    def finished(self, specs: Sequence[CaseSpec]) -> list[CaseResult]:
        """The results of those of ``specs`` that finished, in their order."""
        return [self.done[s.name] for s in specs if s.name in self.done]

