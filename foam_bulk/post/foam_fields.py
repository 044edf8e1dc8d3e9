"""Fields that VTK's OpenFOAM reader cannot parse, read with foamlib instead.

A diverged run writes ``nan`` or ``inf`` into its ASCII fields; VTK's reader then drops
the whole field (with an error on the console). foamlib reads them, so the report can
count the bad values and draw the rest. The cells' values are in OpenFOAM's cell order,
which is VTK's for a mesh of hexahedra and prisms (blockMesh's); a wall patch's values
are its boundaryField's ``value``, or (zeroGradient, no value) the owner cells'.
"""

from __future__ import annotations

import contextlib
import logging
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from foam_bulk.errors import ReportError

__all__ = ["CELL_FIELDS", "cell_values", "fill_missing", "patch_owners", "patch_values",
           "quiet_vtk"]

Array = NDArray[np.float64]


def _read(path: Path) -> Any:
    from foamlib import FoamFieldFile

    if not path.is_file():
        msg = f"{path}: no such field: expected the solver's output"
        raise ReportError(msg)
    try:
        return FoamFieldFile(path)
    except (OSError, ValueError) as exc:
        msg = f"{path}: cannot read it: {exc}"
        raise ReportError(msg) from None


def _sized(values: Any, n: int, path: Path) -> Array:
    arr = np.asarray(values, dtype=float)
    if arr.ndim == 0 or (arr.ndim == 1 and arr.size == 3 and n != 3):  # uniform
        arr = np.broadcast_to(arr, (n, *arr.shape)).copy()
    if arr.shape[0] != n:
        msg = f"{path}: {arr.shape[0]} values: expected {n} (one per cell or face)"
        raise ReportError(msg)
    return arr


def cell_values(case: Path, time_name: str, field: str, cells: int) -> Array:
    """The internal field ``field`` of the write ``time_name`` (one value per cell)."""
    path = case / time_name / field
    try:
        return _sized(_read(path).internal_field, cells, path)
    except (KeyError, TypeError, ValueError) as exc:
        msg = f"{path}: cannot read its internalField: {exc}"
        raise ReportError(msg) from None


def patch_owners(case: Path, patch: str) -> NDArray[np.int64] | None:
    """The cell next to each face of ``patch`` (its owner), in the patch's face order;
    None when the mesh's files cannot tell (a decomposed case without constant/polyMesh)."""
    try:
        return _owners(case, patch)
    except ReportError:
        return None


def _owners(case: Path, patch: str) -> NDArray[np.int64]:
    from foamlib import FoamFile

    mesh = case / "constant" / "polyMesh"
    try:
        boundary: Any = FoamFile(mesh / "boundary")[None]
        start, count = next((int(d["startFace"]), int(d["nFaces"]))
                            for name, d in boundary if name == patch)
        owner = np.asarray(FoamFile(mesh / "owner")[None], dtype=np.int64)
    except (OSError, KeyError, TypeError, ValueError, StopIteration) as exc:
        msg = f"{mesh}: cannot read the {patch} patch's owner cells: {exc}"
        raise ReportError(msg) from None
    return owner[start:start + count]


def patch_values(case: Path, time_name: str, field: str, patch: str, faces: int,
                 cells: Array | None = None) -> Array:
    """The boundary values of ``field`` on ``patch``: its ``value`` entry, else (a
    zeroGradient patch) the owner cells' of ``cells``."""
    path = case / time_name / field
    try:
        entry: Any = _read(path).boundary_field[patch]
        if "value" in entry:
            return _sized(entry["value"], faces, path)
    except (KeyError, TypeError, ValueError) as exc:
        msg = f"{path}: cannot read the {patch} patch's values: {exc}"
        raise ReportError(msg) from None
    if cells is None:
        msg = f"{path}: the {patch} patch has no value and no cells were given"
        raise ReportError(msg)
    return np.asarray(cells, dtype=float)[_owners(case, patch)]


@contextlib.contextmanager
def quiet_vtk() -> Iterator[None]:
    """VTK's errors (a field it cannot parse) go to the root logger: not to the console."""
    root = logging.getLogger()
    level = root.level
    root.setLevel(logging.CRITICAL)
    try:
        yield
    finally:
        root.setLevel(level)


#: the cell fields the report and the export use, read with foamlib if VTK could not
CELL_FIELDS = ("p", "U", "nu", "q0", "pe", "yielded")


def fill_missing(case: Path, name: str, internal: Any, wall: Any) -> None:
    """Fields VTK left out (NaN or Inf in ASCII), read with foamlib."""
    for key in CELL_FIELDS:
        if key not in internal.cell_data and (case / name / key).is_file():
            internal.cell_data[key] = cell_values(case, name, key, internal.n_cells)
    for key in ("p", "wallShearStress", "U"):
        if key not in wall.cell_data and (case / name / key).is_file():
            cells = internal.cell_data[key] if key in ("p", "U") else None
            wall.cell_data[key] = patch_values(case, name, key, "wall", wall.n_cells, cells)
