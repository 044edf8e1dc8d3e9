"""Shear-test and lambda-meter data to the parameters of the cone-cap model.

The procedure, exactly (so that results can be checked independently):

Per yield locus: the linearised yield locus is the least-squares line through its shear
points (not the pre-shear point): slope tan(phi_i), intercept c. sigma1, sigma2: the Mohr
circle through the pre-shear point tangent to that line, tangent point at sigma <=
sigma_pre (the smaller of the two candidate circles); a pre-shear point above the line is
a warning and the circle tangent at sigma_pre is used. fc from eq 8, ffc = sigma1/fc,
tan(phi_beta) and d from eqs 11-12 with the locus' own phi_i and c,
sigma3 = 0.65 (sigma1 + sigma2)/2, p_e = (sigma1 + sigma2 + sigma3)/3.

Across loci: tan(phi_beta) is the mean of the loci's values; d = d0 + md p_e (eq 6) and
rho_b = rho_b0 + rho_s Gamma ln(p_e/p0) (eq 5) by linear least squares.

Lambda-meter: lambda is the least-squares slope of sigma_h on sigma_v through the origin
(eq 9), p_lambda = sigma_v (1 + 2 lambda)/3, rho_b_lambda from eq 10 with the shear test's
Gamma (least squares: the mean of rho_b - rho_s Gamma ln(p_lambda/p0)); the Gamma of the
lambda-meter alone is reported as a consistency check.

Per locus: p_lambda at the locus' measured density (eq 10 inverted), q_lambda (eq 14), R
(eq 13 with the locus' d and p_e and the common tan(phi_beta)); R = R0 + GammaR ln(p_e/p0)
(eq 7) by least squares. When a locus' compaction point lies as high as the top of its cap
(the cone at p_e) or higher, q_lambda >= d + p_e tan(phi_beta), no cap passes through it
(as for a free-flowing, cohesionless material); the cap is then not determined: R0 and
GammaR are None, the material's ``cap_undetermined`` and a warning name the loci and the
numbers; cone, hardening, lambda and densities are fitted as always.

Confidence intervals (95 %) come from the least-squares standard errors of each law
(Student t with n - 2 degrees of freedom), each conditional on the quantities fitted before
it (see :data:`CI_METHOD`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from foam_bulk.errors import CompactionDataError, FitError, ShearDataError
from foam_bulk.fitting.lab_data import CompactionData, Locus, ShearData
from foam_bulk.fitting.regression import CONFIDENCE, LineFit, ci, line_fit, mean_interval, se
from foam_bulk.model.drucker_prager import (
    cap_R_through,
    d_of_c,
    fc_of_c,
    mohr_circle_tangent,
    p_e_of_principal,
    p_lambda_of_sigma_v,
    p_of_rho_b,
    phi_i_of_tan_phi_beta,
    q_lambda_of,
    tan_phi_beta_of_phi_i,
)
from foam_bulk.model.material import Compaction, DruckerPrager, LocusParameters, Material

__all__ = ["CI_METHOD", "CONFIDENCE", "FitResult", "LineFit", "fit_material", "line_fit"]

CI_METHOD = (
    "95% confidence intervals from the regression's standard errors of each linear law: the "
    "larger of the classical and the heteroscedasticity-consistent (HC3) standard error, "
    "Student t with n - 2 degrees of freedom (n = number of yield loci); each is conditional "
    "on the quantities fitted before it (for R0, GammaR: on lambda, rho_b_lambda and Gamma); "
    "tan_phi_beta: t interval of the mean of the loci's values"
)
#: warn when the lambda-meter's own Gamma differs from the shear test's by more than this
GAMMA_MISMATCH = 0.25
#: warn when the loci's phi_i spread more than this [deg] around the common cone
PHI_I_SPREAD_DEG = 5.0


@dataclass(frozen=True)
class FitResult:
    """The fitted material and what it was fitted from (for pictures and checks)."""

    material: Material
    shear: ShearData
    compaction: CompactionData
    used: tuple[bool, ...]  #: which load steps entered lambda (not the initial transient)
    lines: tuple[LineFit, ...]  #: the linearised yield locus of each locus
    d_law: LineFit  #: d on p_e (eq 6)
    rho_b_law: LineFit  #: rho_b on ln(p_e/p0) (eq 5); slope = rho_s Gamma
    R_law: LineFit | None  #: R on ln(p_e/p0) (eq 7); None: the cap is not determined


@dataclass(frozen=True)
class _LocusStep1:
    locus: Locus
    line: LineFit
    phi_i: float
    sigma1: float
    sigma2: float
    fc: float
    tan_phi_beta: float
    d: float
    p_e: float


def _analyse_locus(lo: Locus, source: str, warnings: list[str]) -> _LocusStep1:
    line = line_fit(lo.sigma, lo.tau)
    m, c = line.slope, line.intercept
    if not m > 0.0:
        msg = (f"{source}:{lo.line}: locus {lo.name!r} ({lo.lines}): yield locus slope "
               f"tan(phi_i) = {m:.4g} <= 0; expected shear stress rising with normal stress")
        raise ShearDataError(msg)
    phi_i = math.atan(m)
    sigma1, sigma2, above = mohr_circle_tangent(lo.sigma_pre, lo.tau_pre, m, c)
    if above:
        warnings.append(
            f"{source}:{lo.line}: locus {lo.name!r}: the pre-shear point (sigma = "
            f"{lo.sigma_pre:.6g} Pa, tau = {lo.tau_pre:.6g} Pa) lies above the yield locus "
            f"line (tau = {m * lo.sigma_pre + c:.6g} Pa there); used the Mohr circle tangent "
            "at sigma_pre")
    if c <= 0.0:
        warnings.append(
            f"{source}:{lo.line}: locus {lo.name!r}: yield locus intercept c = {c:.4g} Pa <= 0 "
            "(no cohesion within the data); fc and ffc are not meaningful")
    fc = fc_of_c(c, phi_i)  # eq 8
    tpb = tan_phi_beta_of_phi_i(phi_i)  # eq 11
    d = d_of_c(c, phi_i)  # eq 12
    p_e = p_e_of_principal(sigma1, sigma2)  # sec 4, sigma3 = 0.65 (sigma1 + sigma2)/2
    return _LocusStep1(lo, line, phi_i, sigma1, sigma2, fc, tpb, d, p_e)


@dataclass(frozen=True)
class _Laws:
    """The laws across the loci: the cone, eq 6 and eq 5."""

    tan_phi_beta: float
    phi_i: float  #: [rad] of the common cone
    d_law: LineFit
    rho_law: LineFit
    Gamma: float
    x_e: NDArray[np.float64]  #: ln(p_e/p0) of the loci


@dataclass(frozen=True)
class _Lambda:
    """The lambda-meter's results: eqs 9 and 10."""

    used: NDArray[np.bool_]
    n_steps: int
    lam: float
    rho_b_lambda: float
    p_lambda: NDArray[np.float64]
    r2_lambda: float | None
    r2_rho: float | None
    Gamma_only: float | None
    Gamma_only_ci: list[float] | None


