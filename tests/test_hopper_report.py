"""The hopper's part of a report from plain arrays (no OpenFOAM): EN 1991-4 section 6 with
Table 3.1's values and the model-consistent variant; the flow pattern of a velocity field;
Jenike's limit beside it."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scenes import EXAMPLE

from foam_bulk.case.geometry import SiloGeometry
from foam_bulk.model import en1991
from foam_bulk.model.en1991_hopper import hopper_loads
from foam_bulk.model.janssen import GRAVITY, WallLaw
from foam_bulk.model.material import load_material
from foam_bulk.post.flow_pattern import (
    SLIDE_FRACTION,
    face_lengths,
    flow_numbers,
    flow_pattern,
    jenike_flow,
)
from foam_bulk.post.hopper import apex_offset_m, hopper_report, transition_vertical_stress
from foam_bulk.post.loads import Bands, CellArrays, WallArrays, WallFaces

SILO = SiloGeometry("axisymmetric", 1.0, 7.0, 20.0, 0.3)  # the paper's
RHO_B = 500.0
FRICTION = WallLaw(cohesion=0.0, slope=0.4)  # a friction wall, mu 0.4


def _bands(value: float = 3000.0) -> Bands:
    """Layers 0.1 m high with a uniform section-mean vertical stress."""
    z = np.arange(0.0, 7.0, 0.1)
    sig = np.full(len(z), value)
    return Bands(z, z + 0.1, z + 0.05, sig, sig)


def _wall(sn: float = 1500.0) -> WallFaces:
    """Hopper faces every 0.1 m up to the transition (z_t = 0.9616 m), then shaft faces."""
    z = np.arange(0.05, 2.0, 0.1)
    part = np.where(z < SILO.hopper_height, "hopper", "shaft")
    r = np.where(part == "hopper", SILO.outlet_radius + z * math.tan(math.radians(20.0)), 0.5)
    return WallFaces(z, r, part, np.full(len(z), sn), np.full(len(z), 0.4 * sn),
                     np.arange(len(z)))


def test_characteristic_values_of_a_named_solid() -> None:
    """Table 3.1, largest hopper pressures: K lower, mu lower, phi_i upper (a_phi phi_im)."""
    en = en1991.en1991_parameters("wheat", "D2")
    rep = hopper_report(en, 9000.0, SILO, RHO_B, 29.9, FRICTION, _bands(), _wall())
    rec = rep.record
    assert rec is not None and rep.en is not None
    # wheat: K_m 0.54, a_K 1.11; mu_m (D2) 0.38, a_mu 1.16; phi_im 30, a_phi 1.12
    assert rec.K == pytest.approx(0.54 / 1.11)
    assert rec.mu_h == pytest.approx(0.38 / 1.16)
    assert rec.phi_i_deg == pytest.approx(1.12 * 30.0)
    assert "'wheat'" in rec.sources["phi_i"] and "lower" in rec.sources["K"]
    # tan 20 = 0.364 < (1 - 0.4865)/(2 * 0.3276) = 0.784: steep; S = 2 for the cone
    assert rec.steep is True and rec.bottom == "steep hopper" and rec.S == 2
    assert rec.p_vft_Pa == pytest.approx(9000.0) and rec.C_b == 1.0
    # h_h = R/tan beta: the apex 0.15/tan 20 = 0.412 m below the outlet
    assert rec.h_h_m == pytest.approx(0.5 / math.tan(math.radians(20.0)))
    assert apex_offset_m(SILO) == pytest.approx(0.15 / math.tan(math.radians(20.0)))
    # the profile on the hopper faces is the formula at x = z + offset, NaN on the shaft
    wall = _wall()
    hop = wall.part == "hopper"
    x = wall.height_m[hop] + apex_offset_m(SILO)
    assert rep.p_ne_Pa is not None and rep.p_nf_Pa is not None
    np.testing.assert_allclose(rep.p_ne_Pa[hop], rep.en.normal_Pa(x, "discharge"))
    np.testing.assert_allclose(rep.p_nf_Pa[hop], rep.en.normal_Pa(x, "filling"))
    assert np.isnan(rep.p_ne_Pa[~hop]).all()


def test_without_a_named_solid_phi_i_is_the_fitted_one_times_the_default_a_phi() -> None:
    en = en1991.en1991_parameters(None, "D2", mu=0.4, phi_i_deg=29.9)
    rec = hopper_report(en, 9000.0, SILO, RHO_B, 29.9, FRICTION, _bands(), _wall()).record
    assert rec is not None
    assert rec.phi_i_deg == pytest.approx(1.3 * 29.9)  # the 'default' row's a_phi
    assert rec.mu_h == pytest.approx(0.4 / 1.4) and "fitted phi_i" in rec.sources["phi_i"]


def test_model_consistent_variant_and_the_hopper_mean() -> None:
    """The discharge formula with phi_i, the wall's mu and the simulated p_vft; the mean
    over the hopper below the switch band against it."""
    bands = _bands(2400.0)
    assert transition_vertical_stress(bands, SILO) == pytest.approx(2400.0)
    rep = hopper_report(None, None, SILO, RHO_B, 29.9, FRICTION, bands, _wall(1500.0))
    assert rep.record is None and rep.en is None  # no EN curves: only the model's
    m = rep.model
    assert m is not None
    h_h = 0.5 / math.tan(math.radians(20.0))
    same = hopper_loads(beta_deg=20.0, S=2, K=en1991.k_of_phi_im(29.9), mu_h=0.4,
                        phi_i_deg=29.9, p_vf_Pa=2400.0, h_h_m=h_h,
                        unit_weight_N_m3=RHO_B * GRAVITY)
    assert (m.F_e, m.n_e, m.p_vft_Pa) == pytest.approx((same.F_e, same.n_e, 2400.0))
    # the mean over z = 0.05 (the lowest face) to z_t - D/4 = 0.7116 m
    assert rep.heights_m == pytest.approx([0.05, SILO.hopper_height - 0.25])
    assert rep.mean_Pa == pytest.approx(1500.0)
    wall = _wall()
    hop = wall.part == "hopper"
    assert rep.model_p_ne_Pa is not None
    zs = wall.height_m[hop]
    inside = zs <= SILO.hopper_height - 0.25
    # height-weighted mean of the piecewise-linear curve (the faces are 0.1 m apart)
    grid = np.linspace(0.05, SILO.hopper_height - 0.25, 2001)
    curve = np.interp(grid, zs, rep.model_p_ne_Pa[hop])
    ref = float(np.sum((curve[1:] + curve[:-1]) * np.diff(grid)) / 2 / (grid[-1] - grid[0]))
    assert inside.sum() >= 6
    assert rep.ratio == pytest.approx(1500.0 / ref, rel=1e-4)


def test_a_flat_bottom_gets_p_vft_and_no_hopper_curves() -> None:
    flat = SiloGeometry("axisymmetric", 1.0, 7.0, 90.0, 0.3)
    en = en1991.en1991_parameters(None, "D2", mu=0.4, phi_i_deg=29.9)
    rep = hopper_report(en, 7000.0, flat, RHO_B, 29.9, FRICTION, _bands(), _wall())
    rec = rep.record
    assert rec is not None and rec.bottom == "flat bottom" and rec.steep is None
    assert rec.p_vft_Pa == pytest.approx(7000.0) and rec.F_e is None and rec.model is None
    assert rep.p_ne_Pa is not None and np.isnan(rep.p_ne_Pa).all()  # no hopper: all null
    assert rep.mean_Pa is None and rep.ratio is None
    assert any("6.2" in note for note in rec.notes)


def test_a_shallow_wedge() -> None:
    """A plane silo's 50 deg hopper: S = 1, shallow by (6.1), discharge as filling (6.4)."""
    slot = SiloGeometry("plane", 1.0, 7.0, 50.0, 0.3)
    en = en1991.en1991_parameters(None, "D2", mu=0.4, phi_i_deg=29.9)
    rep = hopper_report(en, 9000.0, slot, RHO_B, 29.9, FRICTION, _bands(), _wall())
    rec = rep.record
    assert rec is not None and rec.S == 1 and rec.steep is False
    assert rec.bottom == "shallow hopper" and rec.F_e == rec.F_f
    assert rec.mu_heff == pytest.approx((1 - rec.K) / (2 * math.tan(math.radians(50.0))))


