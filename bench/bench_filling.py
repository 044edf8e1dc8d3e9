"""Benchmark: the filled paper silo at rest, made, run and reported by foam-bulk, on coarse,
medium and fine meshes, against Janssen with K = lambda.

Each case is ``foam-bulk make-case cases/paper-silo/scene.toml --load-case filling --mesh
LEVEL`` (480, 1,904 and 7,584 cells; the example powder, the scene's friction wall tan 21.8
deg = 0.40), ``foam-bulk run`` and ``foam-bulk report --no-render``; every number is read from
run.json and report.json. The table prints per case: cells, converged, iterations, the run's
wall time and the solver's; the shaft's largest wall normal stress over Janssen's with
K = lambda ("sn ratio", target within 5 %), the lateral pressure ratio over lambda
("K ratio", target within 10 %), the largest section-mean vertical stress over Janssen's,
the hopper's largest wall normal stress (at the transition corner: singular, not
mesh-converged) and the yielded cells. Then the shaft's wall normal stress profile, medium
against fine (largest difference at the medium faces, over the fine largest; target 3 %).

``--variants LEVELS`` repeats it for materials derived from the example (as ``foam-bulk
study`` derives them, :func:`foam_bulk.study.cases.derive_material`): phi_i 20 and 40 deg
(tan(phi_beta) by eq 11) and cohesionless (d0 = md = 0). ``--discharge LEVEL`` also makes
and runs the discharge of the same scene on that mesh (simpleFoam, with its mesh sequence,
as ``foam-bulk run`` runs it) in the same benchmark run, and prints the filled case's wall
time over the discharge's (target: at most 1 on the medium mesh). ``--keep DIR`` keeps the
cases.

Run: ``make bench-filling`` (the example on three meshes, the variants on medium and fine,
the discharge on medium: about 5 minutes on a quiet machine).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import math
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from foamlib import FoamFieldFile

from foam_bulk.cli import main as foam_bulk
from foam_bulk.model.material import load_material, material_to_json
from foam_bulk.openfoam import project_root, solver_binary
from foam_bulk.study.cases import derive_material

ROOT = project_root()
PAPER = ROOT / "cases" / "paper-silo" / "scene.toml"
EXAMPLE = ROOT / "cases" / "example-powder" / "material.json"
#: the paper silo's shaft-hopper transition [m] and its switch zone, D/4 above it
TRANSITION = 0.5 * (1.0 - 0.3) / math.tan(math.radians(20.0))
SWITCH_ZONE = 0.25
VARIANTS: dict[str, dict[str, float]] = {
    "phi_i 20": {"phi_i_deg": 20.0},
    "phi_i 40": {"phi_i_deg": 40.0},
    "cohesionless": {"cohesion_factor": 0.0},
}


@dataclass
class Result:
    label: str
    level: str
    cells: int
    converged: bool
    iterations: int
    wall_s: float  # foam-bulk run, every stage
    solver_s: float  # the solver's stage
    sn_ratio: float
    k_ratio: float
    sv_ratio: float
    sn_max: float
    hopper_max: float
    yielded: int
    wall_z: np.ndarray
    wall_sn: np.ndarray


def _json(path: Path) -> dict[str, Any]:
    return dict(json.loads(path.read_text()))


def _yielded(case: Path, run: dict[str, Any]) -> int:
    last = case / f"{run['last_time']:g}" / "yielded"
    return int(np.asarray(FoamFieldFile(last).internal_field, dtype=float).sum())


def filled(label: str, level: str, case: Path, material: Path | None) -> Result:
    """make-case, run and report one filled case; its numbers."""
    extra = ["--material", str(material)] if material is not None else []
    assert foam_bulk(["make-case", str(PAPER), "--load-case", "filling", "--mesh", level,
                      "-o", str(case), "-q", "--force", *extra]) == 0
    foam_bulk(["run", str(case), "-q", "--clean"])
    assert foam_bulk(["report", str(case), "--no-render"]) == 0
    run, rep = _json(case / "run.json"), _json(case / "report" / "report.json")
    wall = rep["profiles"]["wall"]
    shaft = np.array(wall["part"]) == "shaft"
    sn = np.array(wall["normal_stress_Pa"], dtype=float)
    z = np.array(wall["height_m"], dtype=float)
    return Result(
        label=label, level=level, cells=rep["cells"], converged=rep["converged"],
        iterations=run["iterations"], wall_s=run["wall_time_s"],
        solver_s=next(s["wall_time_s"] for s in run["stages"] if s["name"] == "bulkStressFoam"),
        sn_ratio=rep["max_shaft_wall_normal_stress_Pa"]
        / rep["janssen_filling_max_wall_normal_stress_Pa"],
        k_ratio=rep["shaft_lateral_pressure_ratio"] / rep["janssen_filling_K"],
        sv_ratio=rep["ratio_to_janssen"], sn_max=rep["max_shaft_wall_normal_stress_Pa"],
        hopper_max=float(sn[~shaft].max()) if (~shaft).any() else math.nan,
        yielded=_yielded(case, run), wall_z=z[shaft], wall_sn=sn[shaft])


def discharge(level: str, case: Path) -> tuple[float, float, int]:
    """The discharge of the same scene, as foam-bulk run runs it: its wall time [s], its
    simpleFoam stage on this mesh [s] and its iterations there."""
    assert foam_bulk(["make-case", str(PAPER), "--mesh", level, "-o", str(case), "-q",
                      "--force"]) == 0
    foam_bulk(["run", str(case), "-q", "--clean"])
    run = _json(case / "run.json")
    stage = [s for s in run["stages"] if s["name"] == "simpleFoam"]
    return float(run["wall_time_s"]), float(stage[-1]["wall_time_s"]), int(run["iterations"])


def profile_change(coarse: Result, fine: Result, above: float = 0.05) -> float:
    """Largest |sigma_n| difference of the shaft wall profiles at the coarser faces, over the
    finer profile's largest (the finer interpolated), ``above`` m above the transition and
    0.1 m below the top."""
    z_t = TRANSITION
    sel = (coarse.wall_z > z_t + above) & (coarse.wall_z < 7.0 - 0.1)
    other = np.interp(coarse.wall_z[sel], fine.wall_z, fine.wall_sn)
    return float(np.abs(coarse.wall_sn[sel] - other).max() / fine.wall_sn.max())


def print_table(results: list[Result]) -> None:
    print(f"  {'case':22s} {'cells':>6s} {'conv':>5s} {'iters':>6s} {'run s':>7s}"
          f" {'solver s':>8s} {'sn max Pa':>9s} {'sn ratio':>8s} {'K ratio':>7s}"
          f" {'sv ratio':>8s} {'hopper Pa':>9s} {'yield':>6s}")
    for r in results:
        print(f"  {r.label + ' ' + r.level:22s} {r.cells:6d} {'yes' if r.converged else 'NO':>5s}"
              f" {r.iterations:6d} {r.wall_s:7.2f} {r.solver_s:8.2f} {r.sn_max:9.1f}"
              f" {r.sn_ratio:8.4f} {r.k_ratio:7.4f} {r.sv_ratio:8.4f} {r.hopper_max:9.1f}"
              f" {r.yielded:6d}")


def _materials(root: Path) -> dict[str, Path | None]:
    out: dict[str, Path | None] = {"example": None}
    base = load_material(EXAMPLE)
    for label, change in VARIANTS.items():
        path = root / f"material-{label.replace(' ', '')}.json"
        path.write_text(json.dumps(material_to_json(derive_material(base, **change)), indent=2))
        out[label] = path
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--levels", default="coarse,medium,fine")
    parser.add_argument("--variants", default="medium,fine",
                        help="levels for phi_i 20, 40 and the cohesionless material ('' none)")
    parser.add_argument("--discharge", default="medium", help="level of the discharge ('' none)")
    parser.add_argument("--keep", type=Path)
    args = parser.parse_args()
    solver_binary("bulkStressFoam")  # 'make solver' first
    root = args.keep or Path(tempfile.mkdtemp(prefix="bench-filling-"))
    root.mkdir(parents=True, exist_ok=True)
    materials = _materials(root)
    runs = [("example", level) for level in filter(None, args.levels.split(","))]
    runs += [(label, level) for level in filter(None, args.variants.split(","))
             for label in VARIANTS]
    results: dict[tuple[str, str], Result] = {}
    for label, level in runs:
        case = root / f"filling-{label.replace(' ', '')}-{level}"
        with contextlib.redirect_stdout(io.StringIO()):  # run's and report's own lines
            results[label, level] = filled(label, level, case, materials[label])
    timing = None
    if args.discharge:
        with contextlib.redirect_stdout(io.StringIO()):
            timing = discharge(args.discharge, root / f"discharge-{args.discharge}")

    print("foam-bulk filling (bulkStressFoam, make-case/run/report), the paper silo: sn ratio "
          "= shaft's largest wall sigma_n / Janssen's (K = lambda, mu = 0.40), K ratio = "
          "lateral pressure ratio / lambda, sv ratio = largest section-mean sigma_v / "
          "Janssen's")
    print_table(list(results.values()))
    for label in ["example", *VARIANTS]:
        for a, b in (("coarse", "medium"), ("medium", "fine")):
            if (label, a) in results and (label, b) in results:
                near = profile_change(results[label, a], results[label, b])
                far = profile_change(results[label, a], results[label, b], SWITCH_ZONE)
                print(f"  {label}: shaft wall sigma_n, {a} against {b}: largest difference "
                      f"{near:.2%} of the {b} largest from 0.05 m above the transition, "
                      f"{far:.2%} above the switch zone (D/4 above it)")
    if timing is not None:
        total, stage, iters = timing
        mine = results.get(("example", args.discharge))
        print(f"  discharge on {args.discharge}: foam-bulk run {total:.2f} s (simpleFoam on this "
              f"mesh {stage:.2f} s, {iters} iterations)")
        if mine is not None:
            print(f"  filled {args.discharge} over discharge {args.discharge}, wall time of "
                  f"foam-bulk run: {mine.wall_s / total:.3f} (solver stages: "
                  f"{mine.solver_s / stage:.3f})")
    if not args.keep:
        shutil.rmtree(root, ignore_errors=True)


if __name__ == "__main__":
    main()
