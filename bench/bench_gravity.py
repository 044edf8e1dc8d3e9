"""Benchmark: a silo's gravity discharge as foam-bulk scenes, against Beverloo.

Each run is a scene (``[outlet] type = "free"``, ``[solver] name = "interFoam"``,
``[model] rheology = "muI"``) made, run and reported by foam-bulk (make-case, run, report);
every number is read from scene.json, run.json and report.json. The powder is the
cohesionless sand that ``foam-bulk fit`` fits from the forward model's synthetic lab data
(phi_i 32 deg, rho_b about 1550 kg/m3, d 1 mm; bench_collapse.sand_material), in a
flat-bottomed silo of D_s = 4 D_o filled to ``fill`` D_s (the silo full), the scene's
coarse mesh (8 cells across the outlet's radius) and its gravity-discharge defaults.

Runs (one at a time, one core):

- D15 to D50: outlets of 15, 20, 25, 35, 45 and 50 particle sizes, fill 1.5 D_s, 1 s: the steady
  rate, its ratio to Beverloo (W = C rho_b sqrt(g) (D_o - k d)^(5/2), C = 0.58, k = 1.5;
  Beverloo, Leniger and van de Velde, Chem. Eng. Sci. 15, 1961), the fitted exponent of W
  against D_o - k d and a free fit of C and k (foam_bulk.post.discharge_rates);
- the hourglass: D25 and D45 filled to 1 and to 2 D_s;
- hoppers of 20 and 45 deg half-angle (H20-, H45-, no-slip walls) and the 20 deg one with
  a friction wall of 20 deg (H20F-, in mass flow by Jenike): D25, D35 and D45 (their
  exponent and free fit as the flat bottom's), and the hourglass pairs at D25 (the
  report's flow pattern at the end; Beverloo's is a flat bottom's rate); the
  20 deg hopper alone is 1.03 D_s high, so its silos are filled to 2.5 D_s, the pair to
  2.5 and 3.5 (with less than about 1.5 D_s of shaft above the hopper its rate still
  grows as the fill falls: docs/numerics/2026-12-18-hopper-outlet-cells.md);
- the cohesive example powder (cases/example-powder, drucker-prager, nuMax 100 m2/s as
  the column collapse's) in a 10 deg hopper of 1.2 m, 0.5 s, its outlet 0.7 and 1.3 times
  Jenike's critical outlet (Arnold & McLean's flow factor, foam_bulk.model.arching): it
  should arch (next to nothing discharged) below and flow above;
- ``--set KEY=VALUE`` passes a scene override to every run (``model.nu_max=0.03``).

The table prints per run: cells, outlet cells, the simulated time, the run's wall time,
its solvers' CPU time per simulated second (the target: under 2 minutes for the coarse
flat case; CPU time, as other jobs may share the cores), the steady part, W, Beverloo's
W, their ratio, the ratio over Rose and Tanaka's hopper factor (R-T: 1.42 for the 20 deg
hopper, 1 for the flat bottom and the 45 deg hopper; report.json's beverloo.hopper_factor)
and the discharged fraction.

Run: ``make bench-discharge`` (about 30 minutes on one core), or
``python bench/bench_gravity.py [--only D25 ...] [--keep DIR] [--json FILE]``.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import resource
import shutil
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
from bench_collapse import sand_material

from foam_bulk.cli import main as foam_bulk
from foam_bulk.model.arching import critical_outlet
from foam_bulk.model.material import load_material
from foam_bulk.openfoam import project_root
from foam_bulk.post.discharge_rates import fitted_c_k, fitted_exponent

D = 1e-3  # the particle size [m]
EXAMPLE = project_root() / "cases" / "example-powder" / "material.json"
SCENE = """
[material]
file = "{material}"
particle_size = {d}

[silo]
diameter = {d_s}
height = {height}
hopper_half_angle_deg = {hopper}
outlet_diameter = {d_o}

[wall]
{wall}

[outlet]
type = "free"

[model]
rheology = "{rheology}"

