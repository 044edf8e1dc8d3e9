"""The load case filling without OpenFOAM: make-case writes a bulkStressFoam case from the
scene, its bulk density is eq 10 at Janssen's mean stress with K = lambda, bad input is one
line, and the run's log parser reads the solver's own residuals and stops.

The example powder (cases/example-powder/material.json) in the paper silo with the scene's
friction wall (tan 21.8 deg).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import pytest
from foamlib import FoamFile
from scenes import EXAMPLE, PAPER

from foam_bulk.case.scene import load_scene
from foam_bulk.cli import main
from foam_bulk.model.drucker_prager import tan_phi_beta_of_phi_i
from foam_bulk.model.janssen import GRAVITY
from foam_bulk.openfoam import FILLING_JUDGED_FIELDS
from foam_bulk.run.log import LogState

MU = math.tan(math.radians(21.8))


def _material() -> dict[str, Any]:
    return dict(json.loads(EXAMPLE.read_text()))


def _filling(tmp_path: Path, *extra: str, name: str = "fill") -> tuple[int, Path]:
    case = tmp_path / name
    rc = main(["make-case", str(PAPER), "--load-case", "filling", "-o", str(case), "-q",
               *extra])
    return rc, case


def _compaction_density(material: dict[str, Any], mu: float, a_u: float, h_s: float) -> float:
    """The fixed point of eq 10 at Janssen's mean vertical stress, K = lambda, worked here
    from the closed form (independent of foam_bulk.model.janssen)."""
    lam = material["compaction"]["lambda"]
    rho_l = material["compaction"]["rho_b_lambda"]
    rs_g = material["rho_s"] * material["drucker_prager"]["Gamma"]
    p0, k = material["p0"], lam * mu
    rho = rho_l
    for _ in range(200):
        x = k * h_s / a_u
        mean = rho * GRAVITY * a_u / k * (1 - (1 - math.exp(-x)) / x)
        rho = rho_l + rs_g * math.log((1 + 2 * lam) * mean / 3 / p0)
    return rho


def test_filling_case_is_a_bulk_stress_foam_case(tmp_path: Path) -> None:
    rc, case = _filling(tmp_path)
    assert rc == 0
    control = FoamFile(case / "system" / "controlDict")
    assert control["application"] == "bulkStressFoam"
    assert "libs" not in control and "functions" not in control
    assert control["endTime"] == 8000 and control["startFrom"] == "startTime"
    wall = FoamFile(case / "0" / "D")["boundaryField", "wall"]
    assert wall["type"] == "bulkCoulombWallDisplacement"
    assert wall["mu"] == pytest.approx(MU, rel=1e-12) and wall["adhesion"] == 0
    assert FoamFile(case / "0" / "D")["boundaryField", "outlet", "type"] == "fixedValue"
    assert FoamFile(case / "0" / "D")["boundaryField", "front", "type"] == "wedge"
    assert not (case / "0" / "U").exists() and not (case / "constant" / "transportProperties"
                                                     ).exists()
    props = FoamFile(case / "constant" / "bulkStressProperties")
    m = _material()
    dp = m["drucker_prager"]
    assert props["lambda"] == pytest.approx(m["compaction"]["lambda"], rel=1e-12)
    assert props["rhoBLambda"] == pytest.approx(m["compaction"]["rho_b_lambda"], rel=1e-12)
    for ours, theirs in (("tanPhiBeta", "tan_phi_beta"), ("d0", "d0"), ("md", "md"),
                         ("Gamma", "Gamma"), ("rhoB0", "rho_b0")):
        assert props[ours] == pytest.approx(dp[theirs], rel=1e-12)
    sol = FoamFile(case / "system" / "fvSolution")
    assert sol["bulkStress", "tolerance"] == pytest.approx(1e-5)
    assert "bulkStressFoam" in (case / "Allrun").read_text()
    assert (case / "system" / "blockMeshDict").read_text() == (
        tmp_path / "dis" / "system" / "blockMeshDict").read_text() if main(
        ["make-case", str(PAPER), "-o", str(tmp_path / "dis"), "-q"]) == 0 else False


def test_bulk_density_is_eq_10_at_janssens_mean_stress(tmp_path: Path) -> None:
    rc, case = _filling(tmp_path)
    assert rc == 0
    scene = json.loads((case / "scene.json").read_text())
    h_s = scene["geometry"]["shaft_height_m"]
    expected = _compaction_density(_material(), MU, 0.25, h_s)
    rho = scene["values"]["material"]["bulk_density"]
    assert rho["value"] == pytest.approx(expected, rel=1e-5)
    assert rho["source"].startswith("derived: eq 10 at Janssen's mean vertical stress")
    assert FoamFile(case / "constant" / "bulkStressProperties")["rhoB"] == rho["value"]
    assert scene["load_case"] == "filling"
    assert scene["janssen"]["K"] == pytest.approx(_material()["compaction"]["lambda"])
    active = scene["model_active"]
    assert [k for k, v in active.items() if v["active"]] == [
        "elasticity", "stiffness", "cone", "cohesion_hardening", "wall_friction"]
    assert "eq 9" in active["elasticity"]["why"] and "eq 10" in active["stiffness"]["why"]
    assert not active["cap"]["active"] and not active["plastic_viscosity"]["active"]
    # the viscous model's keys are not the filling case's: out of scene.json, noted
    assert "model" not in scene["values"] and "outlet" not in scene["values"]
    assert any(n.startswith("[model] state, cap, eta") for n in scene["notes"])
    assert scene["values"]["solver"]["name"]["value"] == "bulkStressFoam"


@pytest.mark.parametrize(("extra", "needle"), [
    (["NOSLIP"],
     'noslip.toml: [wall] type = "noSlip": the filling case needs a friction wall: expected '
     'type = "friction" with friction_angle_deg'),
    (["--set", "wall.type=noSlip"],
     'command line --set: wall.type = "noSlip": the filling case needs a friction wall'),
    (["--material", "NOLAMBDA"],
     "no compaction (lambda): the filling case needs the lambda-meter's lambda and "
     "rho_b_lambda (eqs 9, 10): expected a material fitted with 'foam-bulk fit ... "
     "--compaction LAMBDA.csv'"),
], ids=["noSlip", "noSlip-set", "no-lambda"])
def test_bad_filling_scene_is_one_line_and_writes_nothing(
        tmp_path: Path, capsys: pytest.CaptureFixture[str], extra: list[str], needle: str
) -> None:
    raw = _material()
    raw.pop("compaction")
    (tmp_path / "nolambda.json").write_text(json.dumps(raw))
    extra = [str(tmp_path / "nolambda.json") if e == "NOLAMBDA" else e for e in extra]
    if extra == ["NOSLIP"]:
        scene = tmp_path / "noslip.toml"
        scene.write_text(f'[material]\nfile = "{EXAMPLE}"\n[silo]\ndiameter = 1.0\n'
                         "height = 7.0\nhopper_half_angle_deg = 20.0\noutlet_diameter = 0.3\n"
                         '[wall]\ntype = "noSlip"\n[load]\ncase = "filling"\n')
        case = tmp_path / "fill"
        rc = main(["make-case", str(scene), "-o", str(case), "-q"])
    else:
        rc, case = _filling(tmp_path, *extra)
    err = capsys.readouterr().err
    assert rc == 2
    assert needle in err
    assert len(err.strip().splitlines()) == 1
    assert not case.exists() and not any(p.name.startswith(".fill") for p in tmp_path.iterdir())


def test_existing_case_is_not_overwritten(tmp_path: Path,
                                          capsys: pytest.CaptureFixture[str]) -> None:
    rc, case = _filling(tmp_path)
    assert rc == 0
    before = (case / "scene.json").read_text()
    rc, _case = _filling(tmp_path, "--iterations", "10")
    assert rc == 2 and "exists; make-case never overwrites a case" in capsys.readouterr().err
    assert (case / "scene.json").read_text() == before


@pytest.mark.parametrize("phi_i_deg", [None, 20.0], ids=["example-phi_i", "phi_i-20"])
def test_a_cohesionless_material_without_a_cap_makes_a_filling_case(
        tmp_path: Path, phi_i_deg: float | None) -> None:
    raw = _material()
    raw["drucker_prager"].update(d0=0.0, md=0.0, R0=None, GammaR=None)
    if phi_i_deg is not None:
        raw["drucker_prager"]["tan_phi_beta"] = tan_phi_beta_of_phi_i(math.radians(phi_i_deg))
    raw["cap_undetermined"] = "no cap (eq 13) passes through the compaction points"
    (tmp_path / "sand.json").write_text(json.dumps(raw))
    rc, case = _filling(tmp_path, "--material", str(tmp_path / "sand.json"))
    assert rc == 0
    props = FoamFile(case / "constant" / "bulkStressProperties")
    assert props["d0"] == 0 and props["md"] == 0
    scene = json.loads((case / "scene.json").read_text())
    assert not scene["model_active"]["cohesion_hardening"]["active"]
    # confined without cohesion the cone allows K >= (3 - t)/(3 + 2 t): 0.466 below lambda
    # (0.499) for the example's t = 0.83 (phi_i 30 deg), 0.581 above it for phi_i 20 deg,
    # where the cone, not lambda, sets K: the scene says so
    outside = [n for n in scene["notes"] if "lies outside the cone (eq 3)" in n]
    assert len(outside) == (0 if phi_i_deg is None else 1)
    if phi_i_deg is not None:
        assert "holds the lateral ratio at 0.581" in outside[0]


def test_initial_state_needs_state_history_and_a_filling_case(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    rc, fill = _filling(tmp_path)
    assert rc == 0
    out = tmp_path / "dis"
    rc = main(["make-case", str(PAPER), "-o", str(out), "-q", "--initial-state", str(fill)])
    assert rc == 2 and 'expected state = "history"' in capsys.readouterr().err
    rc = main(["make-case", str(PAPER), "-o", str(out), "-q", "--set", "model.state=history",
               "--initial-state", str(PAPER.parent)])
    assert rc == 2 and "no readable scene.json" in capsys.readouterr().err
    rc = main(["make-case", str(PAPER), "-o", str(out), "-q", "--set", "model.state=history",
               "--set", "silo.height=8.0", "--initial-state", str(fill)])
    assert rc == 2 and "its [silo] height = 7.0, this scene's 8.0" in capsys.readouterr().err
    assert not out.exists()
    rc = main(["make-case", str(PAPER), "-o", str(out), "-q", "--set", "model.state=history",
               "--initial-state", str(fill)])
    assert rc == 0
    pe = FoamFile(out / "0" / "pe")
    assert pe["boundaryField", "top", "type"] == "inletOutlet"
    assert pe["boundaryField", "front", "type"] == "wedge"
    scene = json.loads((out / "scene.json").read_text())
    assert scene["values"]["load"]["initial_state"]["value"] == str(fill.resolve())
    assert scene["load_case"] == "discharge"


def test_filling_scene_resolves_its_janssen(tmp_path: Path) -> None:
    scene_file = tmp_path / "s.toml"
    scene_file.write_text(PAPER.read_text().replace(
        'file = "../example-powder/material.json"', f'file = "{EXAMPLE}"')
        + '\n[load]\ncase = "filling"\n')
    scene = load_scene(scene_file)
    assert scene.filling is not None and scene.load_case == "filling"
    lam = _material()["compaction"]["lambda"]
    assert scene.filling.K == pytest.approx(lam)
    # Janssen, K = lambda: sigma_max = rho g A/(K mu U) (1 - exp(-K mu U h/A)), sigma_n = K s
    a_u, h_s = 0.25, scene.silo.shaft_height
    s_max = scene.rho_b * GRAVITY * a_u / (lam * MU) * (1 - math.exp(-lam * MU * h_s / a_u))
    assert scene.filling.janssen.sigma_max == pytest.approx(s_max, rel=1e-12)
    assert scene.filling.max_wall_normal_stress == pytest.approx(lam * s_max, rel=1e-12)


def _feed(state: LogState, lines: list[str]) -> None:
    for line in lines:
        state.feed(line + "\n")


def test_the_log_parser_reads_the_solvers_residuals_and_its_stop() -> None:
    def iteration(t: int, eq: float, pl: float) -> list[str]:
        return [f"Time = {t}", "",
                "DICPCG:  Solving for Dx, Initial residual = 0.5, Final residual = 0.01, "
                "No Iterations 3",
                f"Equilibrium residual = {eq} (load step 1 of 1, gravity x 1, sweep 1, "
                f"iteration {t})",
                f"Plastic correction: yielded cells = 4, residual = {pl}",
                "Coulomb wall faces sticking = 0, max |D| = 0.1 m, max p = 8000 Pa"]

    state = LogState(judged=FILLING_JUDGED_FIELDS, record=True)
    _feed(state, iteration(1, 1.0, 0.1) + iteration(2, 1e-6, 2e-6))
    assert not state.converged(1e-5)  # below the tolerance, but the solver has not stopped
    _feed(state, ["", "bulkStressFoam: converged in 2 iterations (1 load steps), max p = 8 Pa"])
    state.finish()
    assert state.converged(1e-5) and not state.solver_not_converged
    assert state.last_complete["equilibrium"] == 1e-6 and state.last_complete["plastic"] == 2e-6
    assert state.yielded_cells == 4 and state.rows[0][1]["Dx"] == 0.5
    other = LogState(judged=FILLING_JUDGED_FIELDS)
    _feed(other, [*iteration(1, 0.1, 0.1),
                  "bulkStressFoam: not converged at time 1 (endTime): load step 1 of 1"])
    assert other.solver_not_converged and not other.converged(1e-5)


def test_run_without_the_solver_says_make_solver(
        tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    rc, case = _filling(tmp_path)
    assert rc == 0
    (tmp_path / "empty").mkdir()
    monkeypatch.setenv("FOAM_BULK_BIN", str(tmp_path / "empty"))
    assert main(["run", str(case), "-q"]) == 2  # before any process starts (conftest)
    err = capsys.readouterr().err
    assert "bulkStressFoam: foam-bulk's solver bulkStressFoam is not built" in err
    assert "run 'make solver'" in err
    assert not (case / "run.json").exists() and not (case / "log.blockMesh").exists()
