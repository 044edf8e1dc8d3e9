"""Scene files: checking, derived values and their sources, the layered geometry."""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import pytest
from scenes import EXAMPLE, MINIMAL_SCENE, PAPER
from scipy.integrate import solve_ivp

from foam_bulk.case.blocks import extrude, section
from foam_bulk.case.geometry import MeshCounts, SiloGeometry, geometric_cells
from foam_bulk.case.scene import load_scene, sequence_scenes
from foam_bulk.case.values import parse_set
from foam_bulk.errors import SceneError
from foam_bulk.model import janssen
from foam_bulk.model.material import load_material
from foam_bulk.openfoam import project_root

BASE = MINIMAL_SCENE


def scene_file(tmp_path: Path, text: str = BASE, extra: str = "") -> Path:
    path = tmp_path / "scene.toml"
    path.write_text(text + "\n" + extra)
    return path


def test_paper_silo_geometry_and_counts() -> None:
    s = load_scene(PAPER)
    assert s.silo.shape == "axisymmetric"
    # hopper height (D - D_a)/(2 tan 20 deg) = 0.35/tan(20 deg)
    assert s.silo.hopper_height == pytest.approx(0.35 / math.tan(math.radians(20)), rel=1e-12)
    assert s.silo.hopper_height == pytest.approx(0.9616, abs=1e-4)
    assert s.silo.shaft_height + s.silo.hopper_height == pytest.approx(7.0)
    assert s.mesh.cells_radial == 8
    # the shaft, the hopper and the two graded zones either side of the sharp corner
    assert s.mesh.total == 8 * (s.mesh.cells_shaft + s.mesh.cells_lower + 2 * s.mesh.cells_zone)
    assert s.mesh.cells_zone > 0
    assert 300 <= s.mesh.total <= 800
    assert s.records["mesh.cells_radial"].source == "level 'coarse'"
    assert s.records["silo.diameter"].source == "scene.toml"


def test_levels_are_about_four_times_the_cells(tmp_path: Path) -> None:
    cells = [
        load_scene(scene_file(tmp_path), {"mesh.level": (lv, "test")}).mesh.total
        for lv in ("coarse", "medium", "fine", "xfine", "xxfine")
    ]
    for a, b in itertools.pairwise(cells):
        assert 3.5 < b / a < 4.5, cells


def test_override_is_recorded(tmp_path: Path) -> None:
    s = load_scene(scene_file(tmp_path), {"mesh.level": ("medium", "command line --mesh")})
    assert s.mesh_level == "medium"
    assert s.records["mesh.level"].source == "command line --mesh"
    assert s.records["mesh.cells_radial"].value == 16


def test_bulk_density_is_eq5_at_janssens_mean_pressure() -> None:
    s = load_scene(PAPER)
    m = load_material(EXAMPLE)
    # the fixed point: rho_b = eq 5 (rho_b0 + rho_s Gamma ln(p/p0)) at the mean shaft pressure
    assert s.rho_b == pytest.approx(float(m.rho_b(s.janssen.sigma_mean)), rel=1e-5)
    assert "eq 5" in s.records["material.bulk_density"].source
    assert s.janssen.rho_b == s.rho_b
    # Janssen's stress is below the hydrostatic rho g h and below its asymptote
    assert 0 < s.janssen.sigma_mean < s.janssen.sigma_max <= s.janssen.asymptote
    assert s.janssen.sigma_max < s.rho_b * 9.81 * s.silo.shaft_height


def test_janssen_matches_the_slice_balance_integrated() -> None:
    wall = janssen.WallLaw(cohesion=150.0, slope=0.55)
    rho, ratio, h = 520.0, 0.25, 6.0
    sol = solve_ivp(
        lambda _z, s: [9.81 * rho - (wall.cohesion + wall.slope * s[0]) / ratio],
        (0, h),
        [0.0],
        rtol=1e-10,
        atol=1e-8,
        dense_output=True,
    )
    est = janssen.estimate(rho, h, ratio, wall)
    assert est.sigma_max == pytest.approx(sol.y[0, -1], rel=1e-6)
    z = [h * i / 2000 for i in range(2001)]
    mean = sum(sol.sol(zi)[0] for zi in z) / len(z)
    assert est.sigma_mean == pytest.approx(mean, rel=1e-3)
    assert janssen.shaft_stress(h, rho, ratio, wall) == pytest.approx(est.sigma_max)


