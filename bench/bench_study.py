"""Benchmark: the cost of a silo run against its cells, MPI speed-up, and the fit's cost.

Three measurements, each printed as ratios measured in this script, on this machine:

1. **Cost against cells.** The scene (default the paper silo, cases/paper-silo) on the
   coarse, medium and fine mesh levels and one finer level (64 cells across: about 4x the
   fine mesh), each run to convergence by ``foam-bulk study``'s machinery (make-case, run,
   report as library calls) with a wall-time bound per run: iterations, solver wall time,
   time per cell per iteration (the solver stage of run.json over cells x iterations), and
   each against the coarse mesh.
2. **MPI speed-up.** The same fixed number of SIMPLE iterations on the fine mesh (or
   ``--mpi-mesh``), serial and ``mpirun -np 2``: the time per iteration after start-up
   (ExecutionTime of the solver's log, iteration 10 to the last), its ratio, and the whole
   run's (decomposePar and reconstructPar included).
3. **Fit with bootstrap.** 10 yield loci of a cohesive powder (the forward model of
   foam_bulk.model.material, 1 % noise) and its lambda-meter test: the time of one
   ``fit_material`` (best of repeats) and of a bootstrap of B resamplings of the loci (each
   a full fit), their ratio, and the bootstrap's 95 % intervals beside the fit's own
   (classical/HC3 regression intervals, fit.CI_METHOD).

Run: ``.venv/bin/python bench/bench_study.py`` (about 10-15 minutes on 2 cores with the
finer level; ``--quick`` for coarse and medium only and a short fit, about a minute).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent

from foam_bulk.case.scene import load_scene  # noqa: E402
from foam_bulk.case.writer import write_case  # noqa: E402
from foam_bulk.errors import FitError, RunError  # noqa: E402
from foam_bulk.fitting.fit import fit_material  # noqa: E402
from foam_bulk.fitting.lab_data import (  # noqa: E402
    ShearData,
    compaction_csv_text,
    parse_compaction_csv,
    parse_shear_csv,
    shear_csv_text,
)
from foam_bulk.model.drucker_prager import tan_phi_beta_of_phi_i  # noqa: E402
from foam_bulk.model.synthetic import (  # noqa: E402
    p_e_for_preshear,
    synthesise_lambda_test,
    synthesise_loci,
)
from foam_bulk.run.runner import run_case  # noqa: E402
from foam_bulk.study import Axis, RunOptions, machine_info, run_matrix  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_plugin import seconds_per_iteration  # noqa: E402


def solver_seconds(run: dict[str, object]) -> float:
    stages = run.get("stages", [])
    assert isinstance(stages, list)
    return sum(float(s["wall_time_s"]) for s in stages
               if s["name"] not in ("blockMesh", "checkMesh", "decomposePar", "reconstructPar"))


# --------------------------------------------------------------------------- 1. cells


def cost_against_cells(scene: Path, root: Path, radial: list[int], max_time: float) -> None:
    import json

    axis = Axis("mesh.cells_radial", tuple(radial), "bench")
    study = run_matrix(scene, root / "cells", [axis], options=RunOptions(max_time=max_time))
    print(f"bench-study: cost against cells ({scene}, each run to convergence or "
          f"{max_time:g} s)")
    print(f"  {'cells across':>12s} {'cells':>7s} {'status':>10s} {'iterations':>10s} "
          f"{'solver s':>9s} {'us/cell/it':>10s} {'cells x':>8s} {'its x':>6s} "
          f"{'time x':>7s} {'per cell-it x':>13s}")
    base: tuple[int, int, float, float] | None = None
    for r in study.results:
        run = json.loads((r.case_dir / "run.json").read_text())
        cells, its = r.cells or 0, int(run["iterations"])
        t = solver_seconds(run)
        log = (r.case_dir / f"log.{run['solver']}").read_text()
        per = seconds_per_iteration(log) / max(cells, 1) if its > 12 else t / max(cells * its, 1)
        if base is None:
            base = (cells, its, t, per)
        c0, i0, t0, p0 = base
        print(f"  {r.spec.get('mesh.cells_radial'):>12d} {cells:>7d} {r.status:>10s} {its:>10d} "
              f"{t:>9.1f} {1e6 * per:>10.2f} {cells / c0:>8.2f} {its / i0:>6.2f} "
              f"{t / t0:>7.1f} {per / p0:>13.2f}")
    done = [r for r in study.results if r.status == "converged"]
    left = [str(r.spec.get("mesh.cells_radial")) for r in study.results
            if r.status != "converged"]
    print("  iterations against cells: exponent "
          + _exponent([float(r.cells or 0) for r in done], [float(r.iterations or 0) for r in done])
          + f" over the {len(done)} converged levels (the target: at most 0.5)"
          + (f"; not converged: {', '.join(left)} across (its iterations are a lower bound)"
             if left else ""))


def _exponent(x: list[float], y: list[float]) -> str:
    ok = [(a, b) for a, b in zip(x, y, strict=True) if a > 0 and b > 0]
    if len(ok) < 2:
        return "n/a"
    lx, ly = np.log([a for a, _ in ok]), np.log([b for _, b in ok])
    return f"{float(np.polyfit(lx, ly, 1)[0]):.2f}"


# --------------------------------------------------------------------------- 2. MPI


def mpi_speedup(scene: Path, root: Path, radial: int, iterations: int) -> None:
    import json

    times: dict[int, tuple[float, float]] = {}
    cells = 0
    for n in (1, 2):
        over = {"mesh.cells_radial": (radial, "bench"),
                "solver.iterations": (iterations, "bench"),
                "solver.tolerance": (1e-12, "bench: a fixed number of iterations"),
                "solver.processors": (n, "bench")}
        sc = load_scene(scene, over)
        cells = sc.mesh.total
        case = write_case(sc, root / f"mpi-{n}").case
        try:
            run_case(case, np=n)
        except RunError as exc:
            print(f"  np {n}: {str(exc).splitlines()[0]}")
            return
        run = json.loads((case / "run.json").read_text())
        per = seconds_per_iteration((case / f"log.{run['solver']}").read_text())
        times[n] = (per, float(run["wall_time_s"]))
    (s1, w1), (s2, w2) = times[1], times[2]
    print(f"bench-study: MPI speed-up, {cells} cells ({radial} across), {iterations} iterations")
    print(f"  np 1: {1e3 * s1:.2f} ms/iteration, run {w1:.1f} s")
    print(f"  np 2: {1e3 * s2:.2f} ms/iteration, run {w2:.1f} s (decomposePar, reconstructPar "
          "included)")
    print(f"bench-study: speed-up with 2 processes = {s1 / s2:.2f} per iteration, "
          f"{w1 / w2:.2f} for the whole run")


# --------------------------------------------------------------------------- 3. fit


def ten_loci(seed: int = 7) -> tuple[str, str]:
    """Shear and lambda-meter CSV texts: 10 loci, 1 % noise on tau, 0.3 kg/m3 on rho_b."""
    rng = np.random.default_rng(seed)
    tpb = tan_phi_beta_of_phi_i(math.radians(30.0))
    d0, md, rho_b0, gamma, rho_s, p0 = 300.0, 0.2, 480.0, 0.0143, 1400.0, 1000.0
    sigma_pre = np.geomspace(1000.0, 32000.0, 10)
    p_e = [p_e_for_preshear(s, tpb, d0, md) for s in sigma_pre]
    loci = synthesise_loci(p_e, tan_phi_beta=tpb, d0=d0, md=md, rho_b0=rho_b0, Gamma=gamma,
                           rho_s=rho_s, p0=p0)
    noisy = []
    for lo in loci:
        shear = tuple((s, t * (1 + 0.01 * rng.standard_normal())) for s, t in lo.shear)
        noisy.append(dataclasses.replace(
            lo, shear=shear, tau_pre=lo.tau_pre * (1 + 0.01 * rng.standard_normal()),
            rho_b=lo.rho_b + 0.3 * rng.standard_normal()))
    steps = synthesise_lambda_test(np.geomspace(2000.0, 50000.0, 8).tolist(), lambda_=0.5,
                                   rho_b_lambda=477.0, rho_s=rho_s, Gamma=gamma, p0=p0)
    return shear_csv_text(noisy), compaction_csv_text(steps)


def fit_bootstrap(resamples: int, repeats: int) -> None:
    shear_text, lam_text = ten_loci()
    shear = parse_shear_csv(shear_text, "<10 loci>")
    lam = parse_compaction_csv(lam_text, "<lambda>")
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        res = fit_material(shear, lam, rho_s=1400.0)
        best = min(best, time.perf_counter() - t0)
    rng = np.random.default_rng(11)
    keys = ("tan_phi_beta", "d0", "md", "Gamma", "R0")
    samples: dict[str, list[float]] = {k: [] for k in keys}
    failed = 0
    t0 = time.perf_counter()
    n = len(shear.loci)
    for _ in range(resamples):
        pick = rng.integers(0, n, n)
        data = ShearData(shear.source, tuple(shear.loci[i] for i in pick))
        try:
            m = fit_material(data, lam, rho_s=1400.0).material
        except FitError:
            failed += 1
            continue
        for k in keys:
            samples[k].append(getattr(m.drucker_prager, k))
    boot = time.perf_counter() - t0
    print(f"bench-study: fit of {n} yield loci and a lambda-meter test: {1e3 * best:.2f} ms "
          f"(best of {repeats})")
    print(f"  bootstrap of {resamples} resamplings of the loci: {boot:.2f} s "
          f"({failed} refused by the fit), {boot / best:.0f} x one fit")
    ci = res.material.fit_quality["ci95"]
    print(f"  {'parameter':>12s} {'value':>10s} {'fit 95% CI (' + 'classical/HC3)':>30s} "
          f"{'bootstrap 95% CI':>24s} {'width ratio':>11s}")
    for k in keys:
        v = getattr(res.material.drucker_prager, k)
        lo, hi = np.percentile(samples[k], [2.5, 97.5]) if samples[k] else (math.nan, math.nan)
        c = ci.get(k)
        width = (c[1] - c[0]) if c else math.nan
        ctext = f"[{c[0]:.4g}, {c[1]:.4g}]" if c else "n/a"
        print(f"  {k:>12s} {v:>10.4g} {ctext:>30s} {f'[{lo:.4g}, {hi:.4g}]':>24s} "
              f"{(hi - lo) / width if width else math.nan:>11.2f}")
    print(f"bench-study: bootstrap ({resamples}) / one fit = {boot / best:.0f}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scene", type=Path, default=ROOT / "cases/paper-silo/scene.toml")
    parser.add_argument("--quick", action="store_true",
                        help="coarse and medium only, a short MPI run, 50 resamplings")
    parser.add_argument("--max-time", type=float, default=900.0,
                        help="wall-time bound of each run of the cell series [s]")
    parser.add_argument("--mpi-mesh", type=int, default=32, metavar="CELLS_ACROSS",
                        help="cells across the shaft of the MPI case (default 32: the fine mesh)")
    parser.add_argument("--mpi-iterations", type=int, default=300)
    parser.add_argument("--resamples", type=int, default=500)
    parser.add_argument("--keep", type=Path, metavar="DIR", help="keep the cases in DIR")
    args = parser.parse_args(argv)
    m = machine_info()
    print(f"bench-study: {m['cpu']}, {m['cores']} cores, {m['platform']}")
    radial = [8, 16] if args.quick else [8, 16, 32, 64]
    with tempfile.TemporaryDirectory(prefix="bench-study-") as tmp:
        root = args.keep.resolve() if args.keep else Path(tmp)
        root.mkdir(parents=True, exist_ok=True)
        cost_against_cells(args.scene, root, radial, args.max_time)
        mpi_speedup(args.scene, root, 16 if args.quick else args.mpi_mesh,
                    60 if args.quick else args.mpi_iterations)
    fit_bootstrap(50 if args.quick else args.resamples, 5 if args.quick else 20)
    return 0


if __name__ == "__main__":
    sys.exit(main())
