"""``foam-bulk study``: the speed-accuracy matrix of a scene, or its stability map."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any, TextIO

from foam_bulk._util import duration
from foam_bulk.cli._signals import exit_code, stop_on_signals
from foam_bulk.cli.run import format_progress
from foam_bulk.errors import StudyError
from foam_bulk.study.analysis import QUANTITY
from foam_bulk.study.axes import Axis, format_value, parse_axis, parse_set, parse_vary
from foam_bulk.study.cases import RunOptions
from foam_bulk.study.classify import CREEP_FRACTION
from foam_bulk.study.execute import StudyEvent
from foam_bulk.study.matrix import MatrixStudy, run_matrix
from foam_bulk.study.stability import (
    MESH_TOLERANCE,
    OUTLET_FACTORS,
    STABILITY_DEFAULTS,
    STABILITY_ITERATIONS,
    STABILITY_MAX_TIME,
    StabilityStudy,
    run_stability,
)

__all__ = ["StudyPrinter", "add_arguments", "run"]

DEFAULT_MESH = "coarse,medium,fine"
DEFAULT_NU_MAX = "1e3,1e4,1e5"


def _defaults(key: str) -> str:
    return ",".join(format_value(v) for v in STABILITY_DEFAULTS[key])


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scene", type=Path, help="the scene file (TOML)")
    parser.add_argument("-o", "--output", type=Path, required=True, metavar="STUDY",
                        help="study directory (cases, records, study.csv/json, pictures)")
    parser.add_argument("--stability", action="store_true",
                        help="sweep the extremes one setting at a time and classify each run")
    parser.add_argument("--mesh", metavar="LEVEL,...",
                        help=f"mesh levels (default {DEFAULT_MESH}; --stability: the level "
                             "of the sweep, default coarse)")
    parser.add_argument("--nu-max", metavar="M2_S,...",
                        help=f"nuMax values [m2/s] (default {DEFAULT_NU_MAX}; --stability: "
                             f"{_defaults('model.nu_max')})")
    parser.add_argument("--vary", action="append", default=[], metavar="SECTION.KEY=V,...",
                        help="another axis of the matrix, e.g. model.eta=0,10,100; a key of "
                             "[silo], [material], [wall] or [outlet] (e.g. "
                             "silo.hopper_half_angle_deg=15,25) is another silo, analysed "
                             "value by value (repeatable)")
    parser.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=V",
                        dest="fixed",
                        help="a scene override of every case, e.g. outlet.type=free "
                             "(repeatable)")
    parser.add_argument("--quantity", default=QUANTITY, metavar="KEY",
                        help=f"report.json key of the analysis (default {QUANTITY})")
    parser.add_argument("--np", type=int, default=1, metavar="N",
                        help="MPI processes per case (default 1)")
    parser.add_argument("--jobs", type=int, default=1, metavar="N",
                        help="cases run at once (default 1; mind the cores: --jobs x --np "
                             "processes)")
    parser.add_argument("--max-time", type=float, metavar="S",
                        help="wall-time limit of each run [s] (default: none; --stability "
                             f"{STABILITY_MAX_TIME:g} s)")
    parser.add_argument("--iterations", type=int, metavar="N",
                        help="override [solver] iterations of every case (--stability "
                             f"default {STABILITY_ITERATIONS})")
    parser.add_argument("--creep-fraction", type=float, default=CREEP_FRACTION, metavar="F",
                        help="below this volume fraction flowing plastically a converged run "
                             f"did not flow (default {CREEP_FRACTION:g})")
    parser.add_argument("-q", "--quiet", action="store_true",
                        help="no progress lines, only the summary")
    g = parser.add_argument_group("stability sweep (--stability)")
    g.add_argument("--phi-i", metavar="DEG,...",
                   help=f"phi_i values [deg] (default {_defaults('material.phi_i_deg')})")
    g.add_argument("--cohesion", metavar="F,...",
                   help="factors on the material's d0 and md (default "
                        f"{_defaults('material.cohesion_factor')})")
    g.add_argument("--hopper-angle", metavar="DEG,...",
                   help="hopper half-angles [deg] (default "
                        f"{_defaults('silo.hopper_half_angle_deg')})")
    g.add_argument("--outlet", metavar="M,...",
                   help="outlet diameters [m] (default: Jenike's critical outlet x "
                        f"{', '.join(f'{f:g}' for f in OUTLET_FACTORS)} and the scene's)")
    g.add_argument("--no-mesh-check", action="store_true",
                   help="do not repeat converged runs on the next finer mesh")
    g.add_argument("--mesh-tolerance", type=float, default=MESH_TOLERANCE, metavar="F",
                   help=f"relative change on the finer mesh that is mesh-sensitive "
                        f"(default {MESH_TOLERANCE:g})")


class StudyPrinter:
    """Study progress: a line per case; the running solver's progress on a terminal."""

    def __init__(self, stream: TextIO, quiet: bool = False) -> None:
        self.stream = stream
        self.quiet = quiet
        self.tty = stream.isatty()
        self._width = 0
        self._last = 0.0

    def _line(self, text: str) -> None:
        if self._width:
            self.stream.write("\r" + " " * self._width + "\r")
            self._width = 0
        self.stream.write(text + "\n")
        self.stream.flush()

    def __call__(self, e: StudyEvent) -> None:
        if self.quiet:
            return
        if e.kind == "plan":
            self._line(f"study: {e.message}")
        elif e.kind == "start":
            self._line(f"[{e.index}/{e.total}] {e.case}: {e.message}")
        elif e.kind in ("done", "reused") and e.result is not None:
            r = e.result
            tag = "reused" if e.kind == "reused" else "done"
            it = "" if r.iterations is None else f", {r.iterations} iterations"
            self._line(f"[{e.index}/{e.total}] {e.case}: {tag}: {r.classification}{it}, "
                       f"{duration(r.wall_time_s)}: {r.reason}")
        elif e.kind == "run" and e.progress is not None and self.tty:
            now = time.monotonic()
            if now - self._last < 0.2:
                return
            self._last = now
            line = f"  {e.case}: {format_progress(e.progress)}"[:150]
            pad = max(0, self._width - len(line))
            self.stream.write("\r" + line + " " * pad)
            self._width = len(line)
            self.stream.flush()

    def close(self) -> None:
        if self._width:
            self.stream.write("\n")
            self._width = 0