def test_given_bulk_density_is_used(tmp_path: Path) -> None:
    text = BASE.replace("[silo]", "bulk_density = 500.0\n\n[silo]")
    s = load_scene(scene_file(tmp_path, text))
    assert s.rho_b == 500.0
    assert s.records["material.bulk_density"].source == "scene.toml"


def test_cap_critical_state_is_off_and_says_why() -> None:
    s = load_scene(PAPER)
    assert s.model.cap is False
    assert "state critical" in s.active["cap"]["why"]
    assert s.records["model.cap"].source.startswith("auto:")


def test_cap_density_state_below_pe_is_off(tmp_path: Path) -> None:
    # a dense bulk: p_e of rho_b (eq 5 inverted) is far above Janssen's pressures
    text = BASE.replace("[silo]", "bulk_density = 560.0\n\n[silo]")
    s = load_scene(scene_file(tmp_path, text), {"model.state": ("density", "test")})
    assert s.model.cap is False
    assert "stays below p_e" in s.active["cap"]["why"]


def test_cap_density_state_above_pe_is_on(tmp_path: Path) -> None:
    # a loose bulk: p_e of rho_b is below the shaft's largest pressure
    text = BASE.replace("[silo]", "bulk_density = 470.0\n\n[silo]")
    s = load_scene(scene_file(tmp_path, text), {"model.state": ("density", "test")})
    assert s.model.cap is True
    assert "exceeds p_e" in s.active["cap"]["why"]


def test_cap_forced_against_the_estimate_is_noted(tmp_path: Path) -> None:
    text = BASE.replace("[silo]", "bulk_density = 560.0\n\n[silo]")
    s = load_scene(
        scene_file(tmp_path, text, "[model]\nstate = 'density'\ncap = true\n"),
    )
    assert s.model.cap is True
    assert any("cap = true although" in n for n in s.notes)


@pytest.mark.parametrize(
    ("extra", "replace", "needle"),
    [
        ("", ("outlet_diameter = 0.3", "outlet_diameter = 1.2"), "expected less than diameter"),
        ("", ("hopper_half_angle_deg = 20.0", "hopper_half_angle_deg = 2.0"), "hopper is"),
        ("", ("diameter = 1.0", "diameter = -1.0"), "expected > 0"),
        ("", ("height = 7.0", "height = 0"), "expected > 0"),
        ("", ("hopper_half_angle_deg = 20.0", "hopper_half_angle_deg = 95.0"), "(0, 90]"),
        ("", ("diameter = 1.0", 'diameter = "wide"'), "expected a number in m"),
        ("", ("outlet_diameter = 0.3", ""), "outlet_diameter is missing"),
        ("[mesh]\nlevel = 'corse'\n", ("", ""), "did you mean 'coarse'"),
        ("[mesh]\ncells_radial = 1\n", ("", ""), "cells_radial = 1"),
        ("[mesh]\ncells_radial = 8.5\n", ("", ""), "expected a whole number"),
        ("[solver]\nname = 'icoFoam'\n", ("", ""), "expected one of 'simpleFoam', 'pimpleFoam'"),
        ("[model]\nnu_relax = 1.5\n", ("", ""), "in (0, 1]"),
        ("[model]\nnu_relax_min = 0.5\n", ("", ""),
         "nu_relax_min = 0.5: expected <= nu_relax = 0.3"),
        ("[model]\nnu_relax_min = 0\n", ("", ""), "nu_relax_min = 0.0: expected in (0, 1]"),
        ("[model]\nlength_scale = -0.01\n", ("", ""), "expected >= 0"),
        ("[model]\ncap = 'maybe'\n", ("", ""), 'expected true, false or "auto"'),
        ("[wall]\ntype = 'friction'\n", ("", ""), "needs friction_angle_deg"),
        ("[wall]\ntype = 'sticky'\n", ("", ""), "expected one of 'noSlip', 'friction'"),
        ("[outlet]\ntype = 'valve'\n", ("", ""), "expected one of 'feeder', 'free'"),
        ("[outlet]\nvelocity_profile = 'parabolic'\n", ("", ""),
         "expected one of 'uniform', 'interior'"),
        ("", ("outlet_diameter = 0.3", "outlet_diameter = 0.3\ntransition_radius = -1.0"),
         "transition_radius = -1.0"),
    ],
)
def test_impossible_scenes_are_refused(
    tmp_path: Path, extra: str, replace: tuple[str, str], needle: str
) -> None:
    text = BASE.replace(*replace) if replace[0] else BASE
    with pytest.raises(SceneError) as err:
        load_scene(scene_file(tmp_path, text, extra))
    assert needle in str(err.value)
    assert str(err.value).startswith("scene.toml: ")


