"""A friction wall (bulkFrictionWall) in the powder-and-air silo ([solver] name =
"interFoam"): the wall's Coulomb law acts on the powder's effective pressure
p' = p - rho_air gh - p_ambient, as the plug-in's yield stress does (docs/two-phase.md).

The flat-bottomed silo 0.4 m wide and high of tests/test_two_phase_silo.py, the fitted
cohesionless sand (tests/sand_material.py), tan(phi_w) = 0.4 and the feeder outlet, run for
0.05 s: the shaft slides on the wall above about z = 0.1 m and sticks near the bottom.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from foamlib import FoamFieldFile, FoamFile
from sand_material import fit_sand

from foam_bulk.cli import main
from foam_bulk.post.loads import wall_face_stresses
from foam_bulk.post.reader import read_fields

MU = 0.4
SCENE = f"""
[material]
file = "material.json"

[silo]
diameter = 0.4
height = 0.4
hopper_half_angle_deg = 90.0
outlet_diameter = 0.1

[wall]
type = "friction"
friction_angle_deg = {math.degrees(math.atan(MU))!r}

[solver]
name = "interFoam"
end_time = 0.05
"""
#: the atmosphere's pressure of the lifted case [Pa]: p holds it, p' must not
P_AMBIENT = 1.0e5
#: the lifted case's air [kg/m3]: rho_air gh is 1-2 % of p' on the sliding faces
AIR_DENSITY = 12.0


@pytest.fixture(scope="module")
def sand(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("two-phase-friction")
    fit_sand(d)
    (d / "scene.toml").write_text(SCENE)
    return d


def _make(sand: Path, name: str, *extra: str) -> Path:
    case = sand / name
    assert main(["make-case", str(sand / "scene.toml"), "-o", str(case), "-q", *extra]) == 0
    return case


def _lift(case: Path, p_ambient: float) -> None:
    """The atmosphere at p_ambient: p_rgh's start and top, the plug-in's pAmbient."""
    p_rgh = FoamFile(case / "0" / "p_rgh")
    p_rgh["internalField"] = p_ambient
    p_rgh["boundaryField", "top", "p0"] = p_ambient
    p_rgh["boundaryField", "top", "value"] = p_ambient
    tp = FoamFile(case / "constant" / "transportProperties")
    tp["powder", "DruckerPragerCapCoeffs", "pAmbient"] = p_ambient


@pytest.mark.openfoam
def test_the_wall_slides_on_the_effective_pressure(sand: Path) -> None:
    """The atmosphere at 1e5 Pa and air of 12 kg/m3: on the sliding faces the wall's
    traction is mu p' within 0.1 % (measured 1.3e-5, 8.4e-4 on the top face), p' = p -
    rho_air gh - p_ambient; mu (p - p_ambient) is 1-2 % above it (rho_air gh), mu p more
    than 10 times; a sticking face carries at most mu p' (measured 0.04 to 0.995 of it)."""
    case = _make(sand, "lifted", "--set", f"air.density={AIR_DENSITY}")
    _lift(case, P_AMBIENT)
    assert main(["run", str(case), "-q"]) in (0, 1)  # a transient run to its end
    run = json.loads((case / "run.json").read_text())
    assert math.isclose(run["last_time"], 0.05, rel_tol=1e-6), run
    rho_b = float(FoamFile(case / "constant/transportProperties")["powder", "rho"])  # type: ignore[arg-type]

    fields = read_fields(case, run["last_time"])
    wall = fields.wall_arrays  # p: (p - rho_air gh)/rho_powder, the report's
    centres, normals, _sn, _tau = wall_face_stresses(wall, rho_b)
    u_w = FoamFieldFile(case / f"{run['last_time']:g}" / "U")["boundaryField", "wall"]
    traction = rho_b * np.linalg.norm(np.asarray(u_w["traction"], dtype=float), axis=1)
    p_eff = rho_b * wall.p - P_AMBIENT
    assert wall.U is not None
    side = np.abs(normals[:, 2]) < 0.99
    sliding = side & (np.linalg.norm(wall.U, axis=1) > 10 * float(u_w["uSlip"]))
    assert 5 <= sliding.sum() < side.sum()  # the upper shaft slides, its foot sticks

    np.testing.assert_allclose(traction[sliding], MU * p_eff[sliding], rtol=1e-3)
    air = AIR_DENSITY * 9.81 * (0.4 - centres[:, 2])  # rho_air gh, gh = |g| (hRef - z)
    without_air = traction[sliding] / (MU * (p_eff[sliding] + air[sliding]))
    assert np.all(without_air < 1 - 5e-3)
    assert np.all(traction[sliding] < MU * (p_eff[sliding] + P_AMBIENT) / 10)
    sticking = side & ~sliding
    assert np.all(traction[sticking] <= MU * p_eff[sticking] * (1 + 1e-3))


