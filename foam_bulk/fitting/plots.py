"""The pictures of ``foam-bulk fit --plots DIR`` (matplotlib, Agg, no pyplot state).

- ``yield_loci.png``: each yield locus with its points, the linearised line and both Mohr
  circles (steady-state flow through the pre-shear point; fc through the origin, eq 8).
- ``q_p.png``: the q-p diagram of the paper's Figure 1: cone (eq 3) and cap (eq 4) at each
  consolidation level, with the steady-state points, the compaction points of the loci and
  the lambda-meter's load steps (eq 14).
- ``hardening.png``: d, rho_b and R against p_e with the fitted laws (eqs 6, 5, 7) and
  their 95 % confidence bands; the lambda-meter's densities (eq 10) beside rho_b.
- ``flow_function.png``: sigma1 against fc with the lines ffc = 1, 2, 4, 10.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib import colormaps
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter
from numpy.typing import NDArray

from foam_bulk._util import save_figure
from foam_bulk.fitting.fit import FitResult
from foam_bulk.model.drucker_prager import (
    SIGMA3_RATIO,
    c_of_d,
    fc_of_c,
    phi_i_of_tan_phi_beta,
    q0_cone_cap,
    q_lambda_of,
)

__all__ = ["PLOT_NAMES", "plot_fit"]

PLOT_NAMES = ("yield_loci.png", "q_p.png", "hardening.png", "flow_function.png")
_KPA = 1e-3
_DPI = 120


def _colours(n: int) -> list[Any]:
    cmap = colormaps["viridis"]
    return [cmap(0.85 * i / max(n - 1, 1)) for i in range(n)]


def _half_circle(centre: float, radius: float, num: int = 181
                 ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    t = np.linspace(0.0, math.pi, num)
    return centre + radius * np.cos(t), radius * np.sin(t)


def _yield_loci(res: FitResult) -> Figure:
    loci = res.material.loci
    n = len(loci)
    ncols = min(n, 3)
    nrows = math.ceil(n / ncols)
    # equal aspect: the panels' height/width follows the data (about the same for all loci)
    ratio = max(1.12 * max((lp.sigma1 - lp.sigma2) / 2.0, lo.tau_pre) / (1.04 * lp.sigma1)
                for lp, lo in zip(loci, res.shear.loci, strict=True))
    width = 4.6
    fig = Figure(figsize=(width * ncols, (width * 0.82 * ratio + 1.25) * nrows + 0.5),
                 layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=False)
    cols = _colours(n)
    for k, (lp, lo, line) in enumerate(zip(loci, res.shear.loci, res.lines, strict=True)):
        ax: Axes = axes[k // ncols][k % ncols]
        col = cols[k]
        m, c = line.slope, line.intercept
        s_ss, r_ss = (lp.sigma1 + lp.sigma2) / 2.0, (lp.sigma1 - lp.sigma2) / 2.0
        phi = math.atan(m)
        sigma_t = s_ss - r_ss * math.sin(phi)  # tangent point with the steady-state circle
        x, y = _half_circle(s_ss, r_ss)
        ax.plot(x * _KPA, y * _KPA, color=col, lw=1.6, label="Mohr circle of steady-state flow")
        if lp.fc > 0:
            x, y = _half_circle(lp.fc / 2.0, lp.fc / 2.0)
            ax.plot(x * _KPA, y * _KPA, color=col, lw=1.2, ls="--",
                    label="Mohr circle of fc (eq 8)")
        s_end = max(sigma_t, lo.sigma_pre) * 1.08
        xs = np.array([0.0, s_end])
        ax.plot(xs * _KPA, (m * xs + c) * _KPA, color="0.25", lw=1.0,
                label="linearised yield locus (least squares)")
        ax.plot(lo.sigma * _KPA, lo.tau * _KPA, "o", color=col, mec="k", mew=0.6, ms=6,
                label="shear points")
        ax.plot([lo.sigma_pre * _KPA], [lo.tau_pre * _KPA], "s", color="w", mec=col, mew=2,
                ms=7, label="pre-shear point")
        ax.set_xlim(0.0, lp.sigma1 * 1.04 * _KPA)
        ax.set_ylim(0.0, max(r_ss, lo.tau_pre, m * s_end + c) * 1.12 * _KPA)
        ax.set_aspect("equal", adjustable="box")
        ffc = "n/a" if lp.ffc is None else f"{lp.ffc:.2f}"
        ax.set_title(f"locus {lp.locus}: $\\varphi_i$ = {lp.phi_i_deg:.1f}°, c = {c:.0f} Pa, "
                     f"ρ$_b$ = {lp.rho_b:.1f} kg/m³\n"
                     f"$\\sigma_1$ = {lp.sigma1 * _KPA:.2f} kPa, fc = {lp.fc * _KPA:.2f} kPa, "
                     f"ffc = {ffc}", fontsize=9)
        ax.set_xlabel("normal stress σ [kPa]")
        ax.set_ylabel("shear stress τ [kPa]")
        ax.grid(alpha=0.3)
    handles, labels = axes[0][0].get_legend_handles_labels()
    for k in range(n, nrows * ncols):
        axes[k // ncols][k % ncols].set_axis_off()
    if n < nrows * ncols:
        axes[-1][-1].legend(handles, labels, loc="center", fontsize=9, frameon=False)
    else:
        fig.legend(handles, labels, loc="outside lower center", ncols=3, fontsize=8)
    fig.suptitle(f"Yield loci and Mohr circles ({Path(res.shear.source).name})")
    return fig


def _q_p_axes(ax: Axes, res: FitResult, p_lim: float, legend: bool) -> None:
    mat = res.material
    dp = mat.drucker_prager
    assert mat.compaction is not None
    lam = mat.compaction.lambda_
    cols = _colours(len(mat.loci))
    q_lim = 0.0
    for k, lp in enumerate(mat.loci):
        d = float(mat.d(lp.p_e))
        R = float(mat.R(lp.p_e)) if mat.has_cap else math.inf  # no cap: the cone goes on
        apex = d + lp.p_e * dp.tan_phi_beta
        if not mat.has_cap:
            p_end = p_lim
        else:
            p_end = lp.p_e + R * apex if R > 0 else lp.p_e
        p_start = -d / dp.tan_phi_beta if dp.tan_phi_beta > 0 else 0.0
        p = np.unique(np.concatenate([np.linspace(p_start, p_end, 600), [lp.p_e]]))
        q = (q0_cone_cap(p, lp.p_e, dp.tan_phi_beta, d, R) if mat.has_cap
             else np.maximum(d + p * dp.tan_phi_beta, 0.0))
        cap = f"R = {R:.2f}" if mat.has_cap else "no cap"
        ax.plot(p * _KPA, q * _KPA, color=cols[k], lw=1.5,
                label=f"locus {lp.locus}: p$_e$ = {lp.p_e * _KPA:.2f} kPa, {cap}")
        q_ss = lp.d + lp.p_e * dp.tan_phi_beta
        ax.plot([lp.p_e * _KPA], [q_ss * _KPA], "o", color=cols[k], mec="k", mew=0.6, ms=7)
        ax.plot([lp.p_lambda * _KPA], [lp.q_lambda * _KPA], "D", color=cols[k], mec="k",
                mew=0.6, ms=6)
        if not mat.has_cap:
            q_lim = max(q_lim, d + p_lim * dp.tan_phi_beta)
        elif p_end <= p_lim * 1.001:
            q_lim = max(q_lim, q_ss, apex)
    sv, sh = res.compaction.array("sigma_v"), res.compaction.array("sigma_h")
    used = np.array(res.used)
    pl, ql = (sv + 2.0 * sh) / 3.0, sv - sh
    ax.plot(pl[used] * _KPA, ql[used] * _KPA, "x", color="C3", ms=7, mew=1.5,
            label="lambda-meter load steps")
    if (~used).any():
        ax.plot(pl[~used] * _KPA, ql[~used] * _KPA, "x", color="0.6", ms=7, mew=1.5,
                label="lambda-meter, initial transient (left out)")
    pp = np.array([0.0, p_lim])
    ax.plot(pp * _KPA, q_lambda_of(pp, lam) * _KPA, ":", color="C3", lw=1.0,
            label=f"uniaxial compaction, eq 14 (λ = {lam:.3f})")
    q_lim = max(q_lim, float(q_lambda_of(p_lim, lam)))
    if legend:
        ax.plot([], [], "o", color="0.5", mec="k",
                label="steady-state points (p$_e$, d + p$_e$ tan φ$_β$)")
        ax.plot([], [], "D", color="0.5", mec="k",
                label="compaction points at the loci's densities")
        ax.legend(fontsize=8, loc="upper left")
    ax.set_xlim(-0.03 * p_lim * _KPA, p_lim * _KPA)
    ax.set_ylim(0.0, q_lim * 1.08 * _KPA)
    ax.set_xlabel("mean stress p [kPa]")
    ax.set_ylabel("equivalent shear stress q [kPa]")
    ax.grid(alpha=0.3)


def _q_p(res: FitResult) -> Figure:
    mat = res.material
    dp = mat.drucker_prager
    fig = Figure(figsize=(14.0, 6.0), layout="constrained")
    ax_all, ax_zoom = fig.subplots(1, 2, width_ratios=(1.45, 1.0))
    ends = [lp.p_e + float(mat.R(lp.p_e)) * (float(mat.d(lp.p_e)) + lp.p_e * dp.tan_phi_beta)
            if mat.has_cap else lp.p_e for lp in mat.loci]
    sv, sh = res.compaction.array("sigma_v"), res.compaction.array("sigma_h")
    p_all = max(*ends, *(lp.p_lambda for lp in mat.loci), float(((sv + 2 * sh) / 3).max()))
    _q_p_axes(ax_all, res, p_all * 1.05, legend=True)
    ax_all.set_title("all consolidation levels", fontsize=10)
    mid = sorted(ends)[(len(ends) - 1) // 2]
    _q_p_axes(ax_zoom, res, mid * 1.1, legend=False)
    ax_zoom.set_title("zoom on the lower consolidation levels", fontsize=10)
    cap = (f"R = {dp.R0:.3f} {_pm(dp.GammaR, '.3f')} ln(p$_e$/p$_0$)"
           if dp.R0 is not None and dp.GammaR is not None else "no cap (not determined)")
    fig.suptitle("Drucker-Prager cone (eq 3) and cap (eq 4) for each consolidation level: "
                 f"tan φ$_β$ = {dp.tan_phi_beta:.3f}, d = {dp.d0:.0f} Pa + {dp.md:.3f} p$_e$, "
                 f"{cap}", fontsize=11)
    return fig


def _pm(x: float, fmt: str) -> str:
    """``+ 0.04`` or ``− 0.04``: a signed term of a formula."""
    return f"{'−' if x < 0 else '+'} {abs(x):{fmt}}"


def _plain_log_axis(ax: Axes) -> None:
    """Log x axis labelled 1, 2, 5, 10, ... instead of powers of ten."""
    ax.set_xscale("log")
    ax.xaxis.set_major_locator(LogLocator(base=10.0, subs=(1.0, 2.0, 5.0)))
    ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _pos: f"{v:g}"))
    ax.xaxis.set_minor_formatter(NullFormatter())


def _r2(x: float | None) -> str:
    return "n/a" if x is None else f"{x:.4f}"


def _hardening(res: FitResult) -> Figure:
    mat = res.material
    dp = mat.drucker_prager
    p0 = mat.p0
    p_e = np.array([lp.p_e for lp in mat.loci])
    fig = Figure(figsize=(13.5, 4.4), layout="constrained")
    ax_d, ax_rho, ax_r = fig.subplots(1, 3)
    lo, hi = float(p_e.min()) / 1.4, float(p_e.max()) * 1.4
    pg = np.geomspace(lo, hi, 200)
    xg = np.log(pg / p0)
    r2 = mat.fit_quality.get("r_squared", {})

    def panel(ax: Axes, y: NDArray[np.float64], fit_y: NDArray[np.float64],
              band: NDArray[np.float64], scale: float, title: str, ylabel: str) -> None:
        ax.fill_between(pg * _KPA, (fit_y - band) * scale, (fit_y + band) * scale,
                        color="C0", alpha=0.18, lw=0, label="95% confidence band")
        ax.plot(pg * _KPA, fit_y * scale, color="C0", lw=1.5, label="fitted law")
        ax.plot(p_e * _KPA, y * scale, "o", color="C1", mec="k", mew=0.6, ms=7,
                label="yield loci")
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("p$_e$ [kPa]")
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3, which="both")

    d = np.array([lp.d for lp in mat.loci])
    panel(ax_d, d, res.d_law(pg), res.d_law.band(pg), _KPA,
          f"eq 6: d = {dp.d0:.0f} Pa + {dp.md:.4f} p$_e$   (R² = {_r2(r2.get('d'))})",
          "equivalent cohesion d [kPa]")
    ax_d.set_xlim(0.0, hi * _KPA)
    ax_d.set_ylim(min(0.0, 1.15 * float(d.min()) * _KPA), None)
    rho = np.array([lp.rho_b for lp in mat.loci])
    panel(ax_rho, rho, res.rho_b_law(xg), res.rho_b_law.band(xg), 1.0,
          f"eq 5: ρ$_b$ = {dp.rho_b0:.1f} + ρ$_s$ {dp.Gamma:.4g} ln(p$_e$/p$_0$)   "
          f"(R² = {_r2(r2.get('rho_b'))})", "bulk density ρ$_b$ [kg/m³]")
    _lambda_meter_densities(ax_rho, res)
    _plain_log_axis(ax_rho)
    ax_rho.set_xlabel("p$_e$, for the lambda-meter p$_λ$ [kPa]")
    ax_rho.legend(fontsize=8, loc="upper left")
    if res.R_law is not None and dp.R0 is not None and dp.GammaR is not None:
        R = np.array([lp.R for lp in mat.loci], dtype=float)
        panel(ax_r, R, res.R_law(xg), res.R_law.band(xg), 1.0,
              f"eq 7: R = {dp.R0:.3f} {_pm(dp.GammaR, '.4f')} ln(p$_e$/p$_0$)   "
              f"(R² = {_r2(r2.get('R'))})", "cap parameter R [-]")
        _plain_log_axis(ax_r)
        ax_r.set_ylim(0.0, None)
    else:
        ax_r.set_axis_off()
        ax_r.text(0.5, 0.5, "eq 7: the cap is not determined\n(no cap passes through the\n"
                  "lambda-meter's compaction points;\nsee cap_undetermined in material.json)",
                  ha="center", va="center", fontsize=10, transform=ax_r.transAxes)
    ax_d.legend(fontsize=8, loc="upper left")
    fig.suptitle(f"Hardening laws against the steady-state pressure p$_e$ (p$_0$ = {p0:g} Pa)")
    return fig


def _lambda_meter_densities(ax: Axes, res: FitResult) -> None:
    """The lambda-meter's densities against p_lambda (eq 9) and eq 10 through them."""
    mat = res.material
    if mat.compaction is None:
        return
    used = np.array(res.used)
    lam = mat.compaction.lambda_
    pl = res.compaction.array("sigma_v") * (1.0 + 2.0 * lam) / 3.0
    rl = res.compaction.array("rho_b")
    ax.plot(pl[used] * _KPA, rl[used], "x", color="C3", ms=6, mew=1.3,
            label="lambda-meter (vs p$_λ$)")
    pg_l = np.geomspace(float(pl[used].min()), float(pl[used].max()), 100)
    ax.plot(pg_l * _KPA, mat.compaction.rho_b_lambda
            + mat.rho_s * mat.drucker_prager.Gamma * np.log(pg_l / mat.p0), ":", color="C3",
            label="eq 10, ρ$_{bλ}$ = " f"{mat.compaction.rho_b_lambda:.1f}")