def test_unknown_key_gets_did_you_mean(tmp_path: Path) -> None:
    text = BASE.replace("diameter = 1.0", "diamter = 1.0")
    with pytest.raises(SceneError) as err:
        load_scene(scene_file(tmp_path, text))
    first, hint = str(err.value).splitlines()
    assert first == "scene.toml: [silo] unknown key 'diamter'"
    assert hint == "did you mean 'diameter'?"


def test_unknown_section_gets_did_you_mean(tmp_path: Path) -> None:
    with pytest.raises(SceneError, match="unknown section \\[solvers\\]\ndid you mean 'solver'"):
        load_scene(scene_file(tmp_path, BASE, "[solvers]\nname = 'simpleFoam'\n"))


def test_bad_toml_and_missing_files(tmp_path: Path) -> None:
    with pytest.raises(SceneError, match="not valid TOML"):
        load_scene(scene_file(tmp_path, "[silo\n"))
    with pytest.raises(SceneError, match="scene file not found"):
        load_scene(tmp_path / "nope.toml")
    text = BASE.replace(str(EXAMPLE), "missing.json")
    with pytest.raises(SceneError, match="no such file"):
        load_scene(scene_file(tmp_path, text))


def test_cohesion_that_carries_the_weight_needs_a_bulk_density(tmp_path: Path) -> None:
    material = (project_root() / "tests" / "data" / "material.json").read_text()
    strong = tmp_path / "strong.json"
    strong.write_text(material.replace('"d0": 200.0', '"d0": 5000.0'))
    text = BASE.replace(str(EXAMPLE), "strong.json")
    with pytest.raises(SceneError, match="carries the shaft's weight") as err:
        load_scene(scene_file(tmp_path, text))
    assert "bulk_density" in str(err.value).splitlines()[1]


