"""Unit tests of the model's equations (foam_bulk.model.material) and of material.json."""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from foam_bulk.errors import FitError
from foam_bulk.fitting.regression import line_fit
from foam_bulk.model.drucker_prager import (
    c_of_d,
    c_of_fc,
    cap_R,
    cap_R_through,
    cohesion_d,
    d_of_c,
    fc_of_c,
    mohr_circle_tangent,
    p_e_of_principal,
    p_of_rho_b,
    phi_i_of_tan_phi_beta,
    q0_cone_cap,
    q_lambda_of,
    rho_b_of_p,
    tan_phi_beta_of_phi_i,
)
from foam_bulk.model.material import SCHEMA, load_material, material_from_json

ROOT = Path(__file__).resolve().parents[1]


def test_eq11_eq12_by_hand() -> None:
    # phi_i = 30 deg: sin = 1/2, sqrt(1 + 1/12) = sqrt(13/12)
    phi = math.radians(30.0)
    assert tan_phi_beta_of_phi_i(phi) == pytest.approx(math.sqrt(3) / 2 / math.sqrt(13 / 12))
    assert d_of_c(100.0, phi) == pytest.approx(math.sqrt(3) * math.sqrt(3) / 2 / math.sqrt(13 / 12)
                                               * 100.0)
    assert phi_i_of_tan_phi_beta(tan_phi_beta_of_phi_i(phi)) == pytest.approx(phi)
    assert c_of_d(d_of_c(123.0, phi), phi) == pytest.approx(123.0)
    with pytest.raises(FitError, match=r"outside \[0, 1.5\)"):
        phi_i_of_tan_phi_beta(1.5)


@given(st.floats(0.0, 89.0))
def test_eq11_is_monotonic_and_invertible(phi_deg: float) -> None:
    phi = math.radians(phi_deg)
    t = tan_phi_beta_of_phi_i(phi)
    assert 0.0 <= t < 1.5
    assert phi_i_of_tan_phi_beta(t) == pytest.approx(phi, abs=1e-9)


def test_eq8_uniaxial_circle_is_tangent_to_the_locus() -> None:
    phi, c = math.radians(35.0), 700.0
    fc = fc_of_c(c, phi)
    # circle through the origin with diameter fc touches tau = tan(phi) sigma + c
    centre, radius = fc / 2.0, fc / 2.0
    distance = (math.tan(phi) * centre + c) * math.cos(phi)
    assert distance == pytest.approx(radius)
    assert c_of_fc(fc, phi) == pytest.approx(c)


def test_eq5_eq10_and_inverse() -> None:
    assert rho_b_of_p(1000.0, 480.0, 1400.0, 0.02, 1000.0) == pytest.approx(480.0)
    assert rho_b_of_p(1000.0 * math.e, 480.0, 1400.0, 0.02, 1000.0) == pytest.approx(508.0)
    p = np.array([300.0, 5000.0, 40000.0])
    back = p_of_rho_b(rho_b_of_p(p, 480.0, 1400.0, 0.02, 1000.0), 480.0, 1400.0, 0.02, 1000.0)
    assert isinstance(back, np.ndarray)
    np.testing.assert_allclose(back, p, rtol=1e-12)


def test_eq6_eq7() -> None:
    assert cohesion_d(5000.0, 300.0, 0.2) == pytest.approx(1300.0)
    assert cap_R(1000.0 * math.e**2, 0.4, 0.05, 1000.0) == pytest.approx(0.5)


def test_eq13_cap_passes_through_the_compaction_point() -> None:
    p_e, d, t = 5000.0, 1300.0, 0.83
    p_l = 6000.0
    q_l = float(q_lambda_of(p_l, 0.5))  # eq 14
    assert q_l == pytest.approx(3 * 6000.0 * 0.5 / 2.0)
    R = cap_R_through(p_l, q_l, p_e, d, t)
    assert q0_cone_cap(p_l, p_e, t, d, R) == pytest.approx(q_l)
    with pytest.raises(FitError, match="q_lambda"):
        cap_R_through(p_l, d + p_e * t, p_e, d, t)


def test_q0_cone_and_cap() -> None:
    p_e, t, d, R = 5000.0, 0.83, 1300.0, 0.6
    apex = d + p_e * t
    p = np.array([-1e5, -d / t, 0.0, 2500.0, p_e, p_e + 0.5 * R * apex, p_e + R * apex, 1e9])
    q = q0_cone_cap(p, p_e, t, d, R)
    assert np.all(np.isfinite(q)) and np.all(q >= 0.0)
    np.testing.assert_allclose(q[:5], [0.0, 0.0, d, d + 2500.0 * t, apex], atol=1e-9)
    assert q[5] == pytest.approx(apex * math.sqrt(0.75))  # eq 4
    assert q[6] == 0.0 and q[7] == 0.0
    # continuous at p_e, scalar in -> float out
    assert q0_cone_cap(p_e * (1 + 1e-12), p_e, t, d, R) == pytest.approx(apex)
    assert isinstance(q0_cone_cap(1.0, p_e, t, d, R), float)
    assert float(q0_cone_cap(7000.0, p_e, t, d, 0.0)) == 0.0  # no cap: nothing beyond p_e


