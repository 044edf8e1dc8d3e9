"""The column-collapse benchmark: run the matrix, then tabulate it and draw its profiles.

    python table.py run OUT [--only NAME ...]   # each run's measurements to OUT/NAME.json
    python table.py report OUT                  # OUT/table.md and OUT/profiles-*.png

A run whose JSON exists is not run again, so that an interrupted matrix goes on. Runs are
sequential (one core each; the machine is shared).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import column

MUI: dict[str, Any] = {"rheology": "muI"}
DP: dict[str, Any] = {"rheology": "druckerPrager"}
BG: dict[str, Any] = {"rheology": "muI", "regularisation": "BarkerGray"}
#: the example powder (cases/example-powder/material.json), 0.1 mm grains
COHESIVE: dict[str, Any] = {"rheology": "muI", "tanPhiBeta": 0.8305, "d0": 348.0,
                            "md": 0.19, "rhoS": 1400.0, "particleSize": 1e-4}


def matrix() -> dict[str, dict[str, Any]]:
    """Name -> collapse() arguments, cheapest first."""
    runs: dict[str, dict[str, Any]] = {}

    def pair(aspect: float, cells: int) -> None:
        for label, coeffs in (("muI", MUI), ("DP", DP)):
            runs[f"a{aspect:g}-c{cells}-{label}"] = {"aspect": aspect, "cells": cells,
                                                     "coeffs": coeffs}

    for aspect in (0.5, 1.0, 2.0):
        pair(aspect, 20)
    pair(2.0, 10)
    for aspect in (1.0, 2.0):
        runs[f"a{aspect:g}-c20-BG"] = {"aspect": aspect, "cells": 20, "coeffs": BG}
    runs["a2-c20-muI-outer3"] = {"aspect": 2.0, "cells": 20, "coeffs": MUI,
                                 "numerics": {"outer": 3}}
    runs["a2-c20-muI-co025"] = {"aspect": 2.0, "cells": 20, "coeffs": MUI,
                                "numerics": {"maxCo": 0.25}}
    # (harmonic needs nu1 > 0: with eta 0, nu1 is 0 in the powder before p exists)
    runs["a2-c20-muI-harmonic"] = {"aspect": 2.0, "cells": 20,
                                   "coeffs": {**MUI, "eta": 0.01},
                                   "numerics": {"harmonic": True}}
    runs["a2-c20-muI-eta"] = {"aspect": 2.0, "cells": 20, "coeffs": {**MUI, "eta": 0.01}}
    # cohesive columns fail slowly and in steps: to a fixed time, no stop at rest
    for aspect in (2.0, 3.0, 4.0, 6.0, 8.0):
        runs[f"a{aspect:g}-c10-cohesive"] = {"aspect": aspect, "cells": 10,
                                             "coeffs": COHESIVE, "rho_powder": 480.0,
                                             "end_time": 3.0, "ke_ratio": 0.0}
    for label, a_y in (("aY0", 0.0), ("aY05", 0.5)):
        runs[f"a8-c10-cohesive-{label}"] = {"aspect": 8.0, "cells": 10,
                                            "coeffs": {**COHESIVE, "alphaYield": a_y},
                                            "rho_powder": 480.0, "end_time": 3.0,
                                            "ke_ratio": 0.0}
    for label, a_y in (("aY0", 0.0), ("aY05", 0.5)):
        runs[f"a1-c20-muI-{label}"] = {"aspect": 1.0, "cells": 20,
                                       "coeffs": {**MUI, "alphaYield": a_y}}
    for label, coeffs in (("muI", MUI), ("BG", BG)):
        runs[f"a1-c20-{label}-2s"] = {"aspect": 1.0, "cells": 20, "coeffs": coeffs,
                                      "ke_ratio": 0.0, "end_time": 2.0}
    pair(4.0, 20)
    pair(8.0, 10)
    pair(2.0, 40)
    for cells in (10, 40):
        runs[f"a2-c{cells}-BG"] = {"aspect": 2.0, "cells": cells, "coeffs": BG}
    pair(0.5, 40)
    pair(1.0, 40)
    pair(8.0, 20)
    return runs


def run_matrix(out: Path, only: list[str]) -> None:
    out.mkdir(parents=True, exist_ok=True)
    for name, kwargs in matrix().items():
        target = out / f"{name}.json"
        if (only and name not in only) or target.exists():
            continue
        result = column.collapse(out / name, **kwargs)
        target.write_text(json.dumps(result, indent=2))


def done(out: Path, name: str) -> bool:
    """The run has its measurements in OUT (a file without them holds its place)."""
    path = out / f"{name}.json"
    return path.exists() and "run" in json.loads(path.read_text())


def _row(name: str, r: dict[str, Any]) -> str:
    run = r["run"]
    cpu = f"{run['cpu_time']:.0f}" if "cpu_time" in run else "-"
    return (
        f"| {name} | {r['aspect']:g} | {r['cells_per_r0']} ({r['cells']}) "
        f"| {r['runout_ratio']:.3f} | {r['lube_ratio']:.3f} | {r['runout_vs_lube']:.2f} "
        f"| {r['height_ratio']:.3f} | {run['end_time']:.3f} "
        f"| {'yes' if run['at_rest'] else 'no'} | {run['wall_time']:.0f} | {cpu} "
        f"| {r['volume_change']:.1e} |"
    )


def table(out: Path) -> str:
    lines = [
        "| run | a | cells per r0 (cells) | (r_inf - r0)/r0 | Lube | ratio | h_inf/r0 "
        "| t end [s] | at rest | wall [s] | CPU [s] | volume change |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for name in matrix():
        if done(out, name):
            lines.append(_row(name, json.loads((out / f"{name}.json").read_text())))
    return "\n".join(lines) + "\n"


def profiles(out: Path, names: list[str], png: Path, times: list[float]) -> None:
    """alpha = 0.5 at the given times (and the final one) of each run, side by side."""
    fig, axes = plt.subplots(1, len(names), figsize=(5.5 * len(names), 3.2), squeeze=False)
    for ax, name in zip(axes[0], names, strict=True):
        case = out / name
        result = json.loads((out / f"{name}.json").read_text())
        geom = column.Geometry(**result["geometry"])
        written = column.written_times(case)
        chosen = [min(written, key=lambda t, w=w: abs(float(t) - w)) for w in times]
        chosen = sorted(set([*chosen, written[-1]]), key=float)
        # cell centres, with the floor (z = 0) and the axis (r = 0) as zero-gradient
        # rows, so that the contour reaches them
        x = np.concatenate([[0.0], (np.arange(geom.nx) + 0.5) * geom.dx / geom.r0])
        z = np.concatenate([[0.0], (np.arange(geom.nz) + 0.5) * geom.dx / geom.r0])
        colours = plt.cm.viridis(np.linspace(0, 0.9, len(chosen)))
        for t, colour in zip(chosen, colours, strict=True):
            alpha = column.alpha_grid(case, geom, t)
            alpha = np.vstack([alpha[:1], alpha])
            alpha = np.hstack([alpha[:, :1], alpha])
            ax.contour(x, z, alpha, levels=[0.5], colors=[colour])
            ax.plot([], [], color=colour, label=f"t = {float(t):.2f} s")
        lube = 1 + result["lube_ratio"]
        ax.axvline(lube, color="k", ls="--", lw=0.8)
        ax.text(lube, z.max() * 0.5, "Lube et al. ", fontsize=8, ha="right", va="center",
                rotation=90)
        ax.set_aspect("equal")
        ax.set_xlim(0, x.max() + 0.5 * geom.dx / geom.r0)
        ax.set_ylim(0, z.max())
        ax.set_xlabel("r / r0")
        ax.set_ylabel("z / r0")
        ax.set_title(f"{name}: (r - r0)/r0 = {result['runout_ratio']:.2f}", fontsize=9)
        ax.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    plt.close(fig)


def histories(out: Path, names: list[str], png: Path) -> None:
    """Height on the axis and runout against time of each run."""
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.2))
    for name in names:
        result = json.loads((out / f"{name}.json").read_text())
        geom = column.Geometry(**result["geometry"])
        rows = [column.deposit(out / name, geom, t) for t in column.written_times(out / name)]
        t = [d.time for d in rows]
        axes[0].plot(t, [d.height / geom.r0 for d in rows], label=name)
        axes[1].plot(t, [d.runout_ratio for d in rows], label=name)
    axes[0].set_ylabel("h / r0 on the axis")
    axes[1].set_ylabel("(r - r0)/r0 on the floor")
    for ax in axes:
        ax.set_xlabel("t [s]")
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    plt.close(fig)


def report(out: Path) -> None:
    (out / "table.md").write_text(table(out))
    times = [0.0, 0.1, 0.2, 0.3, 0.45]
    for aspect in ("0.5", "1", "2", "4", "8"):
        names = [n for n in (f"a{aspect}-c20-muI", f"a{aspect}-c20-DP") if done(out, n)]
        if names:
            profiles(out, names, out / f"profiles-a{aspect}.png", times)
    cohesive = [n for n in ("a3-c10-cohesive", "a4-c10-cohesive", "a8-c10-cohesive")
                if done(out, n)]
    if cohesive:
        profiles(out, cohesive, out / "profiles-cohesive.png", times)
    for label in ("muI", "DP"):
        meshes = [n for n in (f"a2-c{c}-{label}" for c in (10, 20, 40)) if done(out, n)]
        if label == "muI":
            bg = [n for n in (f"a2-c{c}-BG" for c in (10, 20, 40)) if done(out, n)]
            if bg:
                profiles(out, bg, out / "mesh-a2-BG.png", [0.1, 0.2])
        if meshes:
            profiles(out, meshes, out / f"mesh-a2-{label}.png", [0.1, 0.2])
    long = [n for n in ("a1-c20-muI-2s", "a1-c20-BG-2s") if done(out, n)]
    if long:
        histories(out, long, out / "creep-a1.png")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("action", choices=("run", "report"))
    parser.add_argument("out", type=Path)
    parser.add_argument("--only", nargs="*", default=[])
    args = parser.parse_args()
    if args.action == "run":
        run_matrix(args.out, args.only)
    else:
        report(args.out)


if __name__ == "__main__":
    main()