def test_pimple_time_step_is_derived(tmp_path: Path) -> None:
    s = load_scene(scene_file(tmp_path, BASE, "[solver]\nname = 'pimpleFoam'\nend_time = 100.0\n"))
    assert not s.solver.steady and s.solver.outer_correctors == 100
    assert "solver.iterations" not in s.records
    # outer iterations: Courant 0.5 at the feeder's outlet velocity (shaft velocity x area ratio)
    w_out = s.outlet.shaft_velocity * (s.silo.diameter / s.silo.outlet_diameter) ** 2
    d_min = float(s.records["solver.delta_t"].source.split("dx_min = ")[1].split()[0])
    assert s.solver.delta_t == pytest.approx(0.5 * d_min / w_out, rel=2e-3)
    assert "Courant 0.5" in s.records["solver.delta_t"].source
    note = next(n for n in s.notes if n.startswith("[solver] pimpleFoam"))
    assert f"{100 / s.solver.delta_t:.3g} steps" in note and "outer (PIMPLE)" in note
    # a short run: at least ten steps
    pimple = "[solver]\nname = 'pimpleFoam'\n"
    short = load_scene(scene_file(tmp_path, BASE, pimple + "end_time = 0.5\n"))
    assert short.solver.delta_t == pytest.approx(0.05)
    assert "capped at end_time/10" in short.records["solver.delta_t"].source
    # a free outlet: Beverloo's velocity scale sqrt(g D_out)
    free = load_scene(scene_file(tmp_path, BASE, "[outlet]\ntype = 'free'\n" + pimple
                                 + "end_time = 100.0\n"))
    assert free.solver.delta_t == pytest.approx(
        0.5 * d_min / math.sqrt(9.81 * s.silo.outlet_diameter), rel=2e-3)
    # PISO (one outer iteration): the explicit viscous term's limit 0.5 dx_min^2/nuMax
    piso = load_scene(scene_file(tmp_path, BASE, "[solver]\nname = 'pimpleFoam'\nend_time = 0.01\n"
                                 "outer_correctors = 1\n"))
    assert piso.solver.delta_t == pytest.approx(0.5 * d_min**2 / piso.model.nu_max, rel=2e-3)
    assert "dx_min^2/nuMax" in piso.records["solver.delta_t"].source
    note = next(n for n in piso.notes if n.startswith("[solver] pimpleFoam"))
    assert f"{0.01 / piso.solver.delta_t:.3g} steps" in note and "PISO" in note
    steady = load_scene(scene_file(tmp_path, BASE))
    assert not any(n.startswith("[solver] simpleFoam") for n in steady.notes)
    assert "solver.outer_correctors" not in steady.records


def test_flat_bottom_and_plane_sections() -> None:
    flat = SiloGeometry("axisymmetric", 2.0, 5.0, 90.0, 0.4)
    counts = MeshCounts(8, 10, 6, 2.0, 2.0)
    quads = section(flat, counts)
    assert [q.name for q in quads] == ["lower-inner", "lower-outer", "shaft-inner", "shaft-outer"]
    bm = extrude(quads, "axisymmetric", counts)
    assert bm.cells == counts.total
    assert {h.cells[0] for h in bm.blocks if "inner" in h.name} == {2}
    # bottom: the inner column is the outlet, the outer column a wall
    assert len(bm.patches["outlet"]) == 1 and len(bm.patches["wall"]) == 3
    plane = extrude(section(SiloGeometry("plane", 2.0, 5.0, 30.0, 0.4), counts), "plane", counts)
    assert plane.patch_type("front") == "empty" and plane.patch_type("axis") == "symmetryPlane"
    assert all(abs(v[1]) < 1e-12 or abs(v[1] - counts.thickness) < 1e-12 for v in plane.vertices)


def test_wedge_vertices_and_debug_views() -> None:
    g = SiloGeometry("axisymmetric", 1.0, 7.0, 20.0, 0.3)
    counts = MeshCounts(8, 49, 11, 2.0, 2.0, wedge_angle_deg=5.0)
    bm = extrude(section(g, counts), "axisymmetric", counts)
    # the axis is collapsed: 3 axis points, 3 x 2 off-axis points
    assert len(bm.vertices) == 9
    half = math.radians(2.5)
    for x, y, _z in bm.vertices:
        r = math.hypot(x, y)
        assert r == 0 or abs(abs(y) / r - math.sin(half)) < 1e-6
    text = bm.summary()
    assert "hopper" in text and "shaft" in text and "wedge" in text
    vtk = bm.vtk().splitlines()
    assert vtk[0] == "# vtk DataFile Version 3.0"
    assert "CELLS 2 18" in vtk
    d = bm.as_dict()
    assert d["blocks"][0] == "hex" and d["blocks"][3] == "simpleGrading"
    assert [name for name, _ in d["boundary"]] == ["wall", "top", "outlet", "front", "back", "axis"]


