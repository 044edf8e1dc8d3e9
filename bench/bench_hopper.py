"""Benchmark: the hopper's loads against EN 1991-4 section 6, and its flow pattern.

**Hopper loads** (the default): the paper silo (example powder, friction wall tan(phi_w) =
0.40, feeder outlet) with the hopper half-angles ``--angles`` (default 10, 20, 30 deg) on
the mesh levels ``--levels`` (default coarse, medium, fine); each case goes through
make-case, run and report (as ``foam-bulk`` does) and the table prints the simulation's
section-mean vertical stress at the transition (p_vft, the model-consistent curve's), the
hopper wall's mean normal stress below the switch band and its ratio to EN 1991-4's
model-consistent discharge curve (``hopper_mean_normal_ratio_to_en1991_model``), the
same ratio at the lowest face (by the outlet) and at the highest face of the mean (below
the switch band), the ratio with Janssen's p_vft (the model-consistent Janssen value at
the transition, as EN's p_vf is Janssen's) instead of the simulation's own, EN's
characteristic p_ne at the transition, and, reported apart, the switch peak and band.

**Flow pattern** (``--flow``): the example powder on the friction walls ``--walls``
(default 20 and 30 deg) with the hopper half-angles ``--angles`` (default 10 to 50 deg in
5 deg steps), on ``--levels`` (default coarse) and for each ``--variant`` (scene
overrides, e.g. ``model.nu_max=3e5``; default the scene as it is): per case the flow
pattern, the stagnant share of the hopper wall, the smallest slide ratio, the wall's own
tau_w/sigma_n (the friction wall acts on p, not on sigma_n) and Jenike's limit; per line
the simulated switch from mass to funnel flow against Jenike's limit, also evaluated with
the wall's effective friction angle atan(tau_w/sigma_n).

Run: ``make bench-hopper`` (the hopper-load table, about 10 minutes on 2 cores);
``python bench/bench_hopper.py --flow`` (the coarse sweep, 18 cases, about 2 minutes);
``--keep DIR`` keeps the cases.
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
from bench_silo import make_run_report

from foam_bulk.model.arching import flow_factor
from foam_bulk.model.en1991_hopper import hopper_loads
from foam_bulk.study import parse_set


def run_and_report(root: Path, name: str, overrides: dict[str, Any], max_time: float
                   ) -> tuple[dict[str, Any] | None, float, str]:
    """make-case (mesh sequence), run and report one case: (report.json, wall time, why)."""
    case, wall, why = make_run_report(root, name, overrides, max_time)
    if case is None:
        return None, wall, why
    return json.loads((case / "report" / "report.json").read_text()), wall, ""


def _arr(values: list[Any]) -> np.ndarray:
    return np.array([math.nan if v is None else v for v in values], dtype=float)


def _face_ratios(rep: dict[str, Any]) -> tuple[float, float]:
    """The simulated over the model-consistent p_ne at the lowest face and at the highest
    face of the mean (below the switch band)."""
    wall = rep["profiles"]["wall"]
    z, sn = _arr(wall["height_m"]), _arr(wall["normal_stress_Pa"])
    ref = _arr(wall["hopper_en1991_model_p_ne_Pa"])
    _lo, hi = rep["hopper_mean_heights_m"]
    ok = np.isfinite(ref) & (z <= hi + 1e-9)
    idx = np.flatnonzero(ok)
    return float(sn[idx[0]] / ref[idx[0]]), float(sn[idx[-1]] / ref[idx[-1]])


def _janssen_ratio(rep: dict[str, Any]) -> float:
    """The hopper's mean over the model-consistent curve with Janssen's p_vft."""
    h, m = rep["en1991_hopper"], rep["en1991_hopper"]["model"]
    p_vft = rep["janssen_model_consistent_max_vertical_stress_Pa"]
    loads = hopper_loads(beta_deg=h["beta_deg"], S=h["S"], K=m["K"], mu_h=m["mu_h"],
                         phi_i_deg=m["phi_i_deg"], p_vf_Pa=p_vft, h_h_m=h["h_h_m"],
                         unit_weight_N_m3=h["unit_weight_N_m3"])
    wall = rep["profiles"]["wall"]
    z, sn = _arr(wall["height_m"]), _arr(wall["normal_stress_Pa"])
    lo, hi = rep["hopper_mean_heights_m"]
    sel = (np.array(wall["part"]) == "hopper") & (z >= lo - 1e-9) & (z <= hi + 1e-9)
    x = z[sel] + h["h_h_m"] - rep["transition_height_m"]
    return float(np.trapezoid(sn[sel], z[sel]) / np.trapezoid(loads.normal_Pa(x, "discharge"),
                                                               z[sel]))


LOAD_HEADER = (f"  {'beta':>4s} {'level':6s} {'cells':>6s} {'iters':>5s} {'p_vft Pa':>8s}"
               f" {'mean Pa':>8s} {'EN mod Pa':>9s} {'ratio':>6s} {'outlet':>6s} {'upper':>6s}"
               f" {'Janssen':>7s} {'EN p_ne':>8s} {'peak Pa':>8s} {'band Pa':>8s} {'flow':>6s}"
               f" {'wall s':>6s}")


def load_line(beta: float, level: str, rep: dict[str, Any], wall_s: float) -> str:
    h = rep["en1991_hopper"]
    m = h["model"]
    ratio = rep["hopper_mean_normal_ratio_to_en1991_model"]
    outlet, upper = _face_ratios(rep)
    return (f"  {beta:4g} {level:6s} {rep['cells']:6d} {rep['iterations']:5d}"
            f" {m['p_vft_Pa']:8.0f} {rep['hopper_mean_normal_stress_Pa']:8.0f}"
            f" {rep['hopper_mean_normal_stress_Pa'] / ratio:9.0f} {ratio:6.3f} {outlet:6.3f}"
            f" {upper:6.3f} {_janssen_ratio(rep):7.3f} {h['F_e'] * h['p_vft_Pa']:8.0f}"
            f" {rep['switch_stress_peak_Pa']:8.0f} {rep['switch_band_mean_normal_stress_Pa']:8.0f}"
            f" {rep['flow_pattern']:>6s} {wall_s:6.1f}")


def hopper_loads_table(root: Path, angles: list[float], levels: list[str], max_time: float,
                       fixed: dict[str, Any]) -> None:
    print("hopper mean normal stress against EN 1991-4's model-consistent discharge curve")
    print(LOAD_HEADER)
    for beta in angles:
        for level in levels:
            rep, wall_s, why = run_and_report(
                root, f"b{beta:g}_{level}", {**fixed, "silo.hopper_half_angle_deg": beta,
                                            "mesh.level": level}, max_time)
            print(load_line(beta, level, rep, wall_s) if rep is not None
                  else f"  {beta:4g} {level:6s} {why}", flush=True)


def _wall_friction(rep: dict[str, Any]) -> float:
    """The hopper wall's tau_w/sigma_n (median over its faces) as an angle [deg]."""
    wall = rep["profiles"]["wall"]
    hop = np.array(wall["part"]) == "hopper"
    ratio = _arr(wall["shear_stress_Pa"])[hop] / _arr(wall["normal_stress_Pa"])[hop]
    return math.degrees(math.atan(float(np.median(ratio))))


