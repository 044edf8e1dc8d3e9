"""``foam-bulk toolchain``: where OpenFOAM, its sources, the plug-in and foam-bulk's
solvers are."""

from __future__ import annotations

import argparse
import shutil

from foam_bulk.openfoam import (
    OPENFOAM_RUN_DIR,
    OWN_SOLVERS,
    plugin_library,
    project_root,
    solver_bin_dir,
)

__all__ = ["add_arguments", "run"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--check", action="store_true", help="exit 1 if anything is missing")
    parser.add_argument("-q", "--quiet", action="store_true",
                        help="print nothing (with --check: the exit status alone)")


def run(args: argparse.Namespace) -> int:
    src = project_root() / "build" / "toolchain" / "OpenFOAM"
    items = {
        "simpleFoam": shutil.which("simpleFoam"),
        "blockMesh": shutil.which("blockMesh"),
        "mpirun": shutil.which("mpirun"),
        "OpenFOAM run dir": OPENFOAM_RUN_DIR,
        "OpenFOAM sources": str(src.resolve()) if src.exists() else None,
        "plug-in": str(plugin_library()) if plugin_library().exists() else None,
        **{binary: str(path) if (path := solver_bin_dir() / binary).exists() else None
           for binary in OWN_SOLVERS.values()},
    }
    for key, value in items.items():
        if not args.quiet:
            print(f"{key:18s} {value or 'MISSING (make setup / make plugin / make solver)'}")
    return 1 if args.check and not all(items.values()) else 0
