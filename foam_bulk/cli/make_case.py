"""``foam-bulk make-case``: write a scene as a complete OpenFOAM case."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from foam_bulk.case.scene import LEVELS, Scene, load_scene, sequence_scenes
from foam_bulk.case.values import parse_set
from foam_bulk.case.writer import CaseSummary, write_case
from foam_bulk.errors import CaseExistsError, FoamBulkError, SceneError

__all__ = ["add_arguments", "run"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "scene", type=Path, help="the scene file (TOML), e.g. cases/paper-silo/scene.toml"
    )
    parser.add_argument(
        "-o", "--output", type=Path, required=True, metavar="CASE", help="case directory to write"
    )
    parser.add_argument(
        "--force", action="store_true", help="replace CASE if it is a foam-bulk case"
    )
    parser.add_argument(
        "--material",
        type=Path,
        metavar="JSON",
        help="override [material] file (from foam-bulk fit)",
    )
    parser.add_argument("--mesh", choices=list(LEVELS), help="override [mesh] level")
    parser.add_argument(
        "--solver", choices=["simpleFoam", "pimpleFoam"], help="override [solver] name"
    )
    parser.add_argument("--np", type=int, metavar="N", help="override [solver] processors")
    parser.add_argument("--iterations", type=int, metavar="N", help="override [solver] iterations")
    parser.add_argument(
        "--load-case", choices=["discharge", "filling"],
        help="override [load] case: discharge (the flow) or filling (the silo at rest)",
    )
    parser.add_argument(
        "--initial-state", type=Path, metavar="FILLING_CASE",
        help="override [load] initial_state: a filling case whose p starts the discharge's "
        "p_e (state history)",
    )
    parser.add_argument(
        "--set", action="append", default=[], metavar="SECTION.KEY=VALUE", dest="settings",
        help="override any scene key, e.g. --set outlet.type=free (repeatable)",
    )
    parser.add_argument("-q", "--quiet", action="store_true", help="print only errors")


def _overrides(args: argparse.Namespace) -> dict[str, tuple[Any, str]]:
    """The scene keys the command line sets, with ``command line FLAG`` as their source."""
    overrides: dict[str, tuple[Any, str]] = {}
    for text in args.settings:
        key, value = parse_set(text)
        if key in overrides:
            msg = f"--set {text}: {key} is given twice; expected each key once"
            raise SceneError(msg)
        overrides[key] = (value, "command line --set")
    material = None
    if args.material is not None:
        if not args.material.is_file():
            what = "is not a file" if args.material.exists() else "no such file"
            msg = f"--material {args.material}: {what}"
            raise SceneError(f"{msg}\nmake it with 'foam-bulk fit'")
        material = str(args.material.resolve())
    for key, flag, value in (
        ("material.file", "--material", material),
        ("mesh.level", "--mesh", args.mesh),
        ("solver.name", "--solver", args.solver),
        ("solver.processors", "--np", args.np),
        ("solver.iterations", "--iterations", args.iterations),
        ("load.case", "--load-case", args.load_case),
        ("load.initial_state", "--initial-state",
         None if args.initial_state is None else str(args.initial_state.resolve())),
    ):
        if value is not None:
            if key in overrides:
                msg = f"{flag} and --set {key}: both set {key}; expected one of them"
                raise SceneError(msg)
            overrides[key] = (value, f"command line {flag}")
    return overrides


def _write(scene: Scene, args: argparse.Namespace, coarser: list[Scene]) -> CaseSummary:
    """write_case, with an output that cannot be written named as the option -o."""
    try:
        return write_case(scene, args.output, force=args.force, sequence=coarser)
    except FoamBulkError:
        raise
    except OSError as exc:
        out = Path(args.output)
        blocking = next((p for p in out.absolute().parents if p.exists()), None)
        reason = exc.strerror or str(exc)
        if blocking is not None and not blocking.is_dir():
            why = f"{blocking} is a file, not a folder"
        elif exc.filename and Path(exc.filename).name.startswith(f".{out.name}."):
            why = f"cannot create a folder in {Path(exc.filename).parent} ({reason})"
        else:
            why = reason + (f" ({exc.filename})" if exc.filename else "")
        msg = f"-o {args.output}: {why}; expected a path in a writable folder"
        raise CaseExistsError(msg) from None


def _janssen_lines(scene: Scene) -> list[str]:
    """What make-case prints of the load case and Janssen's estimate."""
    j = scene.janssen
    if scene.filling is None:
        lines = [f"Janssen: largest shaft pressure {j.sigma_max:.4g} Pa, mean "
                 f"{j.sigma_mean:.4g} Pa"]
        if scene.initial_state is not None:
            lines.append(f"initial p_e: the filling case {scene.initial_state} (foam-bulk run "
                         "maps its p onto 0/pe)")
        return lines
    f = scene.filling
    return [f"load case filling: the silo at rest (bulkStressFoam), K = lambda = {f.K:.4g}, "
            f"wall tau_w = {f.adhesion:g} Pa + {f.mu:.4g} sigma_n",
            f"Janssen (K = lambda): largest shaft vertical stress {j.sigma_max:.4g} Pa, mean "
            f"{j.sigma_mean:.4g} Pa, largest wall normal stress {f.max_wall_normal_stress:.4g} Pa"]


def _column(args: argparse.Namespace, overrides: dict[str, Any]) -> int:
    """A [column] scene: the collapse's interFoam case."""
    from foam_bulk.case.column_scene import load_column
    from foam_bulk.case.column_writer import write_column

    scene = load_column(args.scene, overrides)
    case = write_column(scene, args.output, force=args.force)
    if not args.quiet:
        g = scene.geometry
        print(f"make-case: wrote {case} ({g.shape} column a = {g.aspect:.4g}, r0 = {g.r0:g} m, "
              f"{g.cells} cells, rheology {scene.model.rheology.name})", file=sys.stdout)
        for note in scene.notes:
            print(f"  note: {note}", file=sys.stdout)
        print(f"  next: foam-bulk run {case}   (it stops once the powder is at rest)",
              file=sys.stdout)
    return 0


def run(args: argparse.Namespace) -> int:
    overrides = _overrides(args)
    from foam_bulk.case.column_scene import is_column_scene

    if is_column_scene(args.scene):
        return _column(args, overrides)
    scene = load_scene(args.scene, overrides)
    coarser = sequence_scenes(args.scene, overrides, scene)
    summary = _write(scene, args, coarser)
    if args.quiet:
        return 0
    out = sys.stdout
    rho = scene.records["material.bulk_density"]
    cap = scene.active["cap"]
    print(
        f"make-case: wrote {summary.case} ({scene.silo.shape} silo, {summary.cells} cells)",
        file=out,
    )
    patches = ", ".join(f"{name} {n}" for name, n in summary.patches.items())
    print(f"  patches (faces): {patches}; {scene.outlet_cells} cells across the outlet's "
          "radius", file=out)
    print(f"  rhoB = {scene.rho_b:.6g} kg/m3 ({rho.source})", file=out)
    for line in _janssen_lines(scene):
        print(f"  {line}", file=out)
    print(f"  cap {'on' if cap['active'] else 'off'}: {cap['why']}", file=out)
    for note in scene.notes:
        print(f"  note: {note}", file=out)
    if coarser:
        levels = ", ".join(s.mesh_level for s in coarser)
        print(f"  mesh sequence: {levels} first (in {summary.case}/sequence)", file=out)
    print(f"  next: foam-bulk run {summary.case}   (or {summary.case}/Allrun)", file=out)
    return 0