def flow_line(label: str, beta: float, rep: dict[str, Any]) -> tuple[str, float]:
    wall = rep["profiles"]["wall"]
    hop = np.array(wall["part"]) == "hopper"
    slide = _arr(wall["slide_ratio"])[hop]
    phi_eff = _wall_friction(rep)
    delta = rep["jenike_delta_deg"]
    lim_eff = flow_factor(delta, phi_eff, beta).mass_flow_limit_deg
    line = (f"  {label:28s} {beta:4g} {rep['iterations']:5d} {rep['converged']!s:>5s}"
            f" {rep['flow_pattern']:>6s} {rep['stagnant_hopper_wall_fraction']:5.2f}"
            f" {np.nanmin(slide):9.3g} {phi_eff:6.1f} {rep['jenike_mass_flow_limit_deg']:6.1f}"
            f" {lim_eff or math.nan:6.1f}")
    return line, float(lim_eff or math.nan)


def _switch(points: list[tuple[float, str]]) -> str:
    """The angle interval where the pattern changes from mass to funnel flow."""
    points.sort()
    for (a, pa), (b, pb) in itertools.pairwise(points):
        if pa == "mass" and pb == "funnel":
            return f"between {a:g} and {b:g} deg"
    if all(p == "mass" for _, p in points):
        return f"mass flow up to {points[-1][0]:g} deg"
    if all(p == "funnel" for _, p in points):
        return f"funnel flow from {points[0][0]:g} deg"
    return "mixed: " + ", ".join(f"{a:g} {p}" for a, p in points)