def _list(key: str, text: str | None, flag: str) -> tuple[Any, ...] | None:
    return None if text is None else parse_axis(key, text, flag).values


def _print_matrix(study: MatrixStudy, out: TextIO) -> None:
    a = study.analysis
    assert a is not None
    print(f"study: {len(study.results)} cases; {study.files['csv']}, {study.files['json']}, "
          f"{study.files.get('pareto', '')}", file=out)
    w = max([34, *(len(r.spec.name) for r in study.results)])
    print(f"  {'case':{w}s} {'class':14s} {'iter':>6s} {'time':>8s} {a.quantity[:22]:>22s} "
          f"{'error':>8s}", file=out)
    for r in study.results:
        v = r.value(a.quantity)
        e = a.errors.get(r.spec.name, {}).get("error")
        print(f"  {r.spec.name:{w}s} {r.classification[:14]:14s} "
              f"{'' if r.iterations is None else r.iterations:>6} {duration(r.wall_time_s):>8s} "
              f"{'n/a' if v is None else f'{v:.5g}':>22s} "
              f"{'n/a' if e is None else f'{100 * e:.2f}%':>8s}", file=out)
    for g in a.groups:
        c = g.convergence
        if c is not None and c.extrapolated is not None:
            print(f"  Richardson ({', '.join(g.cases)}): {c.extrapolated:.5g}, p = "
                  f"{(c.order or 0):.3g}, GCI fine {100 * (c.gci_fine or 0):.3g} %", file=out)
        else:
            print(f"  Richardson ({', '.join(g.cases)}): n/a ({g.reason})", file=out)
    for line in a.recommendation:
        print(line, file=out)


