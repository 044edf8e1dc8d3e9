"""foam-bulk make-case: the case's files, dictionaries and mesh are what the scene says."""

from __future__ import annotations

import json
import math
import os
import subprocess
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from foamlib import FoamFile

from foam_bulk.case.scene import load_scene
from foam_bulk.case.writer import TEMPLATES, write_case
from foam_bulk.cli import main
from foam_bulk.errors import CaseExistsError
from foam_bulk.model.material import load_material
from foam_bulk.openfoam import OPENFOAM_RUN_DIR, PLUGIN_LIBRARY, plugin_library, project_root
from foam_bulk.run.runner import run_stage

CASES = project_root() / "cases"

PAPER = project_root() / "cases" / "paper-silo" / "scene.toml"
EXAMPLE = project_root() / "cases" / "example-powder" / "material.json"

#: the plug-in's interface, exactly (src/DruckerPragerCapViscosity)
COEFFS = [
    "rhoB", "tanPhiBeta", "d0", "md", "state", "rhoB0", "rhoS", "Gamma", "p0", "cap",
    "R0", "GammaR", "eta", "nuMax", "gammaDotMin", "pMin", "nuRelax", "nuRelaxMin",
    "nuRelaxStall", "lengthScale",
    "writeFields",
]  # fmt: skip

#: a differently shaped silo: a flat-bottomed slot silo
SLOT = f"""
[material]
file = "{EXAMPLE}"

[silo]
shape = "plane"
diameter = 2.0
height = 5.0
hopper_half_angle_deg = 90.0
outlet_diameter = 0.4

[solver]
iterations = 200
"""


@pytest.fixture(scope="module")
def paper_case(tmp_path_factory: pytest.TempPathFactory) -> Path:
    case = tmp_path_factory.mktemp("mc") / "paper"
    assert main(["make-case", str(PAPER), "-o", str(case), "-q"]) == 0
    return case


def test_files(paper_case: Path) -> None:
    for rel in [
        "system/blockMeshDict", "system/controlDict", "system/fvSchemes", "system/fvSolution",
        "system/decomposeParDict", "constant/transportProperties", "constant/g",
        "constant/fvOptions", "constant/turbulenceProperties", "0/U", "0/p", "case.foam",
        "Allrun", "Allclean", "scene.json", "material.json", "debug/blocks.txt",
        "debug/blocks.vtk",
    ]:  # fmt: skip
        assert (paper_case / rel).is_file(), rel
    assert os.access(paper_case / "Allrun", os.X_OK)
    assert not (paper_case / "constant" / "polyMesh").exists()  # writing starts no process


def test_every_dictionary_is_a_foamlib_readable_copy_of_its_template(paper_case: Path) -> None:
    for rel in ["system/controlDict", "system/blockMeshDict", "constant/transportProperties"]:
        written = FoamFile(paper_case / rel).as_dict(include_header=True)
        template = FoamFile(TEMPLATES / rel).as_dict(include_header=True)
        assert written["FoamFile"] == template["FoamFile"]
        assert list(written) == list(template)
    # the template's comments are kept
    assert "stopAtWriteNowSignal" in (paper_case / "system/controlDict").read_text()