def test_mohr_circle_tangent_and_through_the_pre_shear_point() -> None:
    m, c = math.tan(math.radians(30.0)), 500.0
    s1, s2, above = mohr_circle_tangent(8000.0, 4800.0, m, c)
    centre, radius = (s1 + s2) / 2, (s1 - s2) / 2
    assert not above
    assert math.hypot(8000.0 - centre, 4800.0) == pytest.approx(radius)
    assert (m * centre + c) * math.cos(math.atan(m)) == pytest.approx(radius)
    tangent_sigma = centre - radius * math.sin(math.atan(m))
    assert tangent_sigma <= 8000.0
    # the pre-shear point at the tangent point: both candidate circles coincide (to ~1e-8)
    sig_t = 6000.0
    tau_t = m * sig_t + c
    s1, s2, above = mohr_circle_tangent(sig_t, tau_t, m, c)
    assert (s1 + s2) / 2 == pytest.approx(sig_t + m * tau_t, rel=1e-7)
    # above the line: flagged, and the circle tangent at sigma_pre is used
    s1, s2, above = mohr_circle_tangent(sig_t, tau_t * 1.05, m, c)
    assert above
    assert (s1 + s2) / 2 == pytest.approx(sig_t + m * tau_t)


def test_p_e_from_principal_stresses() -> None:
    # sigma3 = 0.65 (s1 + s2)/2 = 0.65 * 5000 = 3250; p_e = (6000 + 4000 + 3250)/3
    assert p_e_of_principal(6000.0, 4000.0) == pytest.approx(13250.0 / 3.0)


def test_line_fit_statistics() -> None:
    x = np.array([1.0, 2.0, 3.0, 4.0, 5.0])
    y = np.array([2.1, 3.9, 6.2, 7.8, 10.1])
    fit = line_fit(x, y)
    slope, intercept = np.polyfit(x, y, 1)
    assert fit.slope == pytest.approx(slope) and fit.intercept == pytest.approx(intercept)
    assert fit.ci_slope is not None and fit.ci_slope[0] < fit.slope < fit.ci_slope[1]
    two = line_fit([1.0, 2.0], [1.0, 3.0])
    assert two.se_slope is None and two.ci_slope is None and np.isnan(two.band(x)).all()
    with pytest.raises(FitError):
        line_fit([1.0, 1.0, 1.0], [1.0, 2.0, 3.0])


# --------------------------------------------------------------------------------------
# material.json
# --------------------------------------------------------------------------------------


def _minimal() -> dict[str, object]:
    return {"schema": SCHEMA, "rho_s": 1400.0, "p0": 1000.0,
            "drucker_prager": {"tan_phi_beta": 0.83, "d0": 300.0, "md": 0.2, "rho_b0": 480.0,
                               "Gamma": 0.0143, "R0": 0.2, "GammaR": 0.04}}


def test_load_example_material() -> None:
    mat = load_material(ROOT / "cases" / "example-powder" / "material.json")
    assert mat.compaction is not None and 0 < mat.compaction.lambda_ < 1
    assert len(mat.loci) == 5
    assert mat.rho_b(mat.p_e(500.0)) == pytest.approx(500.0)
    assert float(mat.q0(0.0, 5000.0)) == pytest.approx(mat.drucker_prager.d0
                                                       + 5000.0 * mat.drucker_prager.md)


def test_minimal_material_is_enough() -> None:
    mat = material_from_json(_minimal(), "m.json")
    assert mat.compaction is None and mat.loci == () and mat.warnings == ()
    assert mat.d(1000.0) == pytest.approx(500.0)


@pytest.mark.parametrize(("edit", "match"), [
    (lambda m: m.update(schema="foam-bulk/material/0"), r"m.json: key 'schema'"),
    (lambda m: m.pop("rho_s"), r"m.json: key 'rho_s' is missing"),
    (lambda m: m["drucker_prager"].update(d0="300"), r"key 'drucker_prager.d0': '300' is not"),
    (lambda m: m["drucker_prager"].pop("GammaR"), r"key 'drucker_prager.GammaR' is missing"),
    (lambda m: m["drucker_prager"].update(Gamma=0.0), r"'drucker_prager.Gamma': 0.0 is not pos"),
    (lambda m: m["drucker_prager"].update(tan_phi_beta=2.0), r"tan_phi_beta': 2.0 is outside"),
    (lambda m: m.update(compaction={"lambda": 1.2, "rho_b_lambda": 470.0}),
     r"'compaction.lambda': 1.2 is outside \(0, 1\)"),
    (lambda m: m.update(loci=[{"phi_i_deg": 30.0}]), r"key 'loci\[0\].c' is missing"),
    (lambda m: m.update(drucker_prager=[1, 2]), r"key 'drucker_prager' is list"),
])
def test_bad_material_json_names_file_and_key(tmp_path: Path, edit: Callable[[Any], object],
                                              match: str) -> None:
    obj = json.loads(json.dumps(_minimal()))
    edit(obj)
    path = tmp_path / "m.json"
    path.write_text(json.dumps(obj))
    with pytest.raises(FitError, match=match) as info:
        load_material(path)
    assert "\n" not in str(info.value)


def test_material_json_not_json(tmp_path: Path) -> None:
    path = tmp_path / "m.json"
    path.write_text('{"schema": ')
    with pytest.raises(FitError, match=r"m.json:1: not valid JSON"):
        load_material(path)
    with pytest.raises(FitError, match=r"cannot read"):
        load_material(tmp_path / "missing.json")


@settings(max_examples=30)
@given(st.floats(100.0, 1e5), st.floats(0.0, 1.4), st.floats(0.0, 5000.0), st.floats(0.01, 2.0))
def test_q0_never_nan_nor_negative(p_e: float, t: float, d: float, R: float) -> None:
    p = np.linspace(-2e5, 5e5, 301)
    q = q0_cone_cap(p, p_e, t, d, R)
    assert np.all(np.isfinite(q)) and np.all(q >= 0.0)
    assert q.max() <= d + p_e * t + 1e-9 * (1 + d + p_e * t)
