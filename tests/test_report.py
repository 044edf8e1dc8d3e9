"""foam-bulk report and export on small finished cases, made and run here.

Two cases, each made once per session: the paper's silo at the coarse level (480 cells,
a bounded run: converged or not, the report must work), and a flat-bottomed slot silo
stopped after 30 iterations (not converged, plane flux, a bottom wall).
"""

from __future__ import annotations

import json
import math
import re
import shutil
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from foamlib import FoamFieldFile, FoamFile
from pngs import assert_real_png
from scenes import EXAMPLE, PAPER

from foam_bulk.case.scene import load_scene
from foam_bulk.case.writer import write_case
from foam_bulk.cli import main
from foam_bulk.cli.report import headline
from foam_bulk.errors import ReportError, RunError
from foam_bulk.openfoam import plugin_library
from foam_bulk.post.export import export_case, read_export
from foam_bulk.post.markdown import write_report
from foam_bulk.post.numbers import ReportNumbers
from foam_bulk.post.plots import figures
from foam_bulk.post.report import Options, build_report, read_case, save_json
from foam_bulk.post.silo_check import shaft_agreement
from foam_bulk.run.runner import results_present, run_case

SLOT = f"""
[material]
file = "{EXAMPLE}"

[silo]
shape = "plane"
diameter = 1.0
height = 3.0
hopper_half_angle_deg = 90.0
outlet_diameter = 0.3

[solver]
iterations = 30
tolerance = 1e-12
"""

#: the headline keys the issue asks for, with their units
HEADLINE = {
    "converged": bool,
    "cells": int,
    "wall_time_s": float,
    "max_shaft_vertical_stress_Pa": float,
    "janssen_model_consistent_max_vertical_stress_Pa": float,
    "ratio_to_janssen": float,
    "janssen_en1991_max_vertical_stress_Pa": float,
    "transition_wall_normal_stress_Pa": float,
    "switch_stress_peak_Pa": float,
    "mass_flow_rate_kg_s": float,
    "beverloo_mass_flow_rate_kg_s": float,
}


def _run(case: Path) -> Path:
    assert plugin_library().exists(), f"{plugin_library()} missing: run 'make plugin'"
    try:
        run_case(case, max_time=120.0)
    except RunError:
        # a run that stopped (time limit, divergence) still leaves a case to report on
        assert results_present(case), f"{case}: the run wrote nothing"
    return case


@pytest.fixture(scope="session")
def paper_case(tmp_path_factory: pytest.TempPathFactory) -> Path:
    scene = load_scene(PAPER, {"mesh.level": ("coarse", "test"),
                               "solver.iterations": (300, "test")})
    return _run(write_case(scene, tmp_path_factory.mktemp("report") / "paper").case)


