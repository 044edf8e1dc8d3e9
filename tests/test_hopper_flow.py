"""The hopper in a report of real runs (coarse meshes): EN 1991-4 section 6, the flow
pattern from the velocity field against Jenike; a hopper beyond the mass-flow limit, a flat
bottom and a wedge still get a report; a study sweeps the hopper angle and draws it."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from foamlib import FoamFieldFile
from pngs import assert_real_png
from scenes import PAPER

from foam_bulk.case.scene import load_scene
from foam_bulk.case.writer import write_case
from foam_bulk.cli import main
from foam_bulk.errors import RunError, SceneError
from foam_bulk.openfoam import plugin_library
from foam_bulk.run.runner import results_present, run_case


def _case(tmp: Path, name: str, **values: Any) -> Path:
    """The paper silo on the coarse mesh with ``values`` (dotted keys), run and reported."""
    assert plugin_library().exists(), f"{plugin_library()} missing: run 'make plugin'"
    over = {"mesh.level": ("coarse", "test"), "solver.iterations": (1000, "test")}
    over |= {k.replace("__", "."): (v, "test") for k, v in values.items()}
    case = write_case(load_scene(PAPER, over), tmp / name).case
    try:
        run_case(case, max_time=120.0)
    except RunError:
        assert results_present(case), f"{case}: the run wrote nothing"
    assert main(["report", str(case)]) == 0
    return case


def _report(case: Path) -> dict[str, Any]:
    return dict(json.loads((case / "report" / "report.json").read_text()))


@pytest.fixture(scope="module")
def paper(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return _case(tmp_path_factory.mktemp("hopper"), "paper")


@pytest.mark.openfoam
def test_the_paper_silos_hopper_loads(paper: Path) -> None:
    rep = _report(paper)
    assert rep["converged"]
    h = rep["en1991_hopper"]
    en = rep["en1991"]
    # Table 3.1, largest hopper pressures: K and mu lower, phi_i upper
    assert h["K"] == pytest.approx(en["load_cases"]["vertical"]["K"])
    assert h["mu_h"] == pytest.approx(en["mu_m"] / en["a_mu"])
    assert h["phi_i_deg"] == pytest.approx(1.3 * 29.93, abs=0.02)
    assert h["bottom"] == "steep hopper" and h["S"] == 2 and h["steep"] is True
    assert h["p_vft_Pa"] == pytest.approx(en["at_transition"]["p_vf_Pa"])
    for k in ("F_f", "F_e", "n_f", "n_e", "b", "C_b", "mu_heff"):
        assert isinstance(h[k], float), k
    assert set(h["sources"]) >= {"K", "mu_h", "phi_i", "p_vf", "C_b"}
    wall = rep["profiles"]["wall"]
    hopper = np.array(wall["part"]) == "hopper"
    for key in ("en1991_p_nf_Pa", "en1991_p_ne_Pa", "hopper_en1991_model_p_ne_Pa"):
        values = np.array([math.nan if v is None else v for v in wall[key]])
        assert np.isfinite(values[hopper]).all() and np.isnan(values[~hopper]).all(), key
    # EN 1991-4 6.3.2 on each hopper face, x = z + (h_h - z_t) above the cone's apex
    xi = (np.array(wall["height_m"])[hopper] + h["h_h_m"] - rep["transition_height_m"]) \
        / h["h_h_m"]
    for case, f, n in (("p_nf", h["F_f"], h["n_f"]), ("p_ne", h["F_e"], h["n_e"])):
        p_v = (h["unit_weight_N_m3"] * h["h_h_m"] / (n - 1) * (xi - xi**n)
               + h["p_vft_Pa"] * xi**n)
        drawn = np.array(wall[f"en1991_{case}_Pa"], dtype=float)[hopper]
        np.testing.assert_allclose(drawn, f * p_v, rtol=1e-9)
    m = h["model"]
    assert m["mu_h"] == pytest.approx(0.40, abs=1e-3) and m["phi_i_deg"] == pytest.approx(29.93,
                                                                                        abs=0.01)
    # the simulation's own vertical stress at the transition: below Janssen's (the switch)
    assert 0.5 * rep["max_shaft_vertical_stress_Pa"] < m["p_vft_Pa"] < rep[
        "max_shaft_vertical_stress_Pa"]
    mean = rep["hopper_mean_normal_stress_Pa"]
    ratio = rep["hopper_mean_normal_ratio_to_en1991_model"]
    assert 0 < mean < rep["switch_stress_peak_Pa"] and 0.3 < ratio < 1.5
    assert rep["units"]["hopper_mean_normal_stress_Pa"] == "Pa"
    assert any("EN 1991-4's hopper loads" in v for v in rep["verdict"])


@pytest.mark.openfoam
def test_the_paper_silo_runs_in_mass_flow_as_jenike_says(paper: Path) -> None:
    rep = _report(paper)
    assert rep["flow_pattern"] == "mass" and rep["stagnant_hopper_wall_fraction"] == 0.0
    assert rep["flow_channel_boundary_m"] is None
    # Jenike for the 20 deg hopper and the 21.8 deg wall (docs/study.md: 23.4 deg)
    assert rep["jenike_mass_flow_limit_deg"] == pytest.approx(23.4, abs=0.1)
    assert rep["flow_pattern_jenike"] == "mass" and rep["flow_pattern_agrees_with_jenike"]
    assert "critical consolidation" in rep["jenike_delta_source"]
    # the slide ratio is the wall patch's own slip over its layer's mean downward velocity:
    # the wall's U of the written time, read here with foamlib
    wall = rep["profiles"]["wall"]
    t = paper / f"{rep['time']:g}"
    slip = np.linalg.norm(np.asarray(FoamFieldFile(t / "U").boundary_field["wall"]["value"],
                                     dtype=float), axis=1)
    ratio = np.array(wall["slide_ratio"])
    hopper = np.array(wall["part"]) == "hopper"
    assert np.all(ratio[hopper] > 0.01)
    # the shaft slides as a plug at the shaft velocity: its slip over the section's mean ~ 1
    assert np.median(ratio[~hopper]) == pytest.approx(1.0, abs=0.02)
    assert np.sort(slip).max() > 0.0
    assert any("mass flow" in v and "they agree" in v for v in rep["verdict"])


@pytest.mark.openfoam
def test_a_hopper_beyond_the_mass_flow_limit_is_funnel_flow(tmp_path: Path) -> None:
    case = _case(tmp_path, "wide", silo__hopper_half_angle_deg=50.0,
                 wall__friction_angle_deg=30.0)
    rep = _report(case)
    assert rep["flow_pattern"] == "funnel" and rep["flow_pattern_jenike"] == "funnel"
    assert rep["flow_pattern_agrees_with_jenike"] is True
    assert 0.5 < rep["stagnant_hopper_wall_fraction"] <= 1.0
    assert rep["jenike_mass_flow_limit_deg"] < 50.0
    assert rep["en1991_hopper"]["bottom"] == "shallow hopper"
    text = (case / "report" / "report.md").read_text()
    assert "**funnel flow**" in text and "funnel flow" in " ".join(rep["verdict"])
    assert_real_png(case / "report" / "section.png")


@pytest.mark.openfoam
def test_a_flat_bottom_gets_funnel_flow_and_p_vft(tmp_path: Path) -> None:
    case = _case(tmp_path, "flat", silo__hopper_half_angle_deg=90.0)
    rep = _report(case)
    h = rep["en1991_hopper"]
    assert h["bottom"] == "flat bottom" and h["model"] is None and h["F_e"] is None
    assert h["p_vft_Pa"] == pytest.approx(h["C_b"] * rep["en1991"]["at_transition"]["p_vf_Pa"])
    bottom = rep["profiles"]["bottom"]
    assert bottom["en1991_p_vft_Pa"] == pytest.approx([h["p_vft_Pa"]] * len(bottom["radius_m"]))
    assert "en1991_p_ne_Pa" in rep["profiles"]["wall"]
    assert rep["hopper_mean_normal_stress_Pa"] is None
    # the bottom outside the outlet rests: funnel flow, as Jenike says of a flat bottom
    assert rep["flow_pattern"] == "funnel" and rep["flow_pattern_jenike"] == "funnel"
    assert rep["stagnant_hopper_wall_fraction"] > 0.5 and rep["flow_channel_boundary_m"]
    assert any("flat bottom: p_vft" in v for v in rep["verdict"])
    assert_real_png(case / "report" / "wall_stress.png")


@pytest.mark.openfoam
def test_a_wedge_hopper(tmp_path: Path) -> None:
    case = _case(tmp_path, "slot", silo__shape="plane", silo__hopper_half_angle_deg=30.0)
    rep = _report(case)
    h = rep["en1991_hopper"]
    assert h["S"] == 1 and h["model"]["F_e"] > 0
    assert rep["flow_pattern"] in ("mass", "funnel")
    assert rep["jenike_mass_flow_limit_deg"] is None and rep["flow_pattern_jenike"] is None
    assert rep["flow_pattern_agrees_with_jenike"] is None
    assert any("plane hopper" in note for note in rep["notes"])


@pytest.mark.openfoam
def test_a_study_sweeps_the_hopper_angle_and_draws_the_stagnant_share(tmp_path: Path) -> None:
    out = tmp_path / "study"
    assert main(["study", str(PAPER), "--mesh", "coarse", "--nu-max", "3e4", "--vary",
                 "silo.hopper_half_angle_deg=20,50", "--set", "wall.friction_angle_deg=30",
                 "--quantity", "stagnant_hopper_wall_fraction", "--max-time", "60", "-q",
                 "-o", str(out)]) == 0
    with (out / "study.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert [r["flow_pattern"] for r in rows] == ["mass", "funnel"]
    assert float(rows[0]["stagnant_hopper_wall_fraction"]) == 0.0
    assert float(rows[1]["stagnant_hopper_wall_fraction"]) > 0.5
    assert all(float(r["jenike_mass_flow_limit_deg"]) < 20.0 for r in rows)
    assert [r["flow_pattern_jenike"] for r in rows] == ["funnel", "funnel"]
    assert_real_png(out / "pareto.png")


def test_the_wall_normal_stress_key_reaches_0_u(tmp_path: Path) -> None:
    """[wall] normal_stress = "total" writes the plug-in's normalStress; another value is
    refused naming the key (no OpenFOAM started)."""
    scene = load_scene(PAPER, {"wall.normal_stress": ("total", "test")})
    case = write_case(scene, tmp_path / "total").case
    text = (case / "0" / "U").read_text()
    assert "normalStress" in text and "total" in text
    default = write_case(load_scene(PAPER), tmp_path / "default").case
    assert "normalStress" not in (default / "0" / "U").read_text()
    refused = r"wall.normal_stress = 'sigma': expected one of 'pressure', 'total'"
    with pytest.raises(SceneError, match=refused):
        load_scene(PAPER, {"wall.normal_stress": ("sigma", "test")})


@pytest.mark.openfoam
def test_a_friction_wall_on_its_whole_normal_stress(tmp_path: Path) -> None:
    """normalStress total: the hopper wall's friction acts on sigma_n = p - 2 nu D_nn, so
    the sliding faces carry tau_w = mu sigma_n (with p, about 0.7 mu sigma_n); a bad value
    stops the solver at read time with a FatalIOError."""
    total = _report(_case(tmp_path, "total", wall__normal_stress="total"))
    plain = _report(_case(tmp_path, "pressure"))

    def mobilised(rep: dict[str, Any]) -> float:
        wall = rep["profiles"]["wall"]
        hop = np.array(wall["part"]) == "hopper"
        tau = np.array(wall["shear_stress_Pa"])[hop][:-1]  # the switch's face left out
        sn = np.array(wall["normal_stress_Pa"])[hop][:-1]
        return float(np.median(tau / (0.4 * sn)))

    assert total["converged"] and mobilised(total) == pytest.approx(1.0, abs=0.03)
    assert mobilised(plain) < 0.85
    assert any("normalStress total" in note for note in total["notes"])
    bad = write_case(load_scene(PAPER, {"mesh.level": ("coarse", "test"),
                                        "solver.iterations": (2, "test")}), tmp_path / "bad").case
    u = (bad / "0" / "U").read_text().replace("relax           0.3;",
                                              "relax           0.3;\n        normalStress sigma;")
    (bad / "0" / "U").write_text(u)
    with pytest.raises(RunError):
        run_case(bad, max_time=60.0)
    log = (bad / "log.simpleFoam").read_text()
    assert "FOAM FATAL IO ERROR" in log
    assert "keyword normalStress = sigma: expected pressure or total" in log
