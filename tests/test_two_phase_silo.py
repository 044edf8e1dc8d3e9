"""Powder and air ([solver] name = "interFoam"): make-case writes the VOF case (the plug-in
as the powder phase's viscosity, Newtonian air, the atmosphere at the top, gh = 0 there),
run judges p_rgh and catches a blow-up, report reads the effective pressure.

The silo is the fitted cohesionless sand (tests/sand_material.py) in a flat-bottomed silo
0.4 m wide and high; interFoam on a hopper's mesh is refused (the packaged solver's
fvc::reconstruct is wrong there: docs/numerics/2026-12-18-interfoam-hopper.md).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
from foamlib import FoamFile
from sand_material import fit_sand

from foam_bulk.cli import main

SCENE = """
[material]
file = "material.json"

[silo]
diameter = 0.4
height = 0.4
hopper_half_angle_deg = 90.0
outlet_diameter = 0.1

[wall]
type = "noSlip"

[solver]
name = "interFoam"
end_time = 0.05
"""


@pytest.fixture(scope="module")
def sand(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("two-phase")
    fit_sand(d)
    (d / "scene.toml").write_text(SCENE)
    return d


def _make(sand: Path, name: str, *extra: str) -> Path:
    case = sand / name
    assert main(["make-case", str(sand / "scene.toml"), "-o", str(case), "-q", *extra]) == 0
    return case


def test_the_case_is_powder_and_air(sand: Path) -> None:
    case = _make(sand, "written", "--set", "air.viscosity=2e-5")
    tp = FoamFile(case / "constant/transportProperties")
    record = json.loads((case / "scene.json").read_text())
    rho_b = record["values"]["material"]["bulk_density"]["value"]
    assert tp["phases"] == ["powder", "air"]
    assert tp["powder", "transportModel"] == "DruckerPragerCap"
    assert tp["powder", "rho"] == pytest.approx(rho_b)
    assert "rhoB" not in tp["powder", "DruckerPragerCapCoeffs"]  # the phase's rho is rhoB
    assert tp["air", "transportModel"] == "Newtonian"
    assert tp["air", "rho"] == pytest.approx(1.2)
    assert tp["air", "nu"] == pytest.approx(2e-5 / 1.2, rel=1e-12)
    assert FoamFile(case / "constant/hRef")["value"] == pytest.approx(0.4)
    alpha = FoamFile(case / "0/alpha.powder")
    assert alpha["internalField"] == 1.0
    assert alpha["boundaryField", "top", "type"] == "inletOutlet"
    assert FoamFile(case / "0/p_rgh")["boundaryField", "top", "type"] == "totalPressure"
    control = FoamFile(case / "system/controlDict")
    assert control["application"] == "interFoam"
    assert control["adjustTimeStep"] is True
    assert "converged" not in control["functions"]
    pimple = FoamFile(case / "system/fvSolution")["PIMPLE"]
    assert pimple["nOuterCorrectors"] == 100
    assert pimple["residualControl"]["p_rgh"]["tolerance"] == 1e-5
    values = record["values"]
    assert values["air"]["density"] == {"value": 1.2, "unit": "kg/m3", "source": "default"}
    assert values["air"]["viscosity"]["source"] == "command line --set"
    assert values["solver"]["p_relax"]["value"] == 0.3
    assert values["solver"]["p_relax"]["source"].startswith("interFoam default")
    assert values["solver"]["mesh_sequence"]["value"] is False
    assert not (case / "0/p").exists()


def test_one_phase_has_no_air(sand: Path) -> None:
    case = _make(sand, "one-phase", "--set", "solver.name=simpleFoam", "--set",
                 "solver.iterations=10", "--set", "air.density=2")
    record = json.loads((case / "scene.json").read_text())
    assert "air" not in record["values"]
    assert any(n.startswith("[air] density is not used") for n in record["notes"])
    assert "phases" not in FoamFile(case / "constant/transportProperties")


@pytest.mark.parametrize(("extra", "needle"), [
    (["--set", "silo.hopper_half_angle_deg=30"],
     "hopper_half_angle_deg = 30 with [solver] name = \"interFoam\": expected 90"),
    (["--set", "air.density=-1"], "air.density"),
], ids=["hopper", "negative-air"])
def test_refused(sand: Path, capsys: pytest.CaptureFixture[str], extra: list[str],
                 needle: str) -> None:
    case = sand / "refused"
    assert main(["make-case", str(sand / "scene.toml"), "-o", str(case), *extra]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) <= 2 and needle in err
    assert not case.exists()


@pytest.mark.openfoam
def test_run_and_report(sand: Path) -> None:
    """A feeder silo for 0.05 s: run.json names interFoam and p_rgh; the report's vertical
    stress is the powder's weight on Janssen's scale (p - rho_air gh over rhoB, not p)."""
    case = _make(sand, "run")
    assert main(["run", str(case), "-q"]) == 1  # a transient run to its end: not converged
    run = json.loads((case / "run.json").read_text())
    assert run["solver"] == "interFoam" and run["status"] == "finished"
    assert run["judged_fields"] == ["p_rgh", "Ux", "Uz"]
    assert math.isclose(run["last_time"], 0.05, rel_tol=1e-6)
    assert main(["report", str(case), "-q"]) == 0
    rep = json.loads((case / "report/report.json").read_text())
    rho_b = rep["bulk_density_kg_m3"]
    hydrostatic = rho_b * 9.81 * 0.4
    assert 0.3 * hydrostatic < rep["max_shaft_vertical_stress_Pa"] < 1.2 * hydrostatic
    assert 0.6 < rep["ratio_to_janssen"] < 1.6


@pytest.mark.openfoam
def test_a_blow_up_fails_the_run(sand: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Unrelaxed outer iterations (p_relax 1, u_relax 0.9: interFoam has no SIMPLEC) blow
    up in the first step: run says so in one line and exits 2, run.json says failed."""
    case = _make(sand, "blow-up", "--set", "solver.p_relax=1", "--set", "solver.u_relax=0.9")
    assert main(["run", str(case), "-q"]) == 2
    err = capsys.readouterr().err
    assert "interFoam: floating-point exception (NaN or overflow) at iteration 1" in err
    assert json.loads((case / "run.json").read_text())["status"] == "failed"


@pytest.mark.openfoam
def test_the_wall_loads_are_the_single_phase_ones(sand: Path) -> None:
    """The full flat silo with air above (interFoam, 0.1 s) and without (pimpleFoam, steady):
    the same plug-in, the same wall loads within 5 % (measured 0.6 % normal, 1.6 % shear):
    the air's hydrostatic pressure is kept out of the powder's stress."""
    loads = {}
    for solver in ("interFoam", "pimpleFoam"):
        case = _make(sand, f"compare-{solver}", "--set", f"solver.name={solver}",
                     "--set", "solver.end_time=0.1", "--set", "solver.mesh_sequence=false")
        assert main(["run", str(case), "-q"]) in (0, 1)
        assert main(["report", str(case), "-q", "--no-render"]) == 0
        rep = json.loads((case / "report/report.json").read_text())
        loads[solver] = (rep["max_wall_normal_stress_Pa"], rep["max_wall_shear_stress_Pa"])
    for two, one in zip(loads["interFoam"], loads["pimpleFoam"], strict=True):
        assert two == pytest.approx(one, rel=0.05)
