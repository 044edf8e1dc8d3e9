"""Verification of the gravity discharge: a flat-bottomed silo through a free floor outlet.

The case cases/verification/gravity-discharge (interFoam, powder and air, axisymmetric
wedge, the plug-in's mu(I)) is sized by its helper discharge.py; its rate measures are in
foam_bulk.post.discharge_rates. Checked here:

- Beverloo's W = C rho_b sqrt(g) (D_o - k d)^(5/2) (Beverloo, Leniger and van de Velde,
  Chem. Eng. Sci. 15, 1961) against the number worked by hand and the model's beverloo();
  the fits of its exponent and of C and k recover the values synthetic rates were made
  with;
- the binning of a flux history and the steady-part detection against closed forms: a
  plateau between two jumps is found to the bin, an exponential approach to W0 is steady
  from about tau ln(1/tol), a ramp is never steady (and never averaged);
- a silo of 4 D_o with a 45 d outlet, filled to 1 D_s (2176 cells, 0.5 s), discharges at
  a steady positive rate within 50 % of Beverloo's (a real interFoam run, about 30 s).
  A 25 d outlet with the same regularisation (nuMax 0.1 m2/s) gives 0.38-0.59 of
  Beverloo, depending on the fill: see docs/numerics/2026-12-17-gravity-discharge.md.
"""

from __future__ import annotations

import importlib.util
import math
import sys
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest

from foam_bulk.model.beverloo import beverloo
from foam_bulk.openfoam import project_root
from foam_bulk.post import discharge_rates as rates

CASE = project_root() / "cases" / "verification" / "gravity-discharge"


def _load(name: str) -> ModuleType:
    sys.path.insert(0, str(CASE))
    spec = importlib.util.spec_from_file_location(name, CASE / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module




def test_beverloo_rate_by_hand() -> None:
    # 0.58 * 1550 * sqrt(9.81) * (0.025 - 0.0015)^2.5 = 2815.75 * 8.4662e-5
    w = rates.beverloo_rate(1550.0, 0.025, 1e-3)
    assert w == pytest.approx(0.58 * 1550 * math.sqrt(9.81) * 0.0235 ** 2.5, rel=1e-12)
    assert w == pytest.approx(0.23838, rel=1e-4)
    model = beverloo(1550.0, 0.025, 1e-3).mass_flow_rate_kg_s
    assert model is not None and model == pytest.approx(w, rel=1e-3)
    assert rates.beverloo_rate(1550.0, 1.4e-3, 1e-3) == 0.0
    ratio = rates.beverloo_rate(1550.0, 0.0415, 1e-3) / rates.beverloo_rate(1550.0, 0.0215, 1e-3)
    assert ratio == pytest.approx(2.0 ** 2.5, rel=1e-12)


@pytest.mark.parametrize(("c", "k", "n"), [(0.58, 1.5, 2.5), (0.7, 2.0, 3.0)])
def test_fits_recover_the_law(c: float, k: float, n: float) -> None:
    d, rho = 1e-3, 1550.0
    d_o = np.array([0.015, 0.025, 0.045])
    w = c * rho * math.sqrt(9.81) * (d_o - k * d) ** n
    assert rates.fitted_exponent(d_o, w, d, k) == pytest.approx(n, rel=1e-9)
    if n == 2.5:
        c_fit, k_fit = rates.fitted_c_k(d_o, w, d, rho)
        assert c_fit == pytest.approx(c, rel=1e-6)
        assert k_fit == pytest.approx(k, rel=1e-6)


def test_binned_linear_history_is_exact() -> None:
    t = np.linspace(0.0, 1.0, 1001)
    out = rates.binned(t, 3.0 * t, 0.1)
    assert out.shape == (10, 2)
    np.testing.assert_allclose(out[:, 0], np.arange(10) * 0.1 + 0.05, atol=1e-12)
    np.testing.assert_allclose(out[:, 1], 3.0 * out[:, 0], rtol=1e-9)


def test_loss_rate_of_a_linear_drain() -> None:
    t = np.sort(np.concatenate([[0.0, 1.0], np.random.default_rng(1).uniform(0, 1, 200)]))
    out = rates.loss_rate(t, 5.0 - 0.7 * t, 0.05)
    assert out.shape == (20, 2)
    np.testing.assert_allclose(out[:, 1], 0.7, rtol=1e-9)


def test_steady_plateau_between_jumps() -> None:
    width = 0.02
    t = (np.arange(60) + 0.5) * width
    w = np.where((t > 0.3) & (t < 0.9), 1.0 + 0.02 * (-1.0) ** np.arange(60), 0.1)
    steady = rates.steady_part(t, w, width, tol=0.05)
    assert steady.steady
    assert steady.start == pytest.approx(0.3, abs=1e-9)
    assert steady.end == pytest.approx(0.9, abs=1e-9)
    assert steady.mean == pytest.approx(1.0, rel=1e-9)


def test_steady_exponential_approach() -> None:
    width, tau, tol = 0.01, 0.1, 0.05
    t = (np.arange(300) + 0.5) * width
    w = 2.0 * (1.0 - np.exp(-t / tau))
    steady = rates.steady_part(t, w, width, tol=tol)
    assert steady.steady and steady.mean is not None
    # all bins within tol of a mean close to W0: from where exp(-t/tau) = tol
    assert steady.start == pytest.approx(tau * math.log(1 / tol), abs=3 * width)
    assert steady.end == pytest.approx(3.0, abs=1e-9)
    assert steady.mean == pytest.approx(2.0, rel=0.02)


def test_ramp_is_not_steady() -> None:
    width = 0.02
    t = (np.arange(50) + 0.5) * width
    steady = rates.steady_part(t, t.copy(), width, tol=0.05, min_duration=0.2)
    assert not steady.steady
    assert steady.mean is None


@pytest.mark.openfoam
def test_silo_discharges_near_beverloo(tmp_path: Path) -> None:
    discharge = _load("discharge")
    result = discharge.discharge(tmp_path / "silo", d_o=0.045, cells=8, fill_ratio=1.0,
                                 silo_ratio=4.0, end_time=0.5)
    assert result["cells"] == 2176
    assert result["run"]["stopped"] == "end_time"
    assert result["steady"]["steady"], result["rate_kg_s"]
    assert result["steady"]["end"] - result["steady"]["start"] >= 0.3
    assert result["steady_rate_kg_s"] > 0
    assert 0.5 < result["ratio_to_beverloo"] < 1.5, result["ratio_to_beverloo"]
    # what left the silo went out through the outlet
    assert result["discharged_through_outlet_fraction"] == pytest.approx(
        result["discharged_fraction"], rel=0.02)
