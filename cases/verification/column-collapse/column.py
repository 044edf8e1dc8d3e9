"""The axisymmetric granular column collapse: size the case, run it to rest, measure it.

The case next to this file is an interFoam case (powder and air, the powder's viscosity
the plug-in's) with its size left to this helper: a column of radius r0 and height
h0 = a r0 on a rough floor at the axis of a wedge of half angle 2.5 deg, square cells of
r0/cells, the domain wide enough for Lube et al.'s runout and a quarter of h0 (at least
r0/2) of air above the column. The run stops once the powder's kinetic energy has fallen
below ``ke_ratio`` of its peak (controlDict stopAt writeNow, read at run time) or at the
end time.

Measured (from alpha.powder of the cells, cell order of the one block: x fastest, z last):
- runout r_inf: the radius of alpha = 0.5 along the floor (the bottom row of cells, linear
  between cell centres), furthest from the axis;
- final height h_inf: the height of alpha = 0.5 on the axis (the first column of cells).

Lube, Huppert, Sparks & Hallworth (J. Fluid Mech. 508, 2004), axisymmetric columns:
(r_inf - r0)/r0 = 1.24 a for a < 1.7 and 1.6 a^(1/2) above.

Command line (one run, its measurements as JSON on stdout)::

    python column.py DEST --aspect 2 --cells 10 --rheology muI [--set key=value ...]
"""

from __future__ import annotations

import argparse
import json
import math
import resource
import shutil
import subprocess
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from foamlib import FoamFieldFile, FoamFile

from foam_bulk.model.lube import lube_runout
from foam_bulk.openfoam import TWO_PHASE_SOLVER, run_env, solver_binary, stop_at_write_now

TEMPLATE = Path(__file__).resolve().parent
WEDGE_HALF_ANGLE = math.radians(2.5)
PHASE = "powder"
COEFFS = (PHASE, "DruckerPragerCapCoeffs")
#: gravity [m/s2] (constant/g)
G = 9.81
#: the powder's 2 KE/rho: volume integral of alpha |U|^2 (controlDict powderKE)
KE_FILE = Path("postProcessing") / "powderKE" / "0" / "volFieldValue.dat"


@dataclass(frozen=True)
class Geometry:
    """Column and domain [m], cells along x and z (square cells of r0/cells)."""

    r0: float
    h0: float
    radius: float
    height: float
    nx: int
    nz: int

    @property
    def dx(self) -> float:
        return self.radius / self.nx


def geometry(aspect: float, cells: int, r0: float = 0.05) -> Geometry:
    """The domain for a column of aspect ratio a = h0/r0 resolved by ``cells`` per r0:
    1.4 times Lube's runout wide (at least 2 r0), 1.25 h0 and at least h0 + r0/2 high."""
    dx = r0 / cells
    nz0 = round(aspect * cells)
    if nz0 < 2 or abs(nz0 - aspect * cells) > 1e-9:
        msg = f"aspect {aspect} x cells {cells} is not a whole number of cells (>= 2) in h0"
        raise ValueError(msg)
    nx = math.ceil(max(2.0, 1.4 * (1 + lube_runout(aspect))) * cells)
    nz = max(math.ceil(1.25 * nz0), nz0 + math.ceil(cells / 2))
    return Geometry(r0, nz0 * dx, nx * dx, nz * dx, nx, nz)


def _set(path: Path, keys: tuple[str, ...], value: Any) -> None:
    with FoamFile(path) as f:
        f[keys] = value


