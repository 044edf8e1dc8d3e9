"""Verification of the rheology muI: the plug-in's mu(I) viscosity against its closed form.

As tests/test_plugin_extremes.py does for the cone, the model is constructed in
``simpleFoam -postProcess`` on given p and U fields of the Bingham channel (40 cells, a
sheared profile with a still plug in the middle third) and writes nu, q0, inertialNumber
and muI; the test recomputes them for every cell:

    I = gammaDot d_p / sqrt(p/rho_s)                    (GDR MiDi 2004)
    mu(I) = mu_s + muDelta/(I0/I + 1), mu_s = tan(phi_beta)/sqrt(3)   (Jop et al. 2006)
    q0 = max(d + sqrt(3) mu(I) p, 0),  nu = min(nuMax, (q0/(sqrt(3) gammaDot) + eta)/rhoB)

with gammaDot floored at gammaDotMin; and the partial regularisation of Barker & Gray
(J. Fluid Mech. 828, 2017, eqs 6.3-6.4) below the smallest root I_1 of their eq 3.9,
mu = sqrt(alpha/ln(A/I)), A = I_1 exp(alpha/mu_J(I_1)^2), found here independently
(brentq) and compared with the plug-in's.
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from ofcase import Case
from scipy.optimize import brentq
from test_plugin_extremes import RHOB, _run_one_step, gamma_dot_of, prepared_case

#: dry sand: phi_i = 32 deg through eq 11, 1 mm grains of quartz
SIN_PHI = math.sin(math.radians(32.0))
TAN_PHI_BETA = math.sqrt(3.0) * SIN_PHI / math.sqrt(1.0 + SIN_PHI**2 / 3.0)
MUI: dict[str, Any] = {
    "rheology": "muI",
    "tanPhiBeta": TAN_PHI_BETA,
    "d0": 0.0,
    "md": 0.0,
    "cap": False,
    "particleSize": 1e-3,
    "rhoS": 2650.0,
    "muDelta": 0.28,
    "I0": 0.4,
    "eta": 0.0,
    "nuMax": 1e3,
    "gammaDotMin": 1e-6,
}


def mu_jop(i: np.ndarray | float, c: dict[str, Any]) -> Any:
    return c["tanPhiBeta"] / math.sqrt(3.0) + c["muDelta"] / (c["I0"] / i + 1.0)


def mu_jop_slope(i: float, c: dict[str, Any]) -> float:
    return float(c["muDelta"] * c["I0"] / (c["I0"] + i) ** 2)


def ill_posedness(mu: Any, nu: Any) -> Any:
    """Barker & Gray's eq 3.9 (Barker et al. 2015): > 0 where mu(I) is ill posed."""
    return 4 * nu**2 - 4 * nu + mu**2 * (1 - nu / 2) ** 2


def switch_point(c: dict[str, Any]) -> tuple[float, float]:
    """I_1 (the smallest root of eq 3.9 on the Jop curve) and alpha_1 (a C1 switch)."""

    def c_of(log_i: float) -> float:
        i = math.exp(log_i)
        mu = mu_jop(i, c)
        return float(ill_posedness(mu, i * mu_jop_slope(i, c) / mu))

    grid = np.linspace(math.log(1e-12), math.log(1e3), 4000)
    first = next(k for k, g in enumerate(grid) if c_of(g) < 0)
    i1 = math.exp(brentq(c_of, grid[first - 1], grid[first], xtol=1e-15, rtol=1e-15))
    mu1 = mu_jop(i1, c)
    return i1, mu1**2 / (2 * i1 * mu_jop_slope(i1, c) / mu1)


