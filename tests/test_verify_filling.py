"""Verification of bulkStressFoam, the filling state (the bed at rest), against closed forms.

Cases: ``cases/verification/filling-column`` (an axisymmetric column, D = 1 m, H = 4 m, a
5 deg wedge, fixed base, free top, the wall a bulkCoulombWallDisplacement) and
``cases/verification/filling-silo`` (the paper silo of ``cases/paper-silo/scene.toml`` on
make-case's coarse mesh, 480 cells, closed gate). Material: the example powder
(lambda = 0.4992, rho_b = 480 kg/m3), stiffness from eq 10 unless said otherwise.

Closed forms (z the depth below the free surface, compressive stresses positive):

* confined, frictionless wall, elastic: sigma_v = rho g z, sigma_h = lambda sigma_v
  (nu = lambda/(1 + lambda), so K_o = nu/(1 - nu) = lambda);
* the same yielding on the cone (eq 3) with the radial return at fixed p:
  sigma_v - sigma_h = q0 = d0 + t p, p = (sigma_v + 2 sigma_h)/3 (t = tan(phi_beta) +
  md p_e/p), so sigma_h = max(lambda sigma_v, (sigma_v (3 - t) - 3 d0)/(3 + 2 t));
* Coulomb wall mu: Janssen with K = lambda,
  sigma_v = rho g A/(K mu U) (1 - exp(-K mu U z/A)), A/U = D/4, wall sigma_n = K sigma_v.
"""

from __future__ import annotations

import math
import shutil
import time
from pathlib import Path

import numpy as np
import pytest
from foamlib import FoamFieldFile
from ofcase import Case, copy_case

from foam_bulk.cli import main
from foam_bulk.openfoam import project_root

SOLVER = project_root() / "build" / "bin" / "bulkStressFoam"
PAPER = project_root() / "cases" / "paper-silo" / "scene.toml"
RHO = 480.0  # kg/m3
G = 9.81  # m/s2
LAMBDA = 0.4992
DIAMETER = 1.0  # m
RADIUS = DIAMETER / 2

pytestmark = pytest.mark.openfoam


def janssen(depth: np.ndarray, mu: float, k: float = LAMBDA) -> np.ndarray:
    """Janssen's vertical stress [Pa] at ``depth`` [m] below the surface, A/U = D/4."""
    a_u = DIAMETER / 4
    return RHO * G * a_u / (k * mu) * (1 - np.exp(-k * mu * depth / a_u))


def solve(case: Case) -> tuple[str, float]:
    """Mesh and run bulkStressFoam; the log and the solver's wall time [s]."""
    assert SOLVER.exists(), f"{SOLVER} missing: run 'make solver'"
    case.mesh()
    start = time.perf_counter()
    proc = case.run(str(SOLVER), log="log.bulkStressFoam")
    wall = time.perf_counter() - start
    assert proc.returncode == 0
    log = proc.stdout
    assert "bulkStressFoam: converged in" in log
    return log, wall


def geometry(case: Case) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Cell centres, cell volumes and the wall's face centres at the latest time."""
    t = case.latest_time()
    for func in ("writeCellCentres", "writeCellVolumes"):
        case.run("postProcess", "-func", func, "-time", t, log=f"log.{func}")
    centres = FoamFieldFile(case.path / t / "C")
    volumes = np.asarray(FoamFieldFile(case.path / t / "V").internal_field, dtype=float)
    wall = np.asarray(centres.boundary_field["wall"]["value"], dtype=float)
    return np.asarray(centres.internal_field, dtype=float), volumes, wall


def wall_normal_stress(case: Case) -> np.ndarray:
    """sigma_n [Pa, compressive positive] on the wall faces, as the condition wrote it."""
    d = FoamFieldFile(case.path / case.latest_time() / "D")
    return np.asarray(d.boundary_field["wall"]["sigmaN"], dtype=float)


