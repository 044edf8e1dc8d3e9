"""Verification of the plug-in as the powder phase of interFoam, and the column collapse.

The case cases/verification/column-collapse (interFoam, powder and air, axisymmetric
wedge) is sized by its helper column.py. The checks, each a real interFoam run of a
few hundred cells:

- a flat powder layer at rest under heavy air with the atmosphere at 1e5 Pa: the
  effective pressure the plug-in uses is the powder's buoyant weight,
  (rho_powder - rho_air) g (h0 - z), and q0 = tan(phi_beta) p_eff w(alpha) with
  w = min(1, alpha/alphaYield); interFoam's p itself is 1e5 Pa larger and holds the air's
  hydrostatic pressure;
- a column of dry sand (a = 1) collapses and comes to rest (the powder's kinetic energy
  below 1e-3 of its peak) with its runout in a stated band of Lube et al.'s (J. Fluid
  Mech. 508, 2004) on this coarse mesh (10 cells per r0), its volume kept, and mu(I)'s
  runout shorter than the rate-independent model's (mu(I) >= mu_s);
- a short column of the cohesive example powder, below the critical height of a vertical
  cut, stands;
- a rhoB other than the phase's rho stops at read time.
"""

from __future__ import annotations

import importlib.util
import math
import sys
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest
from foamlib import FoamFieldFile

from foam_bulk.openfoam import project_root

CASE = project_root() / "cases" / "verification" / "column-collapse"
G = 9.81


def _column() -> ModuleType:
    spec = importlib.util.spec_from_file_location("column", CASE / "column.py")
    assert spec and spec.loader
    module = importlib.util.module_from_spec(spec)
    sys.modules["column"] = module
    spec.loader.exec_module(module)
    return module


column = _column()


def _field(case: Path, time: str, name: str) -> np.ndarray:
    return np.asarray(FoamFieldFile(case / time / name).internal_field, dtype=float)


@pytest.mark.openfoam
def test_flat_layer_takes_the_effective_pressure(tmp_path: Path) -> None:
    """A layer across the wedge, its top row a thin film (alpha 0.05), 10 steps of 1 ms.
    nuMax is small (0.01 m2/s): the pressure of a nearly rigid region holds the viscous
    normal stress of its small start-up motion (nuMax 10: 8 to 14 Pa off after 10 steps),
    a soft layer is hydrostatic within them."""
    rho_powder, rho_air, p_atm = 1550.0, 100.0, 1e5
    geom = column.Geometry(r0=0.05, h0=0.05, radius=0.05, height=0.065, nx=10, nz=13)
    case = column.write_case(
        tmp_path / "layer", geom,
        {"rheology": "druckerPrager", "pAmbient": p_atm, "nuMax": 0.01}, end_time=0.01,
        write_interval=0.01, p_ambient=p_atm, rho_air=rho_air,
    )
    control = case / "system" / "controlDict"
    column._set(control, ("adjustTimeStep",), False)
    column._set(control, ("deltaT",), 1e-3)
    column._run(case, "blockMesh")
    column._run(case, "setFields")
    # a thin top layer of powder: the top row of the layer at alpha 0.05
    alpha = _field(case, "0", "alpha.powder").reshape(geom.nz, geom.nx)
    alpha[9] = 0.05
    with FoamFieldFile(case / "0" / "alpha.powder") as f:
        f.internal_field = alpha.ravel()
    column._run(case, "interFoam")

    z = ((np.arange(geom.nz) + 0.5) * geom.dx)[:, None] * np.ones((1, geom.nx))
    p_eff = _field(case, "0.01", "pEff").reshape(geom.nz, geom.nx)
    p = _field(case, "0.01", "p").reshape(geom.nz, geom.nx)
    q0 = _field(case, "0.01", "q0").reshape(geom.nz, geom.nx)
    alpha = _field(case, "0.01", "alpha.powder").reshape(geom.nz, geom.nx)
    # the powder's buoyant weight in the full rows (the partial row adds its own share)
    top = 0.045 + 0.05 * geom.dx
    exact = (rho_powder - rho_air) * G * np.maximum(top - z, 0.0)
    np.testing.assert_allclose(p_eff[:9], exact[:9], rtol=1e-3, atol=0.5)  # of 608 Pa
    assert np.abs(p_eff[10:]).max() < 1e-3 * exact.max()  # still air: no stress
    # interFoam's p: the atmosphere plus the air's hydrostatic pressure (gh = -g z)
    # (p is one time step newer than the p_eff of the step: 1 Pa)
    np.testing.assert_allclose(p, p_eff + p_atm - rho_air * G * z, rtol=0, atol=1.0)
    tan_phi_beta = 0.877688
    w = np.minimum(1.0, np.maximum(alpha, 0.0) / 0.1)
    np.testing.assert_allclose(q0, np.maximum(tan_phi_beta * p_eff, 0) * w, rtol=1e-6,
                               atol=1e-6)
    assert np.all(w[9] == pytest.approx(0.5, rel=1e-2))  # the thin row: half the yield