def test_transport_properties_are_the_plugin_interface(paper_case: Path) -> None:
    tp = read(paper_case / "constant/transportProperties")
    assert tp["transportModel"] == "DruckerPragerCap"
    assert list(tp["DruckerPragerCapCoeffs"]) == COEFFS
    m = load_material(EXAMPLE)
    dp = m.drucker_prager
    scene = json.loads((paper_case / "scene.json").read_text())
    assert tp["DruckerPragerCapCoeffs"]["tanPhiBeta"] == pytest.approx(dp.tan_phi_beta)
    assert tp["DruckerPragerCapCoeffs"]["d0"] == pytest.approx(dp.d0)
    assert tp["DruckerPragerCapCoeffs"]["md"] == pytest.approx(dp.md)
    assert tp["DruckerPragerCapCoeffs"]["rhoB0"] == pytest.approx(dp.rho_b0)
    assert tp["DruckerPragerCapCoeffs"]["rhoS"] == pytest.approx(m.rho_s)
    assert tp["DruckerPragerCapCoeffs"]["Gamma"] == pytest.approx(dp.Gamma)
    assert tp["DruckerPragerCapCoeffs"]["R0"] == pytest.approx(dp.R0)
    assert tp["DruckerPragerCapCoeffs"]["GammaR"] == pytest.approx(dp.GammaR)
    rho = scene["values"]["material"]["bulk_density"]["value"]
    assert tp["DruckerPragerCapCoeffs"]["rhoB"] == pytest.approx(rho)
    assert tp["DruckerPragerCapCoeffs"]["state"] == "critical"
    assert tp["DruckerPragerCapCoeffs"]["cap"] is False
    assert tp["DruckerPragerCapCoeffs"]["writeFields"] is True
    assert tp["DruckerPragerCapCoeffs"]["eta"] == 10.0
    assert tp["DruckerPragerCapCoeffs"]["nuMax"] == 30000.0
    assert tp["DruckerPragerCapCoeffs"]["nuRelax"] == 0.3
    assert tp["DruckerPragerCapCoeffs"]["nuRelaxMin"] == 0.02  # adaptive, per cell,
    assert tp["DruckerPragerCapCoeffs"]["nuRelaxStall"] == 200  # once the iteration stalls
    assert tp["DruckerPragerCapCoeffs"]["lengthScale"] == 0.05  # default: D/20 (D = 1 m)


def test_control_dict(paper_case: Path) -> None:
    cd = read(paper_case / "system/controlDict")
    assert cd["libs"] == [f'"{PLUGIN_LIBRARY}"']
    assert cd["application"] == "simpleFoam"
    assert cd["endTime"] == 8000 and cd["deltaT"] == 1 and cd["writeInterval"] == 800
    assert cd["runTimeModifiable"] is False
    assert cd["OptimisationSwitches"]["stopAtWriteNowSignal"] == 12
    functions = cd["functions"]
    assert set(functions) >= {"solverInfo", "wallShearStress", "axis", "wall"}
    assert cd["functions"]["wallShearStress"]["patches"] == ["wall"]
    ((name, line),) = cd["functions"]["axis"]["sets"]
    assert name == "axis" and line["axis"] == "z"
    assert line["end"][2] == pytest.approx(7.0, rel=1e-5)
    g = read(paper_case / "constant/g")
    assert list(g["value"]) == [0.0, 0.0, -9.81]
    assert read(paper_case / "constant/fvOptions")["gravity"]["type"] == "buoyancyForce"


def test_block_mesh_dict_and_fields(paper_case: Path) -> None:
    bm = read(paper_case / "system/blockMeshDict")
    names = [name for name, _ in bm["boundary"]]
    assert names == ["wall", "top", "outlet", "front", "back", "axis"]
    types = {name: d["type"] for name, d in bm["boundary"]}
    assert types == {"wall": "wall", "top": "patch", "outlet": "patch", "front": "wedge",
                     "back": "wedge", "axis": "empty"}  # fmt: skip
    zs = [v[2] for v in bm["vertices"]]
    assert min(zs) == 0 and max(zs) == pytest.approx(7.0)
    u = read(paper_case / "0/U")["boundaryField"]
    assert u["wall"]["type"] == "bulkFrictionWall"  # the paper silo: a friction wall
    assert u["front"]["type"] == "wedge" and u["axis"]["type"] == "empty"
    # the feeder: the outlet discharges at 1e-3 m/s in the shaft, (D/D_o)^2 faster there
    # on average (the profile the flow's own: flowRateOutletVelocity, the default)
    assert u["outlet"]["type"] == "flowRateOutletVelocity"
    assert list(u["outlet"]["value"]) == pytest.approx([0.0, 0.0, -1e-3 * (1.0 / 0.3) ** 2])
    p = read(paper_case / "0/p")["boundaryField"]
    assert p["top"]["type"] == "fixedValue" and p["outlet"]["type"] == "zeroGradient"