def layer_means(centres: np.ndarray, volumes: np.ndarray, value: np.ndarray) -> dict[float, float]:
    """Volume-weighted mean of ``value`` over each horizontal layer of cells."""
    z = np.round(centres[:, 2], 6)
    return {float(h): float(np.sum(value[z == h] * volumes[z == h]) / np.sum(volumes[z == h]))
            for h in np.unique(z)}


def column(tmp_path: Path, nr: int = 10, nz: int = 40, height: float = 4.0) -> Case:
    case = copy_case("filling-column", tmp_path)
    case.set("system/blockMeshDict", ("nr",), nr)
    case.set("system/blockMeshDict", ("nz",), nz)
    case.set("system/blockMeshDict", ("H",), height)
    return case


@pytest.mark.parametrize("stiffness", ["compaction", "uniform"])
def test_confined_column_is_geostatic_with_lateral_ratio_lambda(
    tmp_path: Path, stiffness: str
) -> None:
    case = column(tmp_path)
    case.set("constant/bulkStressProperties", ("stiffness",), stiffness)
    case.set("constant/bulkStressProperties", ("E",), 2e5)
    solve(case)
    centres, _, _ = geometry(case)
    sigma = -case.field("sigma")  # compressive positive
    depth = 4.0 - centres[:, 2]
    sv, sh, s_hoop = sigma[:, 5], sigma[:, 0], sigma[:, 3]
    exact = RHO * G * depth

    # The top cell with the eq 10 stiffness: E grows from its floor at the surface within
    # the cell, and the cell-centred strain of the Gauss gradient averages that of the
    # traction-free face (0) with the one below; it is within 1 % of the base stress.
    top = depth < 0.1 if stiffness == "compaction" else np.zeros_like(depth, dtype=bool)
    assert np.all(np.abs(sv - exact)[~top] < 0.01 * exact[~top])
    assert np.all(np.abs(sv - exact) < 0.01 * RHO * G * 4.0)
    assert np.all(np.abs(sh / sv - LAMBDA) < 0.01 * LAMBDA)
    assert np.all(np.abs(s_hoop / sv - LAMBDA) < 0.01 * LAMBDA)
    assert np.all(case.field("yielded") == 0)  # the K_o state lies inside the cone
    d = case.field("D")
    assert np.abs(d[:, 0]).max() < 1e-4 * np.abs(d[:, 2]).max()  # no radial displacement


@pytest.mark.parametrize("d0", [0.0, 500.0], ids=["cohesionless", "cohesive"])
def test_confined_column_on_the_cone(tmp_path: Path, d0: float) -> None:
    t = 0.4  # tan(phi_beta): the K_o state (q = 0.75 p) lies outside the cone
    case = column(tmp_path)
    for key, value in (("tanPhiBeta", t), ("d0", d0), ("md", 0.0)):
        case.set("constant/bulkStressProperties", (key,), value)
    solve(case)
    centres, _, _ = geometry(case)
    sigma = -case.field("sigma")
    sv, sh = sigma[:, 5], sigma[:, 0]
    depth = 4.0 - centres[:, 2]
    below_top = depth > 0.2  # two cells: the free surface's cells (see above)

    assert np.all(np.abs(sv - RHO * G * depth)[below_top] < 0.01 * sv[below_top])
    assert np.all(np.abs(sv - RHO * G * depth) < 0.01 * RHO * G * 4.0)
    expected = np.maximum(LAMBDA * sv, (sv * (3 - t) - 3 * d0) / (3 + 2 * t))
    assert np.all(np.abs(sh - expected)[below_top] < 0.01 * sv[below_top])
    yielded = case.field("yielded")
    plastic = (sv * (3 - t) - 3 * d0) / (3 + 2 * t) > 1.02 * LAMBDA * sv
    assert np.all(yielded[plastic & below_top] == 1)
    if d0 > 0:  # the top of the cohesive column stays elastic
        assert np.any(yielded == 0)


