"""Gravity discharge: a flat-bottomed silo emptying through a floor outlet, against Beverloo.

The case next to this file is an interFoam case (powder and air, the powder's viscosity the
plug-in's, rheology muI) with its size left to this helper: an axisymmetric silo (a wedge
of half angle 2.5 deg about the z axis) of diameter D_s = ``silo_ratio`` D_o, filled with
dry sand at rest to h_fill = ``fill_ratio`` D_s, its flat rough floor (z = 0) open in
r < D_o/2: a free outlet at p = 0 (prghTotalPressure), the powder's outflow free, no
backflow; square cells of (D_o/2)/``cells``, a little air above the fill, open to the
atmosphere at p_rgh = 0. With ``receiver``, the outlet is instead a nozzle through a floor
2 cells thick into a chamber of air as wide as the silo and D_o deep, whose bottom is the
free outlet. The run starts from the filled state at
rest and stops at the end time, or once the silo is empty (its powder volume below 1 % of
the fill, or the outflow below 1 % of its peak: the dead zones of a flat floor stay).

Measured (function objects, every time step):
- the mass flow rate through the outlet: the loss of the powder in the silo (z > 0) in
  bins, times rho_b and 2 pi / wedge angle; and the outflow through the patch outlet
  (interFoam's powder flux alphaPhi0.powder summed), the same without a receiver;
  its history in bins of ``bin_width`` [[t_s, kg_s], ...];
- the fill level: the powder's volume in the silo (z > 0) over the silo's cross-section
  (a mean height; the crater above the outlet lowers the axis faster);
- the steady part (rates.steady_part): the longest run of bins within ``tol`` of its mean,
  its start, end and mean; "not steady" if none lasts 0.2 s (never averaged then);
- the discharged fraction of the fill, Beverloo's W and the ratio.

Beverloo, Leniger and van de Velde (Chem. Eng. Sci. 15, 1961):
W = C rho_b sqrt(g) (D_o - k d)^(5/2), C = 0.58, k = 1.5.

Command line (one run, its measurements as JSON on stdout)::

    python discharge.py DEST --outlet 0.025 [--cells 8] [--fill 1.5] [--end-time 1.0]
        [--receiver] [--max-co 0.2] [--set nuMax=0.1]
"""

from __future__ import annotations

import argparse
import json
import math
import resource
import shutil
import subprocess
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
from foamlib import FoamFile

from foam_bulk.model.janssen import GRAVITY
from foam_bulk.model.material import tan_phi_beta_of_phi_i
from foam_bulk.openfoam import (
    TWO_PHASE_SOLVER,
    function_object_rows,
    run_env,
    solver_binary,
    stop_at_write_now,
)
from foam_bulk.post import discharge_rates as rates

TEMPLATE = Path(__file__).resolve().parent
WEDGE_HALF_ANGLE = math.radians(2.5)
#: the full circle over the wedge's cross-section (flat triangles r^2 sin(2 theta)/2)
WEDGE_FACTOR = 2 * math.pi / math.sin(2 * WEDGE_HALF_ANGLE)
PHASE = "powder"
COEFFS = (PHASE, "DruckerPragerCapCoeffs")
FLUX_FILE = Path("postProcessing") / "orificeFlux" / "0" / "surfaceFieldValue.dat"
SILO_FILE = Path("postProcessing") / "siloPowder" / "0" / "volFieldValue.dat"


@dataclass(frozen=True)
class Sand:
    """Dry sand: phi_i [deg], bulk density rho_b and particle density rho_s [kg/m3],
    particle size d [m]."""

    phi_i_deg: float = 30.0
    rho_b: float = 1550.0
    rho_s: float = 2650.0
    d: float = 1e-3

    def coeffs(self) -> dict[str, Any]:
        """The DruckerPragerCapCoeffs of the sand: tanPhiBeta by eq 11 from phi_i."""
        return {"rheology": "muI", "d0": 0.0, "md": 0.0,
                "tanPhiBeta": round(tan_phi_beta_of_phi_i(math.radians(self.phi_i_deg)), 6),
                "particleSize": self.d, "rhoS": self.rho_s}


