"""A FATAL ERROR block of an OpenFOAM log, shortened to the lines that say what is wrong."""

from __future__ import annotations

import re

from foam_bulk._util import did_you_mean

__all__ = ["LIST_WIDTH", "fatal_excerpt"]

#: characters of a long list that a FATAL ERROR excerpt keeps
LIST_WIDTH = 90
# "Unknown patchField type X for patch type wall", "Unknown viscosityModel type X"
_UNKNOWN = re.compile(r"Unknown \w+ type (\S+)")


def fatal_excerpt(lines: list[str], n: int = 12) -> list[str]:
    """A FATAL ERROR block in at most ``n`` lines: its first lines, a long list (OpenFOAM's
    ``N ( item ... )``, such as the valid types) shortened to one line, and always the
    ``file:`` line that says where the error is; not the source-file lines of OpenFOAM."""
    out: list[str] = []
    i = 0
    while i < len(lines):
        text = lines[i].strip()
        if text.isdigit() and i + 1 < len(lines) and lines[i + 1].strip() == "(":
            end = next((j for j in range(i + 2, len(lines)) if lines[j].strip() == ")"),
                       len(lines))
            items = [ln.strip() for ln in lines[i + 2:end]]
            short = _short_list(int(text), items)
            if out and out[-1].rstrip().endswith(":"):  # "Valid ... types :" and its list
                out[-1] = f"{out[-1].rstrip()} {short}"
            else:
                out.append(short)
            out.extend(_hint(out, items))
            i = end + 1
            continue
        if not text.startswith("in file"):
            out.append(lines[i])
        i += 1
    where = {i for i, ln in enumerate(out) if ln.lstrip().startswith("file:")}
    if len(out) <= n or not where:
        return out[:n]
    head = [i for i in range(len(out)) if i not in where][: max(0, n - len(where))]
    return [out[i] for i in sorted(where.union(head))]


def _hint(lines: list[str], items: list[str]) -> list[str]:
    """A did-you-mean line for an unknown name of the block that lists the known ones."""
    for line in lines:
        m = _UNKNOWN.search(line)
        if m:
            hint = did_you_mean(m.group(1), items, fallback=False)
            return [hint] if hint else []
    return []


def _short_list(count: int, items: list[str], width: int = LIST_WIDTH) -> str:
    """``count (a b c ...)`` cut to about ``width`` characters."""
    text = " ".join(items)
    if len(text) > width:
        text = text[: text.rfind(" ", 0, width)] + " ..."
    return f"{count} ({text})"
