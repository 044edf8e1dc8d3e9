"""A free-flowing material: fit writes it without a cap, make-case runs it where no cap is
needed and refuses it, saying why, where one is.

The data are a synthetic cohesionless sand (phi_i 32 deg, d0 = md = 0) from the forward
model: its lambda-meter needs 1.2 times the steady-state pressure for the same density
(lambda 0.47, Jaky's 1 - sin phi_i), so every compaction point lies above the cone and no
cap (eq 13) passes through it.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
from foamlib import FoamFile
from test_fit_plots import _assert_real_png as assert_real_png

from foam_bulk.cli import main
from foam_bulk.errors import FitError
from foam_bulk.fitting.lab_data import compaction_csv_text, shear_csv_text
from foam_bulk.model.drucker_prager import tan_phi_beta_of_phi_i
from foam_bulk.model.material import load_material, material_from_json, material_to_json
from foam_bulk.model.synthetic import synthesise_lambda_test, synthesise_loci

SAND = {"rho_b0": 1550.0, "Gamma": 0.004, "rho_s": 2650.0, "p0": 1000.0}
TAN_PHI_BETA = tan_phi_beta_of_phi_i(math.radians(32.0))
LAMBDA = 0.47
#: p_lambda = K p_e at the same density (eq 10 against eq 5)
K = 1.2
RHO_B_LAMBDA = SAND["rho_b0"] - SAND["rho_s"] * SAND["Gamma"] * math.log(K)

SCENE = """
[material]
file = "material.json"

[silo]
diameter = 1.0
height = 7.0
hopper_half_angle_deg = 20.0
outlet_diameter = 0.3

[solver]
iterations = 30
mesh_sequence = false
"""


@pytest.fixture(scope="module")
def sand(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The sand's lab data fitted by ``foam-bulk fit``: the folder with material.json."""
    d = tmp_path_factory.mktemp("sand")
    loci = synthesise_loci([2000.0, 4000.0, 8000.0, 16000.0], tan_phi_beta=TAN_PHI_BETA,
                           d0=0.0, md=0.0, **SAND)
    steps = synthesise_lambda_test([3000.0, 6000.0, 12000.0, 24000.0, 48000.0],
                                   lambda_=LAMBDA, rho_b_lambda=RHO_B_LAMBDA,
                                   rho_s=SAND["rho_s"], Gamma=SAND["Gamma"], p0=SAND["p0"])
    (d / "shear.csv").write_text(shear_csv_text(loci))
    (d / "lambda.csv").write_text(compaction_csv_text(steps))
    rc = main(["fit", str(d / "shear.csv"), "--compaction", str(d / "lambda.csv"),
               "--rho-s", "2650", "-o", str(d / "material.json"), "--plots", str(d / "plots")])
    assert rc == 0
    (d / "scene.toml").write_text(SCENE)
    return d


def test_fit_writes_the_cone_without_a_cap(sand: Path) -> None:
    raw = json.loads((sand / "material.json").read_text())
    assert raw["schema"] == "foam-bulk/material/1"
    dp = raw["drucker_prager"]
    assert dp["R0"] is None and dp["GammaR"] is None
    assert [lo["R"] for lo in raw["loci"]] == [None] * 4
    why = raw["cap_undetermined"]
    assert why.startswith("no cap (eq 13) passes through the compaction point of loci '1' "
                          "(q_lambda = 1967 Pa >= 1755 Pa), '2' (q_lambda = 3934 Pa >= 3511 Pa)")
    assert "as for a free-flowing material" in why
    assert raw["warnings"][-1].endswith(why)
    assert raw["fit_quality"]["ci95"]["R0"] is None and raw["fit_quality"]["r_squared"]["R"] is None
    # the rest of the model is fitted exactly from noise-free data
    assert dp["tan_phi_beta"] == pytest.approx(TAN_PHI_BETA, rel=1e-9)
    assert dp["d0"] == pytest.approx(0.0, abs=1e-6) and dp["md"] == pytest.approx(0.0, abs=1e-9)
    assert dp["rho_b0"] == pytest.approx(SAND["rho_b0"], rel=1e-9)
    assert dp["Gamma"] == pytest.approx(SAND["Gamma"], rel=1e-9)
    assert raw["compaction"]["lambda"] == pytest.approx(LAMBDA, rel=1e-9)
    assert raw["compaction"]["rho_b_lambda"] == pytest.approx(RHO_B_LAMBDA, rel=1e-9)
    # the compaction points: p_lambda = K p_e, q_lambda = 3 p (1 - l)/(1 + 2 l) (eq 14)
    for lo in raw["loci"]:
        assert lo["p_lambda"] == pytest.approx(K * lo["p_e"], rel=1e-9)
        assert lo["q_lambda"] > lo["p_e"] * TAN_PHI_BETA
    assert sorted(p.name for p in (sand / "plots").iterdir()) == [
        "flow_function.png", "hardening.png", "q_p.png", "yield_loci.png"]
    for png in (sand / "plots").iterdir():
        assert_real_png(png)


