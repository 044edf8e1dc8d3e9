"""A report directory written completely or not at all.

:func:`staged_directory` hands out a temporary directory beside the target; when the
block ends without an error it takes the place of the target in two renames (the old
directory's other files, such as an export, are kept as hard links), else it is removed
and the target is untouched. An existing file of the target's name is never replaced.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path

from foam_bulk._util import umask_mode
from foam_bulk.errors import ReportError

__all__ = ["check_directory", "staged_directory"]


def _keep_others(old: Path, new: Path) -> None:
    """Hard-link (else copy) what ``old`` has and ``new`` has not into ``new``."""
    if not old.is_dir():
        return
    for entry in old.iterdir():
        target = new / entry.name
        if target.exists() or entry.name.startswith("."):
            continue
        if entry.is_dir():
            shutil.copytree(entry, target, copy_function=_link_or_copy)
        else:
            _link_or_copy(str(entry), str(target))


def _link_or_copy(src: str, dst: str) -> str:
    try:
        os.link(src, dst)
    except OSError:
        shutil.copy2(src, dst)
    return dst


def _swap(tmp: Path, out: Path) -> None:
    if not out.exists():
        os.rename(tmp, out)
        return
    old = Path(tempfile.mkdtemp(prefix=f".{out.name}.old.", dir=out.parent))
    os.rmdir(old)
    os.rename(out, old)
    try:
        os.rename(tmp, out)
    except OSError:
        os.rename(old, out)
        raise
    shutil.rmtree(old, ignore_errors=True)


def check_directory(out: Path, option: str = "") -> None:
    """A ReportError if ``out`` is a file (a report directory never replaces one)."""
    if out.exists() and not out.is_dir():
        name = f"{option} {out}" if option else str(out)
        msg = (f"{name}: is a file: expected a directory for the report "
               "(an existing file is never overwritten)")
        raise ReportError(msg)


@contextlib.contextmanager
def staged_directory(out: Path, option: str = "") -> Iterator[Path]:
    """A temporary directory that replaces ``out`` when the block ends without an error
    (``option``: the command-line option that named ``out``, for the message)."""
    check_directory(out, option)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    except OSError as exc:
        name = f"{option} {out}" if option else str(out)
        msg = f"{name}: cannot make the report directory: {exc.strerror or exc}"
        raise ReportError(msg) from None
    try:
        yield tmp
        _keep_others(out, tmp)
        os.chmod(tmp, umask_mode(directory=True))
        _swap(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
