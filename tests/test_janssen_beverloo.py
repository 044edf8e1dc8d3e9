"""The model's closed forms without OpenFOAM: model-consistent Janssen and Beverloo."""

from __future__ import annotations

import math

import numpy as np
import pytest

from foam_bulk.model.beverloo import beverloo, rose_tanaka_factor
from foam_bulk.model.janssen import GRAVITY, WallLaw, shaft_stress_profile, wall_law

ROOT3 = math.sqrt(3.0)


def test_no_slip_wall_law_is_the_cone_over_root_3() -> None:
    # eq 3 with eq 6: tau_w = q0/sqrt(3) = (d0 + md p_e + p tan phi_beta)/sqrt(3)
    crit = wall_law("noSlip", tan_phi_beta=0.83, d0=348.0, md=0.19, state="critical")
    assert crit.cohesion == pytest.approx(348.0 / ROOT3)
    assert crit.slope == pytest.approx((0.83 + 0.19) / ROOT3)
    fixed = wall_law("noSlip", tan_phi_beta=0.83, d0=348.0, md=0.19, state="density",
                     p_e=2000.0)
    assert fixed.cohesion == pytest.approx((348.0 + 0.19 * 2000.0) / ROOT3)
    assert fixed.slope == pytest.approx(0.83 / ROOT3)
    coulomb = wall_law("friction", tan_phi_beta=0.83, d0=348.0, md=0.19, state="critical",
                       mu=0.4, adhesion_Pa=50.0)
    assert (coulomb.cohesion, coulomb.slope) == (50.0, 0.4)
    with pytest.raises(ValueError, match=r"\[wall\] type = 'slip'"):
        wall_law("slip", tan_phi_beta=0.83, d0=348.0, md=0.19, state="critical")


def test_model_janssen_by_hand_with_cohesion() -> None:
    # rho_b = 500, A/U = 0.25 m, c_w = 100 Pa, k = 0.5:
    # drive = rho g A/U - c_w = 1126.25 Pa, limit 2252.5 Pa; at z = 0.5 m, k z U/A = 1
    wall = WallLaw(100.0, 0.5)
    sigma = shaft_stress_profile(np.array([0.5]), 500.0, 0.25, wall)
    assert sigma[0] == pytest.approx(1423.8516, rel=1e-7)


def test_model_janssen_limits() -> None:
    rho, a_u = 500.0, 0.25
    wall = WallLaw(100.0, 0.5)
    z = np.array([1e-4, 100.0])
    near, deep = shaft_stress_profile(z, rho, a_u, wall)
    # near the top: rho g z less the cohesion's share c_w U/A z
    assert near == pytest.approx((rho * GRAVITY - wall.cohesion / a_u) * 1e-4, rel=1e-3)
    # deep down: (rho g A/U - c_w)/k; cohesionless: rho g A/(U K mu) with K = 1, mu = k
    assert deep == pytest.approx((rho * GRAVITY * a_u - 100.0) / 0.5, rel=1e-12)
    (bare,) = shaft_stress_profile(np.array([100.0]), rho, a_u, WallLaw(0.0, 0.5))
    assert bare == pytest.approx(rho * GRAVITY * a_u / (1.0 * 0.5), rel=1e-12)
    # the cohesion term lowers every value by c_w/k (1 - exp(-k z U/A))
    z5 = np.array([0.3])
    diff = (shaft_stress_profile(z5, rho, a_u, WallLaw(0.0, 0.5))
            - shaft_stress_profile(z5, rho, a_u, wall))[0]
    assert diff == pytest.approx(100.0 / 0.5 * (1 - math.exp(-0.5 * 0.3 / a_u)))
    # a cohesion that carries the weight: no stress at all
    assert shaft_stress_profile(np.array([3.0]), rho, a_u, WallLaw(2000.0, 0.5))[0] == 0.0


def test_beverloo_by_hand_and_its_conditions() -> None:
    # W = 0.58 rho_b sqrt(g) (D_o - 1.5 d)^2.5
    good = beverloo(500.0, 0.3, 1e-3, flat_bottom=True, cohesion_Pa=0.0)
    assert good.mass_flow_rate_kg_s == pytest.approx(44.217414, rel=1e-7)
    assert good.valid and good.notes == []
    fine = beverloo(500.0, 0.3, 1e-4, flat_bottom=False, cohesion_Pa=348.0)
    assert not fine.valid
    text = " ".join(fine.notes)
    assert "< 0.4 mm" in text and "cohesive" in text and "flat-bottomed" in text
    coarse = beverloo(500.0, 0.03, 6e-3)
    assert not coarse.valid and "6 particle sizes" in " ".join(coarse.notes)
    none = beverloo(500.0, 0.3, None)
    assert none.mass_flow_rate_kg_s is None and "particle_size" in none.notes[0]
    slot = beverloo(500.0, 0.3, 1e-3, shape="plane")
    assert slot.mass_flow_rate_kg_s is None and "slot" in slot.notes[0]


def test_rose_tanaka_factor_by_hand() -> None:
    # a 20 deg cone under a stagnant zone of 45 deg: (tan 20 deg * 1)^-0.35
    assert rose_tanaka_factor(20.0) == pytest.approx(0.36397023 ** -0.35, rel=1e-7)
    assert rose_tanaka_factor(20.0) == pytest.approx(1.4244, rel=1e-4)
    # (tan 10 deg tan 60 deg)^-0.35 = (0.17633 * 1.73205)^-0.35
    assert rose_tanaka_factor(10.0, 60.0) == pytest.approx(0.3054073 ** -0.35, rel=1e-6)
    # a hopper as flat as the stagnant zone or flatter, and a flat bottom: no gain
    assert rose_tanaka_factor(45.0) == 1.0
    assert rose_tanaka_factor(60.0) == 1.0
    assert rose_tanaka_factor(90.0) == 1.0
    assert rose_tanaka_factor(44.0) > 1.0
    with pytest.raises(ValueError, match="expected"):
        rose_tanaka_factor(0.0)
