"""The public API: every name resolves, and the four stages run through it end to end."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from scenes import EXAMPLE, PAPER

import foam_bulk as fb

EXAMPLE_DIR = EXAMPLE.parent


def test_every_public_name_resolves() -> None:
    for name in fb.__all__:
        assert getattr(fb, name) is not None, name
    assert issubclass(fb.SceneError, fb.FoamBulkError) and issubclass(fb.SceneError, ValueError)
    with pytest.raises(AttributeError, match="no attribute 'fit'"):
        _ = fb.fit  # type: ignore[attr-defined]


@pytest.mark.openfoam
def test_fit_scene_case_run_report(tmp_path: Path) -> None:
    """The paper silo through the API: its shaft's largest stress is Janssen's (K = 1, the
    friction wall's law) within 1 %."""
    fit = fb.fit_material(fb.read_shear_csv(EXAMPLE_DIR / "shear.csv"),
                          fb.read_compaction_csv(EXAMPLE_DIR / "lambda.csv"),
                          rho_s=1400.0, lambda_min_stress=1500.0)
    material = tmp_path / "material.json"
    material.write_text(json.dumps(fb.material_to_json(fit.material)))
    scene = fb.load_scene(PAPER, {"material.file": (str(material), "test")})
    case = fb.write_case(scene, tmp_path / "silo").case
    assert fb.run_case(case).converged
    report = fb.build_report(fb.read_case(case))
    assert report.numbers.ratio_to_janssen == pytest.approx(1.0, abs=0.01)
