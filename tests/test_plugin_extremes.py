"""The plug-in at the extremes, its states, and its checks of the coefficients.

Most cases here construct the model in ``simpleFoam -postProcess`` on given p and U
fields and write nu, q0, pe and yielded with the writeObjects function object; the test
recomputes q0 and nu for every cell from eqs 2-7 written out below and compares. A
short real solver run at the extremes checks that the fields stay finite.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from foamlib import FoamFieldFile
from ofcase import Case, copy_case

from foam_bulk.model.drucker_prager import apparent_viscosity

#: every test here runs OpenFOAM
pytestmark = pytest.mark.openfoam

RHOB = 1000.0  # kg/m3, as in the bingham-channel case


def q0_closed_form(
    p: np.ndarray,
    *,
    tanPhiBeta: float,
    d0: float,
    md: float = 0.0,
    state: str = "critical",
    pMin: float = 0.0,
    rhoB0: float = 0.0,
    rhoS: float = 1.0,
    Gamma: float = 1.0,
    p0: float = 1000.0,
    cap: bool = True,
    R0: float = 1.0,
    GammaR: float = 0.0,
    rhoB: float = RHOB,
    **_: Any,
) -> tuple[np.ndarray, np.ndarray]:
    """q0 [Pa] and p_e [Pa] from p [Pa] by eqs 3-7 (critical or density state)."""
    if state == "density":
        pe = np.full_like(p, max(p0 * math.exp((rhoB - rhoB0) / (rhoS * Gamma)), pMin))  # eq 5
    else:
        pe = np.maximum(p, pMin)
    d = d0 + md * pe  # eq 6
    cone = np.maximum(d + p * tanPhiBeta, 0.0)  # eq 3, never negative
    if not cap:
        return cone, pe
    R = np.maximum(R0 + GammaR * np.log(np.maximum(pe, 1e-300) / p0), 1e-12)  # eq 7
    qe = np.maximum(d + pe * tanPhiBeta, 0.0)
    radicand = (R * qe) ** 2 - (p - pe) ** 2
    capq = np.where(radicand > 0, np.sqrt(np.maximum(radicand, 0.0)) / R, 0.0)  # eq 4
    return np.where(p <= pe, cone, capq), pe


def nu_closed_form(
    q0: np.ndarray, gamma_dot: np.ndarray, *, eta: float, nuMax: float, gammaDotMin: float
) -> np.ndarray:
    """nu = min(nuMax, (q0/(sqrt(3) max(gammaDot, gammaDotMin)) + eta)/rhoB), eq 2."""
    return np.asarray(apparent_viscosity(q0, gamma_dot, rho_b=RHOB, eta=eta, nu_max=nuMax,
                                         gamma_dot_min=gammaDotMin))


def prepared_case(tmp_path: Path, p_pa: np.ndarray, coeffs: dict[str, Any]) -> Case:
    """The channel with a given p [Pa] (kinematic in the file) and a sheared U."""
    case = copy_case("bingham-channel", tmp_path)
    case.mesh()
    n = case.n_cells()
    assert p_pa.size == n
    with FoamFieldFile(case.path / "0" / "p") as f:
        f.internal_field = p_pa / RHOB
    y = np.linspace(-1.0, 1.0, n)
    u = np.zeros((n, 3))
    # Shear rates from 0 (a still plug in the middle third) to about 100 1/s
    u[:, 0] = np.where(np.abs(y) < 1 / 3, 0.0, np.sign(y) * (np.abs(y) - 1 / 3) ** 2 * 3.0)
    with FoamFieldFile(case.path / "0" / "U") as f:
        f.internal_field = u
    case.coeffs(writeFields=True, **coeffs)
    return case


def construct(case: Case) -> dict[str, np.ndarray]:
    case.run(
        "simpleFoam", "-postProcess", "-func", "writeObjects(nu,q0,pe,yielded)", log="log.pp"
    )
    return {name: case.field(name, "0") for name in ("nu", "q0", "pe", "yielded")}


def gamma_dot_of(case: Case) -> np.ndarray:
    """|du/dy| at the cells as OpenFOAM's Gauss linear gradient gives it (uniform mesh)."""
    u = case.field("U", "0")[:, 0]
    n = u.size
    dy = 0.1 / n
    faces = np.concatenate([[0.0], 0.5 * (u[1:] + u[:-1]), [0.0]])  # noSlip walls
    return np.abs(np.diff(faces) / dy)


