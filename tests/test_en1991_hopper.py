"""EN 1991-4 section 6 (hopper loads) against values worked out by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest

from foam_bulk.model.en1991_hopper import (
    discharge_factor,
    hopper_loads,
    is_steep,
    mean_vertical_stress_Pa,
)

COMMON = {"p_vf_Pa": 1.0e4, "h_h_m": 2.0, "unit_weight_N_m3": 5000.0}


def test_steep_cone() -> None:
    # beta 20, mu_h 0.30, K 0.5, phi_i 35, S 2: tan 20 = 0.36397 < (1 - 0.5)/0.6 = 0.833
    h = hopper_loads(beta_deg=20.0, S=2, K=0.5, mu_h=0.30, phi_i_deg=35.0, **COMMON)
    assert h.steep
    # F_f = 1 - 0.2/(1 + 0.36397/0.30) = 1 - 0.2/2.21325
    assert h.F_f == pytest.approx(0.9096, abs=1e-4)
    # n_f = 2 (0.9096 * 0.30 * cot 20 + 0.9096) - 2 = 2 (0.74975 + 0.90963) - 2
    assert h.n_f == pytest.approx(1.3188, abs=1e-4)
    # phi_wh = atan 0.3 = 16.699; eps = 16.699 + asin(0.28735/0.57358) = 16.699 + 30.065
    assert h.eps_deg == pytest.approx(46.76, abs=1e-2)
    # F_e = (1 + 0.57358 cos 46.764)/(1 - 0.57358 cos 86.764) = 1.39277/0.96762
    assert h.F_e == pytest.approx(1.4395, abs=1e-4)
    assert h.n_e == pytest.approx(3.2521, abs=1e-4)


def test_shallow_cone_discharge_equals_filling() -> None:
    # beta 40, mu_h 0.45, K 0.5: tan 40 = 0.8391 > 0.5/0.9 = 0.556, shallow
    h = hopper_loads(beta_deg=40.0, S=2, K=0.5, mu_h=0.45, phi_i_deg=35.0, **COMMON)
    assert not h.steep and h.eps_deg is None
    # mu_heff = (1 - 0.5)/(2 * 0.83910) = 0.29794
    assert h.mu_heff == pytest.approx(0.29794, abs=1e-5)
    # F = 1 - 0.2/(1 + 0.83910/0.29794) = 1 - 0.2/3.81633
    assert h.F_f == pytest.approx(0.94759, abs=1e-5) and h.F_e == h.F_f
    # (6.28): n = 2 * 0.8 * 0.29794 * cot 40 = 2 * 0.8 * 0.29794 * 1.19175
    assert h.n_f == pytest.approx(0.56811, abs=1e-5) and h.n_e == h.n_f
    x = np.linspace(0.1, 2.0, 7)
    assert np.allclose(h.normal_Pa(x, "filling"), h.normal_Pa(x, "discharge"))
    assert np.allclose(h.friction_Pa(x, "filling"), 0.29794 * h.normal_Pa(x, "filling"),
                       rtol=1e-4)


def test_steep_wedge() -> None:
    # beta 15, mu_h 0.35, K 0.45, phi_i 30, S 1 (a slot hopper)
    h = hopper_loads(beta_deg=15.0, S=1, K=0.45, mu_h=0.35, phi_i_deg=30.0, **COMMON)
    assert h.steep
    # F_f = 1 - 0.2/(1 + 0.267949/0.35) = 1 - 0.2/1.765569
    assert h.F_f == pytest.approx(0.88672, abs=1e-5)
    # n_f = 0.88672 * 0.35 * 3.732051 + 0.88672 - 2
    assert h.n_f == pytest.approx(0.04497, abs=1e-4)
    # eps = 19.290 + asin(0.330350/0.5) = 19.290 + 41.353
    assert h.eps_deg == pytest.approx(60.643, abs=1e-3)
    # F_e = (1 + 0.5 cos 60.643)/(1 - 0.5 cos 90.643) = 1.24514/1.00561
    assert h.F_e == pytest.approx(1.2382, abs=1e-4)
    # n_e = 1.2382 * 0.35 * 3.732051 + 1.2382 - 2
    assert h.n_e == pytest.approx(0.8555, abs=2e-4)


def test_wall_friction_angle_is_capped_at_phi_i() -> None:
    # mu_h above tan phi_i: phi_wh = phi_i, eps = phi_i + 90 deg
    f_e, eps = discharge_factor(20.0, math.tan(math.radians(40.0)), 30.0)
    assert eps == pytest.approx(120.0)
    assert f_e == discharge_factor(20.0, math.tan(math.radians(30.0)), 30.0)[0]


def test_criterion_and_mean_vertical_stress() -> None:
    assert is_steep(20.0, 0.5, 0.3) and not is_steep(40.0, 0.5, 0.45)
    # p_v: p_vft at the transition, 0 at the apex; n = 2, p_vft = 0: gamma h_h (xi - xi^2)
    x = np.array([0.0, 0.5, 1.0, 2.0])
    p = mean_vertical_stress_Pa(x, 2.0, 5000.0, 2.0, 0.0)
    assert p == pytest.approx([0.0, 10000.0 * (0.25 - 0.0625), 2500.0, 0.0])
    assert mean_vertical_stress_Pa(2.0, 2.0, 5000.0, 3.0, 7000.0)[()] == pytest.approx(7000.0)
    # n = 1 is the limit of n -> 1
    near = mean_vertical_stress_Pa(x, 2.0, 5000.0, 1.0 + 1e-7, 3000.0)
    assert mean_vertical_stress_Pa(x, 2.0, 5000.0, 1.0, 3000.0) == pytest.approx(near, rel=1e-5)


def test_bad_shape_and_angle() -> None:
    with pytest.raises(ValueError, match="S = 3"):
        hopper_loads(beta_deg=20.0, S=3, K=0.5, mu_h=0.3, phi_i_deg=35.0, **COMMON)
    with pytest.raises(ValueError, match="beta = 90"):
        hopper_loads(beta_deg=90.0, S=2, K=0.5, mu_h=0.3, phi_i_deg=35.0, **COMMON)


def test_steep_cone_profiles_by_hand() -> None:
    """p_v, p_n, p_t at a quarter, half and three quarters of h_h (EN 1991-4 6.3.2-6.3.3)."""
    h = hopper_loads(beta_deg=20.0, S=2, K=0.5, mu_h=0.30, phi_i_deg=35.0, **COMMON)
    x = np.array([0.5, 1.0, 1.5])  # xi = x/h_h = 0.25, 0.5, 0.75
    # filling, n_f = 1.31877: xi^n = 0.16070, 0.40087, 0.68428; gamma h_h/(n - 1) = 31368 Pa
    # p_v = 31368 (xi - xi^n) + 1e4 xi^n = 2798 + 1607, 3109 + 4009, 2066 + 6843
    assert h.vertical_Pa(x, "filling") == pytest.approx([4408.3, 7118.3, 8904.4], abs=0.5)
    assert h.normal_Pa(x, "filling") == pytest.approx([4009.9, 6475.0, 8099.8], abs=0.5)
    assert h.friction_Pa(x, "filling") == pytest.approx([1203.0, 1942.5, 2429.9], abs=0.2)
    # discharge, n_e = 3.25206: xi^n = 0.011017, 0.10496, 0.39237; gamma h_h/(n - 1) = 4440 Pa
    # p_v = 4440 (xi - xi^n) + 1e4 xi^n = 1061 + 110, 1754 + 1050, 1588 + 3924
    assert h.vertical_Pa(x, "discharge") == pytest.approx([1171.4, 2803.8, 5511.7], abs=0.5)
    # p_ne = F_e p_v, F_e = 1.43954
    assert h.normal_Pa(x, "discharge") == pytest.approx([1686.2, 4036.0, 7934.2], abs=0.5)
    # at the transition p_v = p_vft = C_b p_vf, at the apex 0
    assert h.vertical_Pa([2.0, 0.0], "discharge") == pytest.approx([1e4, 0.0])


def test_wedge_profile_by_hand() -> None:
    # S = 1, n_f = 0.044974 < 1: p_v = 10000/(n - 1) (0.5 - 0.5^n) + 1e4 0.5^n at x = h_h/2
    h = hopper_loads(beta_deg=15.0, S=1, K=0.45, mu_h=0.35, phi_i_deg=30.0, **COMMON)
    # 0.5^n = 0.969307; -10470.6 (0.5 - 0.969307) = 4913.9; + 9693.1
    assert h.vertical_Pa(1.0, "filling")[()] == pytest.approx(14607.1, abs=0.5)
    assert h.normal_Pa(1.0, "filling")[()] == pytest.approx(12952.5, abs=0.5)
