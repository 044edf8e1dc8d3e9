"""Verification: Bingham plane Poiseuille flow (tanPhiBeta = 0, md = 0, eta > 0).

A channel of half width h between no-slip walls, periodic along the flow, driven by a
body force G [m/s2] (fvOption buoyancyForce). With tanPhiBeta = md = 0 the plug-in is a
Bingham fluid of yield stress tau0 = q0/sqrt(3) = d0/sqrt(3) (eq 2, 3) and plastic
viscosity eta. Closed form (Buckingham): the shear stress is rho G |y|, the plug is
|y| < y0 = tau0/(rho G) and

    u(y) = G/(2 nu_p) (h^2 - y^2) - tau0/(rho nu_p) (h - |y|)   for y0 <= |y| <= h
    u    = G/(2 nu_p) (h - y0)^2                               in the plug,

with nu_p = eta/rho. Mesh and settings (cases/verification/bingham-channel): 40 cells
across, nuMax = 1000 nu_p, harmonic interpolation of nu to the faces, SIMPLEC with U
relaxed 0.99, 15000 iterations (about 6 s here).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from ofcase import Case, copy_case, last_residual

#: every test here runs OpenFOAM
pytestmark = pytest.mark.openfoam

H = 0.05  # half width [m]
G = 10.0  # body force [m/s2]
RHO = 1000.0  # bulk density [kg/m3]
ETA = 10.0  # plastic viscosity [Pa s]
D0 = 346.41016  # cohesion [Pa]: tau0 = 200 Pa


def buckingham(y: np.ndarray) -> np.ndarray:
    """Closed-form velocity [m/s] across the channel."""
    tau0 = D0 / math.sqrt(3.0)
    nu_p = ETA / RHO
    y0 = tau0 / (RHO * G)
    ay = np.abs(y)
    sheared = G / (2 * nu_p) * (H**2 - ay**2) - tau0 / (RHO * nu_p) * (H - ay)
    return np.where(ay >= y0, sheared, G / (2 * nu_p) * (H - y0) ** 2)


def plug_half_width(y: np.ndarray, u: np.ndarray, dy: float) -> float:
    """Half width of the numerical plug from the velocity profile.

    The Bingham profile departs from the plug velocity quadratically,
    u_plug - u = G/(2 nu_p) (|y| - y0)^2, so the cells within one cell's worth of that
    departure, G dy^2/(2 nu_p), of the largest velocity are the plug; the edge is the
    outer face of the outermost such cell.
    """
    nu_p = ETA / RHO
    in_plug = u >= u.max() - G * dy**2 / (2 * nu_p)
    return float(np.abs(y[in_plug]).max() + dy / 2)


def test_bingham_channel_matches_buckingham(tmp_path: Path) -> None:
    case = copy_case("bingham-channel", tmp_path)
    case.mesh()
    log = case.solve()

    ny = case.n_cells()
    dy = 2 * H / ny
    y = -H + (np.arange(ny) + 0.5) * dy
    u = case.field("U")[:, 0]
    exact = buckingham(y)

    l2 = float(np.sqrt(np.mean((u - exact) ** 2) / np.mean(exact**2)))
    assert l2 < 0.02, f"L2 velocity error {l2:.3%}"

    y0 = D0 / math.sqrt(3.0) / (RHO * G)
    width = plug_half_width(y, u, dy)
    assert abs(width - y0) <= dy, f"plug half width {width:.4f} m, exact {y0:.4f} m, dy {dy:.4f}"

    # Converged (the out-of-flow component Uy is round-off and is not used).
    assert last_residual(log, "Ux") < 1e-7

    # The model's own fields: pure Bingham has q0 = d0 everywhere; nu within its bounds.
    q0 = case.field("q0")
    nu = case.field("nu")
    assert np.allclose(q0, D0, rtol=1e-9)
    assert np.all(nu <= 10.0 * (1 + 1e-12))
    assert np.all(nu >= ETA / RHO)
    # Cells in the exact plug sit at nuMax (they do not yield) except for the
    # regularised edge; the wall cells yield.
    assert nu[np.abs(y) < y0 / 2].min() == 10.0
    assert nu[[0, -1]].max() < 0.05


def test_friction_wall_slips_as_its_law_says(tmp_path: Path) -> None:
    """bulkFrictionWall on the channel walls, in its regularised range (|u_t| < uSlip).

    The traction is tau_w |u_t|/uSlip with tau_w = mu p (kinematic, p uniform here at
    the reference value P), and equilibrium asks rho G h of each wall, so the walls
    slip at u_w = G h uSlip/(mu P) and the profile is Buckingham's plus u_w.
    """
    mu, p_ref, u_slip = 0.5, 10.0, 1.0  # -, m2/s2, m/s
    case = copy_case("bingham-channel", tmp_path)
    case.set(
        "0/U",
        ("boundaryField", "walls"),
        {"type": "bulkFrictionWall", "mu": mu, "rhoB": RHO, "uSlip": u_slip,
         "value": [0.0, 0.0, 0.0]},
    )
    case.set("system/fvSolution", ("SIMPLE", "pRefValue"), p_ref)
    case.mesh()
    case.solve()

    ny = case.n_cells()
    dy = 2 * H / ny
    y = -H + (np.arange(ny) + 0.5) * dy
    u = case.field("U")[:, 0]
    u_wall = G * H * u_slip / (mu * p_ref)
    exact = buckingham(y) + u_wall
    l2 = float(np.sqrt(np.mean((u - exact) ** 2) / np.mean(exact**2)))
    assert l2 < 0.02, f"L2 velocity error {l2:.3%}"
    # the slip itself: the wall-face velocity from the written boundary value
    from foamlib import FoamFieldFile

    wall = np.asarray(
        FoamFieldFile(case.path / case.latest_time() / "U")["boundaryField", "walls", "value"]
    )
    np.testing.assert_allclose(wall[:, 0], u_wall, rtol=0.02)
    np.testing.assert_allclose(wall[:, 1], 0.0, atol=1e-9)


def _friction_channel(root: Path, wall: dict[str, object], iterations: int) -> Case:
    """The channel with bulkFrictionWall walls (adhesion 2000 Pa: a_w/rhoB = 2 m2/s2 of the
    traction, against mu p = 5 m2/s2), run for a given number of iterations."""
    case = copy_case("bingham-channel", root)
    case.set(
        "0/U",
        ("boundaryField", "walls"),
        {"type": "bulkFrictionWall", "mu": 0.5, "adhesion": 2000.0, "uSlip": 1.0,
         "value": [0.0, 0.0, 0.0], **wall},
    )
    case.set("system/fvSolution", ("SIMPLE", "pRefValue"), 10.0)
    case.set("system/controlDict", ("endTime",), iterations)
    case.set("system/controlDict", ("writeInterval",), iterations)
    case.mesh()
    return case


def test_friction_wall_takes_rhob_from_the_viscosity_model(tmp_path: Path) -> None:
    """Without rhoB of its own the wall takes DruckerPragerCapCoeffs' rhoB: the run equals
    one that gives the same rhoB in 0/U and differs from one that gives another."""
    u = {}
    for name, wall in {"model": {}, "same": {"rhoB": RHO}, "other": {"rhoB": 2 * RHO}}.items():
        case = _friction_channel(tmp_path / name, wall, 200)
        case.solve()
        u[name] = case.field("U", "200")[:, 0]
    np.testing.assert_allclose(u["model"], u["same"], rtol=1e-12, atol=0)
    assert np.abs(u["other"] - u["model"]).max() > 1e-3 * np.abs(u["model"]).max()


def test_friction_wall_without_any_rhob_stops_clearly(tmp_path: Path) -> None:
    """A viscosity model without rhoB (HerschelBulkley) and no rhoB in 0/U: a one-line
    error naming the patch, the field and where rhoB was looked for."""
    case = _friction_channel(tmp_path / "hb", {}, 1)
    case.set("constant/transportProperties", ("transportModel",), "HerschelBulkley")
    proc = case.run("simpleFoam", log="log.simpleFoam", check=False)
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0 and "FOAM FATAL ERROR" in out
    assert ("bulkFrictionWall: patch walls of field U has no keyword rhoB and "
            "transportProperties has no HerschelBulkleyCoeffs/rhoB") in out, out[-2000:]
