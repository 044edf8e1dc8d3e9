"""A silo's gravity discharge as a scene: [outlet] type = "free" with [solver] name =
"interFoam" (powder and air, mu(I)).

make-case resolves the outlet (8 cells across its radius at "coarse", scene.json says how
many), writes the verified discharge's numerics and a free outlet (p_rgh prghTotalPressure,
U and alpha inletOutlet) and the function objects of the outflow and of the powder in the
silo; run stops an emptied silo or at [outlet] stop_fraction and says so; report writes the
rate and fill-level histories, the steady rate against Beverloo (W = C rho_b sqrt(g)
(D_o - k d)^(5/2), Beverloo et al. 1961), the discharged fraction and the pictures.

The real runs: the fitted cohesionless sand (tests/sand_material.py, phi_i 32 deg, d 1 mm)
in a flat-bottomed silo 0.2 m wide, 0.3 m high, outlet 0.05 m (50 d; 1,856 cells, 0.4 s:
about 30 s), and one 0.1 m wide and 0.04 m high that empties (about 15 s).
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest
import pyvista as pv
from foamlib import FoamFile
from sand_material import fit_sand

from foam_bulk.case.discharge import VISCOUS_STEP
from foam_bulk.cli import main
from foam_bulk.post.discharge_rates import Steady
from foam_bulk.post.gravity_discharge import Discharge, discharge_numbers
from foam_bulk.run.discharge import EmptyWatch

SCENE = """
[material]
file = "material.json"
particle_size = 1e-3

[silo]
diameter = {diameter}
height = {height}
hopper_half_angle_deg = 90.0
outlet_diameter = 0.05

[wall]
type = "noSlip"

[outlet]
type = "free"

[model]
rheology = "muI"