# --------------------------------------------------------------------------- flow pattern

N_R, N_Z = 4, 3  # cells across and up: a column of layers 0.3 m high, the wall at x = 0.5


def _cells(u_down: np.ndarray) -> CellArrays:
    """N_Z layers of N_R cells, equal volumes; u_down[layer, cell] the downward speed."""
    x = (np.arange(N_R) + 0.5) * 0.5 / N_R
    centres, z0 = [], []
    for k in range(N_Z):
        for i in range(N_R):
            centres.append([x[i], 0.0, 0.3 * k + 0.15])
            z0.append(0.3 * k)
    z_min = np.array(z0)
    u = np.zeros((N_R * N_Z, 3))
    u[:, 2] = -u_down.ravel()
    n = N_R * N_Z
    return CellArrays(p=np.zeros(n), U=u, nu=None, dwdz=None, volume=np.ones(n),
                      z_min=z_min, z_max=z_min + 0.3, points=np.zeros((1, 3)),
                      centres=np.array(centres))


def _wall_arrays(slip: np.ndarray) -> WallArrays:
    """One vertical wall face at x = 0.5 per layer (0.3 m long), owned by the layer's
    outermost cell; ``slip`` its speed."""
    pts, faces = [], []
    for k in range(N_Z):
        z0, z1 = 0.3 * k, 0.3 * k + 0.3
        base = len(pts)
        pts += [[0.5, -0.01, z0], [0.5, 0.01, z0], [0.5, 0.01, z1], [0.5, -0.01, z1]]
        faces += [4, base, base + 1, base + 2, base + 3]
    u = np.zeros((N_Z, 3))
    u[:, 2] = -slip
    owner = np.array([k * N_R + N_R - 1 for k in range(N_Z)])
    return WallArrays(points=np.array(pts, dtype=float), faces=np.array(faces), p=np.zeros(N_Z),
                      wall_shear_stress=np.zeros((N_Z, 3)), U=u, owner=owner)


