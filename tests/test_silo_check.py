"""foam_bulk.post.silo_check's wall-profile comparison against closed forms (no OpenFOAM).

A report holds the wall's face values; the comparison must not depend on where the faces
are (a coarse and a fine sampling of one profile agree), must measure a known change
exactly, and must keep what happens in the switch band apart from the shaft and hopper.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from foam_bulk.errors import ReportError
from foam_bulk.post.silo_check import SWITCH_BAND_DIAMETERS, switch_band_mean, wall_profile_change

Z_T = 1.0  # m, transition height
DIAMETER = 1.0  # m: hydraulic ratio D/4
HALF = SWITCH_BAND_DIAMETERS * DIAMETER


#: a report.json as foam-bulk report writes it (the paper silo, coarse): the template
TEMPLATE = Path(__file__).parent / "data" / "report-paper.json"


def fake_case(root: Path, name: str, faces: int, normal: Callable[[np.ndarray], np.ndarray],
              shear: Callable[[np.ndarray], np.ndarray] | None = None) -> Path:
    """A case directory whose report.json has the given wall profile."""
    case = root / name
    (case / "report").mkdir(parents=True)
    z = (np.arange(faces) + 0.5) * 7.0 / faces  # face centres of a wall 7 m high
    shear = shear or (lambda h: 0.4 * normal(h))
    report = json.loads(TEMPLATE.read_text())
    report["transition_height_m"] = Z_T
    report["profiles"]["wall"] = {
        "height_m": z[::-1].tolist(),  # any order
        "radius_m": [0.5] * faces,
        "part": ["shaft" if h >= Z_T else "hopper" for h in z[::-1]],
        "normal_stress_Pa": normal(z)[::-1].tolist(),
        "shear_stress_Pa": shear(z)[::-1].tolist(),
    }
    (case / "report" / "report.json").write_text(json.dumps(report))
    scene = {"values": {"silo": {"shape": {"value": "axisymmetric"}}},
             "janssen": {"hydraulic_ratio_m": DIAMETER / 4}}
    (case / "scene.json").write_text(json.dumps(scene))
    return case


def linear(z: np.ndarray) -> np.ndarray:
    return 1000.0 + 100.0 * z


def test_band_mean_of_a_linear_profile_is_its_centre_value(tmp_path: Path) -> None:
    case = fake_case(tmp_path, "a", 700, linear)
    assert switch_band_mean(case) == pytest.approx(1000.0 + 100.0 * Z_T, rel=1e-9)


def test_coarse_and_fine_samplings_of_one_profile_agree(tmp_path: Path) -> None:
    coarse = fake_case(tmp_path, "coarse", 35, linear)
    fine = fake_case(tmp_path, "fine", 560, linear)
    c = wall_profile_change(fine, coarse)
    for value in (c.shaft_normal, c.shaft_shear, c.hopper_normal, c.hopper_shear, c.switch_band):
        assert abs(value) < 1e-6, c


def test_a_uniform_change_is_measured_exactly(tmp_path: Path) -> None:
    ref = fake_case(tmp_path, "ref", 140, linear)
    run = fake_case(tmp_path, "run", 280, lambda z: 1.02 * linear(z))
    c = wall_profile_change(run, ref)
    assert c.shaft_normal == pytest.approx(0.02, rel=1e-6)
    assert c.hopper_shear == pytest.approx(0.02, rel=1e-6)
    assert c.switch_band == pytest.approx(0.02, rel=1e-6)


def test_a_peak_at_the_transition_stays_in_the_switch_band(tmp_path: Path) -> None:
    def peaked(z: np.ndarray) -> np.ndarray:
        return linear(z) + 3000.0 * np.clip(1 - np.abs(z - Z_T) / (0.5 * HALF), 0, None)

    ref = fake_case(tmp_path, "ref", 1400, linear)
    run = fake_case(tmp_path, "run", 1400, peaked)
    c = wall_profile_change(run, ref)
    assert c.shaft_normal < 1e-9 and c.hopper_normal < 1e-9
    # the triangle's area 3000 Pa * HALF/2 spread over the band's 2 HALF
    assert c.switch_band == pytest.approx(750.0 / (1000.0 + 100.0 * Z_T), rel=1e-3)


def test_a_case_without_a_report_says_what_to_run(tmp_path: Path) -> None:
    (tmp_path / "bare").mkdir()
    with pytest.raises(ReportError, match="foam-bulk report"):
        switch_band_mean(tmp_path / "bare")


def test_a_report_without_a_key_names_it(tmp_path: Path) -> None:
    case = fake_case(tmp_path, "a", 70, linear)
    path = case / "report" / "report.json"
    report = json.loads(path.read_text())
    del report["profiles"]["wall"]["shear_stress_Pa"]
    path.write_text(json.dumps(report))
    with pytest.raises(ReportError, match=r"json: no key 'profiles\.wall\.shear_stress_Pa'"):
        switch_band_mean(case)