@pytest.mark.openfoam
def test_the_wall_loads_are_the_single_phase_ones(sand: Path) -> None:
    """normal_stress = "total" (the wall's sigma_n is the report's, p - 2 nu D_nn): on the
    shaft's sliding faces the report's tau_w is mu sigma_n within 5 % (measured 0.977 to
    1.036 with air, 0.954 to 1.037 without), and the largest wall loads are pimpleFoam's
    without air within 5 % (measured 0.7 % normal, 1.8 % shear)."""
    loads = {}
    for solver in ("interFoam", "pimpleFoam"):
        case = _make(sand, f"total-{solver}", "--set", f"solver.name={solver}",
                     "--set", "wall.normal_stress=total")
        assert main(["run", str(case), "-q"]) in (0, 1)
        assert main(["report", str(case), "-q", "--no-render"]) == 0
        rep = json.loads((case / "report/report.json").read_text())
        wall = rep["profiles"]["wall"]
        part, slide = np.asarray(wall["part"]), np.asarray(wall["slide_ratio"], dtype=float)
        sliding = (part == "shaft") & (slide > 0.2)
        assert sliding.sum() >= 4
        sn = np.asarray(wall["normal_stress_Pa"], dtype=float)[sliding]
        tau = np.asarray(wall["shear_stress_Pa"], dtype=float)[sliding]
        np.testing.assert_allclose(tau, MU * sn, rtol=0.05)
        loads[solver] = (rep["max_wall_normal_stress_Pa"], rep["max_wall_shear_stress_Pa"])
    for two, one in zip(loads["interFoam"], loads["pimpleFoam"], strict=True):
        assert two == pytest.approx(one, rel=0.05)


HOPPER_DISCHARGE = """
[material]
file = "material.json"
particle_size = 0.001

[silo]
diameter = 0.1
height = 0.35
hopper_half_angle_deg = 20
outlet_diameter = 0.025

[wall]
type = "friction"
friction_angle_deg = 20

[outlet]
type = "free"

[model]
rheology = "muI"

[solver]
name = "interFoam"
end_time = 0.1
"""


@pytest.mark.openfoam
def test_a_friction_wall_survives_the_powder_unloading_at_the_outlet(sand: Path) -> None:
    """A 20 deg hopper of 0.1 m with a 25 d free outlet, filled to 3.5 D_s (408 cells,
    about 20 s): where the powder unloads at the outlet's rim a wall face's viscosity falls
    by orders in one step. The under-relaxed traction over the new viscosity once put that
    face at 4e9 m/s and the run ended at 0.076 s in a floating-point exception; the wall's
    bounded traction keeps every face's tangential speed at most its cell's, and the
    discharge runs on to its end time."""
    (sand / "hopper.toml").write_text(HOPPER_DISCHARGE)
    case = sand / "hopper"
    assert main(["make-case", str(sand / "hopper.toml"), "-o", str(case), "-q"]) == 0
    assert main(["run", str(case), "-q"]) == 0
    run = json.loads((case / "run.json").read_text())
    assert run["status"] == "discharged" and math.isclose(run["last_time"], 0.1, rel_tol=1e-6)
    u = FoamFieldFile(case / f"{run['last_time']:g}" / "U")
    face = np.linalg.norm(np.asarray(u["boundaryField", "wall", "value"], dtype=float), axis=1)
    cells = np.linalg.norm(np.asarray(u.internal_field, dtype=float), axis=1)
    assert face.max() <= cells.max()
    assert main(["report", str(case), "-q", "--no-render"]) == 0
    rep = json.loads((case / "report/report.json").read_text())
    assert rep["mass_discharged_fraction"] > 0.005  # 0.8 % measured
    # a 20 deg cone is steeper than a flat bottom's stagnant zone: Rose and Tanaka's factor
    bev = rep["beverloo"]
    assert bev["hopper_factor"] == pytest.approx(math.tan(math.radians(20.0)) ** -0.35)
    assert bev["hopper_mass_flow_rate_kg_s"] == pytest.approx(
        bev["hopper_factor"] * rep["beverloo_mass_flow_rate_kg_s"], rel=1e-12)
