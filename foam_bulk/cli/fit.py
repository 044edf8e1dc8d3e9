"""``foam-bulk fit``: shear-test and lambda-meter data to material.json.

``foam-bulk fit SHEAR.csv --compaction LAMBDA.csv --rho-s 1400 [--p0 1000]
[--lambda-min-stress PA] -o material.json [--plots DIR]``

Nothing is written when the data cannot support the model (a material whose cap cannot be
determined, a free-flowing one, is written without it: see
:mod:`foam_bulk.model.material`); material.json is replaced
atomically (temporary file in the same folder, then ``os.replace``), so an existing one is
never half-overwritten.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from foam_bulk._util import write_text_atomic
from foam_bulk.errors import CaseExistsError, FitError
from foam_bulk.fitting.fit import FitResult, fit_material
from foam_bulk.fitting.lab_data import read_compaction_csv, read_shear_csv
from foam_bulk.model.material import material_to_json

__all__ = ["add_arguments", "run", "summary", "write_text_atomic"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("shear", metavar="SHEAR.csv",
                        help="shear test: locus,kind,sigma,tau,rho_b (Pa, or sigma_kPa,tau_kPa)")
    parser.add_argument("--compaction", metavar="LAMBDA.csv", required=True,
                        help="lambda-meter load steps: sigma_v,sigma_h,rho_b (Pa, or _kPa)")
    parser.add_argument("--rho-s", type=float, required=True, metavar="KG_M3",
                        help="particle (solid) density [kg/m3]")
    parser.add_argument("--p0", type=float, default=1000.0, metavar="PA",
                        help="reference pressure of eqs 5, 7, 10 [Pa] (default 1000)")
    parser.add_argument("--lambda-min-stress", type=float, default=None, metavar="PA",
                        help="leave lambda-meter load steps with sigma_v below this out "
                             "(the initial transient) [Pa]")
    parser.add_argument("-o", "--output", required=True, metavar="material.json",
                        help="the material file to write")
    parser.add_argument("-q", "--quiet", action="store_true",
                        help="print only warnings and errors, not the summary")
    parser.add_argument("--plots", metavar="DIR",
                        help="also draw yield loci, q-p diagram, hardening laws and flow "
                             "function as PNGs into DIR")


def _ci(fq: dict[str, object], key: str, fmt: str) -> str:
    ci = fq.get("ci95", {})
    assert isinstance(ci, dict)
    pair = ci.get(key)
    if not pair:
        return ""
    return f" [{pair[0]:{fmt}}, {pair[1]:{fmt}}]"


def summary(result: FitResult, output: str | None = None) -> str:
    """A short account of the fitted parameters with their 95 % confidence intervals."""
    mat = result.material
    dp, cp = mat.drucker_prager, mat.compaction
    fq = dict(mat.fit_quality)
    r2 = fq.get("r_squared", {})
    assert isinstance(r2, dict)

    def rr(key: str) -> str:
        v = r2.get(key)
        return "n/a" if v is None else f"{v:.4f}"

    n_used, n_all = fq.get("n_load_steps_used"), fq.get("n_load_steps")
    lms = fq.get("lambda_min_stress")
    steps = (f"{n_used} of {n_all} load steps of {result.compaction.source}"
             + (f" (sigma_v >= {lms:g} Pa)" if lms else ""))
    lines = [
        f"fitted {len(mat.loci)} yield loci of {result.shear.source} and {steps}; "
        f"rho_s = {mat.rho_s:g} kg/m3, p0 = {mat.p0:g} Pa",
        f"  cone (eq 11)    tan_phi_beta = {dp.tan_phi_beta:.4f}{_ci(fq, 'tan_phi_beta', '.4f')}"
        f"  (phi_i = {fq.get('phi_i_deg', float('nan')):.1f} deg)",
        f"  d (eq 6)        d0 = {dp.d0:.4g} Pa{_ci(fq, 'd0', '.4g')}, "
        f"md = {dp.md:.4g}{_ci(fq, 'md', '.4g')}, R2 = {rr('d')}",
        f"  rho_b (eq 5)    rho_b0 = {dp.rho_b0:.5g} kg/m3{_ci(fq, 'rho_b0', '.5g')}, "
        f"Gamma = {dp.Gamma:.4g}{_ci(fq, 'Gamma', '.4g')}, R2 = {rr('rho_b')}",
    ]
    if cp is not None:
        lines.append(
            f"  lambda-meter    lambda = {cp.lambda_:.4f} (R2 = {rr('lambda')}), rho_b_lambda = "
            f"{cp.rho_b_lambda:.5g} kg/m3, Gamma of the lambda-meter alone = "
            f"{cp.Gamma_lambda_only:.4g}")
    if dp.R0 is not None and dp.GammaR is not None:
        lines.append(f"  R (eq 7)        R0 = {dp.R0:.4g}{_ci(fq, 'R0', '.4g')}, "
                     f"GammaR = {dp.GammaR:.4g}{_ci(fq, 'GammaR', '.4g')}, R2 = {rr('R')}")
    else:
        lines.append("  R (eq 7)        not determined (R0, GammaR null): no cap passes through "
                     "the compaction points; the material runs with state critical or the cap "
                     "off")
    lines.append("  [95% CI: larger of classical and HC3 standard errors, Student t, n - 2 dof]")
    if output:
        lines.append(f"wrote {output}")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    out = Path(args.output)
    if out.is_dir():
        msg = f"{out}: is an existing directory; expected the path of the material.json to write"
        raise CaseExistsError(msg)
    if args.plots is not None and Path(args.plots).exists() and not Path(args.plots).is_dir():
        msg = f"{args.plots}: exists and is not a directory; expected a folder for the pictures"
        raise CaseExistsError(msg)
    shear = read_shear_csv(args.shear)
    compaction = read_compaction_csv(args.compaction)
    result = fit_material(shear, compaction, rho_s=args.rho_s, p0=args.p0,
                          lambda_min_stress=args.lambda_min_stress)
    text = json.dumps(material_to_json(result.material), indent=2, allow_nan=False) + "\n"
    plots: list[Path] = []
    try:
        if args.plots is not None:
            from foam_bulk.fitting.plots import plot_fit  # matplotlib only when asked for

            plots = plot_fit(result, args.plots)
        write_text_atomic(out, text)
    except OSError as exc:
        msg = (f"{exc.filename or out}: cannot write ({exc.strerror or exc}); "
               "expected a writable output path (material.json was not changed)")
        raise FitError(msg) from exc
    for w in result.material.warnings:
        print(f"foam-bulk fit: warning: {w}", file=sys.stderr)
    if args.quiet:
        return 0
    print(summary(result, str(out)))
    if plots:
        print(f"pictures in {args.plots}: {', '.join(p.name for p in plots)}")
    return 0