def test_friction_wall_and_free_outlet(tmp_path: Path) -> None:
    """[wall] type friction writes bulkFrictionWall; [outlet] free keeps p = 0 there."""
    text = (CASES / "paper-silo" / "scene.toml").read_text()
    text = text.replace("friction_angle_deg = 21.8", "friction_angle_deg = 21.8\nadhesion = 50.0")
    text = text.replace('type = "feeder"', 'type = "free"')
    text = text.replace('file = "../example-powder/material.json"',
                        f'file = "{CASES / "example-powder" / "material.json"}"')
    scene_path = tmp_path / "scene.toml"
    scene_path.write_text(text)
    scene = load_scene(scene_path)
    assert scene.wall.mu == pytest.approx(math.tan(math.radians(21.8)))
    # Janssen with the wall's own yield locus: tau_w = adhesion + mu p (K = 1)
    assert scene.janssen.wall.cohesion == 50.0 and scene.janssen.wall.slope == scene.wall.mu
    case = write_case(scene, tmp_path / "case").case
    wall = read(case / "0/U")["boundaryField"]["wall"]
    assert wall["type"] == "bulkFrictionWall"
    assert wall["mu"] == pytest.approx(scene.wall.mu) and wall["adhesion"] == 50.0
    assert "rhoB" not in wall  # the wall takes the viscosity model's (transportProperties)
    assert read(case / "0/p")["boundaryField"]["outlet"]["type"] == "fixedValue"
    active = json.loads((case / "scene.json").read_text())["model_active"]
    assert active["wall_friction"]["active"] and not active["feeder"]["active"]


@pytest.mark.openfoam
@pytest.mark.parametrize("shape", ["axisymmetric", "plane"])
def test_feeder_with_the_profile_from_the_flow(tmp_path: Path, shape: str) -> None:
    """[outlet] velocity_profile = "interior" (default): flowRateOutletVelocity with the
    feeder's rate, w_out times the outlet patch's area as blockMesh makes it; "uniform"
    is the fixed, straight-down velocity."""
    over = {"outlet.velocity_profile": ("interior", "test"), "silo.shape": (shape, "test")}
    scene = load_scene(PAPER, over)
    case = write_case(scene, tmp_path / "case").case
    outlet = read(case / "0/U")["boundaryField"]["outlet"]
    assert outlet["type"] == "flowRateOutletVelocity"
    ratio = scene.silo.diameter / scene.silo.outlet_diameter
    w_out = scene.outlet.shaft_velocity * (ratio**2 if shape == "axisymmetric" else ratio)
    run_stage(case, "blockMesh", ["blockMesh"])
    faces = FoamFile(case / "constant/polyMesh/faces")[None]
    points = np.asarray(FoamFile(case / "constant/polyMesh/points")[None], dtype=float)
    patch = _boundary(case)["outlet"]
    area = 0.0
    for face in faces[patch["startFace"]: patch["startFace"] + patch["nFaces"]]:
        x = points[list(face)]
        area += 0.5 * np.linalg.norm(sum(np.cross(x[i], x[(i + 1) % len(x)])
                                         for i in range(len(x))))
    assert outlet["volumetricFlowRate"] == pytest.approx(w_out * area, rel=1e-9)
    uniform = write_case(
        load_scene(PAPER, {"outlet.velocity_profile": ("uniform", "test")}), tmp_path / "uniform"
    ).case
    assert read(uniform / "0/U")["boundaryField"]["outlet"]["type"] == "fixedValue"


def test_scene_json_records_values_and_sources(paper_case: Path) -> None:
    scene = json.loads((paper_case / "scene.json").read_text())
    v = scene["values"]
    assert v["silo"]["diameter"] == {"value": 1.0, "unit": "m", "source": "scene.toml"}
    assert v["mesh"]["cells_radial"]["source"] == "level 'coarse'"
    assert v["solver"]["divergence_window"]["source"] == "default"
    assert "eq 5" in v["material"]["bulk_density"]["source"]
    assert scene["model_active"]["cap"] == {
        "active": False,
        "why": v["model"]["cap"]["source"].removeprefix("auto: "),
    }
    assert scene["janssen"]["sigma_max_Pa"] > scene["janssen"]["sigma_mean_Pa"] > 0
    assert scene["plugin"] == str(plugin_library())