def mu_closed_form(i: np.ndarray, c: dict[str, Any]) -> np.ndarray:
    mu = np.asarray(mu_jop(i, c), dtype=float)
    if c.get("regularisation") != "BarkerGray":
        return mu
    i1, alpha1 = switch_point(c)
    alpha = c.get("alphaReg", alpha1)
    a = i1 * math.exp(alpha / mu_jop(i1, c) ** 2)  # eq 6.4
    low = np.sqrt(alpha / np.log(a / np.minimum(i, i1)))  # eq 6.3
    return np.where(i < i1, low, mu)


def run_mui(tmp_path: Path, p_pa: np.ndarray, coeffs: dict[str, Any]) -> tuple[Case, dict]:
    case = prepared_case(tmp_path, p_pa, coeffs)
    case.set("system/controlDict", ("writePrecision",), 17)
    case.run("simpleFoam", "-postProcess", "-func",
             "writeObjects(nu,q0,inertialNumber,muI)", log="log.pp")
    fields = {n: case.field(n, "0") for n in ("nu", "q0", "inertialNumber", "muI")}
    return case, fields


def pressure_for(targets: np.ndarray, gamma_dot: np.ndarray, c: dict[str, Any]) -> np.ndarray:
    """p [Pa] that puts each sheared cell at its target I; 2 kPa in the still plug."""
    p = np.full(gamma_dot.size, 2000.0)
    sheared = np.nonzero(gamma_dot > c["gammaDotMin"])[0]
    assert sheared.size >= targets.size
    cells = sheared[: targets.size]
    p[cells] = c["rhoS"] * (gamma_dot[cells] * c["particleSize"] / targets) ** 2
    return p


def expected(p: np.ndarray, gamma_dot: np.ndarray, c: dict[str, Any]) -> dict[str, np.ndarray]:
    g = np.maximum(gamma_dot, c["gammaDotMin"])
    i = g * c["particleSize"] / np.sqrt(np.maximum(p, 1e-300) / c["rhoS"])
    mu = mu_closed_form(i, c)
    d = c["d0"] + c.get("md", 0.0) * np.maximum(p, 0.0)  # eq 6, critical state
    q0 = np.maximum(d + math.sqrt(3.0) * mu * p, 0.0)
    nu = np.minimum(c["nuMax"], (q0 / (math.sqrt(3.0) * g) + c["eta"]) / RHOB)
    return {"inertialNumber": i, "muI": mu, "q0": q0, "nu": nu}


def _gamma_dot(tmp_path: Path) -> np.ndarray:
    return gamma_dot_of(prepared_case(tmp_path / "shear", np.ones(40), MUI))


@pytest.mark.openfoam
def test_mui_nu_cell_by_cell(tmp_path: Path) -> None:
    """I from 1e-6 to 30, tension and the free surface (p <= 0), a cohesive variant."""
    g = _gamma_dot(tmp_path)
    targets = np.logspace(-6, 1.5, 20)
    p = pressure_for(targets, g, MUI)
    extra = np.nonzero(g > MUI["gammaDotMin"])[0][20:]
    assert extra.size >= 3
    p[extra] = np.resize([-500.0, 0.0, 1e-3, 5e5, 1e7, 2e3], extra.size)
    for name, coeffs in {"sand": MUI, "cohesive": {**MUI, "d0": 348.0, "md": 0.19,
                                                   "eta": 2.0}}.items():
        _, fields = run_mui(tmp_path / name, p, coeffs)
        ref = expected(p, g, coeffs)
        for key in ("inertialNumber", "muI", "q0"):
            np.testing.assert_allclose(fields[key], ref[key], rtol=1e-9, atol=1e-9, err_msg=key)
        np.testing.assert_allclose(fields["nu"], ref["nu"], rtol=1e-9, err_msg="nu")
    # the friction spans the law: mu_s at low I, close to mu_s + muDelta at high I
    mu = fields["muI"]
    assert mu.min() == pytest.approx(TAN_PHI_BETA / math.sqrt(3), rel=1e-5)
    assert mu.max() > TAN_PHI_BETA / math.sqrt(3) + 0.9 * MUI["muDelta"]


