"""``foam-bulk export``: a written time of a case (cells and wall patch) as VTU, VTK or
XDMF, optionally revolved into the full silo."""

from __future__ import annotations

import argparse
from pathlib import Path

from foam_bulk.cli.report import add_time_arguments
from foam_bulk.post.export import FORMATS, export_case

__all__ = ["add_arguments", "run"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("case", type=Path, help="a finished case")
    parser.add_argument("--format", choices=FORMATS,
                        help="vtu (VTK XML), vtk (legacy VTK) or xdmf (XML plus HDF5 .h5); "
                             "default: the suffix of -o, else vtu")
    parser.add_argument("-o", "--output", type=Path, metavar="FILE",
                        help="the cells' file, its suffix .vtu, .vtk or .xdmf the format "
                             "(default: CASE/report/CASE-TIME.FORMAT); the wall patch goes "
                             "beside it as NAME-wall.FORMAT")
    add_time_arguments(parser)
    parser.add_argument("-q", "--quiet", action="store_true", help="print only errors")
    parser.add_argument("--revolve", type=int, metavar="N",
                        help="an axisymmetric wedge as the full silo, N sectors of 360/N deg "
                             "(N = 360/wedge angle keeps the cells' shape; 72 for 5 deg)")


def run(args: argparse.Namespace) -> int:
    result = export_case(args.case, args.format, args.output, time=args.time,
                         latest_finite=args.latest_finite, revolve_sectors=args.revolve)
    if args.quiet:
        return 0
    also = "".join(f" (+ {p.name})" for p in result.extra)
    whole = f", revolved in {result.sectors} sectors" if result.sectors else ""
    print(f"export: wrote {result.path} and {result.wall.name}{also}: time {result.time:g}"
          f"{whole}; {result.cells} cells with {', '.join(result.fields)}; "
          f"{result.wall_faces} wall faces with {', '.join(result.wall_fields)}")
    return 0