def _collapse(tmp_path: Path, name: str, aspect: float, cells: int,
              coeffs: dict[str, object], end_time: float = 1.5, rho: float = 1550.0) -> dict:
    return column.collapse(tmp_path / name, aspect, cells, coeffs, end_time=end_time,
                           rho_powder=rho)


@pytest.mark.openfoam
def test_sand_column_collapses_to_rest_within_a_band_of_lube(tmp_path: Path) -> None:
    """a = 1, 10 cells per r0 (480 cells), both rheologies. Measured on this mesh: mu(I)
    0.71 of Lube's runout, the rate-independent model 0.75; 20 and 40 cells per r0 give
    mu(I) 0.85 and 0.91 (the coarse front is short, docs/two-phase.md). The band: 0.6 to
    0.85 of Lube. The volume is kept to 3e-3 (a film of alpha < 0.1 that reaches the outer
    wall is carried up by the air and out of the atmosphere: 1.3e-3 here, 5e-6 on 20
    cells per r0)."""
    mui = _collapse(tmp_path, "muI", 1.0, 10, {"rheology": "muI"})
    assert mui["run"]["at_rest"], mui["run"]
    assert mui["run"]["end_time"] < 1.2
    assert 0.6 < mui["runout_vs_lube"] < 0.85, mui
    assert abs(mui["volume_change"]) < 3e-3
    # it collapsed: the axis is lower than h0 = r0, the deposit still a heap
    assert 0.4 < mui["height_ratio"] < 0.9
    # the rate-independent model runs out further: mu(I) >= mu_s
    dp = _collapse(tmp_path, "DP", 1.0, 10, {"rheology": "druckerPrager"})
    assert dp["run"]["at_rest"], dp["run"]
    assert dp["runout_ratio"] > mui["runout_ratio"] + 0.02, (dp, mui)


@pytest.mark.openfoam
def test_cohesive_column_below_the_critical_height_stands(tmp_path: Path) -> None:
    """The example powder (d0 348 Pa, md 0.19, tan(phi_beta) 0.83, rho_b 480 kg/m3):
    phi = 29.9 deg, c = d0 sqrt(1 + sin^2/3)/(sqrt(3) cos) = 241 Pa (eq 12 inverted),
    h_c = 2 c cos(phi)/(rho g (1 - sin(phi))) = 0.18 m. A column of h0 = 0.1 m stands
    for 1.5 s (a sand column of this size is at rest after 0.8 s, its runout 1.7 r0):
    measured, its toe creeps by 0.09 r0 (under one cell) and its top sinks by 3 %."""
    sin_phi = (0.8305 / math.sqrt(3)) / math.sqrt(1 - (0.8305 / math.sqrt(3)) ** 2 / 3)
    c = 348.0 * math.sqrt(1 + sin_phi**2 / 3) / (math.sqrt(3) * math.sqrt(1 - sin_phi**2))
    h_c = 2 * c * math.sqrt(1 - sin_phi**2) / (480.0 * G * (1 - sin_phi))
    assert h_c == pytest.approx(0.177, abs=0.002)
    coeffs = {"rheology": "muI", "tanPhiBeta": 0.8305, "d0": 348.0, "md": 0.19,
              "rhoS": 1400.0, "particleSize": 1e-4}
    result = column.collapse(tmp_path / "cohesive", 2.0, 10, coeffs, end_time=1.5,
                             ke_ratio=0.0, rho_powder=480.0)
    assert result["run"]["end_time"] == pytest.approx(1.5)
    assert result["runout_ratio"] < 0.12, result
    assert result["height_m"] > 0.95 * 0.1, result


@pytest.mark.openfoam
def test_rhob_other_than_the_phase_rho_stops_at_read_time(tmp_path: Path) -> None:
    """The mixture weighs the powder with its phase's rho: a different rhoB is an error."""
    geom = column.geometry(1.0, 4)
    case = column.write_case(tmp_path / "rho", geom, {"rhoB": 1000.0}, end_time=0.01)
    column._run(case, "blockMesh")
    with pytest.raises(RuntimeError, match="keyword rhoB = 1000 differs from the phase's "
                                           "rho = 1550"):
        column._run(case, "interFoam")