def write_case(
    dest: Path,
    geom: Geometry,
    coeffs: dict[str, Any] | None = None,
    end_time: float = 2.0,
    write_interval: float = 0.05,
    rho_powder: float = 1550.0,
    numerics: dict[str, Any] | None = None,
    p_ambient: float = 0.0,
    rho_air: float = 1.2,
) -> Path:
    """Copy the case to ``dest`` (a fresh folder) with the given size, coefficients
    (DruckerPragerCapCoeffs entries), the powder's bulk density [kg/m3] and numerics
    (maxCo: controlDict maxCo and maxAlphaCo; outer: PIMPLE nOuterCorrectors; harmonic:
    the viscous term's face viscosity harmonic instead of linear). The atmosphere's p_rgh
    is p_ambient [Pa]; setFields puts the column's weight into its p_rgh; the air's
    density is rho_air [kg/m3]."""
    if dest.exists():
        shutil.rmtree(dest)
    shutil.copytree(TEMPLATE, dest, ignore=shutil.ignore_patterns("*.py", "__pycache__"))
    shutil.copytree(dest / "0.orig", dest / "0")
    block = dest / "system" / "blockMeshDict"
    half = geom.radius * math.tan(WEDGE_HALF_ANGLE)
    for key, value in {"R": geom.radius, "H": geom.height, "Rc": geom.radius, "Rs": half,
                       "mRs": -half, "nx": geom.nx, "nz": geom.nz}.items():
        _set(block, (key,), value)
    transport = dest / "constant" / "transportProperties"
    _set(transport, (PHASE, "rho"), rho_powder)
    _set(transport, ("air", "rho"), rho_air)
    fields = dest / "system" / "setFieldsDict"
    _set(fields, ("r0",), geom.r0)
    _set(fields, ("h0",), geom.h0)
    _set(fields, ("pAir",), p_ambient)
    _set(fields, ("pColumn",), p_ambient + (rho_powder - rho_air) * G * geom.h0)
    if p_ambient:
        _set(dest / "0" / "p_rgh", ("internalField",), p_ambient)
        _set(dest / "0" / "p_rgh", ("boundaryField", "atmosphere", "p0"), p_ambient)
    control = dest / "system" / "controlDict"
    _set(control, ("endTime",), end_time)
    _set(control, ("writeInterval",), write_interval)
    numerics = numerics or {}
    if "maxCo" in numerics:
        _set(control, ("maxCo",), numerics["maxCo"])
        _set(control, ("maxAlphaCo",), numerics["maxCo"])
    if "outer" in numerics:
        _set(dest / "system" / "fvSolution", ("PIMPLE", "nOuterCorrectors"), numerics["outer"])
    if numerics.get("harmonic"):
        _set(dest / "system" / "fvSchemes",
             ("laplacianSchemes", "laplacian((rho*nuEff),U)"), ("Gauss", "harmonic", "corrected"))
    for key, value in (coeffs or {}).items():
        _set(transport, (*COEFFS, key), value)
    return dest


def _run(case: Path, *args: str) -> None:
    proc = subprocess.run(list(args), cwd=case, env=run_env(), capture_output=True, text=True,
                          check=False)
    out = proc.stdout + proc.stderr
    (case / f"log.{args[0]}").write_text(out)
    if proc.returncode != 0 or "FOAM FATAL" in out:
        msg = f"{args[0]} failed in {case}:\n" + "\n".join(out.splitlines()[-20:])
        raise RuntimeError(msg)


def kinetic_energy(case: Path) -> np.ndarray:
    """Rows (t [s], integral of alpha |U|^2 dV [m5/s2]) of the run so far."""
    path = case / KE_FILE
    if not path.exists():
        return np.zeros((0, 2))
    rows = [line.split() for line in path.read_text().splitlines()
            if line.strip() and not line.startswith("#")]
    return np.array([[float(r[0]), float(r[1])] for r in rows if len(r) >= 2]).reshape(-1, 2)


@dataclass
class RunResult:
    """How a run went: wall and CPU time of interFoam [s], the time it ended at [s],
    whether it came to rest."""

    wall_time: float
    cpu_time: float
    end_time: float
    at_rest: bool
    peak_ke: float
    final_ke: float
    steps: int