def _check_arguments(rho_s: float, p0: float, lambda_min_stress: float | None) -> None:
    if not (math.isfinite(rho_s) and rho_s > 0.0):
        msg = f"--rho-s: {rho_s!r} kg/m3; expected the particle density > 0"
        raise FitError(msg)
    if not (math.isfinite(p0) and p0 > 0.0):
        msg = f"--p0: {p0!r} Pa; expected a reference pressure > 0"
        raise FitError(msg)
    if lambda_min_stress is not None and not (math.isfinite(lambda_min_stress)
                                              and lambda_min_stress >= 0.0):
        msg = f"--lambda-min-stress: {lambda_min_stress!r} Pa; expected a stress >= 0"
        raise FitError(msg)


def _check_loci(step1: list[_LocusStep1], src: str, warnings: list[str]) -> None:
    n = len(step1)
    p_e = np.array([s.p_e for s in step1])
    if n < 2:
        msg = f"{src}: {n} yield locus; expected at least 2 to fit eqs 5-7"
        raise ShearDataError(msg)
    if n == 2:
        warnings.append(f"{src}: only 2 yield loci: the laws of eqs 5-7 pass exactly through "
                        "them and have no confidence intervals; measure 3 or more")
    if float(np.ptp(p_e)) <= 1e-9 * float(np.max(p_e)):
        msg = (f"{src}: all {n} yield loci have p_e = {p_e[0]:.6g} Pa; expected different "
               "consolidation stresses to fit eqs 5-7")
        raise ShearDataError(msg)