[solver]
name = "interFoam"
end_time = {end}
"""


@pytest.fixture(scope="module")
def sand(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("gravity-discharge")
    fit_sand(d)
    (d / "scene.toml").write_text(SCENE.format(diameter=0.2, height=0.3, end=0.4))
    (d / "empty.toml").write_text(SCENE.format(diameter=0.1, height=0.04, end=3.0))
    return d


def _make(sand: Path, name: str, *extra: str, scene: str = "scene.toml") -> Path:
    case = sand / name
    assert main(["make-case", str(sand / scene), "-o", str(case), "-q", *extra]) == 0
    return case


def test_the_outlet_is_resolved_and_free(sand: Path) -> None:
    case = _make(sand, "written")
    record = json.loads((case / "scene.json").read_text())
    values = record["values"]
    assert record["geometry"]["outlet_cells"] == 8  # at "coarse"
    assert values["mesh"]["cells_radial"]["value"] == 32  # 8 R/r_out
    assert "8 cells across the outlet's radius" in values["mesh"]["cells_radial"]["source"]
    for key, value in (("outer_correctors", 1),):
        assert values["solver"][key]["value"] == value
    assert values["model"]["nu_max"]["value"] == pytest.approx(0.1)
    assert "gravity discharge" in values["model"]["nu_max"]["source"]
    assert FoamFile(case / "0/p_rgh")["boundaryField", "outlet", "type"] == "prghTotalPressure"
    for field in ("U", "alpha.powder"):
        assert FoamFile(case / "0" / field)["boundaryField", "outlet", "type"] == "inletOutlet"
    control = FoamFile(case / "system/controlDict")
    assert control["maxCo"] == pytest.approx(0.2) and control["maxAlphaCo"] == pytest.approx(0.2)
    assert control["functions", "outletPowder", "fields"] == ["alphaPhi0.powder"]
    assert control["functions", "siloPowder", "operation"] == "volIntegrate"
    # a flat bottom's step is the viscous one (Courant about 0.03): one explicit MULES pass
    solution = FoamFile(case / "system/fvSolution")
    assert solution["solvers", '"alpha.powder.*"', "MULESCorr"] is False
    assert solution["solvers", '"alpha.powder.*"', "nAlphaCorr"] == 1
    assert solution["solvers", "p_rgh", "relTol"] == pytest.approx(0.05)
    assert list(solution["cache"]) == ["grad(U)"]  # the strain rate's, computed once a step
    # a finer level doubles the outlet's cells; a given cells_radial is the scene's
    medium = json.loads((_make(sand, "medium", "--mesh", "medium") / "scene.json").read_text())
    assert medium["geometry"]["outlet_cells"] == 16
    given = _make(sand, "given", "--set", "mesh.cells_radial=16")
    assert json.loads((given / "scene.json").read_text())["geometry"]["outlet_cells"] == 4
    # a hopper's section narrows to the outlet: the level's radial cells all cross it
    hopper = _make(sand, "hopper", "--set", "silo.hopper_half_angle_deg=30")
    geometry = json.loads((hopper / "scene.json").read_text())["geometry"]
    assert geometry["outlet_cells"] == 8 and geometry["hopper_height_m"] > 0
    # ... and its non-orthogonal cells get the pressure correctors; a flat bottom's none
    solver = json.loads((hopper / "scene.json").read_text())["values"]["solver"]
    assert solver["non_orthogonal_correctors"]["value"] == 2
    assert "non-orthogonal" in solver["non_orthogonal_correctors"]["source"]
    assert FoamFile(hopper / "system/fvSolution")["PIMPLE", "nNonOrthogonalCorrectors"] == 2
    assert FoamFile(case / "system/fvSolution")["PIMPLE", "nNonOrthogonalCorrectors"] == 0
    # a flat bottom's cells are orthogonal: no correction; a hopper keeps its correction
    # and the semi-implicit MULES
    for name, scheme, explicit in ((case, "uncorrected", True), (hopper, "corrected", False)):
        schemes = FoamFile(name / "system/fvSchemes")
        assert schemes["snGradSchemes", "default"] == scheme
        assert schemes["laplacianSchemes", "default"] == ("Gauss", "linear", scheme)
        alpha = FoamFile(name / "system/fvSolution")["solvers", '"alpha.powder.*"']
        assert alpha["MULESCorr"] is not explicit
    own = _make(sand, "hopper-own", "--set", "silo.hopper_half_angle_deg=30",
                "--set", "solver.non_orthogonal_correctors=1")
    assert FoamFile(own / "system/fvSolution")["PIMPLE", "nNonOrthogonalCorrectors"] == 1


def test_a_hoppers_cells_are_square_at_its_outlet(sand: Path) -> None:
    """A discharge's hopper is graded R/r_out and has enough cells up it that the bottom
    ones are no taller than wide at the outlet (with the loads' grading of 2 and the
    shaft's cell height they are about 4 times as tall, and a 20 deg hopper runs at a tenth
    of its square-celled rate); a scene's own grading and count are kept."""
    hopper = _make(sand, "square", "--set", "silo.hopper_half_angle_deg=20")
    mesh = json.loads((hopper / "scene.json").read_text())["values"]["mesh"]
    assert mesh["outlet_grading"]["value"] == pytest.approx(0.1 / 0.025)  # R/r_out
    assert "bottom one is no taller" in mesh["cells_hopper"]["source"]
    text = (hopper / "system/blockMeshDict").read_text()
    # the hopper is the first block: its cells up it, its grading, its top vertex's height
    n, grading = re.search(r"hex \(0 [\d ]+\) \(8 1 (\d+)\) simpleGrading \([\d.]+ [\d.]+ "
                           r"([\d.]+)\)", text).groups()
    vertices = re.findall(r"\(([-\d.e]+) ([-\d.e]+) ([-\d.e]+)\)", text)
    length = float(vertices[5][2])  # the hopper block's top, on the axis [m]
    r = float(grading) ** (1 / (int(n) - 1))
    bottom = length * (r - 1) / (r ** int(n) - 1)
    width = 0.025 / 8  # the outlet's cells, m
    assert 0.7 * width < bottom <= width * (1 + 1e-6)
    loads = _make(sand, "square-loads", "--set", "silo.hopper_half_angle_deg=20",
                  "--set", "outlet.type=feeder")
    default = json.loads((loads / "scene.json").read_text())["values"]["mesh"]
    assert default["outlet_grading"]["value"] == pytest.approx(2.0)  # loads keep theirs
    assert default["cells_hopper"]["value"] < int(n)
    given = _make(sand, "square-given", "--set", "silo.hopper_half_angle_deg=20",
                  "--set", "mesh.outlet_grading=2", "--set", "mesh.cells_hopper=5")
    kept = json.loads((given / "scene.json").read_text())["values"]["mesh"]
    assert (kept["outlet_grading"]["value"], kept["cells_hopper"]["value"]) == (2.0, 5)


