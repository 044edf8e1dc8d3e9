"""docs/report.md's table of report.json's keys, made from :class:`ReportNumbers`.

The table sits between :data:`BEGIN` and :data:`END` in docs/report.md; :func:`updated`
returns the document with the table made anew, and ``python -m foam_bulk.post.docs``
writes it (tests/test_docs_report_current.py fails while the two differ).
"""

from __future__ import annotations

from pathlib import Path

from foam_bulk._util import write_text_atomic
from foam_bulk.errors import ReportError
from foam_bulk.openfoam import project_root
from foam_bulk.post.numbers import ReportNumbers

__all__ = ["BEGIN", "DOC", "END", "REGENERATE", "key_table", "updated"]

DOC = Path("docs") / "report.md"
BEGIN = "<!-- report.json keys: made by foam_bulk.post.docs from ReportNumbers; do not edit -->"
END = "<!-- end of the report.json keys -->"
REGENERATE = "python -m foam_bulk.post.docs"


def _rows() -> list[tuple[str, str, str]]:
    rows = ReportNumbers.keys_table()
    at = next(i for i, (name, _u, _d) in enumerate(rows) if name == "verdict")
    units = ("units", "", "the unit of each number above, by key (also of profiles)")
    rows.insert(at, units)
    schema = next(r for r in rows if r[0] == "schema")
    rows.remove(schema)
    return [schema, *rows]  # report.json starts with its schema


def key_table() -> str:
    """The markdown table: key, unit, meaning (nested keys as ``a.b``)."""
    lines = ["| key | unit | meaning |", "|---|---|---|"]
    for name, unit, doc in _rows():
        lines.append(f"| `{name}` | {unit.replace('|', '/')} | {doc.replace('|', '/')} |")
    return "\n".join(lines)


def updated(text: str) -> str:
    """``text`` (docs/report.md) with the table between BEGIN and END made anew."""
    try:
        head, rest = text.split(BEGIN + "\n", 1)
        _old, tail = rest.split(END, 1)
    except ValueError:
        msg = f"{DOC}: no {BEGIN!r} ... {END!r} block for the key table"
        raise ReportError(msg) from None
    return f"{head}{BEGIN}\n{key_table()}\n{END}{tail}"


def write_doc(path: Path | None = None) -> Path:
    """Write docs/report.md with its key table made anew."""
    path = path or project_root() / DOC
    write_text_atomic(path, updated(path.read_text(encoding="utf-8")))
    return path


if __name__ == "__main__":
    write_doc()
