"""Benchmark: the paper silo in discharge on coarse, medium and fine meshes.

For the example powder with its internal friction changed to phi_i = 20, 30 and 40 deg
(tan(phi_beta) by eq 11, the example's cohesion kept) and a cohesionless version of the
30 deg powder, each on a friction wall (bulkFrictionWall, the wall 20 % smoother than
the powder: tan(phi_w) = 0.8 tan(phi_beta)/sqrt(3)) and the feeder outlet, and the 30
deg powder also with a rounded shaft-hopper transition (R = 2 m, twice the diameter: the
switch converges there) and on a no-slip wall, every case goes through make-case, run
and report (as `foam-bulk` does) and the table prints the shaft's largest section-
averaged vertical stress, its ratio to the model-consistent Janssen value and the same
above the switch zone (D/4 above the transition, Janssen at that depth), the mean ratio
along the shaft away from its ends (foam_bulk.post.silo_check), the switch-stress peak and
its mean over the band D/4 either side of the transition, the iterations and the wall
time; after each powder, the wall profiles' change from one mesh level to the next
(shaft, hopper, switch band) and, when all three levels converged, Richardson
extrapolation of the largest stress and the switch band (foam_bulk.study.richardson). One
coarse case with a free outlet (p = 0) shows the creeping state. ``--keep DIR`` keeps
the cases.
``--sensitivity`` instead runs the paper scene at nuMax and gammaDotMin about the
defaults and at 10 and 100 times the default eta, and prints each answer's change from
the defaults' on the same mesh (the largest shaft stress and the wall profiles).

Run: ``make bench-silo`` (about 8 minutes on 2 cores with the defaults, 25 with the local
model; ``--levels coarse,medium`` for less, ``--levels medium,fine,xfine`` for the
extra-fine level, about 30,000 cells, and ``fine,xfine,xxfine`` for 120,000; Richardson on
the three finest);
``--set model.nu_relax=0.6`` changes a setting of every case
(``--set solver.mesh_sequence=false`` for cold starts; the wall time of a sequenced case
includes its coarser levels, its iterations are the finest level's).
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from foam_bulk.case.scene import LEVELS, load_scene, sequence_scenes
from foam_bulk.case.writer import write_case
from foam_bulk.errors import FoamBulkError, RunError, StudyError
from foam_bulk.model.drucker_prager import tan_phi_beta_of_phi_i
from foam_bulk.openfoam import project_root
from foam_bulk.post.report import build_report, read_case, save_json
from foam_bulk.post.silo_check import ShaftAgreement, shaft_agreement, wall_profile_change
from foam_bulk.run.runner import run_case
from foam_bulk.study import parse_set
from foam_bulk.study.richardson import grid_convergence

PAPER = project_root() / "cases" / "paper-silo" / "scene.toml"
EXAMPLE = project_root() / "cases" / "example-powder" / "material.json"


def material_variant(dest: Path, phi_i_deg: float, cohesionless: bool) -> tuple[Path, float]:
    """The example powder with another phi_i (eq 11), or without cohesion; its tan(phi_beta)."""
    data = json.loads(EXAMPLE.read_text())
    dp = data["drucker_prager"]
    dp["tan_phi_beta"] = tan_phi_beta_of_phi_i(math.radians(phi_i_deg))
    if cohesionless:
        dp["d0"], dp["md"] = 0.0, 0.0
    path = dest / f"material-{phi_i_deg:g}{'-c0' if cohesionless else ''}.json"
    path.write_text(json.dumps(data, indent=1))
    return path, float(dp["tan_phi_beta"])


def powder_series(root: Path) -> list[tuple[str, dict[str, object]]]:
    """The benchmark's powders and walls (labels and scene overrides), materials in root."""
    series: list[tuple[str, dict[str, object]]] = []
    for phi, c0 in [(30.0, False), (20.0, False), (40.0, False), (30.0, True)]:
        material, tb = material_variant(root, phi, c0)
        mu_w = 0.8 * tb / math.sqrt(3)
        wall = {
            "material.file": str(material),
            "wall.type": "friction",
            "wall.friction_angle_deg": math.degrees(math.atan(mu_w)),
        }
        series.append((f"phi_i {phi:g}{' c=0' if c0 else ''} friction", wall))
        if phi == 30.0 and not c0:
            # the switch at a rounded transition (R = 2 D), where it converges
            series.append(("phi_i 30 friction rounded R 2 m",
                           {**wall, "silo.transition_radius": 2.0}))
    material, _ = material_variant(root, 30.0, False)
    series.append(("phi_i 30 noSlip", {"material.file": str(material), "wall.type": "noSlip"}))
    return series


