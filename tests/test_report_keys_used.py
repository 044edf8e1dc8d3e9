"""The report.json keys other layers read by name are ReportNumbers' fields: a renamed key
fails here, not as a silently empty column."""

from __future__ import annotations

import dataclasses

from foam_bulk.post.numbers import ReportNumbers
from foam_bulk.study.classify import SHAFT_KEYS
from foam_bulk.study.output import ROW_NUMBERS
from foam_bulk.study.stability import STABILITY_NUMBERS

FIELDS = {f.name for f in dataclasses.fields(ReportNumbers)}


def test_study_reads_report_keys() -> None:
    read = (set(ROW_NUMBERS) | set(STABILITY_NUMBERS)) - set(SHAFT_KEYS)
    assert read <= FIELDS, read - FIELDS
    assert not set(SHAFT_KEYS) & FIELDS  # the study's own keys, from silo_check
