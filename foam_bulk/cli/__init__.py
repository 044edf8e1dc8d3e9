"""The ``foam-bulk`` command line.

Each sub-command lives in its own module that provides ``add_arguments(parser)`` and
``run(args) -> int``; this module only dispatches and turns :class:`FoamBulkError` into a
one-line message with exit status 2.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from foam_bulk import __version__
from foam_bulk.errors import FoamBulkError

__all__ = ["main"]

#: sub-command -> (module, one-line help)
COMMANDS: dict[str, tuple[str, str]] = {
    "toolchain": (
        "foam_bulk.cli.toolchain", "show where OpenFOAM, its sources and the plug-in are"
    ),
    "make-case": ("foam_bulk.cli.make_case", "write a silo scene as a complete OpenFOAM case"),
    "run": ("foam_bulk.cli.run", "mesh and run a case, with progress; failures end in one line"),
    "fit": ("foam_bulk.cli.fit", "fit shear-test and lambda-meter data to material.json"),
    "report": ("foam_bulk.cli.report", "wall and vertical stresses against Janssen and EN 1991-4"),
    "export": ("foam_bulk.cli.export", "write a written time (cells and wall) as VTU, VTK or XDMF"),
    "study": ("foam_bulk.cli.study", "speed against accuracy over meshes and nuMax; stability map"),
}


def _chosen(argv: Sequence[str]) -> str | None:
    """The sub-command named in ``argv`` (the first word that is not an option), if any."""
    word = next((a for a in argv if not a.startswith("-")), None)
    return word if word in COMMANDS else None


def _parser(chosen: str | None) -> argparse.ArgumentParser:
    """The parser; only the chosen sub-command's module is imported (the others pull in
    scipy and matplotlib, seconds of start-up), the rest are listed by their help."""
    parser = argparse.ArgumentParser(
        prog="foam-bulk",
        description="Bulk-solid flow in silos with OpenFOAM.",
    )
    parser.add_argument("--version", action="version", version=f"foam-bulk {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (module_name, help_text) in COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        if name == chosen:
            module = importlib.import_module(module_name)
            module.add_arguments(p)
            p.set_defaults(_run=module.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit status."""
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = _parser(_chosen(argv))
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    try:
        return int(args._run(args))
    except FoamBulkError as exc:
        lines = str(exc).splitlines() or [type(exc).__name__]
        print(f"foam-bulk {args.command}: error: {lines[0]}", file=sys.stderr)
        for hint in lines[1:]:
            print(f"  {hint}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"foam-bulk {args.command}: interrupted", file=sys.stderr)
        return 130