HEADER = (
    f"  {'case':34s} {'cells':>6s} {'conv':>5s} {'max sv Pa':>9s} {'Janssen':>9s}"
    f" {'ratio':>6s} {'above':>6s} {'shaft':>6s} {'switch Pa':>9s} {'band Pa':>8s} {'iters':>6s}"
    f" {'wall s':>7s}"
)


def _ratio(value: float | None) -> str:
    return f"{value:6.3f}" if value is not None else f"{'-':>6s}"


def make_run_report(root: Path, dirname: str, overrides: dict[str, object], max_time: float,
                    initial_state: Path | None = None) -> tuple[Path | None, float, str]:
    """make-case (with the scene's mesh sequence), run and report one case, as foam-bulk
    does: (the case, or None if it failed; the run's wall time [s]; why it failed)."""
    over = {k: (v, "bench") for k, v in overrides.items()}
    scene = load_scene(PAPER, over)
    case = write_case(scene, root / dirname, force=True,
                      sequence=sequence_scenes(PAPER, over, scene)).case
    start = time.perf_counter()
    try:
        run_case(case, max_time=max_time, initial_state=initial_state)
    except RunError as exc:
        # a run stopped at the time limit wrote its state: the report says whether its
        # loads still move (a residual floor: "stat" in the table)
        record = case / "run.json"
        status = json.loads(record.read_text()).get("status") if record.is_file() else None
        if status != "time-limit":
            return None, time.perf_counter() - start, f"run failed: {str(exc).splitlines()[0]}"
    wall = time.perf_counter() - start
    try:
        report = build_report(read_case(case))
    except FoamBulkError as exc:
        return None, wall, f"no report: {str(exc).splitlines()[0]}"
    (case / "report").mkdir(exist_ok=True)
    save_json(report, case / "report" / "report.json")
    return case, wall, ""


def _converged(a: ShaftAgreement) -> str:
    """yes; stat (not converged by the residuals, its loads stationary: the report); no."""
    return "yes" if a.converged else ("stat" if a.stationary else "no")


def one(
    root: Path, name: str, overrides: dict[str, object], max_time: float
) -> tuple[str, Path | None]:
    """Make, run and report one case: its table line and the case (None if it failed)."""
    case, wall, why = make_run_report(root, name.replace(" ", "-").replace("=", ""), overrides,
                                      max_time)
    if case is None:
        return f"  {name:34s} {why}", None
    a = shaft_agreement(case)
    line = (
        f"  {name:34s} {a.cells:6d} {_converged(a):>5s}"
        f" {a.max_vertical_stress_Pa:9.1f} {a.janssen_max_vertical_stress_Pa:9.1f}"
        f" {a.ratio_max:6.3f} {_ratio(a.ratio_above_switch)} {a.plateau_mean_ratio:6.3f}"
        f" {a.switch_stress_peak_Pa:9.1f}"
        f" {a.switch_stress_band_Pa:8.1f} {a.iterations:6d} {wall:7.1f}"
    )
    return line, case


def mesh_changes(cases: dict[str, Path]) -> str:
    """The wall profiles' change from one mesh level to the next (relative L2)."""
    parts = []
    levels = [lv for lv in LEVELS if lv in cases]
    for a, b in itertools.pairwise(levels):
        c = wall_profile_change(cases[b], cases[a])
        parts.append(
            f"{a}->{b}: shaft sigma_n {c.shaft_normal:.1%} tau_w {c.shaft_shear:.1%},"
            f" hopper {c.hopper_normal:.1%} {c.hopper_shear:.1%},"
            f" switch band {c.switch_band:+.1%}"
        )
    return "    wall change " + ("; ".join(parts) if parts else "(one level only)")