[solver]
name = "interFoam"
end_time = {end}
"""
#: the wall of the 20 deg hopper's H20F- runs: a steel wall's friction of 20 deg puts it in
#: mass flow by Jenike (his limit is then about 28 deg); the no-slip wall (as rough as the
#: powder) allows him none
FRICTION_WALL = 'type = "friction"\nfriction_angle_deg = 20'
#: name -> (D_o / d, fill / D_s, end time [s], hopper half-angle [deg]; 90: flat)
RUNS: dict[str, tuple[float, float, float, float]] = {
    "D15": (15, 1.5, 1.0, 90), "D20": (20, 1.5, 1.0, 90), "D25": (25, 1.5, 1.0, 90),
    "D35": (35, 1.5, 1.0, 90), "D45": (45, 1.5, 1.0, 90), "D50": (50, 1.5, 1.0, 90),
    "D25-fill1": (25, 1.0, 1.0, 90), "D25-fill2": (25, 2.0, 1.0, 90),
    "D45-fill1": (45, 1.0, 1.0, 90), "D45-fill2": (45, 2.0, 1.0, 90),
    "H20-D25": (25, 2.5, 1.0, 20), "H20-D35": (35, 2.5, 1.0, 20), "H20-D45": (45, 2.5, 1.0, 20),
    "H45-D25": (25, 1.5, 1.0, 45), "H45-D35": (35, 1.5, 1.0, 45), "H45-D45": (45, 1.5, 1.0, 45),
    "H20-D25-fill3.5": (25, 3.5, 1.0, 20),
    "H20F-D25": (25, 2.5, 1.0, 20), "H20F-D35": (35, 2.5, 1.0, 20),
    "H20F-D45": (45, 2.5, 1.0, 20), "H20F-D25-fill3.5": (25, 3.5, 1.0, 20),
    "H45-D25-fill1": (25, 1.0, 1.0, 45), "H45-D25-fill2": (25, 2.0, 1.0, 45),
}
#: the hourglass pairs: the rate at two fills (name -> the two runs)
HOURGLASS: dict[str, tuple[str, str]] = {
    base: (f"{base}-fill{low}", f"{base}-fill{high}")
    for base, low, high in (("D25", 1, 2), ("D45", 1, 2), ("H45-D25", 1, 2))
} | {base: (base, f"{base}-fill3.5") for base in ("H20-D25", "H20F-D25")}
#: the cohesive example powder (cases/example-powder) in a 10 deg hopper of 1.2 m, its
#: outlet a share of Jenike's critical outlet (foam_bulk.model.arching): name -> share
COHESIVE: dict[str, float] = {"COH-0.7": 0.7, "COH-1.3": 1.3}
COHESIVE_SILO = {"diameter": 1.2, "height": 3.0, "hopper": 10.0, "end": 0.5}


def _scene(name: str, material: Path) -> tuple[str, float, float]:
    """The scene of run ``name``: its text, D_o / d (or the share of Jenike's critical
    outlet) and the fill over D_s."""
    if name in COHESIVE:
        s = COHESIVE_SILO
        d_o = COHESIVE[name] * jenike_outlet()
        text = SCENE.format(material=EXAMPLE, d=D, d_s=s["diameter"], height=s["height"],
                            d_o=f"{d_o:.4f}", end=s["end"], hopper=s["hopper"],
                            rheology="drucker-prager", wall='type = "noSlip"')
        text = text.replace(f"particle_size = {D}\n", "").replace(
            'rheology = "drucker-prager"', 'rheology = "drucker-prager"\nnu_max = 100.0')
        return text, COHESIVE[name], s["height"] / s["diameter"]
    ratio, fill, end, hopper = RUNS[name]
    d_o = ratio * D
    wall = FRICTION_WALL if name.startswith("H20F") else 'type = "noSlip"'
    return SCENE.format(material=material, d=D, d_s=4 * d_o, height=fill * 4 * d_o, d_o=d_o,
                        end=end, hopper=hopper, rheology="muI", wall=wall), ratio, fill


def jenike_outlet() -> float:
    """Jenike's critical outlet [m] of the example powder in the cohesive runs' hopper."""
    material = load_material(EXAMPLE)
    res = critical_outlet(material, material.drucker_prager.rho_b0,
                          COHESIVE_SILO["hopper"], 0.5)
    assert res.critical_outlet_m is not None
    return res.critical_outlet_m


def discharge(root: Path, material: Path, name: str, sets: list[str]) -> dict[str, Any]:
    """One scene made, run and reported; its numbers."""
    text, ratio, fill = _scene(name, material)
    scene = root / f"{name}.toml"
    scene.write_text(text)
    case = root / name
    extra = [a for s in sets for a in ("--set", s)]
    wall = cpu = 0.0
    for argv in (["make-case", str(scene), "-o", str(case), "-q", "--force", *extra],
                 ["run", str(case), "-q"], ["report", str(case), "-q", "--no-render"]):
        t0, c0 = time.monotonic(), _children_cpu()
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
            rc = foam_bulk(argv)
        if argv[0] == "run":
            wall, cpu = time.monotonic() - t0, _children_cpu() - c0
        if rc not in (0, 1):
            return {"name": name, "failed": f"{argv[0]} exit {rc}"}
    rep = json.loads((case / "report" / "report.json").read_text())
    run = json.loads((case / "run.json").read_text())
    geometry = json.loads((case / "scene.json").read_text())["geometry"]
    return {"name": name, "outlet_over_d": ratio, "fill_over_ds": fill,
            "d_o": float(json.loads((case / "scene.json").read_text())["values"]["silo"]
                         ["outlet_diameter"]["value"]),
            "cells": geometry["cells"], "outlet_cells": geometry["outlet_cells"],
            "t_end": run["last_time"], "wall_s": wall, "cpu_s": cpu, "status": run["status"],
            "steady": rep["discharge_steady"], "steady_s": rep.get("mass_flow_rate_steady_s"),
            "w": rep["mass_flow_rate_kg_s"], "beverloo": rep["beverloo_mass_flow_rate_kg_s"],
            "ratio": rep.get("ratio_to_beverloo"), "discharged": rep["mass_discharged_fraction"],
            "hopper_factor": rep["beverloo"]["hopper_factor"],
            "rho_b": rep["bulk_density_kg_m3"], "sets": sets}


def _children_cpu() -> float:
    """CPU seconds of the finished child processes (the solver's), user and system."""
    use = resource.getrusage(resource.RUSAGE_CHILDREN)
    return use.ru_utime + use.ru_stime


def _row(r: dict[str, Any]) -> str:
    if "failed" in r:
        return f"{r['name']:<10} FAILED: {r['failed']}"
    part = "not steady" if not r["steady"] else f"{r['steady_s'][0]:.2f}-{r['steady_s'][1]:.2f}"
    w = "-" if r["w"] is None else f"{r['w']:.4g}"
    bev = "-" if r["beverloo"] is None else f"{r['beverloo']:.4g}"
    ratio = "-" if r["ratio"] is None else f"{r['ratio']:.3f}"
    hop = "-" if r["ratio"] is None else f"{r['ratio'] / r['hopper_factor']:.3f}"
    per_s = r["cpu_s"] / r["t_end"] if r["t_end"] else float("nan")
    return (f"{r['name']:<10} {r['outlet_over_d']:>4g} {r['fill_over_ds']:>4g} {r['cells']:>6}"
            f" {r['outlet_cells']:>4} {r['t_end']:>6.2f} {r['wall_s']:>7.1f} {per_s:>7.1f}"
            f" {part:>11} {w:>8} {bev:>8} {ratio:>6} {hop:>6} {r['discharged']:>6.3f}")


def _fit_line(label: str, subset: list[dict[str, Any]]) -> str:
    """The exponent of W against D_o - 1.5 d and the free fit of C and k, over ``subset``."""
    d_o = np.array([r["d_o"] for r in subset])
    w = np.array([r["w"] for r in subset])
    c, k = fitted_c_k(d_o, w, D, float(np.mean([r["rho_b"] for r in subset])))
    names = ", ".join(f"{r['outlet_over_d']:g}" for r in subset)
    return (f"{label}, steady outlets {names} d: exponent of W against (D_o - 1.5 d) "
            f"{fitted_exponent(d_o, w, D):.3f} (Beverloo 2.5); with 5/2: C = {c:.3f}, "
            f"k = {k:.2f} (Beverloo 0.58, 1.5)")


def summary(rows: list[dict[str, Any]]) -> list[str]:
    """The fits over the three outlets and the hourglass pairs."""
    ok = {r["name"]: r for r in rows if "failed" not in r and r["steady"]}
    outlets = [ok[n] for n in ("D15", "D20", "D25", "D35", "D45", "D50") if n in ok]
    lines = [] if len(outlets) >= 2 else ["fewer than two steady outlets: no fit"]
    subsets = [("flat", outlets)] + ([("flat", outlets[-3:])] if len(outlets) > 3 else [])
    for hopper in ("H20", "H20F", "H45"):
        subsets.append((hopper, [ok[n] for n in (f"{hopper}-D{o}" for o in (25, 35, 45))
                                 if n in ok]))
    for label, subset in subsets:
        if len(subset) >= 2:
            lines.append(_fit_line(label, subset))
    for base, (low, high) in HOURGLASS.items():
        a, b = ok.get(low), ok.get(high)
        if a and b:
            diff = abs(a["w"] - b["w"]) / (0.5 * (a["w"] + b["w"]))
            lines.append(f"hourglass {base}: fill {a['fill_over_ds']:g} D_s {a['w']:.4g} kg/s, "
                         f"{b['fill_over_ds']:g} D_s {b['w']:.4g} kg/s, difference "
                         f"{100 * diff:.1f} % of their mean (target < 10 %)")
        else:
            lines.append(f"hourglass {base}: a fill not run or not steady")
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="+", choices=[*RUNS, *COHESIVE],
                        default=[*RUNS, *COHESIVE])
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="a scene override for every run")
    parser.add_argument("--keep", type=Path, help="keep the cases in this folder")
    parser.add_argument("--json", type=Path, help="write the rows as JSON")
    args = parser.parse_args()
    root = args.keep or Path(tempfile.mkdtemp(prefix="bench-gravity-"))
    root.mkdir(parents=True, exist_ok=True)
    material = sand_material(root)
    print(f"gravity discharge, flat silo D_s = 4 D_o, sand phi_i 32 deg, d = {D:g} m"
          + (f", {' '.join(args.set)}" if args.set else ""))
    print(f"{'run':<10} {'Do/d':>4} {'fill':>4} {'cells':>6} {'out':>4} {'t [s]':>6}"
          f" {'wall s':>7} {'cpu/s':>7} {'steady s':>11} {'W kg/s':>8} {'Bev.':>8}"
          f" {'ratio':>6} {'R-T':>6} {'disch.':>6}")
    rows = []
    for name in args.only:
        r = discharge(root, material, name, args.set)
        rows.append(r)
        print(_row(r), flush=True)
    for line in summary(rows):
        print(line)
    if args.json:
        args.json.write_text(json.dumps(rows, indent=2) + "\n")
    if args.keep is None:
        shutil.rmtree(root, ignore_errors=True)


if __name__ == "__main__":
    main()
