"""Verification: a cohesive Coulomb layer flowing down an incline (pressure-dependent).

A layer of depth H on a no-slip bed inclined at theta, periodic along the slope, free
surface on top (slip, p = 0). With z the depth below the surface the equilibrium gives

    p(z) = rho g cos(theta) z,        tau(z) = rho g sin(theta) z,

and in simple shear the equivalent stress is q = sqrt(3) tau, so eqs 2, 3 and 6 in the
critical state (p_e = p) say the layer yields where

    sqrt(3) tau >= d0 + (md + tanPhiBeta) p,

i.e. below the plug depth z_c = B/A with A = rho g (sin(theta) - (md + tanPhiBeta)
cos(theta)/sqrt(3)) and B = d0/sqrt(3). Below it eta du/dz = -(A z - B), so

    u(z) = (A (H^2 - z^2)/2 - B (H - z))/eta     for z >= z_c,   u = u(z_c) above.

Without cohesion (d0 = 0) the whole layer yields (z_c = 0). Settings
(cases/verification/coulomb-incline): 40 cells, nuMax = 100 eta/rho, harmonic
interpolation of nu, SIMPLEC, the pressure level fixed in the top cell (see its
fvSolution).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from ofcase import copy_case, last_residual

#: every test here runs OpenFOAM
pytestmark = pytest.mark.openfoam

H = 0.1  # layer depth [m]
RHO = 1000.0  # kg/m3
G = 9.81  # m/s2
THETA = math.radians(25.0)
TAN_PHI_BETA = 0.5
MD = 0.05
ETA = 50.0  # Pa s


def closed_form(z: np.ndarray, d0: float) -> tuple[np.ndarray, float]:
    """Velocity [m/s] at depth z [m] and the plug depth z_c [m]."""
    a = RHO * G * (math.sin(THETA) - (MD + TAN_PHI_BETA) * math.cos(THETA) / math.sqrt(3.0))
    b = d0 / math.sqrt(3.0)
    zc = b / a
    zz = np.maximum(z, zc)
    return (a * (H**2 - zz**2) / 2 - b * (H - zz)) / ETA, zc


@pytest.mark.parametrize(
    ("d0", "iterations"),
    [(100.0, 30000), (0.0, 8000)],
    ids=["cohesive", "cohesionless"],
)
def test_incline_matches_closed_form(tmp_path: Path, d0: float, iterations: int) -> None:
    case = copy_case("coulomb-incline", tmp_path)
    case.coeffs(d0=d0, nuMax=5.0)
    case.set("system/controlDict", ("endTime",), iterations)
    case.set("system/controlDict", ("writeInterval",), iterations)
    case.mesh()
    log = case.solve()

    ny = case.n_cells()
    dz = H / ny
    z = H - (np.arange(ny) + 0.5) * dz
    u = case.field("U")[:, 0]
    exact, zc = closed_form(z, d0)

    l2 = float(np.sqrt(np.mean((u - exact) ** 2) / np.mean(exact**2)))
    assert l2 < 0.03, f"L2 velocity error {l2:.3%}"
    assert last_residual(log, "Ux") < 1e-5

    # Hydrostatic pressure, the input of the yield stress (kinematic p in the file)
    # (within 1% of the bed pressure; the deviations, a near-uniform offset from the two
    # cells below the surface and more at the bed, come from the cross-stream round-off
    # velocity times the large nu near the boundaries).
    p = case.field("p")
    bed = G * math.cos(THETA) * H
    assert np.abs(p - G * math.cos(THETA) * z).max() < 0.01 * bed

    # The plug: the cells that do not yield (nu at nuMax). The regularised edge
    # (cell-centred strain rate from the central gradient, nu growing about 4x a
    # cell into the plug up to nuMax) makes the numerical plug thinner by about
    # log4(nuMax rho/eta) cells: measured 2.5 cells at nuMax = 100 eta/rho.
    yielded = case.field("yielded")
    if d0 > 0:
        depth = float(z[yielded == 0].max() + dz / 2)
        assert 0 < zc - depth <= 3 * dz, f"plug depth {depth:.4f} m, exact {zc:.4f} m, dz {dz}"
        # the plug moves as one body: its velocity is the closed form's within 3%
        assert abs(u[yielded == 0].mean() / exact[-1] - 1) < 0.03
    else:
        assert np.all(yielded == 1)