EXTREMES = {
    "nuMax 1e8, gammaDotMin 1e-12, steep cone": dict(
        tanPhiBeta=1.5, d0=0.0, md=0.0, nuMax=1e8, gammaDotMin=1e-12, eta=0.0, cap=False
    ),
    "frictionless, no cohesion": dict(
        tanPhiBeta=0.0, d0=0.0, md=0.0, nuMax=1e3, gammaDotMin=1e-6, eta=1.0, cap=False
    ),
    "cohesive, tension": dict(
        tanPhiBeta=0.83, d0=500.0, md=0.2, nuMax=1e4, gammaDotMin=1e-9, eta=0.0, cap=False
    ),
    "density state, p far beyond the cap": dict(
        tanPhiBeta=0.83,
        d0=300.0,
        md=0.1,
        state="density",
        rhoB0=900.0,
        rhoS=1400.0,
        Gamma=0.02,
        p0=1000.0,
        cap=True,
        R0=0.8,
        GammaR=0.05,
        nuMax=1e6,
        gammaDotMin=1e-12,
        eta=0.0,
    ),
}


@pytest.mark.parametrize("name", list(EXTREMES))
def test_fields_finite_bounded_and_as_eqs_2_to_7(tmp_path: Path, name: str) -> None:
    coeffs = EXTREMES[name]
    n = 40
    # From strong tension to far beyond the end of any cap
    p_pa = np.concatenate([-np.logspace(5, 0, 10), np.logspace(0, 9, n - 10)])
    case = prepared_case(tmp_path, p_pa, coeffs)
    fields = construct(case)

    for key, values in fields.items():
        assert np.all(np.isfinite(values)), f"{key} not finite"
    nu, q0 = fields["nu"], fields["q0"]
    assert np.all(q0 >= 0)
    assert np.all(nu >= 0) and np.all(nu <= coeffs["nuMax"] * (1 + 1e-12))
    # Tension leaves at most the cohesion
    pe = fields["pe"]
    d = coeffs["d0"] + coeffs.get("md", 0.0) * pe
    assert np.all(q0[p_pa < 0] <= d[p_pa < 0] + 1e-9)

    q0_ref, pe_ref = q0_closed_form(p_pa, **coeffs)
    np.testing.assert_allclose(pe, pe_ref, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(q0, q0_ref, rtol=1e-9, atol=1e-6)
    nu_ref = nu_closed_form(
        q0_ref,
        gamma_dot_of(case),
        eta=coeffs.get("eta", 0.0),
        nuMax=coeffs["nuMax"],
        gammaDotMin=coeffs["gammaDotMin"],
    )
    np.testing.assert_allclose(nu, nu_ref, rtol=1e-6)
    assert set(np.unique(fields["yielded"])) <= {0.0, 1.0}
    np.testing.assert_array_equal(fields["yielded"], (nu < coeffs["nuMax"]).astype(float))

    if coeffs.get("state") == "density":
        # The cap is reached and its end passed: q0 = 0 there, never NaN
        pe0 = pe_ref[0]
        end = pe0 + 0.8 * (coeffs["d0"] + coeffs["md"] * pe0 + pe0 * coeffs["tanPhiBeta"])
        assert np.any((p_pa > pe0) & (p_pa < end) & (q0 > 0))
        assert np.all(q0[p_pa > 10 * end] == 0)


def helmholtz_smoothed(g: np.ndarray, length: float, dy: float) -> np.ndarray:
    """s - l^2 s'' = g on the cells, zero gradient at both walls (the FV equations)."""
    n = g.size
    a = (length / dy) ** 2
    m = np.zeros((n, n))
    for i in range(n):
        m[i, i] = 1.0
        for j in (i - 1, i + 1):
            if 0 <= j < n:
                m[i, i] += a
                m[i, j] -= a
    return np.linalg.solve(m, g)


def test_length_scale_smooths_the_strain_rate_by_its_helmholtz_equation(
    tmp_path: Path,
) -> None:
    """lengthScale l: nu is eq 2 with max(gammaDot, s), s from s - l^2 laplacian(s) = gammaDot."""
    coeffs = {**EXTREMES["cohesive, tension"], "lengthScale": 0.005}  # two cells of 2.5 mm
    p_pa = np.linspace(100.0, 5e4, 40)
    case = prepared_case(tmp_path, p_pa, coeffs)
    fields = construct(case)
    g = gamma_dot_of(case)
    smooth = helmholtz_smoothed(g, coeffs["lengthScale"], 0.1 / g.size)
    q0_ref, _ = q0_closed_form(p_pa, **coeffs)
    kw = {"eta": coeffs["eta"], "nuMax": coeffs["nuMax"], "gammaDotMin": coeffs["gammaDotMin"]}
    rate = np.maximum(g, smooth)
    np.testing.assert_allclose(fields["nu"], nu_closed_form(q0_ref, rate, **kw), rtol=1e-6)
    # both branches occur: the smoothing lifts the still plug's strain rate, and where
    # the flow strains fastest the local rate is kept (the stress stays at yield)
    assert np.any(smooth > 1.5 * g) and np.any(g > 1.5 * smooth)
    local = nu_closed_form(q0_ref, g, **kw)
    assert np.max(np.abs(fields["nu"] / local - 1)) > 0.5
    assert np.all(fields["nu"] <= local * (1 + 1e-6))  # it only fluidizes


def test_pressure_in_pa_is_detected(tmp_path: Path) -> None:
    """The same stresses given as kinematic p or as p in Pa give the same q0."""
    coeffs = EXTREMES["cohesive, tension"]
    p_pa = np.linspace(-2e3, 5e4, 40)
    kinematic = construct(prepared_case(tmp_path / "kin", p_pa, coeffs))
    case = prepared_case(tmp_path / "pa", p_pa, coeffs)
    with FoamFieldFile(case.path / "0" / "p") as f:
        f.dimensions = [1, -1, -2, 0, 0, 0, 0]
        f.internal_field = p_pa
    in_pa = construct(case)
    np.testing.assert_allclose(in_pa["q0"], kinematic["q0"], rtol=1e-12)
    np.testing.assert_allclose(in_pa["q0"], q0_closed_form(p_pa, **coeffs)[0], rtol=1e-9)


def test_history_state_carries_pe_and_restarts(tmp_path: Path) -> None:
    """state history: pe is written, never below p, kept when p falls, read on restart."""
    case = copy_case("coulomb-incline", tmp_path)
    case.mesh()
    case.coeffs(state="history", cap=True, R0=0.8, GammaR=0.0, p0=1000.0)
    case.set("system/controlDict", ("endTime",), 50)
    case.set("system/controlDict", ("writeInterval",), 50)
    case.solve()
    pe = case.field("pe", "50")
    p_pa = case.field("p", "50") * RHOB
    assert np.all(np.isfinite(pe))
    assert np.all(pe >= p_pa - 1e-9 * np.abs(p_pa).max())

    # Restart with the pressure halved: p_e remembers the larger value it has seen.
    with FoamFieldFile(case.path / "50" / "pe") as f:
        f.internal_field = 2 * pe
    case.set("system/controlDict", ("endTime",), 51)
    case.set("system/controlDict", ("writeInterval",), 1)
    case.set("system/controlDict", ("startFrom",), "latestTime")
    case.solve()
    pe_after = case.field("pe", "51")
    # one iteration carries p_e on by about a cell (the local pseudo time step); it is
    # nearly uniform along the flow here, so it stays the doubled field to 1e-4, where a
    # p_e not read on restart would be half of it
    np.testing.assert_allclose(pe_after, 2 * pe, rtol=1e-4)


def test_real_run_at_the_extremes_stays_finite(tmp_path: Path) -> None:
    """200 SIMPLE iterations with nuMax 1e8, gammaDotMin 1e-12, tanPhiBeta 1.5, d0 0."""
    case = copy_case("coulomb-incline", tmp_path)
    case.mesh()
    case.coeffs(tanPhiBeta=1.5, d0=0.0, md=0.0, nuMax=1e8, gammaDotMin=1e-12)
    case.set("system/controlDict", ("endTime",), 200)
    case.set("system/controlDict", ("writeInterval",), 200)
    case.solve()
    nu, q0 = case.field("nu", "200"), case.field("q0", "200")
    assert np.all(np.isfinite(nu)) and np.all(np.isfinite(q0))
    assert np.all((nu > 0) & (nu <= 1e8)) and np.all(q0 >= 0)
    # tan(25 deg) < 1.5/sqrt(3): the layer does not yield; it creeps (the surface
    # cells, where p and q0 vanish, slowest to stop), far below the 0.04 m/s of the
    # flowing cohesive layer of the incline test.
    assert np.abs(case.field("U", "200")[:, 0]).max() < 1e-3


#: the density state with the cap on (R0 is read only there and in the history state)
CAP_ON = {"state": "density", "cap": True, "rhoB0": 900.0, "rhoS": 1400.0, "Gamma": 0.02}

BAD: list[tuple[dict[str, object], str]] = [
    ({"nuMax": 0}, "keyword nuMax = 0 is out of range: expected > 0"),
    ({**CAP_ON, "R0": -1}, "keyword R0 = -1 is out of range: expected > 0"),
    ({"rhoB": 0}, "keyword rhoB = 0 is out of range: expected > 0"),
    ({"nuRelax": 1.5}, "keyword nuRelax = 1.5 is out of range: expected > 0 and <= 1"),
    ({"nuRelax": 0}, "keyword nuRelax = 0 is out of range: expected > 0 and <= 1"),
    ({"nuRelaxMin": 0}, "keyword nuRelaxMin = 0 is out of range: expected > 0 and <= 1"),
    ({"nuRelaxMin": 1.5}, "keyword nuRelaxMin = 1.5 is out of range: expected > 0 and <= 1"),
    ({"nuRelax": 0.5, "nuRelaxMin": 0.6},
     "keyword nuRelaxMin = 0.6 is out of range: expected > 0 and <= 0.5"),
    ({"nuRelaxStall": -1}, "keyword nuRelaxStall = -1 is out of range: expected >= 0"),
    ({"nuRelaxStall": 2.5}, "expected label"),
    ({"state": "frozen"}, "keyword state = frozen is unknown: expected one of"),
    ({"gammaDotMin": -1e-6}, "keyword gammaDotMin = -1e-06 is out of range: expected > 0"),
    ({"lengthScale": -0.01}, "keyword lengthScale = -0.01 is out of range: expected >= 0"),
    ({**CAP_ON, "rhoS": 0}, "keyword rhoS = 0 is out of range: expected > 0"),
]


def _run_one_step(tmp_path: Path, coeffs: dict[str, object]) -> tuple[int, str]:
    case = copy_case("bingham-channel", tmp_path)
    case.mesh()
    case.coeffs(**coeffs)
    # A real run (in -postProcess mode OpenFOAM traps the error and exits 0)
    case.set("system/controlDict", ("endTime",), 1)
    proc = case.run("simpleFoam", log="log.simpleFoam", check=False)
    return proc.returncode, proc.stdout + proc.stderr


@pytest.mark.parametrize(
    ("coeffs", "message"), BAD, ids=[",".join(f"{k}={v}" for k, v in c.items()) for c, _ in BAD]
)
def test_invalid_coefficients_stop_at_read_time(
    tmp_path: Path, coeffs: dict[str, object], message: str
) -> None:
    returncode, out = _run_one_step(tmp_path, coeffs)
    assert returncode != 0
    assert "FOAM FATAL IO ERROR" in out
    assert message in out, out[-2000:]


@pytest.mark.parametrize(
    "coeffs",
    [{"cap": False, "state": "density", "rhoB0": 900.0, "rhoS": 1400.0, "Gamma": 0.02, "R0": -1},
     {"cap": True, "state": "critical", "R0": -1},
     {"state": "critical", "rhoB0": -5.0, "Gamma": 0}],
    ids=["cap-no", "critical", "density-keys-in-critical"],
)
def test_coefficients_of_an_unused_part_are_ignored(
    tmp_path: Path, coeffs: dict[str, object]
) -> None:
    """R0 is read only where the cap is on, rhoB0, rhoS and Gamma only in the density
    state: elsewhere a value out of range does not stop the run."""
    returncode, out = _run_one_step(tmp_path, coeffs)
    assert returncode == 0 and "FOAM FATAL" not in out, out[-2000:]
    assert "cap off" in out
