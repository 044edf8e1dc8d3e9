"""The example powder end to end: its data is what make_data.py says, its material.json is
what ``foam-bulk fit`` makes of it, and the four pictures are real, non-blank PNGs."""

from __future__ import annotations

import importlib.util
import json
import math
import shutil
from pathlib import Path

import numpy as np
import pytest
from matplotlib import image
from numbers_tree import assert_same_numbers

from foam_bulk.cli import main
from foam_bulk.fitting.fit import fit_material
from foam_bulk.fitting.lab_data import (
    compaction_csv_text,
    parse_compaction_csv,
    parse_shear_csv,
    shear_csv_text,
)
from foam_bulk.fitting.plots import PLOT_NAMES, plot_fit
from foam_bulk.model.drucker_prager import tan_phi_beta_of_phi_i
from foam_bulk.model.synthetic import synthesise_lambda_test, synthesise_loci

EXAMPLE = Path(__file__).resolve().parents[1] / "cases" / "example-powder"
COMMAND = ["--compaction", "lambda.csv", "--rho-s", "1400", "--lambda-min-stress", "1500"]


def _assert_real_png(path: Path) -> None:
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", path
    pixels = image.imread(path)[..., :3]
    assert pixels.shape[0] > 300 and pixels.shape[1] > 400, (path, pixels.shape)
    assert float(pixels.std()) > 0.05, path  # not blank
    # ink everywhere: the picture is not one small drawing in a white page
    ink = (pixels < 0.9).any(axis=-1)
    rows, cols = np.nonzero(ink)
    assert rows.max() - rows.min() > 0.8 * pixels.shape[0], path
    assert cols.max() - cols.min() > 0.8 * pixels.shape[1], path
    # colour: the loci are drawn in colour, not only black on white
    spread = pixels.max(axis=-1) - pixels.min(axis=-1)
    assert (spread > 0.3).mean() > 0.001, path


def test_example_data_is_what_make_data_says() -> None:
    spec = importlib.util.spec_from_file_location("make_data", EXAMPLE / "make_data.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    shear, lam = module.texts()
    assert shear == (EXAMPLE / "shear.csv").read_text(encoding="utf-8")
    assert lam == (EXAMPLE / "lambda.csv").read_text(encoding="utf-8")
    assert "SYNTHETIC" in shear.splitlines()[0] and "SYNTHETIC" in lam.splitlines()[0]


def test_example_fit_and_pictures(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                  monkeypatch: pytest.MonkeyPatch) -> None:
    for name in ("shear.csv", "lambda.csv"):
        shutil.copy(EXAMPLE / name, tmp_path / name)
    monkeypatch.chdir(tmp_path)
    rc = main(["fit", "shear.csv", *COMMAND, "-o", "material.json", "--plots", "plots"])
    out = capsys.readouterr().out
    assert rc == 0
    assert "tan_phi_beta" in out and "R0" in out and "pictures in plots" in out
    made = json.loads((tmp_path / "material.json").read_text())
    shipped = json.loads((EXAMPLE / "material.json").read_text())
    # the shipped file is this command's output (floats to the last digits a CPU may change)
    assert_same_numbers(made, shipped)
    for name in PLOT_NAMES:
        _assert_real_png(tmp_path / "plots" / name)
    # the fit recovers the chosen parameters within its intervals
    dp, ci = made["drucker_prager"], made["fit_quality"]["ci95"]
    chosen = {"d0": 300.0, "md": 0.2, "Gamma": 0.0143, "tan_phi_beta": 0.8320502943378437}
    for key, value in chosen.items():
        assert ci[key][0] <= value <= ci[key][1], (key, dp[key], ci[key])
    assert made["compaction"]["lambda"] == pytest.approx(0.5, abs=0.005)


def test_plots_with_two_loci_and_a_cohesionless_locus(tmp_path: Path) -> None:
    """Edge cases still draw: no confidence bands (2 loci) and c < 0 (no fc circle)."""
    tpb = tan_phi_beta_of_phi_i(math.radians(30.0))
    params = {"tan_phi_beta": tpb, "d0": -0.22 * 2000.0, "md": 0.2, "rho_b0": 480.0,
              "Gamma": 0.0143, "rho_s": 1400.0, "p0": 1000.0}
    loci = synthesise_loci([2000.0, 8000.0], **params)  # d < 0, so c < 0, at the first
    rho_b_lambda = 480.0 - 1400.0 * 0.0143 * math.log(1.04)  # p_lambda = 1.04 p_e
    steps = synthesise_lambda_test([3000.0, 8000.0, 20000.0], lambda_=0.5,
                                   rho_b_lambda=rho_b_lambda, rho_s=1400.0, Gamma=0.0143,
                                   p0=1000.0)
    res = fit_material(parse_shear_csv(shear_csv_text(loci)),
                       parse_compaction_csv(compaction_csv_text(steps)), rho_s=1400.0)
    assert any("only 2 yield loci" in w for w in res.material.warnings)
    assert any("c = " in w and "<= 0" in w for w in res.material.warnings)
    assert res.material.loci[0].ffc is None
    for path in plot_fit(res, tmp_path / "plots"):
        _assert_real_png(path)


def test_same_numbers_tolerates_last_digits_only() -> None:
    """The comparison of computed floats passes last-digit noise and fails real changes."""
    shipped = {"R0": 0.16997580115359356, "loci": [{"n": 3, "kind": "shear", "R": 0.1959}]}
    assert_same_numbers({"R0": 0.16997580115359362,
                         "loci": [{"n": 3, "kind": "shear", "R": 0.1959}]}, shipped)
    for wrong in ({"R0": 0.169976, "loci": [{"n": 3, "kind": "shear", "R": 0.1959}]},
                  {"R0": 0.16997580115359356, "loci": [{"n": 4, "kind": "shear", "R": 0.1959}]},
                  {"R0": 0.16997580115359356, "loci": []}):
        with pytest.raises(AssertionError):
            assert_same_numbers(wrong, shipped)
