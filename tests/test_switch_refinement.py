"""The switch zone: the mesh graded towards a sharp shaft-hopper corner ([mesh]
transition_refinement) and the switch band's Richardson extrapolation across a refinement
series (report.json's switch_band_gci and switch_band_extrapolated_Pa).

Without OpenFOAM: the blocks of the graded zones (the cell at the corner 2^k times shorter
than the shaft's, the zones' far cells no taller than the shaft's), the scene key's checks,
the series' GCI from numbers worked by hand and the verdict's sentence. With OpenFOAM: a
short silo on the fine level through its mesh sequence, whose report extrapolates the band
across CASE/sequence, and ``foam-bulk report --series`` with the same levels named.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import pytest
from scenes import MINIMAL_SCENE, PAPER

from foam_bulk.case.blocks import extrude, section
from foam_bulk.case.mesh import ZONE_DIAMETERS, smallest_cell
from foam_bulk.case.scene import default_value, load_scene
from foam_bulk.case.writer import block_mesh
from foam_bulk.errors import SceneError
from foam_bulk.post.series import Member, summarise
from foam_bulk.study import RunOptions, analyse_matrix, matrix_specs, parse_axis, run_matrix
from foam_bulk.study.axes import CaseSpec
from foam_bulk.study.classify import CaseResult, FlowState, classify

#: the paper silo's friction wall, tan(phi_w) = 0.4
FRICTION_WALL = """
[wall]
type = "friction"
friction_angle_deg = 21.8
"""

KEY = "mesh.transition_refinement"


def _vertical_edges(quad_corners: tuple[tuple[float, float], ...], n: int, ratio: float
                    ) -> list[float]:
    """The cell heights of a graded vertical edge (blockMesh's expansion ratio)."""
    length = quad_corners[2][1] - quad_corners[1][1]
    if n == 1 or ratio == 1:
        return [length / n] * n
    r = ratio ** (1 / (n - 1))
    first = length * (r - 1) / (r**n - 1)
    return [first * r**i for i in range(n)]


@pytest.mark.parametrize("k", [1, 3, 5])
def test_graded_zones_either_side_of_the_corner(k: int) -> None:
    scene = load_scene(PAPER, {KEY: (k, "test"), "mesh.level": ("medium", "test")})
    flat = load_scene(PAPER, {KEY: (0, "test"), "mesh.level": ("medium", "test")})
    m, silo = scene.mesh, scene.silo
    quads = {q.name: q for q in section(silo, m)}
    assert list(quads) == ["hopper", "hopper-zone", "shaft-zone", "shaft"]
    z_t, zh = silo.hopper_height, ZONE_DIAMETERS * silo.diameter
    assert quads["hopper-zone"].corners[2] == pytest.approx((silo.radius, z_t))
    assert quads["hopper-zone"].corners[0][1] == pytest.approx(z_t - zh)
    assert quads["shaft-zone"].corners[2][1] == pytest.approx(z_t + zh)
    dz = (silo.height - z_t - zh) / m.cells_shaft  # the shaft's cells above the zone
    up = _vertical_edges(quads["shaft-zone"].corners, m.cells_zone, m.zone_ratio)
    down = _vertical_edges(quads["hopper-zone"].corners, m.cells_zone, 1 / m.zone_ratio)
    assert up[0] == pytest.approx(down[-1]) and up[-1] == pytest.approx(down[0])
    # the corner's cells 2^k shorter than the zone's far ones, those no taller than the shaft's
    assert up[-1] / up[0] == pytest.approx(2**k)
    assert up[-1] <= dz * (1 + 1e-9) and up[-1] > dz / 1.5
    assert sum(up) == pytest.approx(zh)
    assert smallest_cell(silo, m) <= up[0] * (1 + 1e-9)
    # the zones add rows, not columns
    assert m.total == m.cells_radial * m.cells_vertical == block_mesh(scene).cells
    assert flat.mesh.total < m.total < 1.5 * flat.mesh.total
    assert m.cells_radial == flat.mesh.cells_radial


def test_refinement_of_a_rounded_or_flat_bottom_is_not_applied(tmp_path: Path) -> None:
    rounded = load_scene(PAPER, {KEY: (3, "test"), "silo.transition_radius": (2.0, "test")})
    assert rounded.mesh.cells_zone == 0 and rounded.mesh.zone_ratio == 1.0
    assert any("transition_refinement = 3 is not applied" in n and "rounded" in n
               for n in rounded.notes)
    default = load_scene(PAPER, {"silo.transition_radius": (2.0, "test")})
    assert not any("transition_refinement" in n for n in default.notes)
    quads = section(rounded.silo, rounded.mesh)
    assert [q.name for q in quads] == ["hopper", "transition", "shaft"]
    text = PAPER.read_text().replace("hopper_half_angle_deg = 20.0",
                                     "hopper_half_angle_deg = 90.0")
    text = text.replace('file = "../example-powder',
                        f'file = "{PAPER.parent.parent}/example-powder')
    flat_file = tmp_path / "flat.toml"
    flat_file.write_text(text)
    flat = load_scene(flat_file, {KEY: (2, "test")})
    assert flat.mesh.cells_zone == 0
    bm = extrude(section(flat.silo, flat.mesh), "axisymmetric", flat.mesh)
    assert bm.cells == flat.mesh.total


@pytest.mark.parametrize("value", [-1, 7])
def test_a_bad_refinement_is_named(value: int) -> None:
    with pytest.raises(SceneError, match=rf"transition_refinement = {value}.*expected an "
                       r"integer in \[0, 6\]"):
        load_scene(PAPER, {KEY: (value, "test")})


def test_the_default_grades_every_level() -> None:
    k = default_value(KEY)
    assert isinstance(k, int) and k > 0
    for level in ("coarse", "medium", "fine"):
        m = load_scene(PAPER, {"mesh.level": (level, "test")}).mesh
        assert m.cells_zone > 0 and m.zone_ratio == 2**k


def test_a_filling_case_has_no_series(tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                      ) -> None:
    """report --series on a filling case is refused in one line, before anything is read."""
    from foam_bulk.cli import main

    case = tmp_path / "filled"
    assert main(["make-case", str(PAPER), "--load-case", "filling", "-o", str(case), "-q"]) == 0
    capsys.readouterr()
    assert main(["report", str(case), "--no-render", "--series", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"foam-bulk report: error: --series: {case} "
                                               "is a filling case"), err
    assert not (case / "report").exists()


# ----------------------------------------------------------------- the series' Richardson


def _members(bands: list[float], cells: list[int], converged: list[bool] | None = None
             ) -> list[Member]:
    ok = converged or [True] * len(bands)
    return [Member(Path(f"case{i}"), lv, n, b, c) for i, (lv, n, b, c) in
            enumerate(zip(["coarse", "medium", "fine", "xfine"], cells, bands, ok, strict=False))]


def test_series_gci_by_hand() -> None:
    # r = 2 (cells x4 in 2-D), e32 = 40, e21 = 10: p = 2, f_ext = 1000 + 10/3, GCI 1.25
    # (10/1000)/3 = 0.41667 %
    s = summarise(_members([950.0, 990.0, 1000.0], [500, 2000, 8000]))
    assert s.convergence == "monotonic"
    assert s.order == pytest.approx(2.0, rel=1e-9)
    assert s.extrapolated_Pa == pytest.approx(1000.0 + 10.0 / 3.0, rel=1e-12)
    assert s.gci == pytest.approx(1.25 * 0.01 / 3.0, rel=1e-9)
    assert s.levels == ["coarse", "medium", "fine"] and s.cells == [500, 2000, 8000]
    # four levels: the three finest
    four = summarise(_members([900.0, 950.0, 990.0, 1000.0], [125, 500, 2000, 8000]))
    assert four.gci == pytest.approx(s.gci) and len(four.band_Pa) == 4


def test_series_that_cannot_say() -> None:
    osc = summarise(_members([1000.0, 990.0, 995.0], [500, 2000, 8000]))
    assert osc.convergence == "oscillatory" and osc.gci is None and osc.extrapolated_Pa is None
    assert osc.uncertainty == pytest.approx(5.0 / 995.0)  # half the range (Stern et al. 2001)
    div = summarise(_members([1000.0, 990.0, 970.0], [500, 2000, 8000]))
    assert div.convergence == "divergent" and div.uncertainty is None
    two = summarise(_members([950.0, 990.0], [500, 2000]))
    assert two.convergence == "too few levels" and "Richardson needs three" in two.note
    failed = summarise(_members([950.0, 990.0, 1000.0], [500, 2000, 8000], [True, True, False]))
    assert failed.gci is None and "the case itself did not converge" in failed.note
    # a coarser level that did not converge leaves too few
    hole = summarise(_members([950.0, 990.0, 1000.0], [500, 2000, 8000], [False, True, True]))
    assert hole.gci is None and hole.convergence == "too few levels"
    assert not math.isnan(hole.band_Pa[0])


def test_the_verdict_states_the_uncertainty() -> None:
    from foam_bulk.post.verdict import _band_uncertainty

    class N:
        switch_band_series = summarise(_members([950.0, 990.0, 1000.0], [500, 2000, 8000]))
        switch_band_gci = switch_band_series.gci
        switch_band_extrapolated_Pa = switch_band_series.extrapolated_Pa

    text = _band_uncertainty(N())  # type: ignore[arg-type]
    assert "discretisation uncertainty (GCI) of 0.42 %" in text
    assert "coarse/medium/fine" in text and "extrapolated 1 kPa" in text

    class Osc:
        switch_band_series = summarise(_members([1000.0, 990.0, 995.0], [500, 2000, 8000]))
        switch_band_gci = None
        switch_band_extrapolated_Pa = None

    text = _band_uncertainty(Osc())  # type: ignore[arg-type]
    assert "within 0.5 % (half the range of the coarse/medium/fine meshes, which oscillate" \
        in text and "+0.51 %" in text

    class Alone:
        switch_band_series = None
        switch_band_gci = None
        switch_band_extrapolated_Pa = None

    assert "three mesh levels" in _band_uncertainty(Alone())  # type: ignore[arg-type]


# ----------------------------------------------------------------- the study's axis

BAND = "switch_band_mean_normal_stress_Pa"


def _case(spec: CaseSpec, band: float, seconds: float, cells: int) -> CaseResult:
    r = CaseResult(spec, Path(spec.name), "converged", True, "", 100, seconds, cells,
                   {BAND: band}, FlowState(0.5, 0.5, 0.1))
    r.classification, _ = classify(r)
    return r


def test_study_recommends_the_cheapest_refinement_within_2_percent_of_richardson() -> None:
    # refinement 3: the band 950, 990, 1000 Pa on 500, 2000, 8000 cells: p = 2, f_ext =
    # 1003.333 Pa (test_series_gci_by_hand); errors: fine 0.332 %, medium 1.329 %, coarse
    # 5.316 %. Refinement 0: 700, 800, 880 Pa, 12.3 % off on the fine mesh. Cheapest within
    # 1 %: fine, refinement 3 (40 s); within 2 % and 5 %: medium, refinement 3 (4 s).
    axes = [parse_axis("mesh.level", "coarse,medium,fine", "--mesh"),
            parse_axis(KEY, "0,3", "--vary")]
    data = {(0, "coarse"): (700.0, 0.5, 480), (0, "medium"): (800.0, 2.0, 1900),
            (0, "fine"): (880.0, 10.0, 7600), (3, "coarse"): (950.0, 1.0, 500),
            (3, "medium"): (990.0, 4.0, 2000), (3, "fine"): (1000.0, 40.0, 8000)}
    results = [_case(s, *data[(s.get(KEY), s.get("mesh.level"))]) for s in matrix_specs(axes)]
    a = analyse_matrix(results, axes, quantity=BAND)
    names = {(s.get(KEY), s.get("mesh.level")): s.name for s in matrix_specs(axes)}
    assert a.reference == names[(3, "fine")]
    assert a.best_estimate == pytest.approx(1000.0 + 10.0 / 3.0, rel=1e-12)
    err = {k: v["error"] for k, v in a.errors.items()}
    assert err[names[(3, "medium")]] == pytest.approx(1 - 990.0 / (1000.0 + 10.0 / 3.0))
    assert err[names[(0, "fine")]] == pytest.approx(1 - 880.0 / (1000.0 + 10.0 / 3.0))
    assert a.cheapest == {"1%": names[(3, "fine")], "2%": names[(3, "medium")],
                          "5%": names[(3, "medium")]}
    rec = next(line for line in a.recommendation if line.startswith("recommendation:"))
    assert rec.startswith("recommendation: medium mesh, transition_refinement 3: within 1.3 %")
    assert any("Richardson-extrapolated value" in line and BAND in line
               for line in a.recommendation)
    # each refinement is a group of its own: Richardson across its three meshes
    by_k = {g.settings[0][1]: g for g in a.groups}
    assert by_k[0].convergence is not None and by_k[3].convergence is not None
    assert by_k[0].convergence.convergence == "monotonic"


@pytest.mark.openfoam
def test_study_runs_the_refinement_as_an_axis(tmp_path: Path) -> None:
    """One real run of the axis on the coarse mesh: the refinements are cases of their own,
    with more cells the more they refine, each report's band, and a recommendation."""
    scene = tmp_path / "scene.toml"
    scene.write_text(MINIMAL_SCENE + FRICTION_WALL)
    axes = [parse_axis("mesh.level", "coarse", "--mesh"), parse_axis(KEY, "0,1,2", "--vary")]
    study = run_matrix(scene, tmp_path / "study", axes, options=RunOptions(max_time=120.0),
                       quantity=BAND)
    assert study.complete and study.analysis is not None
    rows = {int(r[KEY]): r for r in csv.DictReader(open(tmp_path / "study" / "study.csv"))}
    assert sorted(rows) == [0, 1, 2]
    cells = [int(rows[k]["cells"]) for k in (0, 1, 2)]
    assert cells[0] < cells[1] < cells[2]
    bands = []
    for k in (0, 1, 2):
        assert rows[k]["classification"] == "converged", rows[k]["reason"]
        rep = json.loads((tmp_path / "study" / "cases" / rows[k]["case"] / "report"
                          / "report.json").read_text())
        assert rep["cells"] == cells[k]
        bands.append(rep[BAND])
    # the coarse band grows towards the refined corner's (bench-silo: 2973 -> 3409 Pa at 2)
    assert bands[0] < bands[1] < bands[2]
    assert study.analysis.quantity == BAND
    assert any(line.startswith("recommendation:") for line in study.analysis.recommendation)


# ----------------------------------------------------------------- a real series

#: a short silo (a 2 m shaft above the paper silo's hopper): the fine level in seconds
SHORT = MINIMAL_SCENE.replace("height = 7.0", "height = 3.0") + FRICTION_WALL


@pytest.fixture(scope="module")
def sequenced(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The short silo on the fine level, its coarse and medium levels in CASE/sequence."""
    from foam_bulk.case.scene import sequence_scenes
    from foam_bulk.case.writer import write_case
    from foam_bulk.run.runner import run_case

    root = tmp_path_factory.mktemp("series")
    scene_path = root / "scene.toml"
    scene_path.write_text(SHORT)
    over = {"mesh.level": ("fine", "test")}
    scene = load_scene(scene_path, over)
    case = write_case(scene, root / "short", sequence=sequence_scenes(scene_path, over, scene)).case
    run_case(case)
    return case


@pytest.mark.openfoam
def test_report_extrapolates_the_band_across_the_mesh_sequence(
        sequenced: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from foam_bulk.cli import main
    from foam_bulk.study.richardson import grid_convergence

    assert main(["report", str(sequenced), "--no-render"]) == 0
    out = capsys.readouterr().out
    rep = json.loads((sequenced / "report" / "report.json").read_text())
    s = rep["switch_band_series"]
    assert s["levels"] == ["coarse", "medium", "fine"] and all(s["converged"])
    assert s["cells"][0] < s["cells"][1] < s["cells"][2] == rep["cells"]
    assert s["band_Pa"][-1] == pytest.approx(rep[BAND], rel=1e-12)
    # each level's band is its own report's (the coarse level's report by itself)
    assert main(["report", str(sequenced / "sequence" / "coarse"), "--no-render",
                 "-o", str(tmp_path / "coarse")]) == 0
    coarse = json.loads((tmp_path / "coarse" / "report.json").read_text())
    assert s["band_Pa"][0] == pytest.approx(coarse[BAND], rel=1e-12)
    assert "switch_band_series" not in coarse  # no coarser level of its own
    # the graded corner converges: monotonic, GCI below 5 % (bench-silo: 0.8-1.6 %)
    g = grid_convergence(s["band_Pa"], s["cells"])
    assert s["convergence"] == g.convergence == "monotonic", s
    assert rep["switch_band_gci"] == pytest.approx(g.gci_fine, rel=1e-12)
    assert rep["switch_band_gci"] < 0.05
    assert rep["switch_band_extrapolated_Pa"] == pytest.approx(g.extrapolated, rel=1e-12)
    assert any("discretisation uncertainty (GCI)" in v for v in rep["verdict"])
    assert "GCI" in out and "coarse/medium/fine" in out
    # the same levels named on the command line give the same numbers
    named = tmp_path / "named"
    assert main(["report", str(sequenced), "--no-render", "-o", str(named), "--series",
                 str(sequenced / "sequence" / "coarse"),
                 str(sequenced / "sequence" / "medium")]) == 0
    again = json.loads((named / "report.json").read_text())
    assert again["switch_band_gci"] == pytest.approx(rep["switch_band_gci"], rel=1e-12)


@pytest.mark.openfoam
def test_a_series_member_of_another_scene_is_refused(
        sequenced: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import shutil

    from foam_bulk.cli import main

    other = tmp_path / "other"
    shutil.copytree(sequenced / "sequence" / "coarse", other)
    scene = json.loads((other / "scene.json").read_text())
    scene["values"]["wall"]["friction_angle_deg"]["value"] = 30.0
    (other / "scene.json").write_text(json.dumps(scene))
    before = (sequenced / "report" / "report.json").read_bytes() \
        if (sequenced / "report" / "report.json").is_file() else None
    assert main(["report", str(sequenced), "--no-render", "--series", str(other),
                 str(sequenced / "sequence" / "medium")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[0].startswith(f"foam-bulk report: error: --series {other}: not the same scene")
    assert "[wall] friction_angle_deg = 30.0" in err[0]
    after = (sequenced / "report" / "report.json").read_bytes() \
        if (sequenced / "report" / "report.json").is_file() else None
    assert after == before  # nothing overwritten
    assert main(["report", str(sequenced), "--no-render", "--series",
                 str(tmp_path / "nowhere")]) == 2
    assert "--series" in capsys.readouterr().err.splitlines()[0]