def test_the_step_is_the_viscous_one(sand: Path) -> None:
    """At nuMax 0.1 m2/s the scene's step is VISCOUS_STEP dx_min^2/nuMax, below its Courant
    step; at nuMax 0.01 the Courant step is the smaller; a given step above the cap is
    kept and noted."""
    record = json.loads((_make(sand, "step") / "scene.json").read_text())
    step = record["values"]["solver"]["delta_t"]
    assert "dx_min^2/nuMax" in step["source"], step
    dx = float(step["source"].split("dx_min = ")[1].split(" m")[0])
    assert step["value"] == pytest.approx(VISCOUS_STEP * dx**2 / 0.1, rel=5e-3)  # 3 digits
    fluid = json.loads((_make(sand, "step-fluid", "--set", "model.nu_max=0.01")
                        / "scene.json").read_text())["values"]["solver"]["delta_t"]
    assert fluid["source"].startswith("gravity discharge: Courant")
    assert step["value"] < fluid["value"] < 10 * step["value"]
    given = json.loads((_make(sand, "step-given", "--set", "solver.delta_t=1e-3")
                        / "scene.json").read_text())
    assert given["values"]["solver"]["delta_t"]["value"] == pytest.approx(1e-3)
    assert any("rate depends on the step" in n for n in given["notes"])
    assert not any("half of" in n for n in record["notes"])


def test_a_stiffer_regularisation_is_told_to_check_the_step(sand: Path) -> None:
    """Above nuMax 0.1 m2/s the step cap was not enough everywhere (a 2 D_s flat fill at
    nuMax 1 ran at 0.44 of Beverloo, 1.22 at half the step): make-case says to check it."""
    record = json.loads((_make(sand, "step-stiff", "--set", "model.nu_max=1.0")
                         / "scene.json").read_text())
    step = record["values"]["solver"]["delta_t"]["value"]
    note = next(n for n in record["notes"] if "half of solver.delta_t" in n)
    assert "model.nu_max = 1 m2/s is above 0.1" in note and f"({step:.3g} s)" in note


def test_stop_fraction_is_checked_and_dropped_elsewhere(sand: Path,
                                                        capsys: pytest.CaptureFixture[str]) -> None:
    scene = str(sand / "scene.toml")
    assert main(["make-case", scene, "-o", str(sand / "bad"), "--set",
                 "outlet.stop_fraction=1.5"]) == 2
    err = capsys.readouterr().err
    assert "stop_fraction" in err and "in (0, 1]" in err and "Traceback" not in err
    assert not (sand / "bad").exists()
    feeder = _make(sand, "feeder", "--set", "outlet.type=feeder", "--set",
                   "outlet.stop_fraction=0.5")
    record = json.loads((feeder / "scene.json").read_text())
    assert "stop_fraction" not in record["values"]["outlet"]
    assert any("stop_fraction is not used" in n for n in record["notes"])


@pytest.mark.openfoam
def test_a_hopper_discharges_about_as_fast_as_a_flat_bottom(sand: Path) -> None:
    """A 45 deg hopper (no steeper than its stagnant zone) runs at about a flat bottom's
    Beverloo rate: measured 0.94-1.06 on the coarse mesh; with the loads' cells, 4-5 times
    taller than wide at the outlet, it ran at 0.16."""
    case = _make(sand, "hopper-run", "--set", "silo.hopper_half_angle_deg=45",
                 "--set", "solver.end_time=0.3")
    assert main(["run", str(case), "-q"]) == 0
    assert main(["report", str(case), "-q", "--no-render"]) == 0
    rep = json.loads((case / "report" / "report.json").read_text())
    assert rep["discharge_steady"] is True
    assert 0.7 < rep["ratio_to_beverloo"] < 1.4
    assert rep["beverloo"]["hopper_factor"] == 1.0  # no steeper than the stagnant zone


