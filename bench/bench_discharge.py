"""Benchmark: gravity discharge of a flat-bottomed silo against Beverloo.

The case cases/verification/gravity-discharge (discharge.py): dry sand (phi_i 30 deg,
rho_b 1550 kg/m3, d 1 mm, mu(I)) in a silo of 4 D_o with a free floor outlet, 8 cells
across the outlet radius, from rest. Runs, one at a time on one core:

- three outlets, D_o = 15, 25 and 45 d: the steady rate, its ratio to Beverloo
  (W = C rho_b sqrt(g) (D_o - k d)^(5/2), C = 0.58, k = 1.5; Beverloo, Leniger and van de
  Velde, Chem. Eng. Sci. 15, 1961), the fitted exponent of W against D_o - k d and a free
  fit of C and k;
- the hourglass property: D_o = 25 d filled to 1 and to 2 silo diameters;
- the regularisation: nuMax 0.01 to 1 m2/s, maxCo 0.5 (maxDeltaT 2e-3 s), 12 cells
  across the outlet radius; nuMax in proportion to D_o^(3/2);
- the three outlets and the hourglass pair again with a receiver (a chamber of air below
  the outlet), and the receiver at nuMax 0.3 and 1 m2/s.

Each run's measurements go to OUT/NAME.json; a run whose JSON exists is not run again.
The table (cells, simulated seconds, wall time, rates) is printed and written to
OUT/table.md.

Run: ``make bench-discharge`` (about 30 minutes on one core), or
``python bench/bench_discharge.py OUT [--only NAME ...]``.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

CASE = Path(__file__).resolve().parent.parent / "cases" / "verification" / "gravity-discharge"
sys.path.insert(0, str(CASE))

import discharge  # noqa: E402

from foam_bulk.post import discharge_rates as rates  # noqa: E402

D = 1e-3
OUTLETS = {"D15": 0.015, "D25": 0.025, "D45": 0.045}


def matrix() -> dict[str, dict[str, Any]]:
    """Name -> discharge() arguments, the outlet series first."""
    runs: dict[str, dict[str, Any]] = {
        name: {"d_o": d_o, "end_time": 1.0} for name, d_o in OUTLETS.items()}
    runs["D25-fill1"] = {"d_o": 0.025, "fill_ratio": 1.0, "end_time": 1.0}
    runs["D25-fill2"] = {"d_o": 0.025, "fill_ratio": 2.0, "end_time": 1.0}
    for nu_max in (0.01, 0.03, 0.3, 1.0):
        runs[f"D25-nuMax{nu_max:g}"] = {"d_o": 0.025, "end_time": 0.6,
                                        "coeffs": {"nuMax": nu_max}}
    runs["D25-co0.5"] = {"d_o": 0.025, "end_time": 0.6, "max_co": 0.5, "max_delta_t": 2e-3}
    runs["D25-c12"] = {"d_o": 0.025, "cells": 12, "end_time": 0.6}
    runs["D45-fill1"] = {"d_o": 0.045, "fill_ratio": 1.0, "end_time": 1.0}
    runs["D45-fill2"] = {"d_o": 0.045, "fill_ratio": 2.0, "end_time": 1.0}
    # nuMax in proportion to sqrt(g) D_o^(3/2), as at D_o = 25 d (0.1 m2/s): the
    # regularisation the same in units of the outlet
    for name, d_o in OUTLETS.items():
        if name != "D25":
            runs[f"{name}-scaled"] = {"d_o": d_o, "end_time": 1.0,
                                      "coeffs": {"nuMax": round(scaled_nu_max(d_o), 5)}}
    # a chamber of air below the outlet (a floor 2 cells thick), which air reaches the
    # arch from
    for name, d_o in OUTLETS.items():
        runs[f"R-{name}"] = {"d_o": d_o, "end_time": 0.6, "receiver": True}
    runs["R-D25-fill1"] = {"d_o": 0.025, "fill_ratio": 1.0, "end_time": 0.6, "receiver": True}
    runs["R-D25-fill2"] = {"d_o": 0.025, "fill_ratio": 2.0, "end_time": 0.6, "receiver": True}
    runs["R-D25-nuMax1"] = {"d_o": 0.025, "end_time": 0.3, "receiver": True,
                            "coeffs": {"nuMax": 1.0}}
    runs["R-D25-nuMax0.3"] = {"d_o": 0.025, "end_time": 0.3, "receiver": True,
                              "coeffs": {"nuMax": 0.3}}
    return runs


def scaled_nu_max(d_o: float, at: float = 0.025, nu_max: float = 0.1) -> float:
    """nuMax [m2/s] in the same proportion to sqrt(g) d_o^(3/2) as nu_max at ``at``."""
    return nu_max * (d_o / at) ** 1.5


def run_all(out: Path, only: list[str]) -> None:
    out.mkdir(parents=True, exist_ok=True)
    for name, kwargs in matrix().items():
        target = out / f"{name}.json"
        if (only and name not in only) or target.exists():
            continue
        print(f"running {name} ...", flush=True)
        try:
            result = discharge.discharge(out / "cases" / name, **kwargs)
        except RuntimeError as err:
            result = {"failed": str(err).splitlines()[0], **kwargs}
        target.write_text(json.dumps(result, indent=1))


def _row(name: str, r: dict[str, Any]) -> str:
    if "failed" in r:
        return f"| {name} | failed: {r['failed']} |"
    steady = r["steady"]
    span = (f"{steady['start']:.2f}-{steady['end']:.2f}" if steady["steady"] else "not steady")
    w = r["steady_rate_kg_s"]
    ratio = r["ratio_to_beverloo"]
    return (f"| {name} | {r['outlet_over_d']:.0f} | {r['cells']} | {r['run']['end_time']:.2f}"
            f" ({r['run']['stopped']}) | {r['run']['wall_time']:.0f} |"
            f" {r['run']['cpu_time']:.0f} | {span} | {w if w is None else f'{w:.4f}'} |"
            f" {r['beverloo_kg_s']:.4f} | {ratio if ratio is None else f'{ratio:.2f}'} |"
            f" {r['discharged_fraction']:.3f} |")


def _series_fit(label: str, series: list[dict[str, Any]]) -> list[str]:
    if len(series) < 2:
        return [f"{label}: fewer than two steady rates, no fit"]
    d_o = np.array([r["outlet_m"] for r in series])
    w = np.array([r["steady_rate_kg_s"] for r in series])
    c, k = rates.fitted_c_k(d_o, w, D, series[0]["sand"]["rho_b"])
    return [f"{label} ({len(series)} outlets): exponent of W against (D_o - 1.5 d) "
            f"{rates.fitted_exponent(d_o, w, D):.3f} (Beverloo 2.5); with exponent 5/2 "
            f"C = {c:.3f}, k = {k:.2f} (Beverloo 0.58, 1.5)"]


def _fits(results: dict[str, dict[str, Any]]) -> list[str]:
    def steady(names: list[str]) -> list[dict[str, Any]]:
        return [results[n] for n in names if n in results and results[n].get("steady_rate_kg_s")]

    lines = _series_fit("nuMax 0.1 m2/s", steady(list(OUTLETS)))
    lines += _series_fit("nuMax scaled with D_o^(3/2)", steady(["D15-scaled", "D25",
                                                                 "D45-scaled"]))
    lines += _series_fit("receiver, nuMax 0.1 m2/s", steady([f"R-{n}" for n in OUTLETS]))
    for d in ("D25", "D45", "R-D25"):
        a, b = results.get(f"{d}-fill1"), results.get(f"{d}-fill2")
        if a and b and a.get("steady_rate_kg_s") and b.get("steady_rate_kg_s"):
            wa, wb = a["steady_rate_kg_s"], b["steady_rate_kg_s"]
            lines.append(f"hourglass {d}: fill 1 D_s {wa:.4f} kg/s, fill 2 D_s {wb:.4f} kg/s,"
                         f" difference {abs(wa - wb) / (0.5 * (wa + wb)):.3f} of their mean "
                         "(target < 0.10)")
    return lines


def report(out: Path) -> str:
    results = {p.stem: json.loads(p.read_text()) for p in sorted(out.glob("*.json"))}
    lines = ["| run | D_o/d | cells | simulated s | wall s | CPU s | steady part s |"
             " W kg/s | Beverloo kg/s | ratio | discharged |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    lines += [_row(name, results[name]) for name in matrix() if name in results]
    text = "\n".join([*lines, "", *_fits(results)]) + "\n"
    (out / "table.md").write_text(text)
    return text


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path, nargs="?", default=Path("build/bench-discharge"))
    parser.add_argument("--only", action="append", default=[], metavar="NAME")
    parser.add_argument("--report", action="store_true", help="only print the table")
    args = parser.parse_args()
    if not args.report:
        run_all(args.out, args.only)
    print(report(args.out))


if __name__ == "__main__":
    main()