def flow_sweep(root: Path, angles: list[float], walls: list[float], levels: list[str],
               variants: list[str], max_time: float, fixed: dict[str, Any]) -> None:
    print("flow pattern from the velocity field against Jenike's mass-flow limit")
    print(f"  {'case':28s} {'beta':>4s} {'iters':>5s} {'conv':>5s} {'flow':>6s} {'stag':>5s}"
          f" {'min slide':>9s} {'phi_eff':>6s} {'Jenike':>6s} {'J(eff)':>6s}")
    for variant in variants:
        over = dict(fixed)
        if variant:
            key, value = parse_set(variant)
            over[key] = value
        for level in levels:
            for phi_w in walls:
                label = f"{variant or 'defaults'} {level} wall {phi_w:g}"
                points, limits, limits_eff = [], [], []
                for beta in angles:
                    tag = (variant or "defaults").replace("=", "-")
                    name = f"{tag}_{level}_w{phi_w:g}_b{beta:g}"
                    rep, _wall_s, why = run_and_report(
                        root, name, {**over, "mesh.level": level,
                                     "wall.friction_angle_deg": phi_w,
                                     "silo.hopper_half_angle_deg": beta}, max_time)
                    if rep is None or rep["flow_pattern"] is None:
                        print(f"  {label:28s} {beta:4g} {why or 'no flow pattern'}", flush=True)
                        continue
                    line, lim_eff = flow_line(label, beta, rep)
                    print(line, flush=True)
                    points.append((beta, rep["flow_pattern"]))
                    limits.append(rep["jenike_mass_flow_limit_deg"])
                    limits_eff.append(lim_eff)
                if points:
                    print(f"  -> {label}: simulated switch {_switch(points)}; Jenike's limit "
                          f"{min(limits):.1f}-{max(limits):.1f} deg, with the wall's effective "
                          f"friction {np.nanmin(limits_eff):.1f}-{np.nanmax(limits_eff):.1f} deg",
                          flush=True)


def _floats(text: str) -> list[float]:
    return [float(v) for v in text.split(",") if v.strip()]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--flow", action="store_true", help="the flow-pattern sweep instead")
    ap.add_argument("--angles", help="hopper half-angles [deg] (default 10,20,30; --flow "
                                     "10,15,...,50)")
    ap.add_argument("--walls", default="20,30", help="--flow: wall friction angles [deg]")
    ap.add_argument("--levels", help="mesh levels (default coarse,medium,fine; --flow coarse)")
    ap.add_argument("--variant", action="append", default=[],
                    help="--flow: a scene override per series, e.g. model.nu_max=3e5 "
                         "(repeatable; default the scene as it is)")
    ap.add_argument("--set", action="append", default=[], dest="fixed",
                    help="a scene override of every case (repeatable)")
    ap.add_argument("--max-time", type=float, default=900.0, help="wall-time limit per run [s]")
    ap.add_argument("--keep", type=Path, help="keep the cases in this directory")
    args = ap.parse_args(argv)
    fixed = dict(parse_set(s) for s in args.fixed)
    default_angles = "10,15,20,25,30,35,40,45,50" if args.flow else "10,20,30"
    angles = _floats(args.angles or default_angles)
    levels = (args.levels or ("coarse" if args.flow else "coarse,medium,fine")).split(",")
    with tempfile.TemporaryDirectory(prefix="bench-hopper-") as tmp:
        root = args.keep or Path(tmp)
        root.mkdir(parents=True, exist_ok=True)
        if args.flow:
            flow_sweep(root, angles, _floats(args.walls), levels, args.variant or [""],
                       args.max_time, fixed)
        else:
            hopper_loads_table(root, angles, levels, args.max_time, fixed)
    return 0


if __name__ == "__main__":
    sys.exit(main())