def run(case: Path, ke_ratio: float = 1e-3, poll: float = 0.5) -> RunResult:
    """blockMesh, setFields and interFoam; stop once the KE is below ke_ratio of its peak."""
    _run(case, "blockMesh")
    _run(case, "setFields")
    log = (case / "log.interFoam").open("w")
    cpu = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.monotonic()
    solver = solver_binary(TWO_PHASE_SOLVER)  # foam-bulk's bulkInterFoam, as foam-bulk run
    proc = subprocess.Popen([solver], cwd=case, env=run_env(), stdout=log,
                            stderr=subprocess.STDOUT, text=True)
    stopped = 0.0
    while proc.poll() is None:
        time.sleep(poll)
        if stopped:
            # written again until seen (file times may have a resolution of 1 s)
            if time.monotonic() - stopped > 2.0:
                stop_at_write_now(case)
                stopped = time.monotonic()
            continue
        ke = kinetic_energy(case)
        if len(ke) < 10:
            continue
        peak = int(np.argmax(ke[:, 1]))
        if peak < len(ke) - 1 and ke[-1, 1] < ke_ratio * ke[peak, 1]:
            stop_at_write_now(case)
            stopped = time.monotonic()
    wall = time.monotonic() - start
    used = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu_time = used.ru_utime + used.ru_stime - cpu.ru_utime - cpu.ru_stime
    log.close()
    out = (case / "log.interFoam").read_text()
    if proc.returncode != 0 or "FOAM FATAL" in out:
        msg = f"interFoam failed in {case}:\n" + "\n".join(out.splitlines()[-20:])
        raise RuntimeError(msg)
    ke = kinetic_energy(case)
    peak_ke = float(ke[:, 1].max())
    return RunResult(
        wall_time=wall,
        cpu_time=cpu_time,
        end_time=float(ke[-1, 0]),
        at_rest=bool(ke[-1, 1] < (ke_ratio or 1e-3) * peak_ke),
        peak_ke=peak_ke,
        final_ke=float(ke[-1, 1]),
        steps=len(ke),
    )


def written_times(case: Path) -> list[str]:
    """The time folders of the case, in order."""
    times = []
    for p in case.iterdir():
        try:
            float(p.name)
        except ValueError:
            continue
        if (p / "alpha.powder").exists():
            times.append(p.name)
    return sorted(times, key=float)


def alpha_grid(case: Path, geom: Geometry, time_name: str) -> np.ndarray:
    """alpha.powder of the cells as a (nz, nx) array."""
    alpha = FoamFieldFile(case / time_name / "alpha.powder").internal_field
    values = np.asarray(alpha, dtype=float)
    if values.ndim == 0:
        values = np.full(geom.nx * geom.nz, float(values))
    return values.reshape(geom.nz, geom.nx)


def _crossing(values: np.ndarray, dx: float) -> float:
    """The coordinate of the last 0.5 crossing of cell values at centres (i + 1/2) dx."""
    full = np.nonzero(values >= 0.5)[0]
    if full.size == 0:
        return 0.0
    i = int(full.max())
    if i == values.size - 1:
        return (i + 0.5) * dx
    return (i + 0.5 + (values[i] - 0.5) / (values[i] - values[i + 1])) * dx


@dataclass
class Deposit:
    """The powder at one time: runout and height [m], volume [m3 per radian]."""

    time: float
    runout: float
    height: float
    volume: float
    runout_ratio: float = field(default=0.0)


def deposit(case: Path, geom: Geometry, time_name: str) -> Deposit:
    """Runout, height and volume of the powder at the written time ``time_name``."""
    alpha = alpha_grid(case, geom, time_name)
    dx = geom.dx
    x = (np.arange(geom.nx) + 0.5) * dx
    volume = float((alpha * x[None, :]).sum() * dx * dx)
    runout = _crossing(alpha[0], dx)
    return Deposit(
        time=float(time_name),
        runout=runout,
        height=_crossing(alpha[:, 0], dx),
        volume=volume,
        runout_ratio=(runout - geom.r0) / geom.r0,
    )


