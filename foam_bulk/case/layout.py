"""A consistent layout for the dictionaries that foamlib has filled.

foamlib keeps a template's text where it sets nothing, but writes the entries and
sub-dictionaries it sets in a layout of its own (blank lines holding spaces, entries
indented from the wrong column, values and comments no longer aligned).

- :func:`realign` puts each one-line entry foamlib set back into its template line's
  columns (keyword, value, trailing comment);
- :func:`tidy_block` lays one block (``boundaryField`` of a field file, whose patches
  foamlib writes whole) out again as OpenFOAM's own files are: 4 spaces per level,
  keywords padded to 16 columns, trailing comments at column 56, no blank lines;
- :func:`drop_entries` takes template entries out before foamlib fills the rest.

Only whitespace (and dropped entries) change: the values are foamlib's.
"""

from __future__ import annotations

import re
from collections import Counter

__all__ = ["COMMENT_COLUMN", "INDENT", "KEYWORD_WIDTH", "drop_entries", "realign",
           "tidy_block"]

#: spaces per level of braces
INDENT = 4
#: a keyword and the spaces after it, before its value
KEYWORD_WIDTH = 16
#: where a trailing comment starts (0-based column)
COMMENT_COLUMN = 56


def _entry(text: str, indent: str) -> str:
    """One line of a block: ``keyword value;`` aligned, its comment at COMMENT_COLUMN."""
    code, sep, comment = text.partition("//")  # field entries hold no "//" of their own
    code = code.strip()
    parts = code.split(None, 1)
    if len(parts) == 2 and code.endswith(";"):
        keyword, value = parts
        code = keyword.ljust(KEYWORD_WIDTH - 1) + " " + value.strip()
    line = indent + code
    if sep:
        line = line.ljust(COMMENT_COLUMN - 1) + " " + sep + comment
    return line


def tidy_block(text: str, keyword: str = "boundaryField") -> str:
    """``text`` with the top-level block ``keyword { ... }`` laid out again (see the module
    docstring); unchanged when it has no such block."""
    lines = text.splitlines()
    try:
        start = next(i for i, line in enumerate(lines) if line.strip() == keyword)
    except StopIteration:
        return text
    out = lines[: start + 1]
    depth = 0
    rest: list[str] = []
    for n, line in enumerate(lines[start + 1:], start=start + 1):
        s = line.strip()
        indent = " " * (INDENT * depth)
        if not s:
            continue
        if s == "{":
            out.append(indent + "{")
            depth += 1
        elif s == "}":
            depth -= 1
            out.append(" " * (INDENT * depth) + "}")
            if depth == 0:
                rest = lines[n + 1:]
                break
        elif s.startswith("//"):
            out.append(indent + s)
        else:
            out.append(_entry(s, indent))
    return "\n".join(out + rest) + ("\n" if text.endswith("\n") else "")


#: a one-line entry: indentation, keyword, value up to its ';', a trailing comment
_ENTRY = re.compile(r"^(?P<indent>\s*)(?P<key>[^\s{}/;]+)\s+(?P<value>[^;{}]*;)"
                    r"\s*(?P<comment>//.*)?$")

Path = tuple[str, ...]


def _paths(lines: list[str]) -> list[Path | None]:
    """The sub-dictionary path of each one-line entry (None for other lines)."""
    stack: list[str] = []
    last = ""
    seen: Counter[Path] = Counter()
    out: list[Path | None] = []
    for line in lines:
        s = line.strip()
        m = _ENTRY.match(line)
        out.append(None)
        if s == "{":
            stack.append(last)
        elif s in ("}", "};"):
            if stack:
                stack.pop()
        elif m is not None:
            path = (*stack, m.group("key"))
            out[-1] = (*path, str(seen[path]))
            seen[path] += 1
        elif s and not s.startswith("//"):
            last = s.split()[0]
    return out


def realign(text: str, template: str) -> str:
    """``text`` (a filled copy of ``template``) with each one-line entry foamlib changed in
    the columns of the template's entry at the same place; a keyword the template lacks
    gets KEYWORD_WIDTH columns. Trailing comments of neighbouring entries share a column."""
    t_lines = template.splitlines()
    columns: dict[Path, tuple[int, int]] = {}
    for line, path in zip(t_lines, _paths(t_lines), strict=True):
        if path is not None and (m := _ENTRY.match(line)):
            col = m.start("comment") if m.group("comment") else 0
            columns[path] = (m.start("value"), col)
    keep = set(t_lines)
    lines = text.splitlines()
    out: list[tuple[str, str, int]] = []  # code, comment, the comment's column
    for line, path in zip(lines, _paths(lines), strict=True):
        m = _ENTRY.match(line)
        if m is None or path is None:
            out.append((line, "", 0))
            continue
        if line in keep:  # as the template has it; its comment joins its neighbours'
            note = m.group("comment") or ""
            code = line[: m.start("comment")].rstrip() if note else line
            out.append((code, note, m.start("comment") if note else 0))
            continue
        indent, key = m.group("indent"), m.group("key")
        value_col, comment_col = columns.get(path, (len(indent) + KEYWORD_WIDTH, 0))
        code = (indent + key).ljust(value_col - 1) + " " + m.group("value").strip()
        out.append((code, m.group("comment") or "", comment_col))
    return "\n".join(_align_comments(out)) + ("\n" if text.endswith("\n") else "")


def _align_comments(lines: list[tuple[str, str, int]]) -> list[str]:
    """Each run of neighbouring commented entries (comment lines between them included)
    gets one comment column: the largest of their template columns and of their code's
    lengths plus one."""
    out: list[str] = []
    run: list[tuple[str, str, int]] = []

    def flush() -> None:
        noted = [(code, c) for code, comment, c in run if comment]
        col = max([c for _, c in noted] + [len(code) + 1 for code, _ in noted])
        out.extend(code.ljust(col) + comment if comment else code for code, comment, _ in run)
        run.clear()

    for code, comment, col in lines:
        if comment or (run and code.lstrip().startswith("//")):  # a comment line stays in
            run.append((code, comment, col))
            continue
        if run:
            flush()
        out.append(code)
    if run:
        flush()
    return out


def drop_entries(text: str, keywords: tuple[str, ...], note: str) -> str:
    """``text`` without the one-line entries of ``keywords`` (and their comments); ``note``
    (unless empty) as a comment where the first of them was, in its indentation."""
    out: list[str] = []
    noted = False
    for line in text.splitlines():
        m = _ENTRY.match(line)
        if m is not None and m.group("key") in keywords:
            if not noted and note:
                out.append(f"{m.group('indent')}// {note}")
                noted = True
            continue
        out.append(line)
    return "\n".join(out) + ("\n" if text.endswith("\n") else "")
