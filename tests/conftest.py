"""Shared test configuration: ``tests/`` is importable for its helper modules, and a test
that starts an OpenFOAM binary must carry the ``openfoam`` marker (so that
``pytest -m "not openfoam"`` runs without OpenFOAM, in seconds)."""

from __future__ import annotations

import os
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

sys.path.insert(0, str(Path(__file__).parent))

#: utilities that are OpenFOAM's besides the solvers (names ending in Foam)
OPENFOAM_TOOLS = {"blockMesh", "checkMesh", "mapFields", "decomposePar", "reconstructPar",
                  "setFields", "foamDictionary", "mpirun", "bash", "sh"}


def _is_openfoam(args: Any) -> bool:
    argv = [args] if isinstance(args, str | os.PathLike) else list(args or [])
    if not argv:
        return False
    name = os.path.basename(str(argv[0])).split()[0]
    if name in ("bash", "sh"):  # Allrun and Allclean run OpenFOAM
        return any(str(a).endswith(("Allrun", "Allclean")) for a in argv[1:])
    return name.endswith("Foam") or name in OPENFOAM_TOOLS


@pytest.fixture(autouse=True)
def _openfoam_needs_its_marker(request: pytest.FixtureRequest,
                               monkeypatch: pytest.MonkeyPatch) -> Iterator[None]:
    if request.node.get_closest_marker("openfoam") is not None:
        yield
        return
    real = subprocess.Popen

    class Guarded(real):  # type: ignore[misc, valid-type]
        def __init__(self, args: Any, *a: Any, **kw: Any) -> None:
            if _is_openfoam(args):
                msg = (f"{request.node.nodeid} starts OpenFOAM ({args!r}) but has no "
                       "@pytest.mark.openfoam")
                raise AssertionError(msg)
            super().__init__(args, *a, **kw)

    monkeypatch.setattr(subprocess, "Popen", Guarded)
    yield