def test_material_without_a_cap_reads_back(sand: Path) -> None:
    mat = load_material(sand / "material.json")
    assert not mat.has_cap and mat.cap_undetermined is not None
    assert material_from_json(material_to_json(mat)) == mat
    with pytest.raises(FitError, match="the material has no cap: no cap"):
        mat.R(1000.0)
    # the cone alone (eq 3) at every p, also beyond p_e
    assert float(mat.q0(5000.0, 1000.0)) == pytest.approx(5000.0 * TAN_PHI_BETA, rel=1e-6)


@pytest.mark.parametrize(("edit", "needle"), [
    (lambda m: m.pop("cap_undetermined"),
     "key 'drucker_prager.R0' is null; expected the cap parameter R0, or null with the key "
     "'cap_undetermined' saying why the cap is not determined"),
    (lambda m: m["drucker_prager"].update(R0=0.2),
     "key 'drucker_prager.R0': 0.2 with 'cap_undetermined' given; expected null"),
    (lambda m: m.update(cap_undetermined=""), "key 'cap_undetermined': ''; expected a sentence"),
], ids=["null-without-reason", "reason-with-R0", "empty-reason"])
def test_a_cap_is_null_only_with_its_reason(sand: Path, edit: object, needle: str) -> None:
    raw = json.loads((sand / "material.json").read_text())
    assert callable(edit)
    edit(raw)
    with pytest.raises(FitError) as err:
        material_from_json(raw, "m.json")
    assert str(err.value).startswith("m.json: ") and needle in str(err.value)


def test_make_case_runs_it_where_no_cap_is_needed(sand: Path) -> None:
    for name, extra in [("critical", []), ("cap-off", ["--set", "model.state=history",
                                                       "--set", "model.cap=false"])]:
        case = sand / name
        assert main(["make-case", str(sand / "scene.toml"), "-o", str(case), "-q", *extra]) == 0
        coeffs = FoamFile(case / "constant/transportProperties")["DruckerPragerCapCoeffs"]
        assert coeffs["cap"] is False
        assert "R0" not in coeffs and "GammaR" not in coeffs
        assert "// R0, GammaR (eq 7): none, the material has no cap" in (
            case / "constant/transportProperties").read_text()
        record = json.loads((case / "scene.json").read_text())
        assert record["material"]["cap_undetermined"].startswith("no cap (eq 13)")
        assert record["material"]["drucker_prager"]["R0"] is None
        assert record["model_active"]["cap"]["active"] is False


@pytest.mark.parametrize(("extra", "why"), [
    (["--set", "model.state=history"], "auto: state history: p_e is the largest p"),
    (["--set", "model.state=density", "--set", "model.cap=true"],
     "cap = true, command line --set"),
], ids=["history", "density-cap-true"])
def test_make_case_refuses_it_where_the_cap_acts(
    sand: Path, capsys: pytest.CaptureFixture[str], extra: list[str], why: str
) -> None:
    case = sand / "refused"
    assert main(["make-case", str(sand / "scene.toml"), "-o", str(case), *extra]) == 2
    first, hint = capsys.readouterr().err.strip().splitlines()
    assert first.startswith(f"foam-bulk make-case: error: scene.toml: [model] cap is on ({why}")
    assert ") but the material has no cap (fit could not determine it: no cap (eq 13) passes " \
        "through the compaction point of loci '1'" in first
    assert hint == '  the cone alone runs with [model] state = "critical", or cap = false'
    assert not case.exists()


@pytest.mark.openfoam
def test_the_sand_runs(sand: Path) -> None:
    """The plug-in takes the coefficients without R0 and GammaR (cap off) and solves."""
    from foam_bulk.run.runner import run_case

    case = sand / "run"
    assert main(["make-case", str(sand / "scene.toml"), "-o", str(case), "-q"]) == 0
    result = run_case(case)
    assert result.status in ("finished", "converged"), result.reason
    assert result.iterations == 30
    log = (case / "log.simpleFoam").read_text()
    assert "FOAM FATAL" not in log
    assert (case / "30" / "U").is_file()


@pytest.mark.openfoam
def test_the_filling_case_needs_no_cap(sand: Path) -> None:
    """The silo at rest has no cap: the fitted sand fills it (make-case, run, report)."""
    case = sand / "filled"
    assert main(["make-case", str(sand / "scene.toml"), "-o", str(case), "-q", "--load-case",
                 "filling", "--iterations", "8000", "--set", "wall.type=friction",
                 "--set", "wall.friction_angle_deg=20.0"]) == 0
    record = json.loads((case / "scene.json").read_text())
    assert record["model_active"]["cap"]["active"] is False
    assert record["material"]["drucker_prager"]["R0"] is None
    assert main(["run", str(case), "-q"]) == 0
    assert main(["report", str(case), "--no-render"]) == 0
    report = json.loads((case / "report" / "report.json").read_text())
    assert report["converged"] and report["janssen_filling_K"] == pytest.approx(LAMBDA)
    assert abs(report["shaft_lateral_pressure_ratio"] / LAMBDA - 1) < 0.10
    assert abs(report["max_shaft_wall_normal_stress_Pa"]
               / report["janssen_filling_max_wall_normal_stress_Pa"] - 1) < 0.05
