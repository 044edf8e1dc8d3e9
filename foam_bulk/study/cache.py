"""Reuse of finished cases: ``STUDY/records/NAME.json`` and its fingerprint.

Each finished case leaves a record: its settings, a fingerprint of the scene file, the
case's material file, its settings and the run options, and its numbers. A case whose
record is complete and matches is reused, so an interrupted study resumes where it stopped
and a finished one is re-analysed in seconds. A case that was interrupted has no record and
is made and run again.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

from foam_bulk._util import write_json_atomic
from foam_bulk.study.axes import CaseSpec
from foam_bulk.study.cases import StudySetup
from foam_bulk.study.classify import SHAFT_KEYS, CaseResult, classify, shaft_numbers

__all__ = ["RECORD_SCHEMA", "CaseCache"]

RECORD_SCHEMA = "foam-bulk/study-case/1"


def _sha(*parts: bytes) -> str:
    h = hashlib.sha256()
    for p in parts:
        h.update(len(p).to_bytes(8, "little"))
        h.update(p)
    return h.hexdigest()


class CaseCache:
    """The records of one study directory."""

    def __init__(self, setup: StudySetup) -> None:
        self.setup = setup

    def path(self, spec: CaseSpec) -> Path:
        return self.setup.dir / "records" / f"{spec.name}.json"

    def fingerprint(self, spec: CaseSpec, material: Path) -> str:
        """What makes a case: the scene, its material, its settings and the run options."""
        options = self.setup.options
        opts = {"np": options.np, "max_time": self.setup.max_time(spec),
                "iterations": options.iterations, "effort": spec.effort,
                "fixed": [[k, v] for k, v in options.fixed]}
        settings = json.dumps([[k, v] for k, v in spec.settings], sort_keys=True)
        return _sha(self.setup.scene_bytes, material.read_bytes(), settings.encode(),
                    json.dumps(opts, sort_keys=True).encode())

    def load(self, spec: CaseSpec, fingerprint: str) -> CaseResult | None:
        """The case's result from its record, classified again (--creep-fraction may differ
        from the first run's); None when it has no complete record of this fingerprint."""
        path = self.path(spec)
        if not path.is_file():
            return None
        try:
            rec = json.loads(path.read_text(encoding="utf-8"))
            if rec.get("fingerprint") != fingerprint or not rec.get("complete"):
                return None
            res = CaseResult.from_record(rec, spec, self.setup.case_dir(spec))
        except (OSError, ValueError, KeyError, TypeError):
            return None
        if res.numbers and SHAFT_KEYS[0] not in res.numbers:
            res.numbers.update(shaft_numbers(res.case_dir))
        res.classification, res.extra["why"] = classify(res, self.setup.options.creep_fraction)
        return res

    def save(self, res: CaseResult, fingerprint: str) -> None:
        rec = {"schema": RECORD_SCHEMA, "fingerprint": fingerprint, "complete": True,
               **res.as_record()}
        write_json_atomic(self.path(res.spec), rec)
