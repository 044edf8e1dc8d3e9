"""Benchmark: can pimpleFoam carry the paper silo's discharge state, and at what time step?

The coarse paper silo (the defaults: friction wall, feeder outlet) is first converged
with simpleFoam. Its state is then the initial state of the same scene run with
pimpleFoam for a fixed number of steps at time steps a multiple of make-case's default
(0.5 dx_min^2/nuMax, the stability limit of the explicit part of the viscous term,
div(nuEff dev2(T(grad U)))). For each it prints whether the run stayed finite, the steps
it survived, and the change of the shaft's largest vertical stress from the steady state
(a stable transient run must keep the steady state it started from). It also prints what
one second of discharge costs at a stable step, which is the point: the steady discharge
is what foam-bulk computes.

Run: ``make bench-transient`` (about 2 minutes).
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
import tempfile
import time
from pathlib import Path

from foam_bulk.casewriter import write_case
from foam_bulk.errors import RunError
from foam_bulk.openfoam import project_root
from foam_bulk.report import build_report, read_case, save_json
from foam_bulk.runner import results_present, run_case
from foam_bulk.scene import load_scene
from foam_bulk.silo_check import shaft_agreement

PAPER = project_root() / "cases" / "paper-silo" / "scene.toml"


def steady(root: Path, level: str) -> tuple[Path, float]:
    """The converged steady discharge: its case and largest shaft vertical stress [Pa]."""
    scene = load_scene(PAPER, {"mesh.level": (level, "bench")})
    case = write_case(scene, root / "steady", force=True).case
    result = run_case(case)
    if not result.converged:
        msg = f"{case}: the steady run did not converge ({result.reason})"
        raise RunError(msg)
    (case / "report").mkdir(exist_ok=True)
    save_json(build_report(read_case(case)), case / "report" / "report.json")
    return case, shaft_agreement(case).max_vertical_stress_Pa


def transient(root: Path, level: str, source: Path, factor: float, steps: int,
              default_dt: float) -> tuple[str, int, float | None, float]:
    """pimpleFoam from the steady state at dt = factor * default: (verdict, steps, stress, s)."""
    dt = factor * default_dt
    over = {
        "mesh.level": (level, "bench"),
        "solver.name": ("pimpleFoam", "bench"),
        "solver.delta_t": (dt, "bench"),
        "solver.end_time": (steps * dt, "bench"),
        "solver.write_interval": (steps * dt, "bench"),
    }
    case = write_case(load_scene(PAPER, over), root / f"dt-x{factor:g}", force=True).case
    latest = source / f"{results_present(source)[-1]:g}"
    for name in ("U", "p"):
        shutil.copyfile(latest / name, case / "0" / name)
    start = time.perf_counter()
    try:
        result = run_case(case)
    except RunError as exc:
        reason = str(exc).splitlines()[0]
        done = int(json.loads((case / "run.json").read_text())["iterations"])
        return f"blew up: {reason[:60]}", done, None, time.perf_counter() - start
    wall = time.perf_counter() - start
    (case / "report").mkdir(exist_ok=True)
    save_json(build_report(read_case(case)), case / "report" / "report.json")
    value = shaft_agreement(case).max_vertical_stress_Pa
    return "finite", result.iterations, value, wall


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--level", default="coarse")
    parser.add_argument("--steps", type=int, default=300)
    parser.add_argument("--factors", default="1,10,30,100,1000", help="dt / make-case's default")
    args = parser.parse_args(argv)
    scene = load_scene(PAPER, {"mesh.level": (args.level, "bench"),
                               "solver.name": ("pimpleFoam", "bench")})
    default_dt = scene.solver.delta_t
    nu_max = scene.model.nu_max
    print(f"bench-transient: paper silo, {args.level} mesh, nuMax {nu_max:g} m2/s;"
          f" make-case's dt {default_dt:.3g} s (0.5 dx_min^2/nuMax)")
    with tempfile.TemporaryDirectory(prefix="bench-transient-") as tmp:
        root = Path(tmp)
        source, sigma = steady(root, args.level)
        print(f"  steady (simpleFoam): largest shaft vertical stress {sigma:.1f} Pa")
        print(f"  {'dt s':>9s} {'x default':>9s} {'verdict':58s} {'steps':>6s}"
              f" {'change':>8s} {'s/step':>8s}")
        per_step = None
        for factor in (float(f) for f in args.factors.split(",")):
            verdict, done, value, wall = transient(root, args.level, source, factor,
                                                   args.steps, default_dt)
            change = f"{value / sigma - 1:+8.2%}" if value is not None else f"{'-':>8s}"
            if value is not None:
                # a stable run keeps the steady state it started from
                verdict = "stable" if abs(value / sigma - 1) < 0.01 else "finite, but leaving it"
            rate = wall / max(done, 1)
            if verdict == "stable" and per_step is None:
                per_step = rate
            print(f"  {factor * default_dt:9.3g} {factor:9g} {verdict:58s} {done:6d}"
                  f" {change} {rate:8.4f}", flush=True)
        if per_step is not None:
            steps_per_s = 1.0 / default_dt
            print(f"  one second of discharge at make-case's dt: {steps_per_s:.3g} steps,"
                  f" about {steps_per_s * per_step / 3600:.3g} h on this mesh")
    return 0


if __name__ == "__main__":
    sys.exit(main())
