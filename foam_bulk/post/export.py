"""``foam-bulk export``: a written time of a case as VTK or XDMF files for other tools.

Two files are written: the cells (the internal mesh) and the wall patch, each with its
fields. The cells carry the solver's own ``p``, ``U``, ``nu`` (kinematic, as in the case),
``q0``, ``pe``, ``yielded`` if written (powder and air: ``alpha.powder`` and ``p_rgh``
too), and in SI ``p_Pa`` (rho_b p), ``sigma_zz_Pa`` (the
report's vertical stress) and ``U_magnitude_m_s``; the wall faces carry ``p``,
``wallShearStress`` and the report's ``sigma_n_Pa`` and ``tau_w_Pa``
(:mod:`foam_bulk.post.loads`). The format follows the file's suffix: ``.vtu`` (VTK XML),
``.vtk`` (legacy VTK), both written by pyvista, or ``.xdmf`` (XML with its heavy data in
an HDF5 ``.h5`` beside it, through pyvista's meshio; needs h5py). ``revolve`` writes the
full silo of an axisymmetric wedge (:mod:`foam_bulk.post.revolve`). Nothing is written
into the case but the export files (by default in ``CASE/report/``).
"""

from __future__ import annotations

import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from foam_bulk.errors import ReportError
from foam_bulk.post.filling import build_filling_report
from foam_bulk.post.filling_read import load_case_of, read_filling
from foam_bulk.post.reader import read_case
from foam_bulk.post.report import build_report
from foam_bulk.post.revolve import revolve

__all__ = ["CELL_FIELDS", "FORMATS", "WALL_FIELDS", "ExportResult", "export_case",
           "export_format", "read_export"]

FORMATS = ("vtu", "vtk", "xdmf")
Format = Literal["vtu", "vtk", "xdmf"]
CELL_FIELDS = ("p", "U", "nu", "q0", "pe", "yielded", "p_Pa", "sigma_zz_Pa", "U_magnitude_m_s",
               "D", "sigmaEq", "alpha.powder", "p_rgh")
WALL_FIELDS = ("p", "wallShearStress", "sigma_n_Pa", "tau_w_Pa")


@dataclass(frozen=True)
class ExportResult:
    """What :func:`export_case` wrote."""

    path: Path  # the cells
    wall: Path  # the wall patch
    extra: list[Path]  # the .h5 files of XDMF
    time: float
    cells: int
    fields: list[str]
    wall_faces: int
    wall_fields: list[str]
    sectors: int | None  # the revolution's sectors (None: the wedge or slab as meshed)


def export_format(fmt: str | None, output: Path | None) -> Format:
    """The format: of ``output``'s suffix, else ``fmt``, else vtu; a suffix that does not
    match ``--format`` is refused."""
    suffix = output.suffix.lower().lstrip(".") if output is not None else ""
    if fmt is not None and fmt not in FORMATS:
        msg = f"--format {fmt}: expected one of {', '.join(FORMATS)}"
        raise ReportError(msg)
    if output is not None and suffix not in FORMATS:
        msg = (f"-o {output}: suffix {output.suffix or '(none)'}: expected .vtu, .vtk or "
               ".xdmf (the format follows it)")
        raise ReportError(msg)
    if fmt is not None and output is not None and suffix != fmt:
        msg = f"-o {output} and --format {fmt}: the suffix .{suffix} is not {fmt}"
        raise ReportError(msg)
    chosen = suffix or fmt or "vtu"
    return "vtk" if chosen == "vtk" else "xdmf" if chosen == "xdmf" else "vtu"


def _keep(mesh: Any, names: tuple[str, ...]) -> list[str]:
    keep = [k for k in names if k in mesh.cell_data]
    for key in list(mesh.cell_data.keys()):
        if key not in keep:
            del mesh.cell_data[key]
    for key in list(mesh.point_data.keys()):
        del mesh.point_data[key]
    return keep


def _write(mesh: Any, path: Path, fmt: Format) -> list[Path]:
    """Write ``mesh`` to ``path`` (and its .h5 for XDMF) through a temporary directory, so
    that no half-written file is left; the paths written."""
    import pyvista as pv

    if fmt == "xdmf":
        try:
            import h5py  # noqa: F401  (meshio's XDMF writer needs it)
        except ImportError:
            msg = "--format xdmf: needs the Python package h5py (meshio writes the data as HDF5)"
            hint = "pip install h5py, or write .vtu"
            raise ReportError(f"{msg}\n{hint}") from None
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{path.name}.", dir=path.parent))
    try:
        target = tmp / path.name
        grid = mesh if fmt == "xdmf" or hasattr(mesh, "celltypes") \
            else mesh.cast_to_unstructured_grid()
        if fmt == "xdmf":
            pv.save_meshio(target, grid)
        else:
            grid.save(target, binary=True)
        written = sorted(tmp.iterdir(), key=lambda p: p.suffix != ".h5")  # the data first
        for item in written:
            os.replace(item, path.parent / item.name)
        return [path.parent / item.name for item in written]
    except (OSError, ValueError, KeyError, TypeError) as exc:
        msg = f"{path}: cannot write the {fmt} file: {exc}"
        raise ReportError(msg) from None
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def export_case(case: Path | str, fmt: str | None = None, output: Path | str | None = None,
                *, time: str | None = None, latest_finite: bool = False,
                revolve_sectors: int | None = None) -> ExportResult:
    """Write a written time of ``case`` (the latest; ``time``; the latest finite one):
    the cells to ``output`` (default ``CASE/report/CASE-TIME.FMT``) and the wall patch
    beside it (``NAME-wall.FMT``); ``revolve_sectors``: the full silo of a wedge."""
    out_arg = Path(output) if output is not None else None
    kind = export_format(fmt, out_arg)
    if load_case_of(case) == "filling":  # the silo at rest: its own fields, in Pa
        data, extra = read_filling(case, time=time)
        rep = build_filling_report(data, extra)
    else:
        data = read_case(case, time=time, latest_finite=latest_finite, previous=False)
        rep = build_report(data)  # adds the SI fields to the cells and the wall faces
    cells, wall = data.internal, data.wall
    fields, wall_fields = _keep(cells, CELL_FIELDS), _keep(wall, WALL_FIELDS)
    if revolve_sectors is not None:
        cells = revolve(cells, revolve_sectors, rep.silo.shape)
        wall = revolve(wall, revolve_sectors, rep.silo.shape)
    out = out_arg if out_arg is not None else (
        data.case / "report" / f"{data.case.name}-{data.time_name}.{kind}")
    wall_path = out.with_name(f"{out.stem}-wall{out.suffix}")
    written = _write(cells, out, kind) + _write(wall, wall_path, kind)
    return ExportResult(out, wall_path, [p for p in written if p.suffix == ".h5"], data.time,
                        int(cells.n_cells), fields, int(wall.n_cells), wall_fields,
                        revolve_sectors)


def read_export(path: Path | str) -> Any:
    """Read an exported file back with meshio (meshio's sys.exit becomes a ReportError)."""
    import meshio

    try:
        return meshio.read(path)
    except SystemExit as exc:
        msg = f"{path}: meshio cannot read it ({exc})"
        raise ReportError(msg) from None
    except (OSError, ValueError, KeyError, meshio.ReadError) as exc:
        msg = f"{path}: meshio cannot read it: {exc}"
        raise ReportError(msg) from None