def test_rounded_transition_section() -> None:
    """The rounding is an arc of radius R tangent to the shaft and to the hopper wall."""
    g = SiloGeometry("axisymmetric", 1.0, 7.0, 20.0, 0.3, transition_radius=0.5)
    alpha = math.radians(20.0)
    t = 0.5 * math.tan(alpha / 2)
    assert g.transition_tangent == pytest.approx(t, rel=1e-12)
    z_low, z_high = g.transition_zone
    assert (z_low, z_high) == pytest.approx((g.hopper_height - t * math.cos(alpha),
                                             g.hopper_height + t))
    counts = MeshCounts(8, 49, 11, 2.0, 2.0, cells_transition=3)
    quads = section(g, counts)
    assert [q.name for q in quads] == ["hopper", "transition", "shaft"]
    hopper, rounded, shaft = quads
    centre = (g.radius - 0.5, z_high)
    mid = rounded.outer_arc
    assert mid is not None
    # the ends and the midpoint are R from the centre; the ends lie on the straight walls
    for p in (rounded.corners[1], rounded.corners[2], mid):
        assert math.dist(p, centre) == pytest.approx(0.5, rel=1e-12)
    r_b, z_b = rounded.corners[1]  # on the hopper wall r = r_out + z tan(alpha)
    assert r_b == pytest.approx(g.outlet_radius + z_b * math.tan(alpha), rel=1e-12)
    assert rounded.corners[2] == (g.radius, z_high)
    assert hopper.corners[2] == rounded.corners[1] and shaft.corners[1] == rounded.corners[2]
    bm = extrude(quads, "axisymmetric", counts)
    assert bm.cells == counts.total == 8 * (49 + 11 + 3)
    edges = bm.as_dict()["edges"]
    assert edges[0::4] == ["arc", "arc"] and len(edges) == 8
    assert "arc" in bm.summary()
    # the sharp corner has no arc and no transition block
    sharp = extrude(section(SiloGeometry("axisymmetric", 1.0, 7.0, 20.0, 0.3), counts),
                    "axisymmetric", counts)
    assert sharp.as_dict()["edges"] == [] and len(sharp.blocks) == 2


def test_rounded_transition_in_a_scene(tmp_path: Path) -> None:
    s = load_scene(PAPER, {"silo.transition_radius": (1.0, "test")})
    assert s.silo.transition_radius == 1.0
    # about the shaft's cell height along the arc (R alpha = 0.35 m; coarse cells 0.125 m)
    assert s.mesh.cells_transition == 3
    # against the sharp corner without its graded zones (a rounding has none)
    sharp = load_scene(PAPER, {"mesh.transition_refinement": (0, "test")})
    assert sharp.mesh.cells_transition == 0 and s.mesh.cells_zone == 0
    assert abs(s.mesh.total - sharp.mesh.total) <= 2 * s.mesh.cells_radial
    with pytest.raises(SceneError, match=r"transition_radius = 20.0 m: the rounding meets"):
        load_scene(PAPER, {"silo.transition_radius": (20.0, "test")})
    flat = scene_file(tmp_path, BASE.replace("hopper_half_angle_deg = 20.0",
                                             "hopper_half_angle_deg = 90.0"))
    with pytest.raises(SceneError, match="expected 0 for a flat bottom"):
        load_scene(flat, {"silo.transition_radius": (0.2, "test")})
    with pytest.raises(SceneError, match=r"transition_radius = -0.1 m?.*expected >= 0"):
        load_scene(PAPER, {"silo.transition_radius": (-0.1, "test")})


def test_geometric_cells() -> None:
    n = geometric_cells(1.0, 2, 2.0, 0.1)
    r = 2.0 ** (1 / (n - 1))
    first = (r - 1) / (r**n - 1)
    assert first * r ** (n - 1) <= 0.1 + 1e-12
    r2 = 2.0 ** (1 / (n - 2))
    first2 = (r2 - 1) / (r2 ** (n - 1) - 1)
    assert first2 * r2 ** (n - 2) > 0.1