def _flow_function(res: FitResult) -> Figure:
    mat = res.material
    dp = mat.drucker_prager
    s1 = np.array([lp.sigma1 for lp in mat.loci])
    fc = np.array([lp.fc for lp in mat.loci])
    fig = Figure(figsize=(9.5, 5.6), layout="constrained")
    ax = fig.subplots()
    x_max = float(s1.max()) * 1.25
    # the model's flow function: sigma1 and fc of the common cone at p_e (eqs 6, 8, 12)
    phi = phi_i_of_tan_phi_beta(dp.tan_phi_beta)
    pe = np.linspace(0.0, x_max, 300)
    centre = 3.0 * pe / (2.0 * (1.0 + SIGMA3_RATIO / 2.0))
    c = np.array([c_of_d(float(mat.d(p)), phi) for p in pe])
    sig1 = centre * (1.0 + math.sin(phi)) + c * math.cos(phi)
    fcm = np.array([fc_of_c(float(ci), phi) for ci in c])
    keep = (sig1 >= 0) & (sig1 <= x_max) & (fcm > 0)
    y_max = max(float(fc.max()) * 1.35, float(fcm[keep].max()) if keep.any() else 0.0)
    xs = np.array([0.0, x_max])
    for ffc in (1, 2, 4, 10):
        ax.plot(xs * _KPA, xs / ffc * _KPA, color="0.55", lw=0.9, ls="--")
        xe = min(x_max, y_max * ffc)  # where the line leaves the axes
        if xe < x_max:  # through the top: label to the right of the line, below the top
            ax.text(xe * 1.01 * _KPA, y_max * 0.985 * _KPA, f"ffc = {ffc}", fontsize=8,
                    color="0.3", ha="left", va="top")
        else:  # through the right-hand side: label below the line
            ax.text(x_max * 0.985 * _KPA, x_max / ffc * 0.985 * _KPA, f"ffc = {ffc}",
                    fontsize=8, color="0.3", ha="right", va="top")
    regimes = {0.55: "not flowing", 1.41: "very cohesive", 2.83: "cohesive",
               6.3: "easy-flowing", 20.0: "free-flowing"}
    for ffc_mid, label in regimes.items():
        xe = min(x_max, y_max * ffc_mid) * 0.8
        ax.text(xe * _KPA, xe / ffc_mid * _KPA, label, fontsize=8, color="0.45",
                ha="center", va="center", style="italic",
                bbox={"boxstyle": "round,pad=0.15", "fc": "w", "ec": "none", "alpha": 0.7})
    ax.plot(sig1[keep] * _KPA, fcm[keep] * _KPA, color="C0", lw=1.5,
            label="model (eqs 6, 8, 12, common φ$_i$)")
    cols = _colours(len(mat.loci))
    for k, lp in enumerate(mat.loci):
        ax.plot([lp.sigma1 * _KPA], [lp.fc * _KPA], "o", color=cols[k], mec="k", mew=0.6, ms=8,
                label=f"locus {lp.locus}: ffc = {'n/a' if lp.ffc is None else f'{lp.ffc:.2f}'}")
    ax.set_xlim(0.0, x_max * _KPA)
    ax.set_ylim(0.0, y_max * _KPA)
    ax.set_xlabel("consolidation stress σ$_1$ [kPa]")
    ax.set_ylabel("unconfined yield strength f$_c$ [kPa]")
    ax.set_title("Flow function (Jenike): σ$_1$ against f$_c$")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    return fig


def plot_fit(result: FitResult, out_dir: str | Path) -> list[Path]:
    """Draw the four pictures of a fit into ``out_dir`` (created if needed); their paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, make in zip(PLOT_NAMES, (_yield_loci, _q_p, _hardening, _flow_function),
                          strict=True):
        fig = make(result)
        path = out / name
        save_figure(fig, path, dpi=_DPI)
        paths.append(path)
    return paths