def richardson_line(cases: dict[str, Path]) -> str | None:
    """Richardson extrapolation (foam_bulk.study.richardson) of the largest shaft stress, the
    switch peak and band from the three finest levels, or None unless all three converged
    (or stopped at a residual floor with stationary loads: the report's check)."""
    runs = [shaft_agreement(cases[lv]) for lv in LEVELS if lv in cases][-3:]
    if len(runs) != 3 or not all(a.converged or a.stationary for a in runs):
        return None
    cells = [a.cells for a in runs]
    parts = []
    quantities = [("max sv", [a.max_vertical_stress_Pa for a in runs], "Pa")]
    above = [a.ratio_above_switch for a in runs]
    if all(r is not None for r in above):
        quantities.append(("ratio above switch", [float(r or 0.0) for r in above], ""))
    quantities.append(("switch peak", [a.switch_stress_peak_Pa for a in runs], "Pa"))
    quantities.append(("switch band", [a.switch_stress_band_Pa for a in runs], "Pa"))
    for name, values, unit in quantities:
        g = grid_convergence(values, cells)
        if g.extrapolated is None or g.order is None or g.gci_fine is None:
            parts.append(f"{name}: {g.convergence}")
        else:
            parts.append(f"{name}: order {g.order:.2f}, extrapolated {g.extrapolated:.4g}"
                         f"{' ' + unit if unit else ''}, fine GCI {g.gci_fine:.1%}")
    return "    Richardson " + "; ".join(parts)


