"""docs/report.md's table of report.json's keys is the one ReportNumbers makes."""

from __future__ import annotations

from foam_bulk.openfoam import project_root
from foam_bulk.post.docs import BEGIN, DOC, END, REGENERATE, key_table, updated
from foam_bulk.post.numbers import ReportNumbers


def test_docs_report_md_is_current() -> None:
    text = (project_root() / DOC).read_text(encoding="utf-8")
    assert BEGIN in text and END in text, f"{DOC}: no key table block"
    assert text == updated(text), f"{DOC} is out of date: run '{REGENERATE}'"


def test_the_table_lists_every_field() -> None:
    table = key_table()
    for name, unit, _doc in ReportNumbers.keys_table():
        assert f"| `{name}` | {unit} |" in table, name