def _laws(step1: list[_LocusStep1], src: str, rho_s: float, p0: float,
          warnings: list[str]) -> _Laws:
    """The common cone (the mean of the loci's tan(phi_beta)), eq 6 and eq 5."""
    p_e = np.array([s.p_e for s in step1])
    d = np.array([s.d for s in step1])
    rho_b = np.array([s.locus.rho_b for s in step1])
    tan_phi_beta = float(np.array([s.tan_phi_beta for s in step1]).mean())
    phi_i_common = phi_i_of_tan_phi_beta(tan_phi_beta)
    phi_spread = np.degrees([s.phi_i for s in step1]) - math.degrees(phi_i_common)
    if float(np.max(np.abs(phi_spread))) > PHI_I_SPREAD_DEG:
        worst = int(np.argmax(np.abs(phi_spread)))
        warnings.append(
            f"{src}: locus {step1[worst].locus.name!r} has phi_i = "
            f"{math.degrees(step1[worst].phi_i):.1f} deg, {abs(phi_spread[worst]):.1f} deg "
            f"from the common cone's {math.degrees(phi_i_common):.1f} deg; one cone fits the "
            "loci poorly")
    d_law = line_fit(p_e, d)  # eq 6
    x_e = np.log(p_e / p0)
    rho_law = line_fit(x_e, rho_b)  # eq 5: slope = rho_s Gamma
    Gamma = rho_law.slope / rho_s
    if not Gamma > 0.0:
        msg = (f"{src}: bulk density does not rise with consolidation (Gamma = {Gamma:.4g} "
               f"from rho_b = {', '.join(f'{r:.5g}' for r in rho_b)} kg/m3 at p_e = "
               f"{', '.join(f'{p:.5g}' for p in p_e)} Pa); expected Gamma > 0 (eq 5)")
        raise FitError(msg)
    if d_law.intercept < 0.0:
        warnings.append(f"{src}: d0 = {d_law.intercept:.4g} Pa < 0: the cohesion law (eq 6) "
                        f"is negative below p_e = {-d_law.intercept / d_law.slope:.4g} Pa"
                        if d_law.slope > 0 else
                        f"{src}: d0 = {d_law.intercept:.4g} Pa < 0 (eq 6)")
    return _Laws(tan_phi_beta, phi_i_common, d_law, rho_law, Gamma, x_e)


def _lambda_meter(compaction: CompactionData, laws: _Laws, rho_s: float, p0: float,
                  lambda_min_stress: float | None, warnings: list[str]) -> _Lambda:
    """lambda (eq 9, through the origin) and rho_b_lambda (eq 10 with the shear test's
    Gamma), and the lambda-meter's own Gamma as a check."""
    csrc, Gamma = compaction.source, laws.Gamma
    sv_all, sh_all = compaction.array("sigma_v"), compaction.array("sigma_h")
    rho_all = compaction.array("rho_b")
    threshold = 0.0 if lambda_min_stress is None else lambda_min_stress
    used = sv_all >= threshold
    n_used = int(used.sum())
    if n_used < 2:
        msg = (f"{csrc}: {n_used} load step(s) with sigma_v >= {threshold:g} Pa (of "
               f"{len(sv_all)}); expected at least 2 (lower --lambda-min-stress?)")
        raise CompactionDataError(msg)
    sv, sh, rho_l = sv_all[used], sh_all[used], rho_all[used]
    lines_used = [s.line for s, u in zip(compaction.steps, used, strict=True) if u]
    lam = float((sv * sh).sum() / (sv * sv).sum())  # eq 9, through the origin
    if not 0.0 < lam < 1.0:
        msg = (f"{csrc}: lambda = {lam:.4g} from {n_used} load steps (lines {min(lines_used)}-"
               f"{max(lines_used)}) is outside (0, 1); expected sigma_h < sigma_v (eq 9)")
        raise CompactionDataError(msg)
    ss_tot_h = float(((sh - sh.mean()) ** 2).sum())
    r2_lam = 1.0 - float(((sh - lam * sv) ** 2).sum()) / ss_tot_h if ss_tot_h > 0 else None
    p_lam = p_lambda_of_sigma_v(sv, lam)
    x_l = np.log(p_lam / p0)
    rho_b_lambda = float((rho_l - rho_s * Gamma * x_l).mean())  # eq 10, least squares
    ss_tot_l = float(((rho_l - rho_l.mean()) ** 2).sum())
    ss_res_l = float(((rho_l - rho_b_lambda - rho_s * Gamma * x_l) ** 2).sum())
    r2_rho_l = 1.0 - ss_res_l / ss_tot_l if ss_tot_l > 0 else None
    if float(np.ptp(x_l)) > 0.0:
        gamma_l_law = line_fit(x_l, rho_l)
        Gamma_l: float | None = gamma_l_law.slope / rho_s
        gamma_l_ci = ci(gamma_l_law, "slope", rho_s)
    else:
        Gamma_l, gamma_l_ci = None, None
    if Gamma_l is not None and abs(Gamma_l - Gamma) > GAMMA_MISMATCH * Gamma:
        warnings.append(
            f"{csrc}: the lambda-meter alone gives Gamma = {Gamma_l:.4g}, the shear test "
            f"{Gamma:.4g} ({100 * (Gamma_l / Gamma - 1):+.0f}%); eq 10 assumes one Gamma for both")
    return _Lambda(used, len(sv_all), lam, rho_b_lambda, p_lam, r2_lam, r2_rho_l, Gamma_l,
                   gamma_l_ci)