@pytest.mark.openfoam
def test_a_steady_discharge_near_beverloo(sand: Path) -> None:
    """The sand's rate settles within 0.1 s and lies within 50 % of Beverloo's; the mass
    the rate history carries out is the silo's loss; the pictures are written."""
    case = _make(sand, "run")
    assert main(["run", str(case), "-q"]) == 0
    run = json.loads((case / "run.json").read_text())
    assert run["status"] == "discharged"
    assert "reached the end time 0.4 s" in run["reason"] and "% of the fill" in run["reason"]
    assert main(["report", str(case), "-q"]) == 0
    rep = json.loads((case / "report" / "report.json").read_text())
    assert rep["discharge_steady"] is True
    start, end = rep["mass_flow_rate_steady_s"]
    assert start < 0.15 and end == pytest.approx(0.4, abs=0.021)
    w, bev = rep["mass_flow_rate_kg_s"], rep["beverloo_mass_flow_rate_kg_s"]
    assert w > 0 and bev == pytest.approx(0.58 * rep["bulk_density_kg_m3"] * math.sqrt(9.81)
                                          * (0.05 - 1.5e-3) ** 2.5, rel=1e-3)
    assert rep["ratio_to_beverloo"] == pytest.approx(w / bev, rel=1e-9)
    assert 0.5 < rep["ratio_to_beverloo"] < 1.5
    rate = np.asarray(rep["mass_flow_rate_history"])
    level = np.asarray(rep["fill_level_history"])
    assert np.all(np.diff(level[:, 1]) < 0) and level[0, 1] == pytest.approx(0.3, abs=2e-3)
    out = float(np.sum(rate[:, 1]) * rep["discharge_bin_s"])  # kg through the outlet
    lost = rep["mass_discharged_fraction"] * rep["fill_mass_kg"]
    assert out == pytest.approx(lost, rel=0.03)  # the last, incomplete bin is dropped
    # the silo loses its powder through the outlet only (within LOST_SHARE of the fill)
    assert not any("other than through the outlet" in note for note in rep["notes"])
    assert rep["fill_mass_kg"] == pytest.approx(rep["bulk_density_kg_m3"] * math.pi * 0.01 * 0.3,
                                                rel=1e-3)
    for name in ("discharge_history.png", "discharge_fill.png", "discharge.gif"):
        assert (case / "report" / name).stat().st_size > 5000


@pytest.mark.openfoam
def test_an_emptied_silo_stops_and_says_so(sand: Path) -> None:
    case = _make(sand, "empty", scene="empty.toml")
    assert main(["run", str(case), "-q"]) == 0
    run = json.loads((case / "run.json").read_text())
    assert run["status"] == "discharged" and run["reason"].startswith("the silo emptied at t = ")
    assert run["last_time"] < 3.0
    assert main(["report", str(case), "-q", "--no-render"]) == 0
    rep = json.loads((case / "report" / "report.json").read_text())
    assert rep["mass_discharged_fraction"] > 0.8
    out = case / "cells.vtu"
    assert main(["export", str(case), "-o", str(out), "-q"]) == 0
    cells = pv.read(out)
    assert "alpha.powder" in cells.cell_data and "p_rgh" in cells.cell_data
    assert float(np.min(cells.cell_data["alpha.powder"])) < 0.01  # the silo is mostly air


@pytest.mark.openfoam
def test_stop_fraction_ends_the_run(sand: Path) -> None:
    case = _make(sand, "fraction", "--set", "outlet.stop_fraction=0.3", scene="empty.toml")
    assert main(["run", str(case), "-q"]) == 0
    run = json.loads((case / "run.json").read_text())
    assert run["status"] == "discharged" and "stop_fraction 0.3" in run["reason"]
    share = float(run["reason"].split(": ")[1].split(" %")[0]) / 100
    assert 0.3 <= share < 0.4