def test_friction_keys_with_a_no_slip_wall_are_noted(tmp_path: Path) -> None:
    """A friction angle with type noSlip (e.g. a study varying wall.type) is noted, unused."""
    scene = load_scene(
        scene_file(tmp_path, BASE, "[wall]\nfriction_angle_deg = 20.0\n"),
    )
    assert scene.wall.type == "noSlip" and scene.wall.mu is None
    assert any("friction_angle_deg is not used" in n for n in scene.notes)


@pytest.mark.parametrize(
    ("extra", "replace", "overrides", "lines"),
    [
        # a hopper 0.6 mm high (2 cells) is no hopper: 90 is the flat bottom
        ("", ("hopper_half_angle_deg = 20.0", "hopper_half_angle_deg = 89.9"), {}, [
            "scene.toml: [silo] hopper_half_angle_deg = 89.9: the hopper is 0.000611 m high, "
            "less than one cell of the coarse mesh (0.0625 m = radius/cells_radial): expected "
            "a hopper at least one cell high",
            "90 for a flat bottom, a smaller hopper_half_angle_deg, or a finer [mesh] level"]),
        ("[mesh]\ncells_hopper = 1\n", ("", ""), {}, [
            "scene.toml: [mesh] cells_hopper = 1: expected at least 2 cells up the hopper "
            "(its grading needs two)"]),
        # a 1 mm outlet is 0.016 coarse cells across
        ("", ("outlet_diameter = 0.3", "outlet_diameter = 0.001"), {}, [
            "scene.toml: [silo] outlet_diameter = 0.001 m: 0.016 cells of the coarse mesh "
            "(0.0625 m = radius/cells_radial) across: expected at least 2 cells, "
            "outlet_diameter >= 0.125 m",
            "a finer [mesh] level, or more [mesh] cells_radial, resolves a smaller outlet"]),
        ("", ("[silo]", "particle_size = 0.06\n\n[silo]"), {}, [
            "scene.toml: [silo] outlet_diameter = 0.3 m: 5 particle sizes (0.06 m): expected at "
            "least 6 (Beverloo's law holds above about 6 particle sizes; narrower outlets jam, "
            "and the bulk is no continuum there)"]),
        ("", ("height = 7.0", "height = inf"), {}, [
            "scene.toml: [silo] height = inf: expected a finite number in m"]),
        ("", ("", ""), {"model.eta": (math.nan, "command line --set")}, [
            "command line --set: model.eta = nan: expected a finite number in Pa s"]),
        ("", ("", ""), {"solver.processors": (999, "command line --np")}, [
            "command line --np: solver.processors = 999: the mesh's 520 cells make 0.521 per "
            "processor: expected at most 10 processors (50 cells or more each)",
            "fewer processors, or a finer [mesh] level"]),
    ],
    ids=["hopper-89.9", "one-hopper-cell", "outlet-1mm", "outlet-5-particles", "height-inf",
         "eta-nan", "processors-999"],
)
def test_unresolvable_or_impossible_inputs_are_refused(
    tmp_path: Path, extra: str, replace: tuple[str, str],
    overrides: dict[str, tuple[object, str]], lines: list[str],
) -> None:
    """Inputs that were accepted silently (or failed with a traceback) are one-line errors
    with the limit and what to do."""
    text = BASE.replace(*replace) if replace[0] else BASE
    with pytest.raises(SceneError) as err:
        load_scene(scene_file(tmp_path, text, extra), overrides)
    assert str(err.value).splitlines() == lines