def _cap_of_locus(s: _LocusStep1, src: str, laws: _Laws, lm: _Lambda, rho_s: float, p0: float,
                  warnings: list[str]) -> LocusParameters:
    """The locus' compaction point (eq 10 inverted, eq 14) and its cap's R (eq 13); R None
    (and a warning) when the point lies as high as the cap's top (the cone at p_e) or higher."""
    lo, tan_phi_beta = s.locus, laws.tan_phi_beta
    pl = float(p_of_rho_b(lo.rho_b, lm.rho_b_lambda, rho_s, laws.Gamma, p0))  # eq 10 inverted
    ql = float(q_lambda_of(pl, lm.lam))  # eq 14
    apex = s.d + s.p_e * tan_phi_beta
    R: float | None = None
    if not ql < apex:
        warnings.append(
            f"{src}:{lo.line}: locus {lo.name!r}: the cap cannot pass through the "
            f"compaction point: q_lambda = {ql:.5g} Pa >= d + p_e tan(phi_beta) = "
            f"{apex:.5g} Pa (d = {s.d:.5g} Pa, p_e = {s.p_e:.5g} Pa, tan(phi_beta) = "
            f"{tan_phi_beta:.4g}, p_lambda = {pl:.5g} Pa at rho_b = {lo.rho_b:.5g} kg/m3)")
    else:
        R = cap_R_through(pl, ql, s.p_e, s.d, tan_phi_beta)  # eq 13
        _compaction_warnings(s, src, pl, lm, warnings)
    return LocusParameters(
        locus=lo.name, phi_i_deg=math.degrees(s.phi_i), c=s.line.intercept,
        sigma1=s.sigma1, sigma2=s.sigma2, fc=s.fc,
        ffc=s.sigma1 / s.fc if s.fc > 0.0 else None, tan_phi_beta=s.tan_phi_beta, d=s.d,
        p_e=s.p_e, rho_b=lo.rho_b, p_lambda=pl, q_lambda=ql, R=R,
        sigma_pre=lo.sigma_pre, tau_pre=lo.tau_pre)


def _compaction_warnings(s: _LocusStep1, src: str, pl: float, lm: _Lambda,
                         warnings: list[str]) -> None:
    """The compaction point on the cone's side of p_e, or far outside the lambda-meter."""
    lo = s.locus
    if pl <= s.p_e:
        warnings.append(
            f"{src}:{lo.line}: locus {lo.name!r}: p_lambda = {pl:.5g} Pa <= p_e = "
            f"{s.p_e:.5g} Pa: the compaction point is on the cone's side, not on the cap "
            "(expected the lambda-meter to need more stress than steady-state flow for "
            "the same density)")
    p_lo, p_hi = float(lm.p_lambda.min()), float(lm.p_lambda.max())
    if not 0.5 * p_lo <= pl <= 2.0 * p_hi:
        warnings.append(
            f"{src}:{lo.line}: locus {lo.name!r}: p_lambda = {pl:.5g} Pa is far outside "
            f"the lambda-meter's range {p_lo:.5g}-{p_hi:.5g} Pa; eq 10 is extrapolated")


def _cap_undetermined(loci: list[LocusParameters], tan_phi_beta: float) -> str | None:
    """Why the cap cannot be fitted (which loci have no cap through their compaction point),
    or None when every locus has one."""
    missing = [lo for lo in loci if lo.R is None]
    if not missing:
        return None
    which = ", ".join(f"{lo.locus!r} (q_lambda = {lo.q_lambda:.4g} Pa >= "
                      f"{lo.d + lo.p_e * tan_phi_beta:.4g} Pa)" for lo in missing)
    loci_word = "locus" if len(missing) == 1 else "loci"
    return (f"no cap (eq 13) passes through the compaction point of {loci_word} {which}: at "
            "the locus' density the lambda-meter's q_lambda reaches the top of the cap, the "
            "cone at p_e (q_lambda >= d + p_e tan(phi_beta)), as for a free-flowing material "
            "whose uniaxial compaction runs close to the cone; a cohesive powder: check the "
            "loci's rho_b against the lambda-meter's densities, and lambda")


