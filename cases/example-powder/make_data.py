"""Synthesise the example powder's lab data (shear.csv, lambda.csv) from chosen parameters.

Not a measurement: realistic parameters of a cohesive white polymer powder (PVC-like,
particle density 1400 kg/m3, phi_i = 30 deg) pushed through foam-bulk's forward model
(foam_bulk.model.material.synthesise_loci / synthesise_lambda_test) plus small random noise with
a fixed seed, so the files are reproducible: ``.venv/bin/python cases/example-powder/make_data.py``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from foam_bulk.model.drucker_prager import tan_phi_beta_of_phi_i
from foam_bulk.model.synthetic import (
    model_cap_R,
    p_e_for_preshear,
    synthesise_lambda_test,
    synthesise_loci,
)

HERE = Path(__file__).resolve().parent
SEED = 20240603

# chosen "true" parameters (SI)
RHO_S = 1400.0  # particle density [kg/m3]
P0 = 1000.0  # reference pressure [Pa]
PHI_I_DEG = 30.0  # angle of the linearised yield loci [deg]
D0, MD = 300.0, 0.20  # eq 6: d = d0 + md p_e [Pa]
RHO_B0, GAMMA = 480.0, 0.0143  # eq 5 [kg/m3], [-]
LAMBDA, RHO_B_LAMBDA = 0.50, 477.0  # eqs 9, 10
PRESHEAR_OFFSET_DEG = 10.0  # pre-shear point 10 deg past the tangent point on its circle
SIGMA_PRE = (1000.0, 2000.0, 4000.0, 8000.0, 16000.0)  # pre-shear normal stresses [Pa]
SHEAR_FRACTIONS = (0.2, 0.4, 0.6, 0.8)  # shear points at these fractions of sigma_pre
SIGMA_V = (500.0, 1000.0, 2000.0, 3000.0, 5000.0, 8000.0, 12000.0, 18000.0, 25000.0,
           35000.0, 50000.0)  # lambda-meter load steps [Pa]
TRANSIENT_PA = 400.0  # made-up initial transient: sigma_h = lambda sigma_v (1 - exp(-sv/400))
# noise (standard deviations)
TAU_REL = 0.01  # shear stresses, relative
RHO_ABS = 0.3  # bulk densities [kg/m3]
SIGMA_H_REL = 0.01  # lambda-meter horizontal stress, relative


def texts() -> tuple[str, str]:
    """The contents of shear.csv and lambda.csv."""
    rng = np.random.default_rng(SEED)
    tpb = tan_phi_beta_of_phi_i(math.radians(PHI_I_DEG))
    p_e = [p_e_for_preshear(s, tpb, D0, MD, PRESHEAR_OFFSET_DEG) for s in SIGMA_PRE]
    loci = synthesise_loci(p_e, tan_phi_beta=tpb, d0=D0, md=MD, rho_b0=RHO_B0, Gamma=GAMMA,
                           rho_s=RHO_S, p0=P0, shear_fractions=SHEAR_FRACTIONS,
                           preshear_offset_deg=PRESHEAR_OFFSET_DEG)
    header = f"""\
Example powder: SYNTHETIC ring shear test data, not a measurement.
Made by cases/example-powder/make_data.py (seed {SEED}) from chosen, realistic parameters
of a cohesive white polymer powder (PVC-like): rho_s = {RHO_S:g} kg/m3, phi_i = {PHI_I_DEG:g} deg
(tan phi_beta = {tpb:.4f}), d = {D0:g} Pa + {MD:g} p_e (eq 6),
rho_b = {RHO_B0:g} kg/m3 + rho_s {GAMMA:g} ln(p_e/{P0:g} Pa) (eq 5), pushed through
foam-bulk's forward model (Mohr circle of steady-state flow tangent to the yield locus,
sigma3 = 0.65 (sigma1 + sigma2)/2, pre-shear point {PRESHEAR_OFFSET_DEG:g} deg past the
tangent point on that circle, shear points at 20-80 % of sigma_pre), plus noise:
shear stresses {100 * TAU_REL:g} % (1 sd), bulk densities {RHO_ABS:g} kg/m3 (1 sd);
normal stresses exact. Stresses in kPa (header sigma_kPa, tau_kPa), rho_b in kg/m3."""
    lines = [f"# {h}" for h in header.splitlines()]
    lines.append("locus,kind,sigma_kPa,tau_kPa,rho_b")
    for lo in loci:
        tau = lo.tau_pre * (1.0 + TAU_REL * rng.standard_normal())
        rho = lo.rho_b + RHO_ABS * rng.standard_normal()
        lines.append(f"{lo.name},preshear,{lo.sigma_pre / 1e3:.3f},{tau / 1e3:.3f},{rho:.1f}")
        for s, t in lo.shear:
            t_noisy = t * (1.0 + TAU_REL * rng.standard_normal())
            lines.append(f"{lo.name},shear,{s / 1e3:.3f},{t_noisy / 1e3:.3f},")
    shear = "\n".join(lines) + "\n"

    R = [model_cap_R(pe, tan_phi_beta=tpb, d0=D0, md=MD, rho_b0=RHO_B0, Gamma=GAMMA,
                     rho_s=RHO_S, lambda_=LAMBDA, rho_b_lambda=RHO_B_LAMBDA) for pe in p_e]
    steps = synthesise_lambda_test(SIGMA_V, lambda_=LAMBDA, rho_b_lambda=RHO_B_LAMBDA,
                                   rho_s=RHO_S, Gamma=GAMMA, p0=P0)
    header = f"""\
Example powder: SYNTHETIC lambda-meter (uniaxial compaction) data, not a measurement.
Made by cases/example-powder/make_data.py (seed {SEED}) from the parameters of shear.csv
plus lambda = {LAMBDA:g} (eq 9) and rho_b = {RHO_B_LAMBDA:g} kg/m3
+ rho_s {GAMMA:g} ln(p_lambda/{P0:g} Pa) (eq 10), plus noise: sigma_h {100 * SIGMA_H_REL:g} %
(1 sd), rho_b {RHO_ABS:g} kg/m3 (1 sd). The first load steps carry a made-up initial
transient, sigma_h = lambda sigma_v (1 - exp(-sigma_v/{TRANSIENT_PA:g} Pa)): leave them out
with --lambda-min-stress 1500. Stresses in Pa, as if corrected for wall friction (the
synthetic data has none). The cap parameter is not chosen: eqs 5, 10, 13 and 14 fix it,
R = {min(R):.3f} to {max(R):.3f} at the five loci of shear.csv."""
    lines = [f"# {h}" for h in header.splitlines()]
    lines.append("sigma_v,sigma_h,rho_b")
    for sv, sh, rho in steps:
        sh_noisy = sh * (1.0 - math.exp(-sv / TRANSIENT_PA)) * (
            1.0 + SIGMA_H_REL * rng.standard_normal())
        rho_noisy = rho + RHO_ABS * rng.standard_normal()
        lines.append(f"{sv:.0f},{sh_noisy:.0f},{rho_noisy:.1f}")
    return shear, "\n".join(lines) + "\n"


def main() -> None:
    shear, lam = texts()
    (HERE / "shear.csv").write_text(shear, encoding="utf-8")
    (HERE / "lambda.csv").write_text(lam, encoding="utf-8")


if __name__ == "__main__":
    main()
