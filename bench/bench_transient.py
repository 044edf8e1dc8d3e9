"""Benchmark: pimpleFoam from rest against simpleFoam's discharge, and the time step.

Each of bench-silo's powders and walls (``--only`` picks some) on each mesh level is run
twice, as ``foam-bulk`` does (make-case, run, report): with simpleFoam (the defaults,
mesh sequence included) and with pimpleFoam from rest (U = 0, p = 0, no mesh sequence) at
make-case's derived step (Courant 0.5 at the feeder's outlet velocity), every step
converged by its outer (PIMPLE) iterations. ``foam-bulk run`` stops the transient once a
step changes nothing (the residuals of its first outer iteration below the tolerance),
so each line prints the steps and the time to steady, the outer iterations, the wall time
of both and their ratio, and how far the transient's answer is from the steady one: the
largest shaft stress, the switch peak and the wall profiles (relative L2, shaft sigma_n,
hopper sigma_n and tau_w; foam_bulk.post.silo_check).

Then, on the coarse mesh of the first powder: the same transient at 0.01 to 100 times
the derived step, and PISO (``[solver] outer_correctors = 1``, one pressure-velocity pass
a step, no outer iterations), started from the steady discharge, at the derived step and
at its own limit 0.5 dx_min^2/nuMax, whose cost per second of discharge it prints.

Run: ``make bench-transient`` (about 6 minutes with the defaults; ``--levels coarse``
and ``--only 'phi_i 30 fr'`` for less).
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

from bench_silo import PAPER, make_run_report, powder_series

from foam_bulk.case.scene import load_scene
from foam_bulk.post.silo_check import shaft_agreement, wall_profile_change

#: the transient's end time [s]: foam-bulk run stops it when steady, long before
END_TIME = 100.0


def transient_over(base: dict[str, object], **solver: object) -> dict[str, object]:
    over = {**base, "solver.name": "pimpleFoam", "solver.end_time": END_TIME,
            "solver.mesh_sequence": False}
    over.update({f"solver.{k}": v for k, v in solver.items()})
    return over


HEADER = (
    f"  {'case':32s} {'cells':>6s} {'dt s':>8s} {'steps':>5s} {'t s':>6s} {'outer':>6s}"
    f" {'max':>4s} {'wall s':>7s} {'steady s':>8s} {'ratio':>6s} {'d max sv':>8s}"
    f" {'d switch':>8s} {'shaft sn':>8s} {'hop sn':>7s} {'hop tw':>7s}"
)


def _change(x: float, width: int = 8) -> str:
    """A relative change, or the factor when it is beyond tenfold (a blown-up run)."""
    text = f"{x:+.2%}" if abs(x) < 10 else "x" + format(1 + x, ".2g")
    return f"{text:>{width}s}"


def compare(name: str, case: Path, wall: float, steady: Path, steady_wall: float) -> str:
    """One table line: the transient `case` against the steady discharge."""
    run = json.loads((case / "run.json").read_text())
    dt = json.loads((case / "scene.json").read_text())["values"]["solver"]["delta_t"]["value"]
    outer = run.get("outer_iterations") or {"total": run["iterations"], "max_per_step": 1}
    a, b = shaft_agreement(case), shaft_agreement(steady)
    w = wall_profile_change(case, steady)
    steps = run["converged_at_iteration"] if run["converged"] else None
    return (
        f"  {name:32s} {a.cells:6d} {dt:8.3g} {steps if steps else 'no':>5} "
        f"{run['last_time']:6.3g} {outer['total']:6d} {outer['max_per_step']:4d} {wall:7.1f}"
        f" {steady_wall:8.1f} {wall / steady_wall:6.2f}"
        f" {_change(a.max_vertical_stress_Pa / b.max_vertical_stress_Pa - 1)}"
        f" {_change(a.switch_stress_peak_Pa / b.switch_stress_peak_Pa - 1)}"
        f" {_change(w.shaft_normal)} {_change(w.hopper_normal, 7)} {_change(w.hopper_shear, 7)}"
    )


def step_study(root: Path, base: dict[str, object], steady: Path, steady_wall: float,
               factors: list[float], max_time: float) -> None:
    """The coarse transient at multiples of the derived step, and PISO."""
    derived = load_scene(PAPER, {k: (v, "bench") for k, v in transient_over(base).items()})
    dt0 = derived.solver.delta_t
    print(f"\n  time step (coarse; make-case's derived step {dt0:.3g} s):")
    print(HEADER)
    for f in factors:
        over = transient_over(base, delta_t=f * dt0, end_time=100 * f * dt0)
        case, wall, why = make_run_report(root, f"dt-x{f:g}", over, max_time)
        label = f"outer iterations, dt x {f:g}"
        print(compare(label, case, wall, steady, steady_wall) if case else
              f"  {label:32s} {why}", flush=True)
    piso_dt = load_scene(PAPER, {k: (v, "bench") for k, v in
                                 transient_over(base, outer_correctors=1).items()}).solver.delta_t
    # PISO from the steady discharge: it should keep it
    for label, dt, steps in (("PISO at the derived step", dt0, 30),
                             ("PISO at 0.5 dx_min^2/nuMax", piso_dt, 300)):
        over = transient_over(base, outer_correctors=1, delta_t=dt, end_time=steps * dt,
                              write_interval=steps * dt)
        case, wall, why = make_run_report(root, label.replace(" ", "-").replace("/", ""), over,
                                          max_time, initial_state=steady)
        if case is None:
            print(f"  {label:32s} {why}", flush=True)
            continue
        print(compare(label, case, wall, steady, steady_wall), flush=True)
        if dt == piso_dt:
            per_step = wall / steps
            print(f"    PISO: one second of discharge is {1 / dt:.3g} steps, about "
                  f"{per_step / dt / 3600:.3g} h on this mesh ({per_step * 1e3:.2f} ms a step"
                  " including start-up)", flush=True)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--levels", default="coarse,medium,fine")
    parser.add_argument("--only", default="phi_i 30 friction,phi_i 40,noSlip", metavar="TEXT",
                        help="comma-separated: the powders whose label contains one of them")
    parser.add_argument("--factors", default="0.01,1,100", help="dt / make-case's derived step")
    parser.add_argument("--max-time", type=float, default=900.0, help="s per run")
    parser.add_argument("--keep", type=Path, default=None, metavar="DIR",
                        help="write the cases into DIR and keep them (default: a temporary one)")
    args = parser.parse_args(argv)
    wanted = [w.strip() for w in args.only.split(",") if w.strip()]
    print("bench-transient: paper silo, pimpleFoam from rest against simpleFoam; d = change"
          " from simpleFoam's answer on the same mesh")
    with tempfile.TemporaryDirectory(prefix="bench-transient-") as tmp:
        root = Path(tmp) if args.keep is None else args.keep
        root.mkdir(parents=True, exist_ok=True)
        first: tuple[dict[str, object], Path, float] | None = None
        print(HEADER)
        for label, base in powder_series(root):
            if not any(w in label for w in wanted):
                continue
            for level in args.levels.split(","):
                name = f"{label} {level}"
                slug = name.replace(" ", "-").replace("=", "")
                over = {**base, "mesh.level": level}
                steady, steady_wall, why = make_run_report(root, f"{slug}-steady", over,
                                                           args.max_time)
                if steady is None:
                    print(f"  {name:32s} steady: {why}", flush=True)
                    continue
                case, wall, why = make_run_report(root, slug, transient_over(over), args.max_time)
                print(compare(name, case, wall, steady, steady_wall) if case else
                      f"  {name:32s} transient: {why}", flush=True)
                if first is None and level == "coarse":
                    first = (over, steady, steady_wall)
        if first is not None:
            factors = [float(f) for f in args.factors.split(",") if f]
            step_study(root, first[0], first[1], first[2], factors, args.max_time)
    return 0


if __name__ == "__main__":
    sys.exit(main())