def test_a_finer_mesh_resolves_what_the_coarse_one_cannot(tmp_path: Path) -> None:
    text = BASE.replace("outlet_diameter = 0.3", "outlet_diameter = 0.1")
    with pytest.raises(SceneError, match=r"outlet_diameter >= 0\.125 m"):
        load_scene(scene_file(tmp_path, text))
    fine = load_scene(scene_file(tmp_path, text), {"mesh.level": ("medium", "test")})
    assert fine.silo.outlet_diameter == 0.1 and fine.mesh.cells_radial == 16
    # the largest hopper angle the coarse mesh takes: hopper height = radius/cells_radial
    steep = math.degrees(math.atan(0.35 / 0.0625))
    ok = load_scene(scene_file(tmp_path, BASE), {"silo.hopper_half_angle_deg": (steep - 0.1, "t")})
    assert ok.silo.hopper_height > 0.0625
    with pytest.raises(SceneError, match="less than one cell"):
        load_scene(scene_file(tmp_path, BASE), {"silo.hopper_half_angle_deg": (steep + 0.1, "t")})


def test_processors_beyond_the_cpus_are_noted_not_refused(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr("os.cpu_count", lambda: 2)
    s = load_scene(scene_file(tmp_path), {"solver.processors": (4, "test")})
    assert s.solver.processors == 4
    assert "[solver] processors = 4 is more than the 2 CPUs of this machine: the processes " \
        "share them and the run is slower than on 2" in s.notes
    assert not any("CPUs" in n for n in load_scene(scene_file(tmp_path)).notes)


def test_feeder_keys_with_a_free_outlet_are_noted(tmp_path: Path) -> None:
    s = load_scene(scene_file(tmp_path, BASE, "[outlet]\ntype = 'free'\nshaft_velocity = 0.01\n"))
    assert s.outlet.type == "free" and "outlet.shaft_velocity" not in s.records
    assert s.notes[0] == ('[outlet] shaft_velocity is not used: type = "free" (the discharge is '
                          'gravity\'s; it needs type = "feeder")')
    # the single-phase solvers' free outlet: what its rate is, and what to use instead
    free = load_scene(scene_file(tmp_path, BASE, "[outlet]\ntype = 'free'\n"))
    outlet = [n for n in free.notes if n.startswith("[outlet]")]
    assert len(outlet) == 1 and "not a prediction" in outlet[0]
    assert 'type = "feeder"' in outlet[0] and 'name = "interFoam"' in outlet[0]
    assert not any(n.startswith("[outlet]") for n in load_scene(scene_file(tmp_path)).notes)


def test_coarser_levels_of_a_parallel_case_run_on_one_processor(tmp_path: Path) -> None:
    """foam-bulk run converges the mesh sequence serially; the coarse level's 480 cells on
    the fine case's 16 processors would be refused."""
    path = scene_file(tmp_path, BASE, "[solver]\nprocessors = 16\n")
    fine = load_scene(path, {"mesh.level": ("fine", "test")})
    assert fine.solver.processors == 16
    coarser = sequence_scenes(path, {"mesh.level": ("fine", "test")}, fine)
    assert [s.mesh_level for s in coarser] == ["coarse", "medium"]
    assert [s.solver.processors for s in coarser] == [1, 1]
    assert coarser[0].records["solver.processors"].source.endswith(
        "converges the coarser levels on one processor")


def test_parse_set_types_values_as_the_scene_keys() -> None:
    assert parse_set("silo.height=7") == ("silo.height", 7.0)
    assert isinstance(parse_set("silo.height=7")[1], float)
    assert parse_set("mesh.cells_radial = 12") == ("mesh.cells_radial", 12)
    assert parse_set("model.cap=auto") == ("model.cap", "auto")
    assert parse_set("model.cap=true") == ("model.cap", True)
    assert parse_set("outlet.type=free") == ("outlet.type", "free")
    assert parse_set('outlet.type="free"') == ("outlet.type", "free")
    assert parse_set("model.nu_max=1e4") == ("model.nu_max", 1e4)
    with pytest.raises(SceneError, match=r"--set mesh\.level = 'corse': expected one of"):
        parse_set("mesh.level=corse")
    with pytest.raises(SceneError, match="expected a whole number"):
        parse_set("mesh.cells_radial=8.5")