def _rows(path: Path, rows: list[tuple[float, float]]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("# Time value\n" + "".join(f"{t:.6g}\t{v:.8g}\n" for t, v in rows))


def test_empty_watch(tmp_path: Path) -> None:
    """The silo is empty below 1 % of its fill, or once the outflow of the last two 0.05 s
    windows is below 1 % of the largest; stop_fraction stops earlier; a half-written line
    waits."""
    (tmp_path / "system").mkdir()
    (tmp_path / "system" / "controlDict").write_text("functions { siloPowder {} }\n")
    scene = {"values": {"outlet": {"type": {"value": "feeder"}}}}
    (tmp_path / "scene.json").write_text(json.dumps(scene))
    assert EmptyWatch.of(tmp_path) is None  # a feeder's silo runs to its end time
    scene["values"]["outlet"]["type"]["value"] = "free"
    (tmp_path / "scene.json").write_text(json.dumps(scene))
    watch = EmptyWatch.of(tmp_path)
    assert watch is not None and watch.stop_fraction is None
    t = np.arange(1, 401) * 1e-3  # 0.4 s
    flux = np.where(t < 0.2, 5.0, 5e-4)  # the outflow stops at 0.2 s
    silo = 1.1 - np.cumsum(flux) * 1e-3  # a dead zone of 9 % stays
    flux_file = tmp_path / "postProcessing/outletPowder/0/surfaceFieldValue.dat"
    silo_file = tmp_path / "postProcessing/siloPowder/0/volFieldValue.dat"
    _rows(flux_file, list(zip(t[:150], flux[:150], strict=True)))
    _rows(silo_file, list(zip(t[:150], silo[:150], strict=True)))
    assert not watch.at_rest()  # 0.15 s: still flowing
    for path, values in ((flux_file, flux), (silo_file, silo)):
        with path.open("a") as f:
            f.write("".join(f"{a:.6g}\t{b:.8g}\n" for a, b in zip(t[150:], values[150:],
                                                                   strict=True))
                    + "0.401\t1.2")  # no newline yet
    assert watch.at_rest()
    assert watch.reason().startswith("the silo emptied at t = 0.4 s")
    assert watch.discharged() == pytest.approx(1.0 / 1.1, rel=1e-2)
    stopping = EmptyWatch(tmp_path, 0.1)
    assert stopping.at_rest() and "stop_fraction 0.1" in stopping.reason()


def test_an_outflow_that_stops_early_is_held_not_emptied(tmp_path: Path) -> None:
    """An outflow that stops with little of the fill out (an arch over the outlet) does not
    end the run; the reason says the powder holds, until the outflow starts again."""
    (tmp_path / "system").mkdir()
    (tmp_path / "system" / "controlDict").write_text("functions { siloPowder {} }\n")
    scene = {"values": {"outlet": {"type": {"value": "free"}}}}
    (tmp_path / "scene.json").write_text(json.dumps(scene))
    t = np.arange(1, 401) * 1e-3
    flux = np.where(t < 0.05, 0.4, 0.0)  # 2 % of the fill, then nothing
    silo = 1.0 - np.cumsum(flux) * 1e-3
    flux_file = tmp_path / "postProcessing/outletPowder/0/surfaceFieldValue.dat"
    silo_file = tmp_path / "postProcessing/siloPowder/0/volFieldValue.dat"
    _rows(flux_file, list(zip(t, flux, strict=True)))
    _rows(silo_file, list(zip(t, silo, strict=True)))
    watch = EmptyWatch.of(tmp_path)
    assert watch is not None and not watch.at_rest()
    assert watch.reason().startswith("the outflow stopped at t = ")
    share = float(watch.reason().split(" with ")[1].split(" %")[0])
    assert share == pytest.approx(2.0, abs=0.15)  # the windows' sum of the rows
    assert "of the fill out through the outlet: the powder holds over it" in watch.reason()
    status, reason = watch.at_end(0.4)
    assert status == "discharged" and "holds over it" in reason
    # the arch breaks: the outflow resumes and the held note goes
    later = np.arange(401, 501) * 1e-3
    with flux_file.open("a") as f:
        f.write("".join(f"{a:.6g}\t0.4\n" for a in later))
    assert not watch.at_rest() and "holds" not in watch.reason()


def test_a_rate_that_never_settles_is_not_averaged() -> None:
    t = np.arange(0.01, 1.0, 0.02)
    ramp = Discharge(rate=np.column_stack([t, t]), level=np.column_stack([t, 1 - t]),
                     steady=Steady(False), fill_mass_kg=10.0, discharged=0.1, end_s=1.0)
    keys, notes = discharge_numbers(ramp, 2.0)
    assert keys["discharge_steady"] is False
    assert keys["mass_flow_rate_kg_s"] is None and keys["ratio_to_beverloo"] is None
    assert keys["mass_flow_rate_steady_s"] is None
    assert any("not steady" in n and "not averaged" in n for n in notes)