def _print_stability(study: StabilityStudy, out: TextIO) -> None:
    files = ", ".join(map(str, study.files.values()))
    print(f"study --stability: {len(study.results)} runs; {files}", file=out)
    for key, runs in study.boundaries.items():
        parts = [f"{r['class']} {_g(r['from'])}" + (f"..{_g(r['to'])}" if r["to"] != r["from"]
                                                     else "") for r in runs]
        print(f"  {key}: " + " | ".join(parts), file=out)
    j = study.jenike_base
    if j is not None:
        crit = "none" if j.critical_outlet_m is None else f"{j.critical_outlet_m:.3g} m"
        print(f"  Jenike at the scene's hopper: critical outlet {crit}, the scene's "
              f"{j.outlet_m:g} m {j.verdict}", file=out)
    a = study.agreement
    if a:
        print(f"  against Jenike: {a.get('agree', 0)} agree, {a.get('disagree', 0)} disagree, "
              f"{a.get('not_comparable', 0)} not comparable"
              + (f" ({a['note']})" if a.get("note") else ""), file=out)


def _g(x: Any) -> str:
    return f"{x:g}" if isinstance(x, int | float) else str(x)


def _sweep(args: argparse.Namespace) -> dict[str, Any]:
    """The stability sweep's axes given on the command line."""
    sweep: dict[str, Any] = {}
    for key, text, flag in (
        ("material.phi_i_deg", args.phi_i, "--phi-i"),
        ("material.cohesion_factor", args.cohesion, "--cohesion"),
        ("model.nu_max", args.nu_max, "--nu-max"),
        ("silo.hopper_half_angle_deg", args.hopper_angle, "--hopper-angle"),
        ("silo.outlet_diameter", args.outlet, "--outlet"),
    ):
        values = _list(key, text, flag)
        if values is not None:
            sweep[key] = values
    return sweep


def _stability(args: argparse.Namespace, fixed: tuple[tuple[str, Any], ...],
               printer: StudyPrinter) -> None:
    if args.vary:
        msg = "--vary: not used with --stability (use --phi-i, --cohesion, --nu-max, " \
              "--hopper-angle, --outlet)"
        raise StudyError(msg)
    mesh = args.mesh or "coarse"
    if "," in mesh:
        msg = f"--mesh {mesh}: --stability takes one level (the sweep's)"
        raise StudyError(msg)
    options = RunOptions(
        np=args.np, jobs=args.jobs, fixed=fixed,
        max_time=args.max_time if args.max_time is not None else STABILITY_MAX_TIME,
        iterations=args.iterations or STABILITY_ITERATIONS,
        creep_fraction=args.creep_fraction)
    stab = run_stability(args.scene, args.output, sweep=_sweep(args), mesh=mesh,
                         mesh_check=not args.no_mesh_check,
                         mesh_tolerance=args.mesh_tolerance, options=options,
                         quantity=args.quantity, progress=printer)
    printer.close()
    _print_stability(stab, sys.stdout)


def _matrix(args: argparse.Namespace, fixed: tuple[tuple[str, Any], ...],
            printer: StudyPrinter) -> None:
    axes: list[Axis] = [
        parse_axis("mesh.level", args.mesh or DEFAULT_MESH, "--mesh"),
        parse_axis("model.nu_max", args.nu_max or DEFAULT_NU_MAX, "--nu-max"),
        *(parse_vary(v) for v in args.vary),
    ]
    options = RunOptions(np=args.np, jobs=args.jobs, max_time=args.max_time, fixed=fixed,
                         iterations=args.iterations, creep_fraction=args.creep_fraction)
    study = run_matrix(args.scene, args.output, axes, options=options,
                       quantity=args.quantity, progress=printer)
    printer.close()
    _print_matrix(study, sys.stdout)


def run(args: argparse.Namespace) -> int:
    if args.jobs < 1 or args.np < 1:
        msg = f"--jobs {args.jobs}, --np {args.np}: expected >= 1"
        raise StudyError(msg)
    printer = StudyPrinter(sys.stderr, quiet=args.quiet)
    fixed = tuple(parse_set(text) for text in args.fixed)
    try:
        with stop_on_signals():
            (_stability if args.stability else _matrix)(args, fixed, printer)
        return 0
    except KeyboardInterrupt as exc:
        printer.close()
        print(f"study: {exc or 'interrupted'}; finished cases are kept in "
              f"{args.output}/records and reused when the same command runs again",
              file=sys.stderr)
        return exit_code(exc)
    finally:
        printer.close()