def test_janssen_column_with_coulomb_wall(tmp_path: Path) -> None:
    mu = 0.4
    case = column(tmp_path)
    case.set("0/D", ("boundaryField", "wall", "mu"), mu)
    log, _ = solve(case)
    centres, volumes, wall = geometry(case)
    sv_mean = layer_means(centres, volumes, -case.field("sigma")[:, 5])
    sn = wall_normal_stress(case)
    zw = wall[:, 2]

    z = np.array(sorted(sv_mean))
    sv = np.array([sv_mean[h] for h in z])
    depth = 4.0 - z
    # below the top D/4: within 5 % (the elastic bed's lateral ratio at the wall is
    # below K near the free surface, so less friction); one diameter from either end: 3 %
    assert np.all(np.abs(sv / janssen(depth, mu) - 1)[depth > DIAMETER / 4] < 0.05)
    band = (z > DIAMETER) & (z < 4.0 - DIAMETER)
    assert np.all(np.abs(sv / janssen(depth, mu) - 1)[band] < 0.03)

    wband = (zw > DIAMETER) & (zw < 4.0 - DIAMETER)
    sn_janssen = LAMBDA * janssen(4.0 - zw, mu)
    assert np.all(np.abs(sn / sn_janssen - 1)[wband] < 0.03)
    # The largest wall stress away from the base corner (the rigid base holds the bed
    # back within about D/4 of it: +8 %, the same on 20 x 80 cells) within 5 % of
    # Janssen's largest.
    above_base = zw > DIAMETER / 2
    assert abs(sn[above_base].max() / (LAMBDA * janssen(np.array(4.0), mu)) - 1) < 0.05
    # the lateral ratio, wall sigma_n over the section-mean sigma_v
    ratio = [sn[np.argmin(np.abs(zw - h))] / sv_mean[h] for h in z[band]]
    assert abs(float(np.median(ratio)) / LAMBDA - 1) < 0.10
    # the wall slides (full friction) along the band
    traction = np.asarray(
        FoamFieldFile(case.path / case.latest_time() / "D").boundary_field["wall"]["traction"]
    )
    tau = np.linalg.norm(traction, axis=1)
    assert np.all(np.abs(tau / (mu * sn) - 1)[wband] < 0.01)
    sticking = [line for line in log.splitlines() if "Coulomb wall faces sticking" in line]
    assert sticking[-1].startswith("Coulomb wall faces sticking = 0,")


def test_parallel_run_matches_serial(tmp_path: Path) -> None:
    serial = column(tmp_path / "serial")
    serial.set("0/D", ("boundaryField", "wall", "mu"), 0.4)
    solve(serial)
    parallel = column(tmp_path / "parallel")
    parallel.set("0/D", ("boundaryField", "wall", "mu"), 0.4)
    parallel.mesh()
    parallel.run("decomposePar", log="log.decomposePar")
    proc = parallel.run("mpirun", "-np", "2", str(SOLVER), "-parallel", log="log.bulkStressFoam")
    assert "bulkStressFoam: converged in" in proc.stdout
    parallel.run("reconstructPar", "-latestTime", log="log.reconstructPar")

    sn_serial, sn_parallel = wall_normal_stress(serial), wall_normal_stress(parallel)
    assert np.abs(sn_parallel - sn_serial).max() < 1e-3 * sn_serial.max()
    sv_serial = -serial.field("sigma")[:, 5]
    sv_parallel = -parallel.field("sigma")[:, 5]
    assert np.abs(sv_parallel - sv_serial).max() < 1e-3 * sv_serial.max()


def paper_silo(tmp_path: Path, level: str = "coarse") -> Case:
    """The filling-silo case on make-case's mesh of the paper silo at ``level``."""
    made = tmp_path / "made"
    assert main(["make-case", str(PAPER), "-o", str(made), "--mesh", level, "-q"]) == 0
    case = copy_case("filling-silo", tmp_path)
    shutil.copy(made / "system" / "blockMeshDict", case.path / "system" / "blockMeshDict")
    return case