def _logged(case: Case) -> dict[str, float]:
    text = (case.path / "log.pp").read_text()
    match = re.search(r"I_1 ([-+.\deE]+), alphaReg ([-+.\deE]+), A_- ([-+.\deE]+)", text)
    assert match, text[-2000:]
    return dict(zip(("I1", "alpha", "A"), map(float, match.groups()), strict=True))


#: relative offsets of the cells from the switch point I_1
OFFSETS = np.array([-0.5, -0.1, -1e-2, -1e-3, -1e-4, -1e-5, -1e-6,
                    1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 0.1, 0.5])


def _about_switch(tmp_path: Path, coeffs: dict[str, Any]) -> tuple[dict, np.ndarray, dict]:
    g = _gamma_dot(tmp_path)
    i1, _ = switch_point(coeffs)
    targets = i1 * (1 + OFFSETS)
    p = pressure_for(np.concatenate([targets, [1e-8, 1e-6, 1e-4, 1e-2]]), g, coeffs)
    case, fields = run_mui(tmp_path / "bg", p, coeffs)
    ref = expected(p, g, coeffs)
    for key in ("inertialNumber", "muI", "q0", "nu"):
        np.testing.assert_allclose(fields[key], ref[key], rtol=1e-9, err_msg=key)
    sheared = np.nonzero(g > coeffs["gammaDotMin"])[0][: OFFSETS.size]
    return fields, sheared, _logged(case)


def _one_sided_slopes(i: np.ndarray, mu: np.ndarray, k: int) -> tuple[float, float]:
    """Slopes below and above I_1 from the cells at -1e-4, -1e-5 and 1e-5, 1e-4."""
    below = (mu[k + 5] - mu[k + 4]) / (i[k + 5] - i[k + 4])
    above = (mu[k + 9] - mu[k + 8]) / (i[k + 9] - i[k + 8])
    return float(below), float(above)


@pytest.mark.openfoam
def test_barker_gray_switch_is_continuous_with_a_continuous_slope(tmp_path: Path) -> None:
    """Default alphaReg (alpha_1): mu and its slope continuous at I_1; the branch below
    is well posed (eq 3.9 <= 0) where the Jop curve is not."""
    coeffs = {**MUI, "regularisation": "BarkerGray"}
    fields, cells, logged = _about_switch(tmp_path, coeffs)
    i1, alpha1 = switch_point(coeffs)
    assert logged["I1"] == pytest.approx(i1, rel=1e-5)  # printed with 6 digits
    assert logged["alpha"] == pytest.approx(alpha1, rel=1e-5)
    i, mu = fields["inertialNumber"][cells], fields["muI"][cells]
    # continuity: across 2e-6 of I_1 mu changes by its slope's share, no step
    jump = abs(mu[7] - mu[6])
    assert jump < 2.1e-6 * i1 * mu_jop_slope(i1, coeffs)
    below, above = _one_sided_slopes(i, mu, 0)
    assert below == pytest.approx(mu_jop_slope(i1, coeffs), rel=1e-3)
    assert above == pytest.approx(below, rel=1e-3)
    # well posed below I_1 on the branch (nu = mu^2/(2 alpha)), ill posed on Jop's
    low = i < i1
    assert np.all(ill_posedness(mu[low], mu[low] ** 2 / (2 * alpha1)) <= 1e-12)
    jop = mu_jop(i[low], coeffs)
    nu_jop = i[low] * np.array([mu_jop_slope(x, coeffs) for x in i[low]]) / jop
    assert np.all(ill_posedness(jop, nu_jop) > 0)
    # and the regularised friction is below mu_s at low I (no yield stress as I -> 0)
    assert fields["muI"].min() < TAN_PHI_BETA / math.sqrt(3) - 0.15


