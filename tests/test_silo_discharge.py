"""Issue 5: the paper silo in discharge converges by itself and agrees with Janssen.

The coarse paper silo (480 cells) with the example powder (phi_i = 30 deg,
tan(phi_beta) = 0.83, its cohesion) on a friction wall (bulkFrictionWall, tan(phi_w) = 0.4)
and the feeder outlet goes through make-case, run and report with the defaults, no
continuation by hand, and the section-averaged vertical stress of the shaft is compared
with the model-consistent Janssen solution (K = 1, tau_w = tan(phi_w) p):

    sigma(z) = rho g (A/U)/mu (1 - exp(-mu z U/A))      (Janssen 1895, no adhesion)

computed here from the scene's numbers, independently of the report.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from foamlib import FoamFieldFile
from ofcase import Case

from foam_bulk.case.scene import load_scene
from foam_bulk.case.writer import write_case
from foam_bulk.errors import RunError
from foam_bulk.openfoam import project_root
from foam_bulk.post.report import build_report, read_case, save_json
from foam_bulk.post.silo_check import shaft_agreement, wall_profile_change
from foam_bulk.run.runner import run_case

PAPER = project_root() / "cases" / "paper-silo" / "scene.toml"


#: the paper silo's friction wall, tan(phi_w) = 0.4
FRICTION: dict[str, tuple[object, str]] = {
    "wall.type": ("friction", "test"),
    "wall.friction_angle_deg": (math.degrees(math.atan(0.4)), "test"),
}


def _run_with(root: Path, name: str, overrides: dict[str, tuple[object, str]]) -> Path:
    """make-case, run and report one scene of the paper silo."""
    case = write_case(load_scene(PAPER, overrides), root / name).case
    run_case(case)
    (case / "report").mkdir(exist_ok=True)
    save_json(build_report(read_case(case)), case / "report" / "report.json")
    return case


@pytest.fixture(scope="module")
def discharged(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return _run_with(tmp_path_factory.mktemp("silo"), "paper-silo", FRICTION)


@pytest.mark.openfoam
def test_converges_by_itself(discharged: Path) -> None:
    run = json.loads((discharged / "run.json").read_text())
    assert run["converged"] and run["status"] == "converged"
    assert run["iterations"] < 1000
    assert run["tolerance"] == 1e-5  # the default (bench-silo: within 0.01 % of 1e-6)
    assert max(run["final_residuals"][k] for k in ("p", "Ux", "Uz")) < run["tolerance"]
    # a run that converges never stalls: the one factor nu_relax throughout
    assert "adaptive relaxation" not in (discharged / "log.simpleFoam").read_text()
    # it flows: the material yields in the hopper and the shaft slides as a plug
    yielded = np.asarray(
        __import__("foamlib").FoamFieldFile(discharged / f"{run['last_time']:g}" / "yielded")
        .internal_field
    )
    assert 0.05 < yielded.mean() < 0.6


@pytest.mark.openfoam
def test_shaft_agrees_with_model_consistent_janssen(discharged: Path) -> None:
    scene = json.loads((discharged / "scene.json").read_text())
    rho = scene["values"]["material"]["bulk_density"]["value"]
    ratio_au = scene["janssen"]["hydraulic_ratio_m"]
    shaft = scene["geometry"]["shaft_height_m"]
    mu = 0.4
    janssen = rho * 9.81 * ratio_au / mu * (1 - math.exp(-mu * shaft / ratio_au))
    a = shaft_agreement(discharged)
    assert a.janssen_max_vertical_stress_Pa == pytest.approx(janssen, rel=1e-6)
    # the largest section-averaged vertical stress of the shaft (it lies just above the
    # transition, where the switch begins) within 5 %
    assert abs(a.ratio_max - 1) < 0.05, a
    # above the switch zone (D/4 above the transition) against Janssen at its depth: 2 %
    assert a.ratio_above_switch is not None and abs(a.ratio_above_switch - 1) < 0.02, a
    # and the Janssen profile itself along the shaft, away from its ends, within 3 %
    assert a.plateau_worst_deviation < 0.03, a
    assert abs(a.plateau_mean_ratio - 1) < 0.01, a
    # the switch: the wall normal stress peaks at the transition, above the shaft's
    assert a.switch_stress_peak_Pa > 1.3 * janssen


@pytest.mark.openfoam
@pytest.mark.parametrize(
    ("key", "factor"), [("model.nu_max", 3.0), ("model.gamma_dot_min", 0.1)]
)
def test_stiffer_limits_than_the_defaults_leave_the_answer(
    discharged: Path, tmp_path: Path, key: str, factor: float
) -> None:
    """nuMax 3x larger, or gammaDotMin 10x smaller, than the defaults: < 1 % change."""
    scene = load_scene(PAPER)
    default = scene.model.nu_max if key == "model.nu_max" else scene.model.gamma_dot_min
    overrides = {**FRICTION, key: (default * factor, "test")}
    stiffer = shaft_agreement(_run_with(tmp_path, "stiffer", overrides))
    base = shaft_agreement(discharged)
    assert stiffer.converged
    change = stiffer.max_vertical_stress_Pa / base.max_vertical_stress_Pa - 1
    assert abs(change) < 0.01, (key, change)
    assert abs(stiffer.plateau_mean_ratio - base.plateau_mean_ratio) < 0.01


@pytest.mark.openfoam
def test_the_default_nonlocal_model_against_the_local_one(
    discharged: Path, tmp_path: Path
) -> None:
    """The defaults, [model] length_scale = D/20 (eq 2 with the larger of the local and
    the smoothed strain rate) and the feeder's profile from the flow, against the local
    eq 2 with the uniform outlet: fewer iterations, the shaft the same within 1 %; the
    fluidity it spreads reaches the switch (its band moves: by 1.3 % on the coarse mesh
    graded towards the corner, 3289 against 3333 Pa)."""
    notes = json.loads((discharged / "report" / "report.json").read_text())["notes"]
    assert any(n.startswith("nonlocal strain rate: [model] length_scale = 0.05 m") for n in notes)
    local = shaft_agreement(_run_with(tmp_path, "local", {
        **FRICTION, "model.length_scale": (0.0, "test"),
        "outlet.velocity_profile": ("uniform", "test")}))
    default = shaft_agreement(discharged)
    assert local.converged and default.iterations < local.iterations
    change = default.max_vertical_stress_Pa / local.max_vertical_stress_Pa - 1
    assert abs(change) < 0.01, change
    assert abs(default.plateau_mean_ratio - local.plateau_mean_ratio) < 0.005
    assert abs(default.switch_stress_band_Pa / local.switch_stress_band_Pa - 1) > 0.01


@pytest.mark.openfoam
def test_the_feeder_sets_the_rate_and_the_flow_its_profile(discharged: Path) -> None:
    """[outlet] velocity_profile = "interior" (default): the discharge is the feeder's rate
    through the real outlet patch, and the outlet's face velocities are the flow's own."""
    report = json.loads((discharged / "report" / "report.json").read_text())
    scene = json.loads((discharged / "scene.json").read_text())
    rho = scene["values"]["material"]["bulk_density"]["value"]
    w = scene["values"]["outlet"]["shaft_velocity"]["value"]
    assert report["mass_flow_rate_kg_s"] == pytest.approx(rho * w * math.pi * 0.5**2, rel=1e-6)
    u_file = FoamFieldFile(discharged / Case(discharged).latest_time() / "U")
    u_face = np.asarray(u_file.boundary_field["outlet"]["value"], dtype=float)
    assert u_face.ndim == 2 and len(u_face) == 8
    assert u_face[:, 2].max() < 0 and u_face[:, 2].max() / u_face[:, 2].min() < 0.95


@pytest.mark.openfoam
def test_rounded_transition_relieves_the_corner(discharged: Path, tmp_path: Path) -> None:
    """[silo] transition_radius = 1 m: the wall turns through an arc (a blockMesh arc edge)
    instead of at a corner. It converges, its shaft agrees with Janssen as the sharp
    corner's does, and its switch peak lies on the arc and is lower than the corner's."""
    overrides = {**FRICTION, "silo.transition_radius": (1.0, "test")}
    case = _run_with(tmp_path, "rounded", overrides)
    rounded, sharp = shaft_agreement(case), shaft_agreement(discharged)
    assert rounded.converged
    assert abs(rounded.ratio_max - 1) < 0.02, rounded
    assert abs(rounded.plateau_mean_ratio - sharp.plateau_mean_ratio) < 0.005
    report = json.loads((case / "report" / "report.json").read_text())
    z_low, z_high = json.loads((case / "scene.json").read_text())["geometry"]["transition_zone_m"]
    assert z_high - z_low > 0.3  # R (1 + cos alpha) tan(alpha/2) = 0.34 m
    assert z_low < report["switch_stress_peak_height_m"] < z_high
    # the switch zone starts where the shaft's vertical wall does, at the rounding's top
    assert report["switch_zone_top_m"] == pytest.approx(z_high + 0.25)
    assert report["max_shaft_vertical_stress_above_switch_height_m"] >= z_high + 0.25
    assert rounded.switch_stress_peak_Pa < 0.8 * sharp.switch_stress_peak_Pa, (rounded, sharp)
    corner = "sharp shaft-hopper corner"
    assert not any(n.startswith(corner) for n in report["notes"])
    sharp_notes = json.loads((discharged / "report" / "report.json").read_text())["notes"]
    assert any(n.startswith(corner) for n in sharp_notes)


@pytest.mark.openfoam
def test_history_state_enters_with_the_pressure_of_the_top_layer(tmp_path: Path) -> None:
    """[model] state = "history": the material entering at the top brings the p_e of the
    layer it enters (the plug-in sets the top's inflow value from the top cells' p),
    p_e is never below p, and in the shaft, where p grows with depth along the flow, it is
    p. (A zero-gradient top kept whatever p its cells had seen during the iterations.)"""
    overrides = {**FRICTION, "model.state": ("history", "test"),
                 "solver.iterations": (400, "test")}
    case = write_case(load_scene(PAPER, overrides), tmp_path / "history").case
    run_case(case)
    ofcase = Case(case)
    time = ofcase.latest_time()
    ofcase.run("simpleFoam", "-postProcess", "-func", "writeCellCentres", "-time", time,
               log="log.cellCentres")
    z = ofcase.field("C", time)[:, 2]
    rho = json.loads((case / "scene.json").read_text())["values"]["material"]["bulk_density"]
    p_pa = ofcase.field("p", time) * rho["value"]
    pe = ofcase.field("pe", time)
    assert np.all(pe >= p_pa - 1e-6 * np.abs(p_pa).max())
    top = z > z.max() - 1e-6
    assert pe[top].max() < 1.5 * p_pa[top].max(), (pe[top], p_pa[top])
    # mid-shaft (Janssen's p there is 0.9-1 of its asymptote and still growing downwards)
    mid = np.abs(z - 4.0) < 0.07
    assert np.allclose(pe[mid], p_pa[mid], rtol=0.05), (pe[mid], p_pa[mid])


@pytest.mark.openfoam
def test_mesh_sequence_starts_the_medium_mesh_from_the_coarse_solution(tmp_path: Path) -> None:
    """[solver] mesh_sequence: the same answer as a cold start, in fewer iterations."""
    base = {**FRICTION, "mesh.level": ("medium", "test")}
    cold = shaft_agreement(_run_with(tmp_path, "cold", base))
    coarse = load_scene(PAPER, {**base, "mesh.level": ("coarse", "test")})
    scene = load_scene(PAPER, {**base, "solver.mesh_sequence": (True, "test")})
    case = write_case(scene, tmp_path / "sequenced", sequence=[coarse]).case
    assert (case / "sequence" / "coarse" / "system" / "controlDict").is_file()
    run_case(case)
    run = json.loads((case / "run.json").read_text())
    names = [s["name"] for s in run["stages"]]
    assert names.index("sequence coarse") < names.index("mapFields") < names.index("simpleFoam")
    first = next(s for s in run["stages"] if s["name"] == "sequence coarse")
    assert first["converged"] and run["converged"]
    # the case's own initial state is kept, and the mapped one is not it
    assert (case / "0.orig" / "U").read_text() != (case / "0" / "U").read_text()
    (case / "report").mkdir()
    save_json(build_report(read_case(case)), case / "report" / "report.json")
    warm = shaft_agreement(case)
    assert warm.iterations < 0.9 * cold.iterations, (warm.iterations, cold.iterations)
    assert warm.max_vertical_stress_Pa == pytest.approx(cold.max_vertical_stress_Pa, rel=1e-3)
    # --clean starts again from the case's own 0/ (and maps again)
    run_case(case, clean=True)
    assert json.loads((case / "run.json").read_text())["converged"]


@pytest.mark.openfoam
def test_transient_from_rest_reaches_the_steady_discharge(
    discharged: Path, tmp_path: Path
) -> None:
    """pimpleFoam, the same scene, from rest (U = 0, p = 0), at make-case's time step
    (Courant 0.5 at the outlet, capped at a tenth of the run: 0.3 s here, 1e8 times the
    explicit viscous limit 0.5 dx_min^2/nuMax): with outer iterations every step is
    converged, so the run is stable and ends steady, with the stresses of simpleFoam's
    discharge. The same step in PISO mode (outer_correctors = 1) does not survive."""
    over = {**FRICTION, "solver.name": ("pimpleFoam", "test"), "solver.end_time": (3.0, "test")}
    scene = load_scene(PAPER, over)
    piso_dt = load_scene(PAPER, {**over, "solver.outer_correctors": (1, "test")}).solver.delta_t
    assert scene.solver.delta_t > 1e6 * piso_dt
    case = _run_with(tmp_path, "transient", over)
    run = json.loads((case / "run.json").read_text())
    assert run["status"] == "converged" and run["reason"].startswith("steady at time step")
    assert run["iterations"] < 20 and run["last_time"] < 2.0
    outer = run["outer_iterations"]
    assert outer["total"] > run["iterations"] and outer["max_per_step"] <= 100
    # only the first steps from rest use all 100 outer iterations; the rest converge
    assert outer["steps_not_converged"] < run["iterations"] / 2, outer
    transient, steady = shaft_agreement(case), shaft_agreement(discharged)
    change = transient.max_vertical_stress_Pa / steady.max_vertical_stress_Pa - 1
    assert abs(change) < 1e-3, change
    assert transient.switch_stress_peak_Pa == pytest.approx(steady.switch_stress_peak_Pa, rel=5e-3)
    walls = wall_profile_change(case, discharged)
    assert max(walls.shaft_normal, walls.hopper_normal, walls.hopper_shear) < 0.01, walls
    # PISO at the same step, 10 steps: the explicit viscous term does not settle (measured:
    # 28,000 times the steady stress at 3 s), or blows up
    piso = {**over, "solver.outer_correctors": (1, "test"),
            "solver.delta_t": (scene.solver.delta_t, "test")}
    try:
        left = shaft_agreement(_run_with(tmp_path, "piso", piso))
    except RunError:
        return
    assert not left.converged
    assert abs(left.max_vertical_stress_Pa / steady.max_vertical_stress_Pa - 1) > 0.1


@pytest.mark.openfoam
def test_transient_history_carries_pe_with_the_material(
    discharged: Path, tmp_path: Path
) -> None:
    """[model] state = "history" in pimpleFoam: each step carries p_e over dt once,
    whatever the number of outer iterations. A step of the p_e field (2 kPa more above
    z = 4 m) moves down with the shaft's plug, about u dt = 0.1 m (0.8 cells) in one
    step of 100 s, not 20 times as far (one pass per outer iteration, 2 m)."""
    over = {**FRICTION, "model.state": ("history", "test"),
            "solver.name": ("pimpleFoam", "test"), "solver.delta_t": (100.0, "test"),
            "solver.end_time": (100.0, "test"), "solver.write_interval": (100.0, "test"),
            "solver.outer_correctors": (20, "test"), "solver.tolerance": (1e-12, "test")}
    case = write_case(load_scene(PAPER, over), tmp_path / "history").case
    source = discharged / Case(discharged).latest_time()
    for name in ("U", "p"):
        (case / "0" / name).write_text((source / name).read_text())
    run_case(case)
    ofcase = Case(case)
    ofcase.run("pimpleFoam", "-postProcess", "-func", "writeCellCentres", "-time", "100",
               log="log.cellCentres")
    z = ofcase.field("C", "100")[:, 2]
    with FoamFieldFile(case / "100" / "pe") as f:
        pe = np.asarray(f.internal_field, dtype=float)
        f.internal_field = np.where(z > 4.0, pe + 2000.0, pe)
    ofcase.set("system/controlDict", ("endTime",), 200.0)
    result = run_case(case, resume=True)
    assert result.outer_iterations is not None and result.outer_iterations["max_per_step"] == 20
    rho = json.loads((case / "scene.json").read_text())["values"]["material"]["bulk_density"]
    excess = ofcase.field("pe", "200") - ofcase.field("p", "200") * rho["value"]
    # above 2 m (the shaft's p grows downwards there, so p_e is p but for the step);
    # lower down p_e keeps the larger p of the shaft by itself
    front = z[(excess > 500.0) & (z > 2.0)].min()
    dz = np.diff(np.unique(np.round(z[z > 3.0], 6))).min()
    start = z[z > 4.0].min()  # the lowest cell of the step
    # implicit upwind at 0.8 cells a step: the cell below gets about 0.44 of the step
    assert start - 2.5 * dz < front < start - 0.5 * dz, (front, start, dz)


@pytest.mark.openfoam
@pytest.mark.parametrize(
    "geometry", [{"silo.shape": ("plane", "test")},
                 {"silo.hopper_half_angle_deg": (90.0, "test")}], ids=["slot", "flat-bottom"]
)
def test_transient_agrees_with_steady_on_other_silos(
    tmp_path: Path, geometry: dict[str, tuple[object, str]]
) -> None:
    """The slot silo and the flat bottom: pimpleFoam from rest ends steady at simpleFoam's
    stresses (measured: the same largest shaft stress to four digits)."""
    steady = shaft_agreement(_run_with(tmp_path, "steady", geometry))
    over = {**geometry, "solver.name": ("pimpleFoam", "test"), "solver.end_time": (20.0, "test")}
    case = _run_with(tmp_path, "transient", over)
    assert json.loads((case / "run.json").read_text())["status"] == "converged"
    transient = shaft_agreement(case)
    change = transient.max_vertical_stress_Pa / steady.max_vertical_stress_Pa - 1
    assert abs(change) < 1e-3, change


@pytest.mark.openfoam
def test_adaptive_relaxation_converges_where_one_factor_oscillates(tmp_path: Path) -> None:
    """nu unrelaxed (nu_relax 1) on the medium mesh from a cold start: with the one factor
    everywhere the run does not settle; with each cell's own factor (nu_relax_min, the
    plug-in's nuRelaxMin: halved where the update reverses), from the start
    (nu_relax_stall 0) or once the plug-in sees the nu update stall (here after 50
    iterations without a new low), it converges to the answer."""
    base = {**FRICTION, "mesh.level": ("medium", "test"), "model.nu_relax": (1.0, "test"),
            "solver.mesh_sequence": (False, "test"), "solver.iterations": (1500, "test")}
    plain = write_case(load_scene(PAPER, {**base, "model.nu_relax_min": (1.0, "test"),
                                          "solver.iterations": (800, "test")}),
                       tmp_path / "plain").case
    result = run_case(plain)
    assert result.status == "finished" and result.final_residuals["p"] > 1e-4
    assert "adaptive relaxation" not in (plain / "log.simpleFoam").read_text()
    for stall in (0, 50):
        adaptive = _run_with(tmp_path, f"stall-{stall}", {
            **base, "model.nu_relax_min": (0.02, "test"),
            "model.nu_relax_stall": (stall, "test")})
        run = json.loads((adaptive / "run.json").read_text())
        assert run["converged"] and run["iterations"] < 1000, (stall, run["iterations"])
        log = (adaptive / "log.simpleFoam").read_text()
        assert "DruckerPragerCap: adaptive relaxation: " in log  # its count at the writes
        if stall:
            start = log.index("DruckerPragerCap: adaptive relaxation on at time ")
            assert stall < int(log[start:].split()[6].rstrip(":")) < run["iterations"]
        a = shaft_agreement(adaptive)
        assert abs(a.ratio_max - 1) < 0.05 and abs(a.plateau_mean_ratio - 1) < 0.01, a