@pytest.fixture(scope="session")
def slot_case(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("report-slot")
    scene = folder / "slot.toml"
    scene.write_text(SLOT)
    return _run(write_case(load_scene(scene), folder / "slot").case)


@pytest.fixture(scope="session")
def paper_report(paper_case: Path) -> dict[str, Any]:
    assert main(["report", str(paper_case), "--particle-size", "1e-3"]) == 0
    return dict(json.loads((paper_case / "report" / "report.json").read_text()))


def _copy(case: Path, dest: Path) -> Path:
    target = dest / case.name
    shutil.copytree(case, target, ignore=shutil.ignore_patterns("report"))
    return target


@pytest.mark.openfoam
def test_report_json_keys_and_units(paper_case: Path, paper_report: dict[str, Any]) -> None:
    rep = paper_report
    scene = json.loads((paper_case / "scene.json").read_text())
    run = json.loads((paper_case / "run.json").read_text())
    for key, kind in HEADLINE.items():
        assert isinstance(rep[key], kind), (key, rep[key])
    assert rep["converged"] is run["converged"] and rep["wall_time_s"] == run["wall_time_s"]
    if rep["converged"]:  # the stationarity check is for runs that did not converge
        assert rep["change_since_previous_write"] is None
    assert rep["cells"] == scene["geometry"]["cells"] == 480
    for key in rep:  # every stress in Pa, every length in m, each listed in units
        if key.endswith("_Pa"):
            assert rep["units"][key] == "Pa"
        if key.endswith("_m"):
            assert rep["units"][key] == "m"
    rho = scene["values"]["material"]["bulk_density"]["value"]
    assert rep["bulk_density_kg_m3"] == rho
    # the model-consistent Janssen value is make-case's estimate (same wall law, K = 1)
    assert rep["janssen_model_consistent_max_vertical_stress_Pa"] == pytest.approx(
        scene["janssen"]["sigma_max_Pa"], rel=1e-9)
    janssen = rep["janssen_model_consistent_max_vertical_stress_Pa"]
    assert rep["ratio_to_janssen"] == pytest.approx(rep["max_shaft_vertical_stress_Pa"] / janssen)
    weight = rho * 9.81 * rep["shaft_height_m"]  # the shaft's weight over its cross section
    assert rep["wall_carried_weight_fraction"] == pytest.approx(
        1 - rep["max_shaft_vertical_stress_Pa"] / weight)
    assert rep["janssen_wall_carried_weight_fraction"] == pytest.approx(1 - janssen / weight)
    assert 0 < rep["shaft_wall_friction_mobilised"] < 2
    # profiles: SI units, the shaft's largest section average is the headline number
    sec = rep["profiles"]["section"]
    shaft = np.array(sec["band_bottom_m"]) >= rep["transition_height_m"] - 1e-9
    assert max(np.array(sec["vertical_stress_Pa"])[shaft]) == rep["max_shaft_vertical_stress_Pa"]
    # above the switch zone (D/4 = 0.25 m): the largest there, over Janssen at its depth
    assert rep["switch_zone_top_m"] == pytest.approx(rep["transition_height_m"] + 0.25)
    clear = np.array(sec["band_bottom_m"]) >= rep["transition_height_m"] + 0.25 - 1e-9
    top = max(np.array(sec["vertical_stress_Pa"])[clear])
    assert rep["max_shaft_vertical_stress_above_switch_Pa"] == top
    assert top <= rep["max_shaft_vertical_stress_Pa"]
    z_above = rep["max_shaft_vertical_stress_above_switch_height_m"]
    assert z_above >= rep["transition_height_m"] + 0.25
    depth = rep["shaft_height_m"] + rep["transition_height_m"] - z_above
    wall_law = rep["janssen_model_consistent"]
    slope, a_u = wall_law["wall_slope"], wall_law["hydraulic_ratio_m"]
    at_depth = (rho * 9.81 * a_u - wall_law["wall_cohesion_Pa"]) / slope * (
        1 - np.exp(-slope * depth / a_u))
    assert rep["ratio_to_janssen_above_switch"] == pytest.approx(top / at_depth, rel=1e-9)
    assert np.all(np.diff(sec["height_m"]) > 0) and len(sec["height_m"]) == 60
    wall = rep["profiles"]["wall"]
    assert len(wall["height_m"]) == 60 and set(wall["part"]) == {"shaft", "hopper"}
    assert {"normal_stress_Pa", "shear_stress_Pa", "janssen_model_consistent_normal_Pa",
            "en1991_p_hf_Pa", "en1991_p_he_Pa", "en1991_p_wf_Pa", "en1991_p_we_Pa"} <= set(wall)
    assert rep["switch_stress_peak_Pa"] <= rep["max_wall_normal_stress_Pa"]
    # the switch band's mean normal stress, D/4 either side of the transition: the exact
    # integral of the piecewise-linear face profile (faces and the band's two ends)
    zw, sn = np.array(wall["height_m"]), np.array(wall["normal_stress_Pa"])
    lo, hi = rep["transition_height_m"] - 0.25, rep["transition_height_m"] + 0.25
    pts = np.concatenate([[lo], zw[(zw > lo) & (zw < hi)], [hi]])
    vals = np.interp(pts, zw, sn)
    exact = float(np.sum((vals[1:] + vals[:-1]) * np.diff(pts)) / 2 / (hi - lo))
    assert rep["switch_band_mean_normal_stress_Pa"] == pytest.approx(exact, rel=2e-3)
    assert 0 < exact < rep["switch_stress_peak_Pa"]
    assert rep["verdict"] and rep["verdict"][0].startswith(
        "Converged" if rep["converged"] else "NOT converged")
    # the verdict names the switch zone exactly when the largest value lies in it
    in_zone = rep["max_shaft_vertical_stress_height_m"] < rep["transition_height_m"] + 0.25
    assert any("lies in the switch zone" in v for v in rep["verdict"]) == in_zone


@pytest.mark.openfoam
def test_kinematic_fields_times_rho_b(paper_case: Path, paper_report: dict[str, Any]) -> None:
    """OpenFOAM's own samples of the wall (kinematic p and wallShearStress) times rho_b."""
    rep = paper_report
    rho = rep["bulk_density_kg_m3"]
    sample = paper_case / "postProcessing" / "wall" / f"{rep['time']:g}"
    p = np.loadtxt(sample / "p_wall.raw")  # x y z p
    s = np.loadtxt(sample / "wallShearStress_wall.raw")  # x y z sx sy sz
    shaft = p[:, 0] > 0.499  # the shaft's faces (normal +x); the hopper's lean inwards
    order = np.argsort(p[shaft, 2])
    normal = rho * (p[shaft, 3] - s[shaft, 3])[order]  # rho_b (p - n.s), n = +x
    shear = rho * s[shaft, 5][order]  # rho_b s.t, t = +z
    wall = rep["profiles"]["wall"]
    in_shaft = np.array(wall["part"]) == "shaft"
    np.testing.assert_allclose(np.array(wall["height_m"])[in_shaft], p[shaft, 2][order],
                               atol=1e-6)
    scale = float(np.max(np.abs(normal)))
    np.testing.assert_allclose(np.array(wall["normal_stress_Pa"])[in_shaft], normal,
                               rtol=1e-5, atol=1e-6 * scale)
    np.testing.assert_allclose(np.array(wall["shear_stress_Pa"])[in_shaft], shear,
                               rtol=1e-5, atol=1e-6 * scale)
    # the cells: the section averages of rho_b p stay within the cells' range
    t = paper_case / f"{rep['time']:g}"
    cells = rho * np.asarray(FoamFieldFile(t / "p").internal_field, dtype=float)
    sec = np.array(rep["profiles"]["section"]["pressure_Pa"])
    assert cells.min() - 1e-6 * scale <= sec.min() and sec.max() <= cells.max() + 1e-6 * scale


@pytest.mark.openfoam
def test_pngs_exist_and_are_not_blank(paper_case: Path, paper_report: dict[str, Any]) -> None:
    folder = paper_case / "report"
    for name in ("wall_stress.png", "vertical_stress.png", "residuals.png", "section.png"):
        assert_real_png(folder / name)
    md = (folder / "report.md").read_text()
    assert "## Verdict" in md and "![" in md and "section.png" in md and "wall_stress.png" in md


def _runs(mask: np.ndarray, gap: int = 3) -> list[tuple[int, int]]:
    """The runs of True in a row (first, last column), joined over gaps up to ``gap``."""
    cols = np.flatnonzero(mask)
    runs: list[tuple[int, int]] = []
    for c in cols:
        if runs and c - runs[-1][1] <= gap + 1:
            runs[-1] = (runs[-1][0], int(c))
        else:
            runs.append((int(c), int(c)))
    return runs


@pytest.mark.openfoam
def test_rendering_is_mirrored(paper_case: Path, paper_report: dict[str, Any]) -> None:
    """The stress panel's row through the shaft is the silo's section, mirrored: its
    colours read the same from either wall; it fills much of the panel."""
    img = assert_real_png(paper_case / "report" / "section.png")
    left = img[:, : img.shape[1] // 2]  # the vertical-stress panel and its colour bar
    row = left[int(0.45 * len(left))]  # through the shaft, below mid-height
    coloured = np.ptp(row, axis=1) > 0.15
    silo = _runs(coloured)[0]  # the section (the colour bar is a separate run)
    width = silo[1] - silo[0] + 1
    assert width > 0.3 * left.shape[1], (silo, left.shape)
    cells = row[silo[0]: silo[1] + 1]
    mismatch = np.abs(cells - cells[::-1]).max(axis=1)
    assert float(np.median(mismatch)) < 0.02, "the two halves differ"
    assert (mismatch < 0.05).mean() > 0.9, "the two halves differ"


@pytest.mark.openfoam
def test_en1991_material_from_the_scene(paper_case: Path, tmp_path: Path) -> None:
    case = _copy(paper_case, tmp_path)
    record = json.loads((case / "scene.json").read_text())
    record["values"]["wall"]["en1991_material"] = {"value": "cement", "unit": "", "source": "t"}
    record["values"]["wall"]["wall_class"] = {"value": "D2", "unit": "", "source": "t"}
    (case / "scene.json").write_text(json.dumps(record))
    rep = build_report(read_case(case)).as_json()
    en = rep["en1991"]
    assert (en["material"], en["wall_class"], en["K_m"], en["mu_m"]) == ("cement", "D2", 0.54, 0.46)
    assert en["load_cases"]["vertical"]["K"] == pytest.approx(0.45)
    # 6140 Pa by hand for rho_b = 488.875 kg/m3; p_vf is proportional to the unit weight
    rho = record["values"]["material"]["bulk_density"]["value"]
    expected = 6140.0 * rho / 488.875
    assert rep["janssen_en1991_max_vertical_stress_Pa"] == pytest.approx(expected, rel=2e-3)
    assert en["table_unit_weight_kN_m3"] == [13.0, 16.0]
    # the command line wins over the scene
    rep2 = build_report(read_case(case), Options(en1991_material="wheat", wall_class="D1"))
    assert rep2.numbers.en1991 is not None and rep2.numbers.en1991.mu_m == 0.24
    with pytest.raises(ReportError, match=r"^--en1991-material cemnt: .*\ndid you mean 'cement'"):
        build_report(read_case(case), Options(en1991_material="cemnt"))


@pytest.mark.openfoam
def test_friction_wall_of_the_plug_in(paper_case: Path, tmp_path: Path) -> None:
    """A case whose wall is the plug-in's Coulomb wall: tau_w = adhesion + mu sigma_n."""
    case = _copy(paper_case, tmp_path)
    with FoamFile(case / "0" / "U") as f:
        f["boundaryField", "wall"] = {"type": "bulkFrictionWall", "mu": 0.4, "adhesion": 50.0,
                                      "rhoB": 488.875, "value": [0.0, 0.0, 0.0]}
    files = write_report(case, render=False)
    rep = files.report.numbers
    law = rep.janssen_model_consistent
    assert law is not None and rep.en1991 is not None
    assert (law.wall_type, law.wall_slope, law.wall_cohesion_Pa) == ("friction", 0.4, 50)
    rho, a_u, h = rep.bulk_density_kg_m3, 0.25, rep.shaft_height_m
    expected = (rho * 9.81 * a_u - 50.0) / 0.4 * (1 - math.exp(-0.4 * h / a_u))
    assert rep.janssen_model_consistent_max_vertical_stress_Pa == pytest.approx(expected)
    assert rep.en1991.mu_m == 0.4 and "friction wall" in rep.en1991.sources["mu_m"]
    # report.md's definitions give this wall's law, not the no-slip wall's
    definitions = files.markdown.read_text().split("## Definitions", 1)[1]
    assert "friction wall (bulkFrictionWall): tau_w = adhesion + mu sigma_n, here 50 Pa + " \
        "0.400 sigma" in definitions
    assert "q0/sqrt(3)" not in definitions


@pytest.mark.openfoam
def test_not_converged_and_without_run_json(paper_case: Path, tmp_path: Path) -> None:
    case = _copy(paper_case, tmp_path)
    run = json.loads((case / "run.json").read_text())
    run.update(converged=False, status="failed", reason="diverging (made up for the test)")
    (case / "run.json").write_text(json.dumps(run))
    files = write_report(case, render=False)
    assert files.report.numbers.converged is False
    # run.json says it diverged: at its last iteration, as the reason names none
    assert files.report.numbers.diverged_at_iteration == run["iterations"]
    assert files.report.verdict[0].startswith(
        f"DIVERGED at iteration {run['iterations']} (diverging (made up for the test))")
    run.update(reason="stopped (made up for the test)")
    (case / "run.json").write_text(json.dumps(run))
    assert build_report(read_case(case)).verdict[0].startswith("NOT converged (failed: stopped")
    (case / "run.json").unlink()
    rep = build_report(read_case(case))
    assert rep.numbers.run_record == "log"
    assert any("no run.json" in note for note in rep.notes)


@pytest.mark.openfoam
def test_flat_bottomed_slot_silo(slot_case: Path) -> None:
    files = write_report(slot_case)
    rep = files.report.as_json()
    assert rep["converged"] is False and rep["iterations"] == 30
    assert rep["transition_height_m"] == 0.0
    assert rep["switch_band_mean_normal_stress_Pa"] is None  # no transition, no switch
    assert rep["mass_flow_rate_kg_s"] is None and isinstance(rep["mass_flow_rate_kg_m_s"], float)
    assert rep["beverloo_mass_flow_rate_kg_s"] is None and "slot" in rep["beverloo"]["notes"][0]
    assert len(rep["profiles"]["bottom"]["radius_m"]) > 0  # the flat bottom's wall faces
    assert all(z > 0 for z in rep["profiles"]["wall"]["height_m"])
    assert len(files.images) == 4
    # 30 iterations, a write every 3: too short to call the loads stationary
    change = rep["change_since_previous_write"]
    assert change["previous_time"] == 27 and change["steps"] == 3
    assert change["switch_band_mean_normal_stress_rel"] is None and not change["stationary"]
    assert "too few iterations between the writes" in rep["verdict"][1]


def _times_after(case: Path, t: float) -> None:
    for d in case.iterdir():
        try:
            if float(d.name) > t:
                shutil.rmtree(d)
        except ValueError:
            continue


@pytest.mark.openfoam
def test_stationary_at_a_residual_floor(paper_case: Path, tmp_path: Path) -> None:
    """A converged case run on at an unreachable tolerance: not converged by the residuals,
    but its loads no longer move, and the report says so; the changes are those of two
    reports, one of each write."""
    case = _copy(paper_case, tmp_path)
    last = json.loads((case / "run.json").read_text())["last_time"]
    # a multiple of the write interval (30); the restart disturbs p (its residual jumps to
    # 4e-3 and falls back within about 100 iterations), so compare well after it
    end = 30 * math.ceil((last + 240) / 30)
    FoamFile(case / "system/controlDict")["endTime"] = end
    assert run_case(case, resume=True, tolerance=1e-12).status == "finished"
    rep = build_report(read_case(case))
    typed = rep.numbers.change_since_previous_write
    assert typed is not None
    change = typed.as_json()
    assert change["steps"] >= 100 and change["previous_time"] == end - change["interval"]
    assert change["stationary"] and change["wall_normal_stress_rel_L2"] < 0.01
    assert rep.verdict[0].startswith("NOT converged by the residuals")
    assert "stationary (all within 1 %)" in rep.verdict[1]
    (case / "report").mkdir()
    save_json(rep, case / "report" / "report.json")
    agreement = shaft_agreement(case)  # bench-silo's "stat"
    assert agreement.stationary and not agreement.converged
    before = _copy(case, tmp_path / "before")
    _times_after(before, change["previous_time"])
    rep0 = build_report(read_case(before))
    assert rep0.numbers.time == change["previous_time"]
    for key in ("max_shaft_vertical_stress", "switch_band_mean_normal_stress"):
        assert change[f"{key}_rel"] == pytest.approx(
            getattr(rep.numbers, f"{key}_Pa") / getattr(rep0.numbers, f"{key}_Pa") - 1,
            rel=1e-9, abs=1e-12)
    sn = rep.wall_faces.normal_stress_Pa
    assert change["wall_normal_stress_rel_L2"] == pytest.approx(
        np.linalg.norm(sn - rep0.wall_faces.normal_stress_Pa) / np.linalg.norm(sn))


@pytest.mark.openfoam
def test_still_moving_from_a_cold_start(tmp_path: Path,
                                        capsys: pytest.CaptureFixture[str]) -> None:
    scene = load_scene(PAPER, {"mesh.level": ("coarse", "test"),
                               "solver.iterations": (120, "test"),
                               "solver.write_interval": (10, "test"),
                               "solver.tolerance": (1e-12, "test")})
    case = write_case(scene, tmp_path / "cold").case
    run_case(case)
    assert main(["report", str(case), "--no-render"]) == 0
    assert "still moving" in capsys.readouterr().out
    rep = json.loads((case / "report" / "report.json").read_text())
    change = rep["change_since_previous_write"]
    assert change["previous_time"] == 20 and change["steps"] == 100
    assert not change["stationary"]
    assert max(abs(change[k]) for k in change if k.endswith(("_rel", "_L2"))) > 0.01
    assert "still moving: go on with 'foam-bulk run --continue'" in rep["verdict"][1]


@pytest.mark.openfoam
def test_export_formats_and_the_wall(paper_case: Path, paper_report: dict[str, Any],
                                     tmp_path: Path) -> None:
    rho = paper_report["bulk_density_kg_m3"]
    assert main(["export", str(paper_case)]) == 0  # default: VTK XML in CASE/report
    vtu = paper_case / "report" / f"paper-{paper_report['time']:g}.vtu"
    assert b'<VTKFile type="UnstructuredGrid"' in vtu.read_bytes()[:400]
    mesh = read_export(vtu)
    assert sum(len(c.data) for c in mesh.cells) == 480
    assert {c.type for c in mesh.cells} == {"hexahedron", "wedge"}
    p = np.concatenate(mesh.cell_data["p"])
    np.testing.assert_allclose(np.concatenate(mesh.cell_data["p_Pa"]), rho * p, rtol=1e-6)
    assert np.concatenate(mesh.cell_data["U"]).shape == (480, 3)
    # the format follows the suffix: legacy VTK, XDMF with its HDF5
    legacy = export_case(paper_case, None, tmp_path / "silo.vtk")
    assert legacy.path.read_bytes().startswith(b"# vtk DataFile Version")
    xdmf = export_case(paper_case, None, tmp_path / "silo.xdmf")
    assert b"<Xdmf" in xdmf.path.read_bytes()[:400]
    assert sorted(p.name for p in xdmf.extra) == ["silo-wall.h5", "silo.h5"]
    back = read_export(xdmf.path)
    np.testing.assert_allclose(np.concatenate(back.cell_data["sigma_zz_Pa"]),
                               np.concatenate(mesh.cell_data["sigma_zz_Pa"]))
    # the wall patch: its faces with the report's sigma_n and tau_w [Pa]
    wall = read_export(legacy.wall)
    assert legacy.wall.name == "silo-wall.vtk" and legacy.wall_faces == 60
    assert set(legacy.wall_fields) == {"p", "wallShearStress", "sigma_n_Pa", "tau_w_Pa"}
    profile = paper_report["profiles"]["wall"]
    np.testing.assert_allclose(np.sort(np.concatenate(wall.cell_data["sigma_n_Pa"])),
                               np.sort(profile["normal_stress_Pa"]), rtol=1e-9)
    np.testing.assert_allclose(np.sort(np.concatenate(wall.cell_data["tau_w_Pa"])),
                               np.sort(profile["shear_stress_Pa"]), rtol=1e-9)


@pytest.mark.openfoam
def test_export_revolves_the_wedge(paper_case: Path, tmp_path: Path) -> None:
    import pyvista as pv

    wedge = export_case(paper_case, None, tmp_path / "wedge.vtu")
    full = export_case(paper_case, None, tmp_path / "full.vtu", revolve_sectors=72)
    assert (full.cells, full.wall_faces, full.sectors) == (480 * 72, 60 * 72, 72)
    one, whole = pv.read(wedge.path), pv.read(full.path)
    assert whole.volume == pytest.approx(72 * one.volume, rel=1e-6)  # 5 deg wedge, 72 x 5
    assert pv.read(full.wall).area == pytest.approx(72 * pv.read(wedge.wall).area, rel=1e-6)
    bounds = np.array(whole.bounds)  # the full circle: x and y from -R to R
    assert bounds[0] == pytest.approx(-bounds[1], rel=1e-6)
    assert bounds[2] == pytest.approx(-bounds[3], rel=1e-6)
    # velocities turn with their sector: horizontally radial, their sizes kept
    u = np.asarray(whole.cell_data["U"])
    c = np.asarray(whole.cell_centers().points)
    horizontal = np.hypot(u[:, 0], u[:, 1])
    moving = horizontal > 1e-3 * horizontal.max()
    across = np.abs(u[:, 0] * c[:, 1] - u[:, 1] * c[:, 0]) / np.hypot(c[:, 0], c[:, 1])
    assert float(np.max(across[moving] / horizontal[moving])) < 0.05
    np.testing.assert_allclose(np.sort(np.linalg.norm(u, axis=1))[::72],
                               np.sort(np.asarray(one.cell_data["U_magnitude_m_s"])),
                               rtol=1e-5, atol=1e-12)
    with pytest.raises(ReportError, match=r"--revolve 2: expected 3 to 720 sectors"):
        export_case(paper_case, None, tmp_path / "few.vtu", revolve_sectors=2)


def test_export_read_errors_are_report_errors(tmp_path: Path) -> None:
    bad = tmp_path / "bad.vtu"
    bad.write_text("<VTKFile>not really</VTKFile>")
    with pytest.raises(ReportError, match=r"bad\.vtu: meshio cannot read it"):
        read_export(bad)


@pytest.mark.openfoam
def test_the_words_say_what_each_number_is(paper_case: Path,
                                           paper_report: dict[str, Any]) -> None:
    n = ReportNumbers.from_json(paper_report)
    lines = headline(n)
    assert f"EN 1991-4 p_vf {n.janssen_en1991_max_vertical_stress_Pa / 1e3:.4g} kPa" in lines[1]
    # a feeder outlet: the rate it imposes, beside Beverloo's free-outflow capacity
    assert n.outlet == "feeder" and n.beverloo_mass_flow_rate_kg_s is not None
    flow = next(ln for ln in lines if ln.startswith("mass flow "))
    pattern = f"flow pattern: {n.flow_pattern} flow"
    assert n.flow_pattern in ("mass", "funnel") and any(ln.startswith(pattern) for ln in lines)
    assert flow == (f"mass flow {n.mass_flow_rate_kg_s:.4g} kg/s, imposed by the feeder "
                         "outlet (not a prediction); Beverloo's free-outflow capacity "
                         f"{n.beverloo_mass_flow_rate_kg_s:.4g} kg/s")
    said = " ".join(n.verdict)
    assert "the rate the feeder outlet imposes ([outlet] shaft_velocity), not a prediction" in said
    # heights above the outlet; a depth is below the fill
    z = n.max_shaft_vertical_stress_height_m
    assert f"at z = {z:.2f} m above the outlet ({7.0 - z:.2f} m below the fill)" in said
    # the switch peak with how far to trust it, the band as the design load
    scene = json.loads((paper_case / "scene.json").read_text())["values"]
    per_l = scene["model"]["length_scale"]["value"] / (0.5 / scene["mesh"]["cells_radial"]["value"])
    assert n.cells_per_length_scale == pytest.approx(per_l)
    assert f"resolves the nonlocal length l with {per_l:.2g} cells, about 10 are needed" in said
    assert "The switch load to design with is the mean over 0.25 D" in said
    assert "The largest wall load" not in said
    md = (paper_case / "report" / "report.md").read_text()
    assert "z is the height above the outlet" in md and "below the top of the fill" in md
    assert "EN 1991-4 vertical stress p_vf (filling) at the transition" in md
    assert not re.search(r"\b(nan|inf) ?(kPa|Pa|m\b|%)", md + said)  # no number printed as nan


@pytest.mark.openfoam
def test_plots_use_the_height_above_the_outlet(paper_case: Path) -> None:
    rep = build_report(read_case(paper_case))
    n = rep.numbers
    for name, fig in figures(rep).items():
        if name == "residuals.png":
            continue
        ax = fig.axes[0]
        assert ax.get_ylabel().startswith("height above the outlet z [m]"), name
        assert ax.get_ylim() == pytest.approx((0.0, 7.0), abs=0.05), name
        right = [c for a in fig.axes for c in a.child_axes
                 if c.get_ylabel() == "depth below the fill [m]"]
        assert right, f"{name}: no depth axis"
    ax = figures(rep)["vertical_stress.png"].axes[0]
    (mark,) = [line for line in ax.get_lines() if line.get_marker() == "D"]
    assert mark.get_ydata()[0] == pytest.approx(n.max_shaft_vertical_stress_height_m)
    assert mark.get_xdata()[0] == pytest.approx(n.max_shaft_vertical_stress_Pa / 1e3)


@pytest.mark.openfoam
def test_nan_in_a_field_is_counted_and_left_out(paper_case: Path, paper_report: dict[str, Any],
                                                tmp_path: Path,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    """NaN written into three cells of a converged case's p (mid-shaft, near the axis)."""
    case = _copy(paper_case, tmp_path)
    data = read_case(case)
    centres = np.asarray(data.internal.cell_centers().points)
    mid = np.flatnonzero(np.abs(centres[:, 2] - 4.0) < 0.3)
    poisoned = mid[np.argsort(centres[mid, 0])][:3]
    field = FoamFieldFile(case / data.time_name / "p")
    p = np.array(field.internal_field, dtype=float)
    p[poisoned] = np.nan
    field.internal_field = p  # written as "nan", which VTK's reader cannot parse
    assert main(["report", str(case)]) == 0
    out = capsys.readouterr()
    assert "3 NaN/Inf cell or face values left out" in out.out and "Traceback" not in out.err
    rep = json.loads((case / "report" / "report.json").read_text())
    assert rep["non_finite_values"] == {"p": 3}
    assert any("NaN or Inf at" in note and "p in 3 of 480 cells" in note for note in rep["notes"])
    assert "But this write holds NaN or Inf (p 3 cells or faces)" in rep["verdict"][0]
    sec = rep["profiles"]["section"]
    for z in centres[poisoned, 2]:  # the poisoned cells' layers have no average
        (k,) = [i for i, (lo, hi) in enumerate(zip(sec["band_bottom_m"], sec["band_top_m"],
                                                    strict=True)) if lo <= z <= hi]
        assert sec["vertical_stress_Pa"][k] is None and sec["pressure_Pa"][k] is None
    # the rest is as before: the wall faces do not touch those cells
    assert rep["max_shaft_vertical_stress_Pa"] == pytest.approx(
        paper_report["max_shaft_vertical_stress_Pa"], rel=1e-6)
    assert rep["profiles"]["wall"]["normal_stress_Pa"] == pytest.approx(
        paper_report["profiles"]["wall"]["normal_stress_Pa"], rel=1e-6)
    img = assert_real_png(case / "report" / "section.png")
    grey = (np.abs(img - 0.6) < 0.02).all(axis=-1)
    assert grey.sum() > 20, "the NaN cells are not drawn grey"
    title = figures(build_report(read_case(case)))["vertical_stress.png"].axes[0].get_title()
    assert "cell layers with NaN or Inf not drawn" in title


def test_report_errors_name_the_case(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["report", str(tmp_path / "nowhere")]) == 2
    assert "nowhere: no such case directory" in capsys.readouterr().err
    (tmp_path / "empty").mkdir()
    with pytest.raises(ReportError, match=r"no scene\.json"):
        read_case(tmp_path / "empty")
    case = tmp_path / "unrun"
    write_case(load_scene(PAPER), case)
    with pytest.raises(ReportError, match=r"no results .*\nrun the case first"):
        read_case(case)
    assert main(["export", str(case), "--format", "vtu"]) == 2