@pytest.mark.openfoam
def test_barker_gray_with_a_smaller_alpha_keeps_continuity_but_kinks(tmp_path: Path) -> None:
    """alphaReg 1.9 (Barker & Gray's glass beads): continuous, the slope below steeper."""
    coeffs = {**MUI, "regularisation": "BarkerGray", "alphaReg": 1.9}
    fields, cells, logged = _about_switch(tmp_path, coeffs)
    i1, _ = switch_point(coeffs)
    assert logged["alpha"] == pytest.approx(1.9, rel=1e-12)
    i, mu = fields["inertialNumber"][cells], fields["muI"][cells]
    assert abs(mu[7] - mu[6]) < 2.1e-6 * i1 * 2 * mu_jop_slope(i1, coeffs)
    below, above = _one_sided_slopes(i, mu, 0)
    mu1 = mu_jop(i1, coeffs)
    assert below == pytest.approx(mu1**3 / (2 * 1.9 * i1), rel=1e-3)  # d/dI of eq 6.3
    assert below > 1.03 * above


BAD: list[tuple[dict[str, object], str]] = [
    ({"rheology": "granular"}, "keyword rheology = granular is unknown: expected one of"),
    ({"particleSize": 0}, "keyword particleSize = 0 is out of range: expected > 0"),
    ({"rhoS": -2650}, "keyword rhoS = -2650 is out of range: expected > 0"),
    ({"muDelta": -0.1}, "keyword muDelta = -0.1 is out of range: expected >= 0"),
    ({"I0": 0}, "keyword I0 = 0 is out of range: expected > 0"),
    ({"regularisation": "Tikhonov"},
     "keyword regularisation = Tikhonov is unknown: expected one of"),
    ({"regularisation": "BarkerGray", "alphaReg": 2.5},
     "keyword alphaReg = 2.5 is out of range: expected > 0 and <= 1.99"),
    ({"regularisation": "BarkerGray", "muDelta": 0.01},
     "mu(I) is ill posed at every I in [1e-12, 1e3]"),
    ({"alphaYield": 1.5}, "keyword alphaYield = 1.5 is out of range: expected >= 0 and <= 1"),
    ({"rhoAmbient": -1.2}, "keyword rhoAmbient = -1.2 is out of range: expected >= 0"),
]


@pytest.mark.openfoam
@pytest.mark.parametrize(
    ("coeffs", "message"), BAD, ids=[",".join(f"{k}={v}" for k, v in c.items()) for c, _ in BAD]
)
def test_invalid_mui_coefficients_stop_at_read_time(
    tmp_path: Path, coeffs: dict[str, object], message: str
) -> None:
    returncode, out = _run_one_step(tmp_path, {**MUI, **coeffs})
    assert returncode != 0
    assert "FOAM FATAL IO ERROR" in out
    assert message in out, out[-2000:]


@pytest.mark.openfoam
def test_rhoambient_outside_a_mixture_needs_gh(tmp_path: Path) -> None:
    """rhoAmbient in simpleFoam (no gh): a one-line error naming the keyword, not a crash."""
    returncode, out = _run_one_step(tmp_path, {**MUI, "rhoAmbient": 1.2})
    assert returncode != 0
    assert "rhoAmbient 1.2 kg/m3 and pAmbient 0 Pa need the field gh" in out, out[-2000:]


@pytest.mark.openfoam
def test_mui_fields_are_not_written_for_the_default_rheology(tmp_path: Path) -> None:
    """rheology druckerPrager writes neither inertialNumber nor muI (the default's output
    is unchanged)."""
    case = prepared_case(tmp_path, np.linspace(100.0, 5e4, 40), {"tanPhiBeta": 0.8})
    case.run("simpleFoam", "-postProcess", "-func", "writeObjects(nu,q0)", log="log.pp")
    assert (case.path / "0" / "q0").exists()
    assert not (case.path / "0" / "inertialNumber").exists()
    assert not (case.path / "0" / "muI").exists()
    assert "rheology muI" not in (case.path / "log.pp").read_text()