def test_paper_silo_shaft_follows_janssen(tmp_path: Path) -> None:
    mu = math.tan(math.radians(21.8))
    case = paper_silo(tmp_path)
    case.set("0/D", ("boundaryField", "wall", "mu"), mu)
    _, wall_time = solve(case)
    centres, volumes, wall = geometry(case)
    height = 7.0
    transition = 0.5 * (1.0 - 0.3) / math.tan(math.radians(20.0))  # hopper height [m]
    sn = wall_normal_stress(case)
    shaft = np.hypot(wall[:, 0], wall[:, 1]) > RADIUS - 1e-3
    zw = wall[:, 2]

    sn_max = sn[shaft].max()
    assert abs(sn_max / (LAMBDA * janssen(np.array(height - transition), mu)) - 1) < 0.05

    in_shaft = centres[:, 2] > transition
    sv_mean = layer_means(centres[in_shaft], volumes[in_shaft], -case.field("sigma")[in_shaft, 5])
    band = [h for h in sv_mean if transition + DIAMETER < h < height - DIAMETER]
    assert len(band) > 10
    ratio = [sn[shaft][np.argmin(np.abs(zw[shaft] - h))] / sv_mean[h] for h in band]
    assert abs(float(np.median(ratio)) / LAMBDA - 1) < 0.10
    for h in band:
        assert abs(sv_mean[h] / janssen(np.array(height - h), mu) - 1) < 0.05
    assert wall_time < 30


def test_bad_coefficient_is_one_fatal_line(tmp_path: Path) -> None:
    case = column(tmp_path, nr=2, nz=4)
    case.set("constant/bulkStressProperties", ("lambda",), 1.2)
    case.mesh()
    proc = case.run(str(SOLVER), log="log.bulkStressFoam", check=False)
    assert proc.returncode != 0
    assert "FOAM FATAL IO ERROR" in proc.stdout + proc.stderr
    assert "keyword lambda = 1.2 is out of range: expected > 0 and < 1" in proc.stdout + proc.stderr
    assert "bulkStressProperties" in proc.stdout + proc.stderr


def test_misspelt_keyword_is_refused(tmp_path: Path) -> None:
    case = column(tmp_path, nr=2, nz=4)
    case.set("constant/bulkStressProperties", ("pmin",), 5.0)
    case.mesh()
    proc = case.run(str(SOLVER), log="log.bulkStressFoam", check=False)
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0
    assert "bulkStressProperties: unknown keyword pmin: expected one of" in out
    assert "pMin" in out


def test_bad_wall_friction_names_the_keyword(tmp_path: Path) -> None:
    case = column(tmp_path, nr=2, nz=4)
    case.set("0/D", ("boundaryField", "wall", "mu"), -0.1)
    case.mesh()
    proc = case.run(str(SOLVER), log="log.bulkStressFoam", check=False)
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0
    assert "bulkCoulombWallDisplacement: keyword mu = -0.1 is out of range" in out


def test_divergence_and_no_convergence_are_reported(tmp_path: Path) -> None:
    case = column(tmp_path, nr=2, nz=8)
    case.set("system/fvSolution", ("bulkStress", "maxDisplacement"), 1e-6)
    case.mesh()
    proc = case.run(str(SOLVER), log="log.bulkStressFoam", check=False)
    assert proc.returncode != 0
    assert "FOAM FATAL ERROR" in proc.stdout + proc.stderr
    assert "diverged at iteration 1" in proc.stdout + proc.stderr

    other = column(tmp_path / "short", nr=2, nz=8)
    other.set("0/D", ("boundaryField", "wall", "mu"), 0.4)
    other.set("system/controlDict", ("endTime",), 3)
    other.mesh()
    proc = other.run(str(SOLVER), log="log.bulkStressFoam", check=False)
    assert proc.returncode == 2
    assert "bulkStressFoam: not converged at time 3 (endTime)" in proc.stdout
    assert (other.path / "3" / "sigma").exists()  # the last iteration is written