@dataclass(frozen=True)
class Geometry:
    """Outlet and silo diameter, fill height and the silo's height [m]; cells across
    the outlet radius n, radial cells of the silo beyond it, vertical cells."""

    d_o: float
    d_s: float
    h_fill: float
    height: float
    n: int
    n_wall: int
    n_silo: int
    #: receiver: a floor n_floor cells thick, a chamber of air n_chamber cells deep below
    n_floor: int = 0
    n_chamber: int = 0

    @property
    def dx(self) -> float:
        return self.d_o / 2 / self.n

    @property
    def cells(self) -> int:
        return ((self.n + self.n_wall) * (self.n_silo + self.n_chamber)
                + self.n * self.n_floor)


def geometry(d_o: float, cells: int = 8, silo_ratio: float = 4.0,
             fill_ratio: float = 1.5, receiver: bool = False) -> Geometry:
    """The silo for an outlet of diameter d_o [m] with ``cells`` across its radius:
    D_s = silo_ratio D_o, h_fill = fill_ratio D_s (whole cells), cells/2 cells of air
    above it; with a receiver, a floor of 2 cells and a chamber of air D_o deep below."""
    dx = d_o / 2 / cells
    n_wall = silo_ratio * cells - cells
    n_fill = fill_ratio * silo_ratio * 2 * cells
    if cells < 2 or abs(n_wall - round(n_wall)) > 1e-9 or abs(n_fill - round(n_fill)) > 1e-9:
        msg = (f"silo_ratio {silo_ratio} and fill_ratio {fill_ratio} with {cells} cells are"
               " not whole numbers of cells")
        raise ValueError(msg)
    n_silo = round(n_fill) + max(2, cells // 2)
    return Geometry(d_o, silo_ratio * d_o, round(n_fill) * dx, n_silo * dx, cells,
                    round(n_wall), n_silo, 2 if receiver else 0, 2 * cells if receiver else 0)


def _chamber(geom: Geometry) -> tuple[str, str, str]:
    """Vertices, blocks and the patches' extra faces of the receiver: the outlet a
    nozzle through a floor n_floor cells thick, into a chamber as wide as the silo whose
    bottom is open."""
    if not geom.n_chamber:
        return "", "", ""
    c, s = math.cos(WEDGE_HALF_ANGLE), math.sin(WEDGE_HALF_ANGLE)
    r_o, r_s = geom.d_o / 2, geom.d_s / 2
    z1, z2 = -geom.n_floor * geom.dx, -(geom.n_floor + geom.n_chamber) * geom.dx
    vertices = "".join(f"    (0 0 {z})\n    ({r_o * c} {-r_o * s} {z}) ({r_o * c} {r_o * s} {z})\n"
                       f"    ({r_s * c} {-r_s * s} {z}) ({r_s * c} {r_s * s} {z})\n"
                       for z in (z1, z2))
    n, nw, nf, nc = geom.n, geom.n_wall, geom.n_floor, geom.n_chamber
    blocks = (f"    hex (10 11 12 10 0 1 2 0) nozzle ({n} 1 {nf}) simpleGrading (1 1 1)\n"
              f"    hex (15 16 17 15 10 11 12 10) chamber ({n} 1 {nc}) simpleGrading (1 1 1)\n"
              f"    hex (16 18 19 17 11 13 14 12) chamber ({nw} 1 {nc}) simpleGrading (1 1 1)\n")
    return vertices, blocks, ""


def _patches(geom: Geometry) -> dict[str, str]:
    """Faces of each patch, without or with the receiver."""
    if not geom.n_chamber:
        return {"floor": "(1 2 4 3)", "siloWall": "(3 4 9 8)", "outlet": "(0 2 1 0)",
                "front": "(0 1 6 5) (1 3 8 6)", "back": "(0 5 7 2) (2 7 9 4)"}
    return {"floor": "(1 2 4 3) (11 12 2 1) (11 13 14 12)",
            "siloWall": "(3 4 9 8) (18 19 14 13)",
            "outlet": "(15 17 16 15) (16 17 19 18)",
            "front": "(0 1 6 5) (1 3 8 6) (10 11 1 0) (15 16 11 10) (16 18 13 11)",
            "back": "(0 5 7 2) (2 7 9 4) (10 0 2 12) (15 10 12 17) (17 12 14 19)"}


def block_mesh(geom: Geometry) -> str:
    """blockMeshDict: the silo's axis block (over the outlet) and wall block, both
    cellZone silo, over z in [0, height]."""
    c, s = math.cos(WEDGE_HALF_ANGLE), math.sin(WEDGE_HALF_ANGLE)
    r_o, r_s = geom.d_o / 2, geom.d_s / 2

    def ring(z: float) -> str:
        return (f"    (0 0 {z})\n    ({r_o * c} {-r_o * s} {z}) ({r_o * c} {r_o * s} {z})\n"
                f"    ({r_s * c} {-r_s * s} {z}) ({r_s * c} {r_s * s} {z})\n")

    n, nw, ns = geom.n, geom.n_wall, geom.n_silo
    more_vertices, more_blocks, _ = _chamber(geom)
    faces = _patches(geom)
    return f"""FoamFile
{{
    version 2.0; format ascii; class dictionary; object blockMeshDict;
}}
// written by discharge.py: x radial, z up, the outlet r < {r_o} at z = 0
scale 1;
vertices
(
{ring(0.0)}{ring(geom.height)}{more_vertices});
blocks
(
    hex (0 1 2 0 5 6 7 5) silo ({n} 1 {ns}) simpleGrading (1 1 1)
    hex (1 3 4 2 6 8 9 7) silo ({nw} 1 {ns}) simpleGrading (1 1 1)
{more_blocks});
boundary
(
    floor      {{ type wall;  faces ({faces["floor"]}); }}
    siloWall   {{ type wall;  faces ({faces["siloWall"]}); }}
    atmosphere {{ type patch; faces ((5 6 7 5) (6 8 9 7)); }}
    outlet     {{ type patch; faces ({faces["outlet"]}); }}
    front      {{ type wedge; faces ({faces["front"]}); }}
    back       {{ type wedge; faces ({faces["back"]}); }}
);
"""


def _set(path: Path, keys: tuple[str, *tuple[str, ...]], value: Any) -> None:
    with FoamFile(path) as f:
        f[keys] = value


def write_case(dest: Path, geom: Geometry, sand: Sand, end_time: float = 1.0,
               coeffs: dict[str, Any] | None = None, rho_air: float = 1.2,
               max_co: float | None = None, max_delta_t: float | None = None) -> Path:
    """Copy the case to ``dest`` (a fresh folder) for the geometry and the sand (its
    coefficients, then ``coeffs`` over them); max_co: maxCo and maxAlphaCo;
    max_delta_t: maxDeltaT [s]."""
    if dest.exists():
        shutil.rmtree(dest)
    shutil.copytree(TEMPLATE, dest, ignore=shutil.ignore_patterns("*.py", "__pycache__"))
    shutil.copytree(dest / "0.orig", dest / "0")
    (dest / "system" / "blockMeshDict").write_text(block_mesh(geom))
    transport = dest / "constant" / "transportProperties"
    _set(transport, (PHASE, "rho"), sand.rho_b)
    _set(transport, ("air", "rho"), rho_air)
    for key, value in {**sand.coeffs(), **(coeffs or {})}.items():
        _set(transport, (*COEFFS, key), value)
    fields = dest / "system" / "setFieldsDict"
    _set(fields, ("hFill",), geom.h_fill)
    _set(fields, ("pFill",), (sand.rho_b - rho_air) * GRAVITY * geom.h_fill)
    control = dest / "system" / "controlDict"
    _set(control, ("endTime",), end_time)
    _set(control, ("writeInterval",), max(end_time / 5, 0.05))
    if max_co is not None:
        _set(control, ("maxCo",), max_co)
        _set(control, ("maxAlphaCo",), max_co)
    if max_delta_t is not None:
        _set(control, ("maxDeltaT",), max_delta_t)
    return dest


def _run(case: Path, *args: str) -> None:
    proc = subprocess.run(list(args), cwd=case, env=run_env(), capture_output=True, text=True,
                          check=False)
    out = proc.stdout + proc.stderr
    (case / f"log.{args[0]}").write_text(out)
    if proc.returncode != 0 or "FOAM FATAL" in out:
        msg = f"{args[0]} failed in {case}:\n" + "\n".join(out.splitlines()[-20:])
        raise RuntimeError(msg)


def history(case: Path, name: Path) -> np.ndarray:
    """Rows (t [s], value) of a function object's file; the first value column."""
    path = case / name
    if not path.exists():
        return np.zeros((0, 2))
    return np.array(function_object_rows(path.read_text()), dtype=float).reshape(-1, 2)


def is_empty(case: Path, empty_share: float = 0.01, window: float = 0.05) -> bool:
    """The silo's powder below empty_share of its fill, or (after 0.3 s) the outflow over
    each of the last two windows below empty_share of the largest window's."""
    silo = history(case, SILO_FILE)
    if len(silo) < 10 or silo[0, 1] <= 0:
        return False
    if silo[-1, 1] < empty_share * silo[0, 1]:
        return True
    flux = history(case, FLUX_FILE)
    if len(flux) < 10 or flux[-1, 0] < 0.3:
        return False
    rate = rates.binned(flux[:, 0], flux[:, 1], window)[:, 1]
    return bool(rate.max() > 0 and np.all(rate[-2:] < empty_share * rate.max()))


@dataclass
class RunResult:
    """Wall and CPU time of interFoam [s], the time it ended at [s], why it stopped."""

    wall_time: float
    cpu_time: float
    end_time: float
    stopped: str
    steps: int


def run(case: Path, poll: float = 0.5) -> RunResult:
    """blockMesh, setFields and interFoam; stop once the silo is empty."""
    for tool in ("blockMesh", "setFields"):
        _run(case, tool)
    log = (case / "log.interFoam").open("w")
    cpu = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.monotonic()
    solver = solver_binary(TWO_PHASE_SOLVER)  # foam-bulk's bulkInterFoam, as foam-bulk run
    proc = subprocess.Popen([solver], cwd=case, env=run_env(), stdout=log,
                            stderr=subprocess.STDOUT, text=True)
    stopped = 0.0
    while proc.poll() is None:
        time.sleep(poll)
        if (stopped and time.monotonic() - stopped > 2.0) or (not stopped and is_empty(case)):
            # written again until seen (file times may have a resolution of 1 s)
            stop_at_write_now(case)
            stopped = time.monotonic()
    wall = time.monotonic() - start
    used = resource.getrusage(resource.RUSAGE_CHILDREN)
    log.close()
    out = (case / "log.interFoam").read_text()
    if proc.returncode != 0 or "FOAM FATAL" in out:
        msg = f"interFoam failed in {case}:\n" + "\n".join(out.splitlines()[-20:])
        raise RuntimeError(msg)
    flux = history(case, FLUX_FILE)
    return RunResult(wall, used.ru_utime + used.ru_stime - cpu.ru_utime - cpu.ru_stime,
                     float(flux[-1, 0]), "empty" if is_empty(case) else "end_time", len(flux))


def measure(case: Path, geom: Geometry, sand: Sand, bin_width: float = 0.02,
            tol: float = 0.05) -> dict[str, Any]:
    """The rate and fill histories, the steady part, the discharged fraction and
    Beverloo's rate of a finished run."""
    flux = history(case, FLUX_FILE)
    silo = history(case, SILO_FILE)
    t = np.concatenate([[0.0], flux[:, 0]])
    w = np.concatenate([[0.0], flux[:, 1]]) * sand.rho_b * WEDGE_FACTOR
    # the silo's loss: the outflow through the outlet in the floor, also with a receiver
    rate = rates.loss_rate(np.concatenate([[0.0], silo[:, 0]]),
                           np.concatenate([[silo[0, 1]], silo[:, 1]]) * sand.rho_b
                           * WEDGE_FACTOR, bin_width)
    level = silo[:, 1] / silo[0, 1] * geom.h_fill
    fill = rates.binned(np.concatenate([[0.0], silo[:, 0]]),
                        np.concatenate([[geom.h_fill], level]), bin_width)
    steady = rates.steady_part(rate[:, 0], rate[:, 1], bin_width, tol)
    beverloo = rates.beverloo_rate(sand.rho_b, geom.d_o, sand.d)
    out_flux = float(np.sum(0.5 * (w[1:] + w[:-1]) * np.diff(t)))
    fill_mass = silo[0, 1] * sand.rho_b * WEDGE_FACTOR
    return {
        "rate_kg_s": rate.round(6).tolist(),
        "fill_level_m": fill.round(6).tolist(),
        "steady": asdict(steady) if steady.steady else {"steady": False, "note": "not steady"},
        "steady_rate_kg_s": steady.mean,
        "beverloo_kg_s": beverloo,
        "ratio_to_beverloo": steady.mean / beverloo if steady.mean else None,
        "discharged_fraction": 1 - float(silo[-1, 1] / silo[0, 1]),
        "discharged_through_outlet_fraction": out_flux / fill_mass,
        "fill_mass_kg": fill_mass,
    }


def discharge(dest: Path, d_o: float, cells: int = 8, fill_ratio: float = 1.5,
              silo_ratio: float = 4.0, end_time: float = 1.0, sand: Sand | None = None,
              coeffs: dict[str, Any] | None = None, bin_width: float = 0.02,
              max_co: float | None = None, receiver: bool = False,
              max_delta_t: float | None = None) -> dict[str, Any]:
    """Write, run and measure one discharge; the measurements as a JSON-able dict."""
    sand = sand or Sand()
    geom = geometry(d_o, cells, silo_ratio, fill_ratio, receiver)
    case = write_case(dest, geom, sand, end_time, coeffs, max_co=max_co,
                      max_delta_t=max_delta_t)
    result = run(case)
    return {"outlet_m": d_o, "outlet_over_d": d_o / sand.d, "cells": geom.cells,
            "geometry": asdict(geom), "sand": asdict(sand), "coeffs": coeffs or {},
            "max_co": max_co, "max_delta_t": max_delta_t,
            "run": asdict(result), **measure(case, geom, sand, bin_width)}


def _value(text: str) -> Any:
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        return text


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dest", type=Path)
    parser.add_argument("--outlet", type=float, required=True, help="outlet diameter D_o [m]")
    parser.add_argument("--cells", type=int, default=8, help="cells across the outlet radius")
    parser.add_argument("--fill", type=float, default=1.5, help="fill height / D_s")
    parser.add_argument("--silo", type=float, default=4.0, help="D_s / D_o")
    parser.add_argument("--end-time", type=float, default=1.0, help="[s]")
    parser.add_argument("--d", type=float, default=1e-3, help="particle size [m]")
    parser.add_argument("--receiver", action="store_true",
                        help="a chamber of air below a floor of 2 cells, its bottom open")
    parser.add_argument("--max-co", type=float, help="maxCo and maxAlphaCo")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="a DruckerPragerCapCoeffs entry")
    args = parser.parse_args()
    coeffs = {k: _value(v) for k, _, v in (s.partition("=") for s in args.set)}
    result = discharge(args.dest, args.outlet, args.cells, args.fill, args.silo,
                       args.end_time, Sand(d=args.d), coeffs, max_co=args.max_co,
                       receiver=args.receiver)
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