def interface(case: Path, geom: Geometry, time_name: str, rho_powder: float) -> dict[str, float]:
    """How sharp and how soft the powder's surface is at ``time_name``: the cells of
    0.05 < alpha < 0.95, the largest mixture viscosity alpha rho1 nu1 + (1 - alpha) rho2 nu2
    [Pa s] in the cells of 1e-3 < alpha < 0.1 (the skin; the air's own is 1.8e-5) and the
    fastest air (alpha < 0.01) [m/s]."""
    alpha = alpha_grid(case, geom, time_name).ravel()
    nu1 = np.asarray(FoamFieldFile(case / time_name / "nu1").internal_field, dtype=float)
    nu1 = np.broadcast_to(nu1, alpha.shape)
    u = np.asarray(FoamFieldFile(case / time_name / "U").internal_field, dtype=float)
    speed = np.linalg.norm(u.reshape(-1, 3), axis=1) if u.size > 3 else np.zeros(alpha.size)
    transport = FoamFile(case / "constant" / "transportProperties")
    rho_air, nu_air = float(transport["air", "rho"]), float(transport["air", "nu"])
    mu = alpha * rho_powder * nu1 + (1 - alpha) * rho_air * nu_air
    skin = (alpha > 1e-3) & (alpha < 0.1)
    air = alpha < 0.01
    return {
        "interface_cells": int(((alpha > 0.05) & (alpha < 0.95)).sum()),
        "skin_viscosity": float(mu[skin].max()) if skin.any() else 0.0,
        "air_speed": float(speed[air].max()) if air.any() else 0.0,
    }


def collapse(
    dest: Path,
    aspect: float,
    cells: int,
    coeffs: dict[str, Any] | None = None,
    end_time: float = 2.0,
    ke_ratio: float = 1e-3,
    rho_powder: float = 1550.0,
    numerics: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """Write, run and measure one collapse; the measurements as a JSON-able dict."""
    geom = geometry(aspect, cells)
    case = write_case(dest, geom, coeffs, end_time, rho_powder=rho_powder, numerics=numerics)
    result = run(case, ke_ratio)
    last = written_times(case)[-1]
    final = deposit(case, geom, last)
    initial = deposit(case, geom, "0")
    lube = lube_runout(aspect)
    return {
        "aspect": aspect,
        "cells_per_r0": cells,
        "rho_powder": rho_powder,
        "numerics": numerics or {},
        "cells": geom.nx * geom.nz,
        "coeffs": coeffs or {},
        "geometry": asdict(geom),
        "run": asdict(result),
        "runout_ratio": final.runout_ratio,
        "lube_ratio": lube,
        "runout_vs_lube": final.runout_ratio / lube,
        "height_ratio": final.height / geom.r0,
        "volume_change": final.volume / initial.volume - 1,
        "runout_m": final.runout,
        "height_m": final.height,
        "interface": interface(case, geom, last, rho_powder),
    }


def _value(text: str) -> Any:
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        return text


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dest", type=Path)
    parser.add_argument("--aspect", type=float, required=True, help="h0/r0")
    parser.add_argument("--cells", type=int, default=10, help="cells per r0")
    parser.add_argument("--rheology", default="muI", choices=("muI", "druckerPrager"))
    parser.add_argument("--end-time", type=float, default=2.0)
    parser.add_argument("--rho", type=float, default=1550.0, help="bulk density [kg/m3]")
    parser.add_argument("--max-co", type=float, help="maxCo and maxAlphaCo")
    parser.add_argument("--outer", type=int, help="PIMPLE nOuterCorrectors")
    parser.add_argument("--ke-ratio", type=float, default=1e-3,
                        help="stop once the kinetic energy is below this share of its peak"
                        " (0: run to the end time)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="a DruckerPragerCapCoeffs entry")
    args = parser.parse_args()
    coeffs: dict[str, Any] = {"rheology": args.rheology}
    for item in args.set:
        key, _, value = item.partition("=")
        coeffs[key] = _value(value)
    numerics: dict[str, Any] = {}
    if args.max_co is not None:
        numerics["maxCo"] = args.max_co
    if args.outer is not None:
        numerics["outer"] = args.outer
    result = collapse(args.dest, args.aspect, args.cells, coeffs, args.end_time,
                      ke_ratio=args.ke_ratio, rho_powder=args.rho, numerics=numerics)
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