def plot_levels(cases: dict[str, Path], path: Path, title: str) -> None:
    """Wall and section stresses of one powder on every mesh level, with Janssen (PNG)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(13.0, 6.5), layout="constrained")
    ax_n, ax_t, ax_v = fig.subplots(1, 3, sharey=True)
    for i, (level, case) in enumerate(cases.items()):
        report = json.loads((case / "report" / "report.json").read_text())
        wall, sec = report["profiles"]["wall"], report["profiles"]["section"]
        kw = {"color": f"C{i}", "lw": 1.0, "ms": 2.5, "label": f"{level} ({report['cells']} cells)"}
        ax_n.plot(np.array(wall["normal_stress_Pa"]) / 1e3, wall["height_m"], "o-", **kw)
        ax_t.plot(np.array(wall["shear_stress_Pa"]) / 1e3, wall["height_m"], "o-", **kw)
        ax_v.plot(np.array(sec["vertical_stress_Pa"]) / 1e3, sec["height_m"], "o-", **kw)
        if i == len(cases) - 1:
            jn = np.array(wall.get("janssen_model_consistent_normal_Pa", []), dtype=float)
            jt = np.array(wall.get("janssen_model_consistent_shear_Pa", []), dtype=float)
            jv = np.array(sec.get("janssen_model_consistent_Pa", []), dtype=float)
            jk = {"color": "0.1", "lw": 1.6, "label": "Janssen, model-consistent"}
            if jn.size:
                ax_n.plot(jn / 1e3, wall["height_m"], **jk)
                ax_t.plot(jt / 1e3, wall["height_m"], **jk)
            if jv.size:
                ax_v.plot(jv / 1e3, sec["height_m"], **jk)
            z_t = float(report["transition_height_m"])
    for ax, name in ((ax_n, "wall normal stress [kPa]"), (ax_t, "wall shear stress [kPa]"),
                     (ax_v, "section-averaged vertical stress [kPa]")):
        ax.axhline(z_t, color="0.5", ls=":", lw=0.9)
        ax.set_xlabel(name)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper right")
    ax_n.set_ylabel("height above the outlet [m]")
    fig.suptitle(title, fontsize=11)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)


def sensitivity(levels: list[str], max_time: float, extra: dict[str, object],
                root_dir: Path | None = None) -> int:
    """The answer's change with nuMax and gammaDotMin a factor 3 and 10 about the defaults,
    and with eta 10 and 100 times the default's: the largest shaft stress and the wall
    profiles (shaft, hopper: relative L2) against the defaults' on the same mesh."""
    defaults = load_scene(PAPER).model
    nu0, g0, eta0 = defaults.nu_max, defaults.gamma_dot_min, defaults.eta
    print("bench-silo --sensitivity: paper silo, example powder, friction wall, feeder")
    print(f"  defaults: nuMax {nu0:g} m2/s, gammaDotMin {g0:g} 1/s, eta {eta0:g} Pa s")
    print(HEADER + "  max sv   shaft sn  hopper sn tau_w")
    settings: list[tuple[str, float]] = [("model.nu_max", nu0)]
    settings += [("model.nu_max", nu0 * f) for f in (0.1, 0.3, 3.0)]
    settings += [("model.gamma_dot_min", g0 * f) for f in (0.1, 10.0)]
    settings += [("model.eta", eta0 * f) for f in (10.0, 100.0)]
    with tempfile.TemporaryDirectory(prefix="bench-silo-") as tmp:
        root = Path(tmp) if root_dir is None else root_dir
        root.mkdir(parents=True, exist_ok=True)
        for level in levels:
            base: tuple[float, Path] | None = None
            for key, value in settings:
                name = f"{key.split('.')[1]} {value:g} {level}"
                line, case = one(root, name, {**extra, key: value, "mesh.level": level},
                                 max_time)
                if case is not None:
                    a = shaft_agreement(case)
                    base = (a.max_vertical_stress_Pa, case) if base is None else base
                    c = wall_profile_change(case, base[1])
                    line += (f" {a.max_vertical_stress_Pa / base[0] - 1:+7.2%}"
                             f" {c.shaft_normal:8.2%} {c.hopper_normal:8.2%}"
                             f" {c.hopper_shear:6.2%}")
                print(line, flush=True)
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--levels", default="coarse,medium,fine")
    parser.add_argument("--max-time", type=float, default=600.0, help="s per run")
    parser.add_argument(
        "--sensitivity",
        action="store_true",
        help="instead: nuMax and gammaDotMin about the defaults (phi_i 30, friction wall)",
    )
    parser.add_argument("--plots", type=Path, default=None, metavar="DIR",
                        help="write each powder's profiles on every mesh level as a PNG")
    parser.add_argument("--keep", type=Path, default=None, metavar="DIR",
                        help="write the cases into DIR and keep them (default: a temporary one)")
    parser.add_argument("--only", default="", metavar="TEXT",
                        help="only the powders whose label contains TEXT, e.g. 'phi_i 30 fr'")
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="a scene setting for every case, e.g. model.nu_relax=0.6 (repeatable)",
    )
    args = parser.parse_args(argv)
    extra: dict[str, object] = {}
    for item in args.set:
        try:
            key, value = parse_set(item)  # typed and checked as the scene key
        except StudyError as exc:
            parser.error(str(exc).splitlines()[0])
        extra[key] = value
    if extra:
        print("  with " + ", ".join(f"{k} = {v}" for k, v in extra.items()))
    if args.sensitivity:
        return sensitivity(args.levels.split(","), args.max_time, extra, args.keep)
    levels = args.levels.split(",")
    print("bench-silo: paper silo (D 1 m, H 7 m, hopper 20 deg, outlet 0.3 m), feeder outlet")
    print(HEADER)
    with tempfile.TemporaryDirectory(prefix="bench-silo-") as tmp:
        root = Path(tmp) if args.keep is None else args.keep
        root.mkdir(parents=True, exist_ok=True)
        series = powder_series(root)
        for label, over in series:
            if args.only not in label:
                continue
            cases: dict[str, Path] = {}
            for level in levels:
                line, case = one(root, f"{label} {level}",
                                 {**over, **extra, "mesh.level": level}, args.max_time)
                print(line, flush=True)
                if case is not None:
                    cases[level] = case
            print(mesh_changes(cases), flush=True)
            extrapolated = richardson_line(cases)
            if extrapolated is not None:
                print(extrapolated, flush=True)
            if args.plots is not None and cases:
                png = args.plots / f"{label.replace(' ', '-').replace('=', '')}.png"
                plot_levels(cases, png, f"paper silo, {label}: every mesh level")
                print(f"    picture: {png}", flush=True)
        over = {
            "material.file": str(material_variant(root, 30.0, False)[0]),
            "outlet.type": "free",
            "wall.type": "noSlip",
            "mesh.level": "coarse",
        }
        print(one(root, "phi_i 30 noSlip FREE outlet coarse", {**over, **extra},
                  args.max_time)[0], flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