def _fit_quality(step1: list[_LocusStep1], laws: _Laws, lm: _Lambda, R_law: LineFit | None,
                 rho_s: float, lambda_min_stress: float | None, src: str, csrc: str
                 ) -> dict[str, object]:
    tpb_loci = np.array([s.tan_phi_beta for s in step1])
    se_tpb, ci_tpb = mean_interval(tpb_loci)
    d_law, rho_law = laws.d_law, laws.rho_law
    parts = {"d0": (d_law, "intercept", 1.0), "md": (d_law, "slope", 1.0),
             "rho_b0": (rho_law, "intercept", 1.0), "Gamma": (rho_law, "slope", rho_s),
             "R0": (R_law, "intercept", 1.0), "GammaR": (R_law, "slope", 1.0)}
    return {
        "ci_method": CI_METHOD,
        "confidence": CONFIDENCE,
        "ci95": {"tan_phi_beta": ci_tpb, **{k: ci(*v) for k, v in parts.items()},
                 "Gamma_lambda_only": lm.Gamma_only_ci},
        "std_err": {"tan_phi_beta": se_tpb, **{k: se(*v) for k, v in parts.items()}},
        "r_squared": {
            "d": d_law.r_squared,
            "rho_b": rho_law.r_squared,
            "R": None if R_law is None else R_law.r_squared,
            "lambda": lm.r2_lambda,
            "rho_b_lambda": lm.r2_rho,
            "yield_loci": [s.line.r_squared for s in step1],
        },
        "phi_i_deg": math.degrees(laws.phi_i),
        "tan_phi_beta_loci_std": float(tpb_loci.std(ddof=1)),
        "n_loci": len(step1),
        "n_load_steps": lm.n_steps,
        "n_load_steps_used": int(lm.used.sum()),
        "lambda_min_stress": lambda_min_stress,
        "shear_file": src,
        "compaction_file": csrc,
    }


def fit_material(shear: ShearData, compaction: CompactionData, *, rho_s: float,
                 p0: float = 1000.0, lambda_min_stress: float | None = None) -> FitResult:
    """Fit the cone-cap model to a shear test and a lambda-meter test (module docstring).

    ``rho_s`` particle density [kg/m3], ``p0`` reference pressure [Pa],
    ``lambda_min_stress`` [Pa]: load steps with sigma_v below it are the initial transient
    and do not enter lambda. Raises :class:`ShearDataError`, :class:`CompactionDataError` or
    :class:`FitError` (one line, naming the file, locus or line and the numbers).
    """
    _check_arguments(rho_s, p0, lambda_min_stress)
    src, csrc = shear.source, compaction.source
    warnings: list[str] = []
    step1 = [_analyse_locus(lo, src, warnings) for lo in shear.loci]  # per yield locus
    _check_loci(step1, src, warnings)
    laws = _laws(step1, src, rho_s, p0, warnings)  # across loci: cone, eq 6, eq 5
    lm = _lambda_meter(compaction, laws, rho_s, p0, lambda_min_stress, warnings)  # eqs 9, 10
    loci = [_cap_of_locus(s, src, laws, lm, rho_s, p0, warnings) for s in step1]  # eq 13
    no_cap = _cap_undetermined(loci, laws.tan_phi_beta)
    R_law = None
    if no_cap is None:
        R_law = line_fit(laws.x_e, np.array([lo.R for lo in loci]))  # eq 7
    else:
        warnings.append(f"{src}: the cap (eqs 4, 7) is not determined, R0 and GammaR are null "
                        "(runs need state critical or [model] cap = false): " + no_cap)
    fit_quality = _fit_quality(step1, laws, lm, R_law, rho_s, lambda_min_stress, src, csrc)
    material = Material(
        rho_s=rho_s, p0=p0,
        drucker_prager=DruckerPrager(
            tan_phi_beta=laws.tan_phi_beta, d0=laws.d_law.intercept, md=laws.d_law.slope,
            rho_b0=laws.rho_law.intercept, Gamma=laws.Gamma,
            R0=None if R_law is None else R_law.intercept,
            GammaR=None if R_law is None else R_law.slope),
        compaction=Compaction(lambda_=lm.lam, rho_b_lambda=lm.rho_b_lambda,
                              Gamma_lambda_only=math.nan if lm.Gamma_only is None
                              else lm.Gamma_only),
        loci=tuple(loci), fit_quality=fit_quality, warnings=tuple(warnings),
        cap_undetermined=no_cap)
    return FitResult(material, shear, compaction, tuple(bool(u) for u in lm.used),
                     tuple(s.line for s in step1), laws.d_law, laws.rho_law, R_law)
