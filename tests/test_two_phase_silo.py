"""Powder and air ([solver] name = "interFoam"): make-case writes the VOF case (the plug-in
as the powder phase's viscosity, Newtonian air, the atmosphere at the top, gh = 0 there),
run judges p_rgh and catches a blow-up, report reads the effective pressure.

The silo is the fitted cohesionless sand (tests/sand_material.py) in a flat-bottomed silo
0.4 m wide and high, and with a 30 deg hopper: on a hopper's mesh the packaged interFoam's
fvc::reconstruct is wrong and it diverges in its first step; foam-bulk runs its own build
with the reconstruction written out, bulkInterFoam (src/bulkInterFoam, make solver;
docs/numerics/2026-12-18-interfoam-hopper.md).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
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


#: the scene with a 30 deg hopper below the shaft (128 cells at "coarse")
HOPPER = ("--set", "silo.hopper_half_angle_deg=30")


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
    # a feeder's step is the Courant one: the semi-implicit MULES with two correctors
    alpha = FoamFile(case / "system/fvSolution")["solvers", '"alpha.powder.*"']
    assert alpha["MULESCorr"] is True and alpha["nAlphaCorr"] == 2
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
    (["--set", "air.density=-1"], "air.density"),
], ids=["negative-air"])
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


def _ran(case: Path) -> str:
    """The binary run.json says the solver stage started."""
    run = json.loads((case / "run.json").read_text())
    return next(s["command"] for s in run["stages"] if s["name"] == run["solver"])


@pytest.mark.openfoam
def test_a_hopper_loads_as_single_phase(sand: Path) -> None:
    """The 30 deg hopper fed for 0.1 s with air above (foam-bulk's bulkInterFoam) and
    without (pimpleFoam, to steady): interFoam reaches its end time, and the wall loads
    agree within 6 % (measured: max normal -1.0 %, hopper mean normal -3.1 %, max shear
    +3.4 %, the same mesh and plug-in)."""
    loads = {}
    for solver in ("interFoam", "pimpleFoam"):
        case = _make(sand, f"hopper-{solver}", *HOPPER, "--set", f"solver.name={solver}",
                     "--set", "solver.end_time=0.1", "--set", "solver.mesh_sequence=false")
        assert main(["run", str(case), "-q"]) in (0, 1)
        run = json.loads((case / "run.json").read_text())
        assert run["status"] in ("finished", "discharged", "converged"), run["reason"]
        assert main(["report", str(case), "-q", "--no-render"]) == 0
        rep = json.loads((case / "report/report.json").read_text())
        loads[solver] = (rep["max_wall_normal_stress_Pa"], rep["hopper_mean_normal_stress_Pa"],
                         rep["max_wall_shear_stress_Pa"])
        if solver == "interFoam":
            assert _ran(case).endswith("/bulkInterFoam")
            assert math.isclose(run["last_time"], 0.1, rel_tol=1e-6)
    for two, one in zip(loads["interFoam"], loads["pimpleFoam"], strict=True):
        assert two == pytest.approx(one, rel=0.06)


@pytest.mark.openfoam
def test_a_hopper_discharges(sand: Path) -> None:
    """The 30 deg hopper with a free outlet (mu(I), d = 1 mm, the outlet resolved: 1,760
    cells) for 0.2 s: the powder flows out of the hopper, the report's rate history is
    positive at the end and what it carries out is the silo's loss."""
    case = _make(sand, "hopper-free", *HOPPER, "--set", "outlet.type=free", "--set",
                 "model.rheology=muI", "--set", "material.particle_size=1e-3",
                 "--set", "solver.end_time=0.2")
    assert main(["run", str(case), "-q"]) == 0
    run = json.loads((case / "run.json").read_text())
    assert run["status"] == "discharged" and math.isclose(run["last_time"], 0.2, rel_tol=1e-6)
    assert _ran(case).endswith("/bulkInterFoam")
    assert main(["report", str(case), "-q", "--no-render"]) == 0
    rep = json.loads((case / "report/report.json").read_text())
    rate = np.asarray(rep["mass_flow_rate_history"])
    assert len(rate) >= 4 and np.all(np.isfinite(rate)) and rate[-1, 1] > 0
    out = float(np.sum(rate[:, 1]) * rep["discharge_bin_s"])  # kg through the outlet
    lost = rep["mass_discharged_fraction"] * rep["fill_mass_kg"]
    assert lost > 0 and out == pytest.approx(lost, rel=0.1)  # the last bin is dropped


def test_a_missing_build_stops_before_any_process(sand: Path, tmp_path: Path,
                                                  monkeypatch: pytest.MonkeyPatch,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    """interFoam cases run foam-bulk's bulkInterFoam: without it the run stops at once,
    with the fix (make solver)."""
    case = _make(sand, "no-solver", *HOPPER)
    monkeypatch.setenv("FOAM_BULK_BIN", str(tmp_path))
    assert main(["run", str(case), "-q"]) == 2
    err = capsys.readouterr().err
    assert f"{tmp_path}/bulkInterFoam: foam-bulk's solver bulkInterFoam" in err
    assert "run 'make solver'" in err
    assert not (case / "log.blockMesh").exists()
