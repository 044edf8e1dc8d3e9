"""Small helpers every layer uses: atomic writes, JSON-safe values, hints, durations.

Atomic replacement: the new content goes to a temporary file in the same folder, which
then replaces the target with ``os.replace``; an existing file keeps its permissions, a
new one gets the umask's. On any failure the temporary file is removed and the target is
untouched, so nothing a user had is half-overwritten.
"""

from __future__ import annotations

import difflib
import json
import math
import os
import tempfile
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "did_you_mean",
    "duration",
    "json_safe",
    "replace_atomically",
    "save_figure",
    "umask_mode",
    "write_json_atomic",
    "write_text_atomic",
]


def umask_mode(directory: bool = False) -> int:
    """The mode a new file (0o666) or directory (0o777) gets under the current umask."""
    umask = os.umask(0)
    os.umask(umask)
    return (0o777 if directory else 0o666) & ~umask


def _mode(path: Path) -> int:
    try:
        return path.stat().st_mode & 0o777
    except FileNotFoundError:
        return umask_mode()


def replace_atomically(path: Path, write: Callable[[str], None], suffix: str = ".tmp") -> None:
    """Replace ``path`` by what ``write(tmp_name)`` writes to the temporary file."""
    path.parent.mkdir(parents=True, exist_ok=True)
    mode = _mode(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=suffix, dir=path.parent)
    os.close(fd)
    try:
        write(tmp)
        os.chmod(tmp, mode)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_text_atomic(path: Path, text: str) -> None:
    """Replace ``path`` by ``text`` (UTF-8), flushed to disk before the replacement."""

    def write(tmp: str) -> None:
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())

    replace_atomically(path, write)


def save_figure(fig: Any, path: Path, dpi: int = 120) -> Path:
    """Write a matplotlib figure as a PNG, atomically."""
    replace_atomically(path, lambda tmp: fig.savefig(tmp, format="png", dpi=dpi), ".png")
    return path


def write_json_atomic(path: Path, obj: Any) -> None:
    """Replace ``path`` by ``obj`` as indented JSON (made safe with :func:`json_safe`)."""
    write_text_atomic(path, json.dumps(json_safe(obj), indent=2) + "\n")


def json_safe(obj: Any) -> Any:
    """A JSON-safe copy: numpy arrays and scalars to lists and numbers, paths to strings,
    NaN and infinities to None (JSON has no NaN)."""
    if isinstance(obj, Mapping):
        return {str(k): json_safe(v) for k, v in obj.items()}
    if isinstance(obj, np.ndarray):
        return [json_safe(v) for v in obj.tolist()]
    if isinstance(obj, list | tuple):
        return [json_safe(v) for v in obj]
    if isinstance(obj, np.generic):
        return json_safe(obj.item())
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, Path):
        return str(obj)
    return obj


def did_you_mean(word: str, options: Iterable[str], n: int = 1, *, fallback: bool = True) -> str:
    """A hint line: the closest of ``options`` to ``word``, else all of them (or "" without
    ``fallback``, where the message has listed them already)."""
    known = list(options)
    close = difflib.get_close_matches(word, known, n=n)
    if close:
        return "did you mean " + ", ".join(f"'{c}'" for c in close) + "?"
    return "known: " + ", ".join(known) if fallback else ""


def duration(seconds: float | None) -> str:
    """A wall time for people: '42 s', '3 min 05 s', '1 h 02 min'; '?' if unknown."""
    if seconds is None or not math.isfinite(seconds):
        return "?"
    s = round(seconds)
    if s < 60:
        return f"{s} s"
    if s < 3600:
        return f"{s // 60} min {s % 60:02d} s"
    return f"{s // 3600} h {s % 3600 // 60:02d} min"
