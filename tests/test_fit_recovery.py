"""Property tests of ``foam-bulk fit``: data made by the forward model from known parameters
is fitted back to those parameters (1e-6 relative without noise; inside the reported 95 %
confidence intervals, at about the nominal rate, with noise).

The forward model cannot choose R0 and GammaR freely: eqs 5, 10, 13 and 14 fix the cap
parameter R at every p_e once lambda and rho_b_lambda are chosen
(:func:`foam_bulk.model.material.model_cap_R`), and that R is not exactly of the form of eq 7.
The truth for R0, GammaR is therefore the least-squares line of eq 7 through the model's
own R at the loci's p_e.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from foam_bulk.fitting.fit import fit_material
from foam_bulk.fitting.lab_data import (
    compaction_csv_text,
    parse_compaction_csv,
    parse_shear_csv,
    shear_csv_text,
)
from foam_bulk.model.drucker_prager import c_of_d, fc_of_c, tan_phi_beta_of_phi_i
from foam_bulk.model.synthetic import (
    SyntheticLocus,
    model_cap_R,
    p_e_for_preshear,
    synthesise_lambda_test,
    synthesise_loci,
)

REL = 1e-6


@dataclass(frozen=True)
class Truth:
    """Chosen parameters and the lab data the forward model makes of them."""

    params: dict[str, float]
    lambda_: float
    rho_b_lambda: float
    p_e: tuple[float, ...]
    loci: tuple[SyntheticLocus, ...]
    steps: tuple[tuple[float, float, float], ...]
    R: tuple[float, ...]  #: the model's R at the loci (eq 13 via model_cap_R)
    R0: float
    GammaR: float


@st.composite
def truths(draw: st.DrawFn, max_cap_fraction: float = 0.8, min_k_max: float = 1.05) -> Truth:
    phi_i = math.radians(draw(st.floats(15.0, 50.0)))
    tpb = tan_phi_beta_of_phi_i(phi_i)
    rho_s = draw(st.floats(800.0, 3000.0))
    params = {
        "tan_phi_beta": tpb,
        "d0": draw(st.one_of(st.just(0.0), st.floats(0.0, 2000.0))),
        "md": draw(st.floats(0.02, 0.6)),
        "rho_b0": rho_s * draw(st.floats(0.3, 0.65)),
        "Gamma": draw(st.floats(0.005, 0.05)),
        "rho_s": rho_s,
        "p0": draw(st.sampled_from([1000.0, 500.0, 2500.0])),
    }
    n = draw(st.integers(3, 7))
    first, ratio = draw(st.floats(200.0, 5000.0)), draw(st.floats(1.3, 3.0))
    p_e = tuple(first * ratio**i for i in range(n))
    n_shear = draw(st.integers(2, 5))
    fractions = tuple(np.linspace(0.2, 0.85, n_shear))
    # pre-shear point past the tangent point; at 0 the two candidate circles coincide and
    # rounding alone moves p_e by ~1e-8 (sqrt of the machine epsilon): see test_fit_material
    offset = draw(st.floats(2.0, 40.0))
    loci = synthesise_loci(p_e, shear_fractions=fractions, preshear_offset_deg=offset, **params)
    assume(all(lo.rho_b > 0.1 * rho_s for lo in loci))
    # a lab can only pre-shear a powder that flows: ffc = sigma1/fc > 1, sigma_pre > 0
    assume(all(lo.sigma_pre > 0 and lo.sigma1 > fc_of_c(lo.c, lo.phi_i) for lo in loci))
    # lambda and rho_b_lambda such that every cap passes through its compaction point:
    # p_lambda = K p_e with K > 1 and k K p_e < d + p_e tan(phi_beta) at every locus
    lam = draw(st.floats(0.25, 0.75))
    k = 3.0 * (1.0 - lam) / (1.0 + 2.0 * lam)
    k_max = min((params["d0"] + params["md"] * pe + tpb * pe) / (k * pe) for pe in p_e)
    assume(k_max > min_k_max)
    K = 1.0 + draw(st.floats(0.1, max_cap_fraction)) * (k_max - 1.0)
    rho_b_lambda = params["rho_b0"] - rho_s * params["Gamma"] * math.log(K)
    p_lam = np.geomspace(K * p_e[0] / 1.5, K * p_e[-1] * 1.5, 8)
    sigma_v = tuple(3.0 * p_lam / (1.0 + 2.0 * lam))
    steps = synthesise_lambda_test(sigma_v, lambda_=lam, rho_b_lambda=rho_b_lambda,
                                   rho_s=rho_s, Gamma=params["Gamma"], p0=params["p0"])
    assume(all(s[2] > 0.05 * rho_s for s in steps))
    R = tuple(model_cap_R(pe, lambda_=lam, rho_b_lambda=rho_b_lambda,
                          **{key: v for key, v in params.items() if key != "p0"})
              for pe in p_e)
    GammaR, R0 = np.polyfit(np.log(np.array(p_e) / params["p0"]), R, 1)
    return Truth(params, lam, rho_b_lambda, p_e, tuple(loci), tuple(steps), R, float(R0),
                 float(GammaR))


def _fit(loci: Any, steps: Any, truth: Truth) -> Any:
    shear = parse_shear_csv(shear_csv_text(loci), "shear.csv")
    comp = parse_compaction_csv(compaction_csv_text(steps), "lambda.csv")
    return fit_material(shear, comp, rho_s=truth.params["rho_s"], p0=truth.params["p0"])


def _close(got: float, want: float, scale: float | None = None) -> bool:
    tol = REL * (abs(want) if scale is None else scale)
    return abs(got - want) <= max(tol, 1e-300)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(truths())
def test_noise_free_data_is_recovered(truth: Truth) -> None:
    res = _fit(truth.loci, truth.steps, truth)
    mat = res.material
    dp, cp, p = mat.drucker_prager, mat.compaction, truth.params
    assert cp is not None
    d_scale = max(lo.d for lo in truth.loci)
    assert _close(dp.tan_phi_beta, p["tan_phi_beta"])
    assert _close(dp.d0, p["d0"], d_scale)
    assert _close(dp.md, p["md"])
    assert _close(dp.rho_b0, p["rho_b0"])
    assert _close(dp.Gamma, p["Gamma"])
    assert _close(cp.lambda_, truth.lambda_)
    assert _close(cp.rho_b_lambda, truth.rho_b_lambda)
    assert _close(cp.Gamma_lambda_only, p["Gamma"])
    r_scale = max(truth.R)
    assert _close(dp.R0, truth.R0, r_scale)
    assert _close(dp.GammaR, truth.GammaR, r_scale)
    for got, lo, R in zip(mat.loci, truth.loci, truth.R, strict=True):
        assert _close(got.p_e, lo.p_e)
        assert _close(got.sigma1, lo.sigma1)
        assert _close(got.sigma2, lo.sigma2, lo.sigma1)
        assert _close(got.phi_i_deg, math.degrees(lo.phi_i))
        assert _close(got.c, lo.c, d_scale)
        assert _close(got.d, lo.d, d_scale)
        assert _close(got.fc, fc_of_c(lo.c, lo.phi_i), d_scale * 10)
        assert _close(got.rho_b, lo.rho_b)
        assert _close(got.R, R)
        assert got.p_lambda > got.p_e
    assert not [w for w in mat.warnings if "above the yield locus" in w]
    # eq 12 inverted gives back each locus' intercept
    assert all(_close(c_of_d(lo.d, lo.phi_i), lo.c, d_scale) for lo in truth.loci)


def _noisy(truth: Truth, rng: np.random.Generator, tau_rel: float, rho_sd: float,
           h_rel: float) -> tuple[list[SyntheticLocus], list[tuple[float, float, float]]]:
    """The lab's scatter: relative on shear stresses, absolute on densities."""
    loci = [replace(lo, tau_pre=lo.tau_pre * (1.0 + tau_rel * rng.standard_normal()),
                    rho_b=lo.rho_b + rho_sd * rng.standard_normal(),
                    shear=tuple((s, t * (1.0 + tau_rel * rng.standard_normal()))
                                for s, t in lo.shear))
            for lo in truth.loci]
    steps = [(sv, sh * (1.0 + h_rel * rng.standard_normal()), rho + rho_sd * rng.standard_normal())
             for sv, sh, rho in truth.steps]
    return loci, steps