def test_existing_case_is_never_overwritten(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    case = tmp_path / "case"
    assert main(["make-case", str(PAPER), "-o", str(case), "-q"]) == 0
    (case / "marker").write_text("mine")
    assert main(["make-case", str(PAPER), "-o", str(case)]) == 2
    err = capsys.readouterr().err
    assert "exists; make-case never overwrites a case" in err and "--force" in err
    assert (case / "marker").exists()
    assert main(["make-case", str(PAPER), "-o", str(case), "--force", "--mesh", "medium"]) == 0
    assert not (case / "marker").exists()
    scene = json.loads((case / "scene.json").read_text())
    assert scene["values"]["mesh"]["level"] == {
        "value": "medium", "unit": "", "source": "command line --mesh"
    }  # fmt: skip
    other = tmp_path / "notacase"
    other.mkdir()
    (other / "precious").write_text("x")
    with pytest.raises(CaseExistsError, match="not a foam-bulk case"):
        write_case(load_scene(PAPER), other, force=True)
    assert (other / "precious").exists()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temporary left


def test_cli_summary(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["make-case", str(PAPER), "-o", str(tmp_path / "c"), "--solver", "pimpleFoam"]) == 0
    out = capsys.readouterr().out
    assert "axisymmetric silo" in out and "rhoB =" in out and "cap off" in out
    cd = read(tmp_path / "c" / "system/controlDict")
    assert cd["application"] == "pimpleFoam" and cd["writeControl"] == "adjustableRunTime"
    fv = read(tmp_path / "c" / "system/fvSolution")
    assert "PIMPLE" in fv and "SIMPLE" not in fv
    # outer iterations, nu in each, every step converged to the tolerance
    pimple = fv["PIMPLE"]
    assert pimple["nOuterCorrectors"] == 100 and pimple["nCorrectors"] == 1
    assert pimple["turbOnFinalIterOnly"] is False and pimple["consistent"] is True
    assert pimple["residualControl"]["p"]["tolerance"] == 1e-5
    assert fv["relaxationFactors"]["equations"]['"U.*"'] == 0.9
    assert read(tmp_path / "c" / "system/fvSchemes")["ddtSchemes"]["default"] == "Euler"


def test_bad_scene_is_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    scene = tmp_path / "s.toml"
    text = PAPER.read_text().replace("outlet_diameter = 0.3", "outlet_diameter = 1.5")
    scene.write_text(text.replace("../example-powder/material.json", str(EXAMPLE)))
    assert main(["make-case", str(scene), "-o", str(tmp_path / "c")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [
        "foam-bulk make-case: error: s.toml: [silo] outlet_diameter = 1.5 m: "
        "expected less than diameter = 1.0 m"
    ]
    assert not (tmp_path / "c").exists()


def read(path: Path) -> Any:
    """A dictionary (or a header-only file's list) as plain Python data."""
    f = FoamFile(path)
    return f[None] if None in f else f.as_dict()


def _boundary(case: Path) -> dict[str, dict[str, Any]]:
    entries = read(case / "constant/polyMesh/boundary")
    return {name: d for name, d in entries}


def _cells(case: Path) -> int:
    header: Any = FoamFile(case / "constant/polyMesh/owner").as_dict(include_header=True)
    text = str(header["FoamFile"]["note"])
    return int(text.split("nCells:")[1].split()[0])


@pytest.mark.openfoam
@pytest.mark.parametrize("which", ["paper", "slot", "rounded"])
def test_block_mesh_and_check_mesh(tmp_path: Path, which: str) -> None:
    if which == "paper":
        scene = load_scene(PAPER)
    elif which == "rounded":
        scene = load_scene(PAPER, {"silo.transition_radius": (1.0, "test")})
    else:
        (tmp_path / "slot.toml").write_text(SLOT)
        scene = load_scene(tmp_path / "slot.toml")
    summary = write_case(scene, tmp_path / which)
    case = summary.case
    run_stage(case, "blockMesh", ["blockMesh"])
    log = run_stage(case, "checkMesh", ["checkMesh"])
    assert any(line.strip() == "Mesh OK." for line in log.tail)
    assert _cells(case) == summary.cells == scene.mesh.total
    boundary = _boundary(case)
    assert list(boundary) == ["wall", "top", "outlet", "front", "back", "axis"]
    for name, n in summary.patches.items():
        assert boundary[name]["nFaces"] == n, name
    if which != "slot":
        assert boundary["front"]["type"] == "wedge" and boundary["axis"]["nFaces"] == 0
        text = (case / "log.checkMesh").read_text()
        assert "Wedge front with angle 2.5 degrees" in text
    else:
        assert boundary["front"]["type"] == "empty"
        assert boundary["axis"]["type"] == "symmetryPlane"
        # flat bottom: outlet across the inner column, the rest of the bottom is wall
        assert boundary["outlet"]["nFaces"] + boundary["wall"]["nFaces"] == (
            scene.mesh.cells_radial + scene.mesh.cells_shaft + scene.mesh.cells_lower
        )
    points = read(case / "constant/polyMesh/points")
    zs = [pt[2] for pt in points]
    assert min(zs) == pytest.approx(0.0, abs=1e-9)
    assert max(zs) == pytest.approx(scene.silo.height, rel=1e-9)
    r_max = max(math.hypot(pt[0], pt[1]) if which != "slot" else pt[0] for pt in points)
    assert r_max == pytest.approx(scene.silo.radius, rel=1e-6)
    if which == "rounded":
        # the wall's points between the tangent points lie on the arc (blockMesh's arc edge)
        g = scene.silo
        z_low, z_high = g.transition_zone
        centre = (g.radius - g.transition_radius, z_high)
        front = [
            (math.hypot(x, y), z) for x, y, z in points if y < 0 and z_low < z < z_high
        ]
        on_wall = [
            math.dist(p, centre) for p in front if math.dist(p, centre) > g.transition_radius - 1e-3
        ]
        assert len(on_wall) == scene.mesh.cells_transition - 1
        assert on_wall == pytest.approx([g.transition_radius] * len(on_wall), rel=1e-6)


@pytest.mark.openfoam
def test_allrun_and_allclean_work_without_python(tmp_path: Path) -> None:
    (tmp_path / "slot.toml").write_text(SLOT.replace("iterations = 200", "iterations = 20"))
    case = write_case(load_scene(tmp_path / "slot.toml"), tmp_path / "c").case
    env = {"PATH": "/usr/bin:/bin", "HOME": str(tmp_path)}  # no venv, no WM_PROJECT_DIR
    proc = subprocess.run(["./Allrun"], cwd=case, env=env, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert (case / "20" / "U").is_file() and (case / "log.simpleFoam").is_file()
    assert OPENFOAM_RUN_DIR in (case / "Allrun").read_text()
    proc = subprocess.run(["./Allclean"], cwd=case, env=env, capture_output=True, text=True)
    assert proc.returncode == 0
    assert sorted(p.name for p in case.iterdir()) == sorted(
        ["0", "constant", "system", "debug", "Allrun", "Allclean", "case.foam", "scene.json",
         "material.json"]
    )  # fmt: skip


def test_mesh_sequence_writes_every_coarser_level(tmp_path: Path) -> None:
    text = PAPER.read_text().replace("[solver]\n", "[solver]\nmesh_sequence = true\n", 1)
    text = text.replace('file = "../example-powder/material.json"',
                        f'file = "{PAPER.parent.parent / "example-powder" / "material.json"}"')
    scene = tmp_path / "scene.toml"
    scene.write_text(text)
    out = tmp_path / "fine"
    assert main(["make-case", str(scene), "-o", str(out), "--mesh", "fine", "-q"]) == 0
    levels = sorted(d.name for d in (out / "sequence").iterdir())
    assert levels == ["coarse", "medium"]
    for level in levels:
        sub = json.loads((out / "sequence" / level / "scene.json").read_text())
        assert sub["values"]["mesh"]["level"]["value"] == level
        assert not (out / "sequence" / level / "sequence").exists()
    # the coarse level has nothing coarser to start from
    coarse = tmp_path / "coarse"
    assert main(["make-case", str(scene), "-o", str(coarse), "-q"]) == 0
    assert not (coarse / "sequence").exists()
    # it is the default; mesh_sequence = false writes the case alone
    assert load_scene(PAPER).solver.mesh_sequence
    scene.write_text(text.replace("mesh_sequence = true", "mesh_sequence = false"))
    alone = tmp_path / "alone"
    assert main(["make-case", str(scene), "-o", str(alone), "--mesh", "fine", "-q"]) == 0
    assert not (alone / "sequence").exists()


def test_case_directory_gets_the_umask_mode(tmp_path: Path) -> None:
    """Other accounts (a ParaView user, a group folder) can read a case: the umask's mode,
    not the 0o700 of a temporary directory."""
    old = os.umask(0o022)
    try:
        case = tmp_path / "shared"
        assert main(["make-case", str(PAPER), "-o", str(case), "-q"]) == 0
    finally:
        os.umask(old)
    assert case.stat().st_mode & 0o777 == 0o755
    assert (case / "system").stat().st_mode & 0o777 == 0o755
    assert (case / "system" / "controlDict").stat().st_mode & 0o777 == 0o644


def _error_lines(capsys: pytest.CaptureFixture[str]) -> list[str]:
    return capsys.readouterr().err.strip().splitlines()


def test_unwritable_output_is_one_line_naming_the_option(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["make-case", str(PAPER), "-o", "/proc/foam-bulk-case"]) == 2
    (line,) = _error_lines(capsys)
    assert line.startswith("foam-bulk make-case: error: -o /proc/foam-bulk-case: cannot create "
                           "a folder in /proc (")
    assert line.endswith("); expected a path in a writable folder")
    blocker = tmp_path / "afile"
    blocker.write_text("")
    assert main(["make-case", str(PAPER), "-o", str(blocker / "case")]) == 2
    assert _error_lines(capsys) == [
        f"foam-bulk make-case: error: -o {blocker}/case: {blocker} is a file, not a folder; "
        "expected a path in a writable folder"]


def test_material_option_error_names_the_option(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["make-case", str(PAPER), "-o", str(tmp_path / "c"), "--material",
                 "/nope.json"]) == 2
    assert _error_lines(capsys) == [
        "foam-bulk make-case: error: --material /nope.json: no such file",
        "  make it with 'foam-bulk fit'"]
    assert main(["make-case", str(PAPER), "-o", str(tmp_path / "c"), "--material",
                 str(tmp_path)]) == 2
    assert _error_lines(capsys)[0] == f"foam-bulk make-case: error: --material {tmp_path}: " \
        "is not a file"
    assert not (tmp_path / "c").exists()


def test_set_overrides_any_key_and_is_recorded(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    case = tmp_path / "c"
    assert main(["make-case", str(PAPER), "-o", str(case), "-q", "--set", "outlet.type=free",
                 "--set", "solver.iterations=300", "--set", "model.write_fields=false",
                 "--set", 'wall.en1991_material="cement"']) == 0
    v = json.loads((case / "scene.json").read_text())["values"]
    assert v["outlet"]["type"] == {"value": "free", "unit": "", "source": "command line --set"}
    assert v["solver"]["iterations"]["value"] == 300
    assert v["model"]["write_fields"]["value"] is False
    assert v["wall"]["en1991_material"]["value"] == "cement"
    assert read(case / "system/controlDict")["endTime"] == 300
    for args, lines in [
        (["--set", "silo.heigth=3"], ["--set silo.heigth=3: unknown key 'heigth' in [silo]",
                                      "  did you mean 'height'?"]),
        (["--set", "slio.height=3"], ["--set slio.height=3: unknown section [slio]",
                                      "  did you mean 'silo'?"]),
        (["--set", "silo.height"], ["--set silo.height: expected SECTION.KEY=VALUE, e.g. "
                                    "mesh.level=medium"]),
        (["--set", "silo.height=tall"], ["--set silo.height = 'tall': expected a number in m"]),
        (["--set", "silo.height=inf"], ["--set silo.height = inf: expected a finite number in m"]),
        (["--set", "mesh.level=medium", "--mesh", "fine"],
         ["--mesh and --set mesh.level: both set mesh.level; expected one of them"]),
        (["--set", "solver.processors=999"],
         ["command line --set: solver.processors = 999: the mesh's 520 cells make 0.521 per "
          "processor: expected at most 10 processors (50 cells or more each)",
          "  fewer processors, or a finer [mesh] level"]),
    ]:
        assert main(["make-case", str(PAPER), "-o", str(tmp_path / "bad"), *args]) == 2, args
        assert _error_lines(capsys) == [f"foam-bulk make-case: error: {lines[0]}", *lines[1:]]
    assert not (tmp_path / "bad").exists()


@pytest.mark.openfoam
def test_allrun_finds_the_plugin_of_another_machine(tmp_path: Path) -> None:
    """The recorded build/lib is a fallback only: a case moved to a machine where that path
    does not hold the plug-in runs with FOAM_BULK_LIB (or FOAM_USER_LIBBIN) set."""
    (tmp_path / "slot.toml").write_text(SLOT.replace("iterations = 200", "iterations = 5"))
    case = write_case(load_scene(tmp_path / "slot.toml"), tmp_path / "c").case
    allrun = case / "Allrun"
    recorded = str(plugin_library().parent)
    assert f'recorded="{recorded}"' in allrun.read_text()
    allrun.write_text(allrun.read_text().replace(f'recorded="{recorded}"',
                                                 'recorded="/elsewhere/build/lib"'))
    base = {"PATH": "/usr/bin:/bin", "HOME": str(tmp_path)}

    def allrun_with(**env: str) -> subprocess.CompletedProcess[str]:
        return subprocess.run(["./Allrun"], cwd=case, env={**base, **env},
                              capture_output=True, text=True)

    lost = allrun_with()
    assert lost.returncode == 1
    assert lost.stderr.splitlines()[0] == (
        f"Allrun: {PLUGIN_LIBRARY} not found: FOAM_BULK_LIB is not set, FOAM_USER_LIBBIN "
        "(not set) and /elsewhere/build/lib (where make-case found it) do not hold it")
    assert "FOAM_BULK_LIB=/path/to/foam-bulk/build/lib ./Allrun" in lost.stderr
    wrong = allrun_with(FOAM_BULK_LIB=str(tmp_path))
    assert wrong.returncode == 1 and f"FOAM_BULK_LIB={tmp_path} has no" in wrong.stderr
    assert not (case / "log.blockMesh").exists()  # nothing ran
    moved = allrun_with(FOAM_BULK_LIB=recorded)
    assert moved.returncode == 0, moved.stdout + moved.stderr
    assert (case / "5" / "U").is_file()
    assert subprocess.run(["./Allclean"], cwd=case, env=base).returncode == 0
    user = allrun_with(FOAM_USER_LIBBIN=recorded)
    assert user.returncode == 0, user.stdout + user.stderr
    assert (case / "5" / "U").is_file()


def _boundary_lines(path: Path) -> list[str]:
    lines = path.read_text().splitlines()
    start = lines.index("boundaryField")
    end = start + lines[start:].index("}")
    return lines[start + 1: end + 1]


@pytest.mark.parametrize("over", [
    {},  # the paper silo: bulkFrictionWall, flowRateOutletVelocity
    {"wall.type": ("noSlip", "test"), "outlet.type": ("free", "test")},
    {"silo.shape": ("plane", "test"), "outlet.velocity_profile": ("uniform", "test")},
], ids=["friction-feeder", "noslip-free", "plane-uniform"])
def test_field_files_are_laid_out_consistently(tmp_path: Path, over: dict[str, Any]) -> None:
    """The patches foamlib sets are laid out as the template's: 4 spaces per level of
    braces, no blank lines, values from column 24, comments from column 56."""
    case = write_case(load_scene(PAPER, over), tmp_path / "case").case
    for rel in ("0/U", "0/p"):
        depth = 0
        for line in _boundary_lines(case / rel):
            text = line.strip()
            assert text, f"{rel}: a blank line in boundaryField"
            if text == "}":
                depth -= 1
            assert line == " " * (4 * depth) + text, (rel, line)
            if text == "{":
                depth += 1
            code, _, comment = line.partition("//")
            keyword, _, value = code.strip().partition(" ")
            if code.rstrip().endswith(";") and len(keyword) < 16:
                assert code.index(value.strip()) == 24, (rel, line)
            if comment and code.strip():
                assert line.index("//") == 56, (rel, line)
        assert depth == 0, rel
    u = read(case / "0/U")["boundaryField"]
    assert set(u) == {"wall", "top", "outlet", "front", "back", "axis"}
    assert u["front"]["type"] == ("empty" if "silo.shape" in over else "wedge")


def test_filled_entries_keep_the_template_columns(paper_case: Path) -> None:
    """The values foamlib sets stand in their template line's column; the comments of a
    block of entries share one column."""
    coeffs = (paper_case / "constant/transportProperties").read_text().split(
        "DruckerPragerCapCoeffs\n{\n")[1].split("\n}")[0].splitlines()
    assert [line.split()[0] for line in coeffs] == COEFFS
    for line in coeffs:
        keyword = line.split()[0]
        assert line.index(line.split()[1]) == (16 if len(keyword) < 12 else len(keyword) + 5)
    assert len({line.index("//") for line in coeffs}) == 1
    control = (paper_case / "system/controlDict").read_text().splitlines()
    for keyword in ("libs", "application", "endTime", "deltaT", "writeControl", "writeInterval"):
        (line,) = [x for x in control if x.startswith(keyword + " ")]
        assert line[16] != " " and line[15] == " " and line[:16].rstrip() == keyword, line
