"""Benchmark: the plug-in's time per iteration against OpenFOAM's HerschelBulkley.

The same Bingham channel (cases/verification/bingham-channel, refined to a 2-D mesh so
that an iteration costs measurably more than the start-up) runs with
``transportModel DruckerPragerCap`` (tanPhiBeta = md = 0: a Bingham fluid) and with
``transportModel HerschelBulkley`` at the same yield stress, plastic viscosity and
nuMax (n = 1), in one script, one after the other, and the ratio of the time per
iteration is printed. The first iterations (start-up) are left out: the time per
iteration is the ExecutionTime difference between iteration 10 and the last. Also timed:
the history state, and the nonlocal strain rate (lengthScale, one Helmholtz solve per
iteration).

Run: ``make bench-plugin`` (or ``.venv/bin/python bench/bench_plugin.py [--cells-x 40]``).
"""

from __future__ import annotations

import argparse
import re
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))

from ofcase import Case, copy_case

EXEC = re.compile(r"^ExecutionTime = ([0-9.eE+-]+) s", re.MULTILINE)


def seconds_per_iteration(log: str, skip: int = 10) -> float:
    times = [float(t) for t in EXEC.findall(log)]
    if len(times) <= skip + 1:
        msg = "too few iterations in the log to time"
        raise RuntimeError(msg)
    return (times[-1] - times[skip]) / (len(times) - 1 - skip)


def prepare(root: Path, name: str, nx: int, ny: int, iterations: int, **coeffs: object) -> Case:
    case = copy_case("bingham-channel", root / name)
    blocks = f"hex (0 1 2 3 4 5 6 7) ({nx} {ny} 1) simpleGrading (1 1 1)"
    case.set("system/blockMeshDict", ("lx",), 0.01 * nx)
    text = (case.path / "system/blockMeshDict").read_text()
    text = text.replace("hex (0 1 2 3 4 5 6 7) (1 $ny 1) simpleGrading (1 1 1)", blocks)
    (case.path / "system/blockMeshDict").write_text(text)
    case.set("system/controlDict", ("endTime",), iterations)
    case.set("system/controlDict", ("writeInterval",), iterations)
    for key, value in coeffs.items():
        case.set("constant/transportProperties", tuple(key.split(".")), value)
    case.mesh()
    return case


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cells-x", type=int, default=100, help="cells along the flow")
    parser.add_argument("--cells-y", type=int, default=100, help="cells across the channel")
    parser.add_argument("--iterations", type=int, default=200)
    parser.add_argument("--repeats", type=int, default=2, help="alternating runs of each")
    args = parser.parse_args(argv)

    with tempfile.TemporaryDirectory(prefix="bench-plugin-") as tmp:
        root = Path(tmp)
        variants = {
            "DruckerPragerCap": {"transportModel": "DruckerPragerCap"},
            "DruckerPragerCap, state history": {
                "transportModel": "DruckerPragerCap",
                "DruckerPragerCapCoeffs.state": "history",
                "DruckerPragerCapCoeffs.writeFields": False,
            },
            "DruckerPragerCap, lengthScale 2 mm": {
                "transportModel": "DruckerPragerCap",
                "DruckerPragerCapCoeffs.lengthScale": 0.002,
            },
            "HerschelBulkley": {"transportModel": "HerschelBulkley"},
        }
        cases = {
            name: prepare(
                root,
                f"v{i}",
                args.cells_x,
                args.cells_y,
                args.iterations,
                **coeffs,
            )
            for i, (name, coeffs) in enumerate(variants.items())
        }
        cells = cases["HerschelBulkley"].n_cells()
        best: dict[str, float] = {}
        for _ in range(args.repeats):
            for name, case in cases.items():
                log = case.solve()
                t = seconds_per_iteration(log)
                best[name] = min(best.get(name, float("inf")), t)

    base = best["HerschelBulkley"]
    print(f"bench-plugin: Bingham channel, {cells} cells, {args.iterations} SIMPLE iterations,")
    print(f"  best of {args.repeats} alternating runs, time per iteration after start-up")
    print(f"  {'model':34s} {'ms/iteration':>12s} {'ratio':>7s}")
    for name, t in best.items():
        print(f"  {name:34s} {1e3 * t:12.3f} {t / base:7.3f}")
    ratio = best["DruckerPragerCap"] / base
    print(f"bench-plugin: DruckerPragerCap / HerschelBulkley time per iteration = {ratio:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