#: a hopper taller than the column: every wall face is a hopper face
TALL = SiloGeometry("axisymmetric", 1.0, 7.0, 10.0, 0.3)


def test_mass_flow_when_every_wall_face_slides() -> None:
    u = np.ones((N_Z, N_R)) * 1e-3
    u[:, -1] = 0.5e-3  # the wall cells at half the speed; the layer's mean 0.875e-3
    fp = flow_pattern(_cells(u), _wall_arrays(np.full(N_Z, 0.4e-3)), TALL, "friction")
    assert fp.pattern == "mass" and fp.stagnant_fraction == 0.0 and fp.channel is None
    assert fp.judged.all()
    np.testing.assert_allclose(fp.face_ratio, 0.4e-3 / 0.875e-3)
    assert face_lengths(_wall_arrays(np.ones(N_Z)).points,
                        _wall_arrays(np.ones(N_Z)).faces) == pytest.approx([0.3] * N_Z)


def test_funnel_flow_with_a_stagnant_zone_and_its_channel() -> None:
    """The top layer's wall rests: a third of the wall's length, the channel's edge where
    the cells' speed crosses 1 % of the mean (linear between the cell centres)."""
    u = np.ones((N_Z, N_R)) * 1e-3
    u[2] = [2e-3, 1.6e-3, 0.4e-3, 0.0]  # mean 1e-3: ratios 2, 1.6, 0.4, 0
    slip = np.array([0.5e-3, 0.5e-3, 0.5e-3 * SLIDE_FRACTION])
    fp = flow_pattern(_cells(u), _wall_arrays(slip), TALL, "friction")
    assert fp.pattern == "funnel"
    assert fp.stagnant_fraction == pytest.approx(1 / 3)
    assert fp.stagnant.tolist() == [False, False, True]
    # the crossing of 0.01 between x = 0.3125 (0.4) and 0.4375 (0): 0.3125 + 0.125 * 0.39/0.4
    assert fp.channel is not None and len(fp.channel) == 1
    assert fp.channel[0] == pytest.approx([0.75, 0.3125 + 0.125 * 0.39 / 0.4])
    numbers = flow_numbers(fp, jenike_flow(None, RHO_B, TALL, 0.4))
    assert numbers["flow_pattern"] == "funnel"
    assert numbers["flow_pattern_agrees_with_jenike"] is None  # Jenike: no material


def test_a_no_slip_wall_is_judged_by_its_cells() -> None:
    u = np.ones((N_Z, N_R)) * 1e-3
    u[0, -1] = 0.0  # the lowest layer's wall cell rests
    fp = flow_pattern(_cells(u), _wall_arrays(np.zeros(N_Z)), TALL, "noSlip")
    assert fp.pattern == "funnel" and fp.stagnant.tolist() == [True, False, False]


def test_jenike_limit_beside_it() -> None:
    material = load_material(EXAMPLE)
    jen = jenike_flow(material, RHO_B, SILO, math.tan(math.radians(21.8)))
    # the stability map's number for the paper silo (docs/study.md): 23.4 deg, delta 68 deg
    assert jen.limit_deg == pytest.approx(23.4, abs=0.1) and jen.pattern == "mass"
    assert jen.delta_deg == pytest.approx(68.1, abs=0.1)
    assert jen.delta_source is not None and "critical consolidation" in jen.delta_source
    flat = jenike_flow(material, RHO_B, SiloGeometry("axisymmetric", 1.0, 7.0, 90.0, 0.3), 0.4)
    assert flat.pattern == "funnel" and flat.limit_deg is None
    wide = jenike_flow(material, RHO_B, SiloGeometry("axisymmetric", 1.0, 7.0, 45.0, 0.3), 0.4)
    assert wide.pattern == "funnel" and wide.limit_deg is not None and wide.limit_deg < 45.0
    plane = jenike_flow(material, RHO_B, SiloGeometry("plane", 1.0, 7.0, 20.0, 0.3), 0.4)
    assert plane.pattern is None and "plane" in plane.note
