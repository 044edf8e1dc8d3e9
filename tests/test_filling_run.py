"""The filled silo end to end: make-case --load-case filling, foam-bulk run, foam-bulk report.

The paper silo (cases/paper-silo/scene.toml) on make-case's coarse mesh (480 cells), the
example powder, the scene's friction wall (tan 21.8 deg). Janssen with K = lambda on that
wall (A/U = D/4, the shaft's height below the free surface) is the closed form the filled
shaft must follow: its largest wall normal stress K sigma_v within 5 %, the lateral
pressure ratio within 10 % of lambda (docs/filling.md; on the coarse mesh 1.007 and 0.997
of them).
"""

from __future__ import annotations

import json
import math
import subprocess
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from foamlib import FoamFieldFile
from pngs import assert_real_png
from scenes import EXAMPLE, PAPER

from foam_bulk.cli import main
from foam_bulk.model.janssen import GRAVITY

pytestmark = pytest.mark.openfoam

MU = math.tan(math.radians(21.8))


def _json(path: Path) -> dict[str, Any]:
    return dict(json.loads(path.read_text()))


@pytest.fixture(scope="module")
def filled(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The filled paper silo, made, run and reported by foam-bulk."""
    case = tmp_path_factory.mktemp("filling") / "silo"
    assert main(["make-case", str(PAPER), "--load-case", "filling", "-o", str(case), "-q"]) == 0
    assert main(["run", str(case), "-q"]) == 0
    assert main(["report", str(case)]) == 0
    return case


def test_run_judges_the_solvers_own_residuals(filled: Path) -> None:
    run = _json(filled / "run.json")
    assert run["converged"] and run["status"] == "converged"
    assert run["solver"] == "bulkStressFoam"
    assert run["judged_fields"] == ["equilibrium", "plastic"]
    assert run["final_residuals"]["equilibrium"] < 1e-5
    assert run["final_residuals"]["plastic"] < 1e-5
    assert "the bed is at rest" in run["reason"]
    assert [s["name"] for s in run["stages"]] == ["blockMesh", "checkMesh", "bulkStressFoam"]
    log = (filled / "log.bulkStressFoam").read_text()
    assert f"bulkStressFoam: converged in {run['iterations']} iterations" in log


def test_filled_shaft_follows_janssen_with_k_lambda(filled: Path) -> None:
    report = _json(filled / "report" / "report.json")
    scene = _json(filled / "scene.json")
    lam = scene["material"]["compaction"]["lambda"]
    rho = scene["values"]["material"]["bulk_density"]["value"]
    h_s = scene["geometry"]["shaft_height_m"]
    # Janssen with K = lambda at the transition, worked here
    janssen = rho * GRAVITY * 0.25 / (lam * MU) * (1 - math.exp(-lam * MU * h_s / 0.25))
    assert report["load_case"] == "filling"
    assert report["janssen_filling_K"] == pytest.approx(lam)
    assert report["janssen_filling_max_wall_normal_stress_Pa"] == pytest.approx(lam * janssen,
                                                                                 rel=1e-9)
    sn = report["max_shaft_wall_normal_stress_Pa"]
    assert abs(sn / (lam * janssen) - 1) < 0.05
    assert abs(report["shaft_lateral_pressure_ratio"] / lam - 1) < 0.10
    # the profiles behind them: the wall condition's own sigmaN, shaft faces only
    wall = report["profiles"]["wall"]
    last = filled / str(int(_json(filled / "run.json")["last_time"]))
    d = FoamFieldFile(last / "D")
    assert max(wall["normal_stress_Pa"]) == pytest.approx(
        float(np.max(d.boundary_field["wall"]["sigmaN"])), rel=1e-6)
    shaft = [s for s, part in zip(wall["normal_stress_Pa"], wall["part"], strict=True)
             if part == "shaft"]
    assert max(shaft) == pytest.approx(sn)
    # the section-mean vertical stress follows Janssen too (largest within 5 %)
    assert abs(report["ratio_to_janssen"] - 1) < 0.05
    assert report["janssen_model_consistent_max_vertical_stress_Pa"] == pytest.approx(janssen)


def test_report_has_the_hopper_filling_loads_and_the_en1991_k(filled: Path) -> None:
    report = _json(filled / "report" / "report.json")
    lam = report["janssen_filling_K"]
    en = report["en1991"]
    assert en["K_m"] == pytest.approx(1.1 * lam) and "Annex C" in en["sources"]["K_m"]
    hop = report["en1991_hopper"]
    model = hop["model"]
    assert hop["p_vf_Pa"] == pytest.approx(en["at_transition"]["p_vf_Pa"])
    assert hop["F_f"] > 0 and model["F_f"] > 0
    assert model["K"] == pytest.approx(lam) and model["mu_h"] == pytest.approx(MU)
    wall = report["profiles"]["wall"]
    parts = np.array(wall["part"])
    p_nf = np.array([math.nan if v is None else v for v in wall["en1991_p_nf_Pa"]])
    assert np.isnan(p_nf[parts == "shaft"]).all() and (p_nf[parts == "hopper"] > 0).all()
    own = np.array([math.nan if v is None else v for v in wall["hopper_en1991_model_p_nf_Pa"]])
    assert np.isnan(own[parts == "shaft"]).all() and (own[parts == "hopper"] > 0).all()
    assert report["outlet"] == "closed" and report["mass_flow_rate_kg_s"] is None
    names = sorted(p.name for p in (filled / "report").glob("*.png"))
    assert names == ["residuals.png", "vertical_stress.png", "wall_stress.png"]
    for name in names:
        assert_real_png(filled / "report" / name)
    md = (filled / "report" / "report.md").read_text()
    assert "filling (at rest)" in md and "EN 1991-4 section 6, filling" in md


def test_a_run_that_does_not_reach_rest_says_so(tmp_path: Path,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    case = tmp_path / "short"
    assert main(["make-case", str(PAPER), "--load-case", "filling", "-o", str(case), "-q",
                 "--iterations", "30"]) == 0
    assert main(["run", str(case), "-q"]) == 1
    run = _json(case / "run.json")
    assert run["status"] == "finished" and not run["converged"]
    assert "the bed did not reach rest by the end time 30" in run["reason"]
    assert "equilibrium" in run["reason"] and run["final_residuals"]["equilibrium"] > 1e-5
    assert (case / "30" / "sigma").is_file()  # the last iteration is written
    capsys.readouterr()
    assert main(["report", str(case), "--no-render"]) == 0
    report = _json(case / "report" / "report.json")
    assert not report["converged"] and report["verdict"][0].startswith("NOT at rest")


def test_parallel_run_matches_serial(filled: Path, tmp_path: Path) -> None:
    case = tmp_path / "np2"
    assert main(["make-case", str(PAPER), "--load-case", "filling", "-o", str(case), "-q"]) == 0
    assert main(["run", str(case), "-q", "--np", "2"]) == 0
    run = _json(case / "run.json")
    assert run["np"] == 2 and "reconstructPar" in [s["name"] for s in run["stages"]]
    serial = _json(filled / "report" / "report.json")["profiles"]
    assert main(["report", str(case), "--no-render"]) == 0
    parallel = _json(case / "report" / "report.json")["profiles"]
    for part, key in (("wall", "normal_stress_Pa"), ("section", "vertical_stress_Pa")):
        a, b = np.array(serial[part][key]), np.array(parallel[part][key])
        assert np.abs(a - b).max() < 1e-3 * np.abs(a).max()


def test_compare_with_the_discharge(filled: Path, tmp_path: Path) -> None:
    discharge = tmp_path / "discharge"
    assert main(["make-case", str(PAPER), "-o", str(discharge), "-q"]) == 0
    assert main(["run", str(discharge), "-q"]) == 0
    out = tmp_path / "compared"
    assert main(["report", str(filled), "--compare", str(discharge), "-o", str(out)]) == 0
    c = _json(out / "report.json")["discharge_to_filling_ratio"]
    assert c["C_h"] == 1.15
    assert Path(c["filling_case"]) == filled.resolve()
    ratio = np.array([math.nan if v is None else v for v in c["ratio"]])
    f, d = np.array(c["filling_normal_stress_Pa"]), np.array(c["discharge_normal_stress_Pa"])
    ok = f > 0
    assert np.allclose(ratio[ok], d[ok] / f[ok])
    assert c["largest"] >= 1.0 and math.isfinite(c["of_largest"])
    for name in ("compare_wall_stress.png", "compare_vertical_stress.png"):
        assert_real_png(out / name)
    # two cases of one load case are refused
    assert main(["report", str(filled), "--compare", str(filled), "-o", str(out)]) == 2


def test_discharge_starts_from_the_filled_state(filled: Path, tmp_path: Path,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    case = tmp_path / "history"
    assert main(["make-case", str(PAPER), "-o", str(case), "-q", "--set", "model.state=history",
                 "--initial-state", str(filled), "--iterations", "20"]) == 0
    assert main(["run", str(case), "-q"]) == 1  # 20 iterations: not converged, but run
    run = _json(case / "run.json")
    assert "mapFields.initial_state" in [s["name"] for s in run["stages"]]
    last = filled / str(int(_json(filled / "run.json")["last_time"]))
    p = np.asarray(FoamFieldFile(last / "p").internal_field, dtype=float)
    pe = np.asarray(FoamFieldFile(case / "0" / "pe").internal_field, dtype=float)
    assert np.abs(pe - p).max() < 1e-6 * p.max()  # the same mesh: mapped one to one
    assert FoamFieldFile(case / "0" / "pe").boundary_field["top"]["type"] == "inletOutlet"
    assert (case / "0.orig" / "pe").is_file()  # the case's own start, for --clean
    # a filling case that has not reached rest is no start
    short = tmp_path / "short"
    assert main(["make-case", str(PAPER), "--load-case", "filling", "-o", str(short), "-q",
                 "--iterations", "5"]) == 0
    other = tmp_path / "other"
    assert main(["make-case", str(PAPER), "-o", str(other), "-q", "--set", "model.state=history",
                 "--initial-state", str(short)]) == 0
    capsys.readouterr()
    assert main(["run", str(other), "-q"]) == 2
    assert "the filling case has no converged state (run.json status: not run)" in (
        capsys.readouterr().err)
    assert not (other / "log.blockMesh").exists()  # refused before anything ran


def test_export_of_the_filled_silo(filled: Path, tmp_path: Path) -> None:
    out = tmp_path / "filled.vtu"
    assert main(["export", str(filled), "-o", str(out)]) == 0
    from foam_bulk.post.export import read_export

    mesh = read_export(out)
    assert "sigma_zz_Pa" in mesh.cell_data and "sigmaEq" in mesh.cell_data
    wall = read_export(out.with_name("filled-wall.vtu"))
    assert {"sigma_n_Pa", "tau_w_Pa"} <= set(wall.cell_data)


#: a flat-bottomed slot silo (plane: front and back empty, the axis a symmetry plane; the
#: bottom beside the outlet is wall too), filled
SLOT = """
[material]
file = "{material}"

[silo]
shape = "plane"
diameter = 2.0
height = 5.0
hopper_half_angle_deg = 90.0
outlet_diameter = 0.4

[wall]
type = "friction"
friction_angle_deg = 21.8

[load]
case = "filling"
"""


def test_slot_silo_by_allrun_without_python(tmp_path: Path) -> None:
    (tmp_path / "slot.toml").write_text(SLOT.format(material=EXAMPLE))
    case = tmp_path / "slot"
    assert main(["make-case", str(tmp_path / "slot.toml"), "-o", str(case), "-q"]) == 0
    env = {"PATH": "/usr/bin:/bin", "HOME": str(tmp_path)}  # no venv, no WM_PROJECT_DIR
    proc = subprocess.run(["./Allrun"], cwd=case, env=env, capture_output=True, text=True,
                          check=False)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "bulkStressFoam: converged in" in (case / "log.bulkStressFoam").read_text()
    assert main(["report", str(case), "--no-render"]) == 0  # judged from the log
    report = _json(case / "report" / "report.json")
    assert report["run_record"] == "log" and report["converged"]
    lam = report["janssen_filling_K"]
    assert abs(report["shaft_lateral_pressure_ratio"] / lam - 1) < 0.10
    # a slot's Janssen has A/U = B/2 (two walls); the wall stress follows it
    assert abs(report["max_shaft_wall_normal_stress_Pa"]
               / report["janssen_filling_max_wall_normal_stress_Pa"] - 1) < 0.10