REPLICATES = 40
CI_KEYS = ("d0", "md", "Gamma", "R0", "GammaR", "tan_phi_beta")


@settings(max_examples=12, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(truths(max_cap_fraction=0.6, min_k_max=1.2), st.floats(0.002, 0.015),
       st.floats(0.003, 0.015),
       st.integers(0, 2**32 - 1))
def test_noisy_data_within_reported_confidence_intervals(truth: Truth, tau_rel: float,
                                                         rho_eta: float, seed: int) -> None:
    """Coverage of the 95 % intervals over replicated noisy data sets.

    Each replicate is one lab campaign with scatter of ``tau_rel`` on shear stresses and
    ``rho_eta rho_s Gamma`` on bulk densities (the densities' scatter matters relative to
    how much they change with stress). The truth must lie inside the reported interval in
    most replicates. Nominally that is 95 %; p_e carries scatter too (the Mohr circle
    through the pre-shear point amplifies the scatter of tau about fivefold), so the
    regression intervals, which treat p_e as exact, cover less when all stresses scale
    with p_e over decades (about 75-80 % for md at d0 = 0 in the worst cases explored).
    At least 60 % is asserted per case: far above what too-narrow intervals would give and
    out of binomial chance's reach for 40 replicates of a 75 % interval.
    """
    p = truth.params
    truth_values = {"d0": p["d0"], "md": p["md"], "Gamma": p["Gamma"], "R0": truth.R0,
                    "GammaR": truth.GammaR, "tan_phi_beta": p["tan_phi_beta"]}
    rng = np.random.default_rng(seed)
    rho_sd = rho_eta * p["rho_s"] * p["Gamma"]
    hits = dict.fromkeys(CI_KEYS, 0)
    failed = 0
    for _ in range(REPLICATES):
        loci, steps = _noisy(truth, rng, tau_rel, rho_sd, 0.01)
        mat = _fit(loci, steps, truth).material
        if not mat.has_cap:
            failed += 1  # noise pushed a compaction point onto the cone: the fit says so
            assert mat.cap_undetermined and mat.fit_quality["ci95"]["R0"] is None
            continue
        ci = mat.fit_quality["ci95"]
        for key in CI_KEYS:
            lo, hi = ci[key]
            hits[key] += lo <= truth_values[key] <= hi
    done = REPLICATES - failed
    assert failed <= REPLICATES // 5, (failed, truth)
    coverage = {key: hits[key] / done for key in CI_KEYS}
    assert min(coverage.values()) >= 0.6, coverage


def _example_like_truth() -> Truth:
    """The example powder's chosen parameters (cases/example-powder/make_data.py)."""
    tpb = tan_phi_beta_of_phi_i(math.radians(30.0))
    params = {"tan_phi_beta": tpb, "d0": 300.0, "md": 0.2, "rho_b0": 480.0, "Gamma": 0.0143,
              "rho_s": 1400.0, "p0": 1000.0}
    p_e = tuple(p_e_for_preshear(s, tpb, 300.0, 0.2, 10.0)
                for s in (1000.0, 2000.0, 4000.0, 8000.0, 16000.0))
    loci = synthesise_loci(p_e, shear_fractions=(0.2, 0.4, 0.6, 0.8), preshear_offset_deg=10.0,
                           **params)
    lam, rho_b_lambda = 0.5, 477.0
    steps = synthesise_lambda_test(
        (2000.0, 3000.0, 5000.0, 8000.0, 12000.0, 18000.0, 25000.0, 35000.0, 50000.0),
        lambda_=lam, rho_b_lambda=rho_b_lambda, rho_s=1400.0, Gamma=0.0143, p0=1000.0)
    R = tuple(model_cap_R(pe, lambda_=lam, rho_b_lambda=rho_b_lambda,
                          **{k: v for k, v in params.items() if k != "p0"}) for pe in p_e)
    GammaR, R0 = np.polyfit(np.log(np.array(p_e) / 1000.0), R, 1)
    return Truth(params, lam, rho_b_lambda, p_e, tuple(loci), tuple(steps), R, float(R0),
                 float(GammaR))


def test_coverage_near_nominal_for_the_example_powder() -> None:
    """With the example powder's parameters and scatter, the intervals are close to 95 %."""
    truth = _example_like_truth()
    p = truth.params
    truth_values = {"d0": p["d0"], "md": p["md"], "Gamma": p["Gamma"], "R0": truth.R0,
                    "GammaR": truth.GammaR, "tan_phi_beta": p["tan_phi_beta"]}
    rng = np.random.default_rng(12345)
    n = 200
    hits = dict.fromkeys(CI_KEYS, 0)
    for _ in range(n):
        loci, steps = _noisy(truth, rng, 0.01, 0.3, 0.01)
        ci = _fit(loci, steps, truth).material.fit_quality["ci95"]
        for key in CI_KEYS:
            hits[key] += ci[key][0] <= truth_values[key] <= ci[key][1]
    coverage = {key: hits[key] / n for key in CI_KEYS}
    assert min(coverage.values()) >= 0.85, coverage
