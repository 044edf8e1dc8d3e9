"""The plots of a filling report (matplotlib, Agg, no pyplot state).

- ``wall_stress.png``: wall normal and shear stress of the silo at rest against the height
  z, beside Janssen with K = lambda on the case's wall, EN 1991-4's shaft filling and
  discharge loads with K_m = 1.1 lambda (Annex C) and its hopper filling p_nf (from EN's
  p_vf and from the simulation's);
- ``vertical_stress.png``: the section-mean vertical stress with the same references and
  the hydrostatic line;
- ``residuals.png``: bulkStressFoam's own residuals (equilibrium and plastic) per iteration.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from numpy.typing import NDArray

from foam_bulk._util import save_figure
from foam_bulk.model.janssen import GRAVITY
from foam_bulk.post.plots import _depth_axis, _finite, _status, _transition
from foam_bulk.post.report import Report

__all__ = ["FILLING_PLOTS", "filling_figures", "plot_filling"]

FILLING_PLOTS = ("wall_stress.png", "vertical_stress.png", "residuals.png")
_KPA = 1e-3
_DPI = 120
_SIM, _MODEL, _FILL, _DISCH, _HOP = "C0", "0.1", "C1", "C3", "C2"

Array = NDArray[np.float64]


def _lam(rep: Report) -> float:
    return rep.numbers.janssen_filling_K or 1.0


def _en_label(rep: Report, case: str) -> str:
    en = rep.en_params
    if en is None:
        return ""
    c = en.load_cases()[case]
    return f"K = {c.K:.3g}, μ = {c.mu:.3g}; K$_m$ = 1.1 λ" if "Annex C" in en.sources.get(
        "K_m", "") else f"K = {c.K:.3g}, μ = {c.mu:.3g}"


def _hopper_curves(ax: Axes, rep: Report) -> None:
    hop = rep.hopper
    if hop is None or rep.silo.flat_bottom:
        return
    z = np.linspace(0.0, rep.transition_height_m, 80)
    x = hop.x_m(z)
    for loads, style, label in ((hop.en, "--", "EN 1991-4 hopper p$_{nf}$ (EN's p$_{vf}$)"),
                                (hop.model, ":", "EN 1991-4 hopper p$_{nf}$ (the "
                                 "simulation's p$_{vf}$, K = λ)")):
        if loads is not None:
            ax.plot(loads.normal_Pa(x, "filling") * _KPA, z, style, color=_HOP, lw=1.5,
                    label=label)


def _normal(ax: Axes, rep: Report, z_s: Array, sv: Array | None) -> None:
    wf = rep.wall_faces
    x, z, _n = _finite(wf.normal_stress_Pa * _KPA, wf.height_m)
    ax.plot(x, z, "o-", color=_SIM, ms=3.5, lw=1.2, label="simulation, wall faces (at rest)")
    if sv is not None:
        ax.plot(_lam(rep) * sv * _KPA, z_s, color=_MODEL, lw=1.6,
                label=f"Janssen, K = λ = {_lam(rep):.3g}, the wall's μ")
    en = rep.en1991_loads(rep.silo.height - z_s)
    if en is not None:
        ax.plot(en.p_hf * _KPA, z_s, "--", color=_FILL, lw=1.4,
                label=f"EN 1991-4 filling p$_{{hf}}$ ({_en_label(rep, 'wall_normal')})")
        ax.plot(en.p_he * _KPA, z_s, "-.", color=_DISCH, lw=1.2,
                label="EN 1991-4 discharge p$_{he}$ = 1.15 p$_{hf}$")
    _hopper_curves(ax, rep)
    ax.set_xlabel("wall normal stress σ$_n$ [kPa]")
    ax.set_title("normal stress on the wall", fontsize=10)


def _shear(ax: Axes, rep: Report, z_s: Array, sv: Array | None) -> None:
    wf = rep.wall_faces
    x, z, _n = _finite(wf.shear_stress_Pa * _KPA, wf.height_m)
    ax.plot(x, z, "o-", color=_SIM, ms=3.5, lw=1.2, label="simulation, wall faces")
    law = rep.janssen_wall
    if sv is not None and law is not None:
        ax.plot((law.cohesion + law.slope * sv) * _KPA, z_s, color=_MODEL, lw=1.6,
                label=f"Janssen τ$_w$ = {law.cohesion:.0f} Pa + μ K σ$_v$")
    en = rep.en1991_loads(rep.silo.height - z_s)
    if en is not None:
        ax.plot(en.p_wf * _KPA, z_s, "--", color=_FILL, lw=1.4,
                label=f"EN 1991-4 filling p$_{{wf}}$ ({_en_label(rep, 'wall_friction')})")
    ax.set_xlabel("wall shear stress τ$_w$ [kPa] (> 0: the solid drags the wall down)")
    ax.set_title("shear stress on the wall", fontsize=10)


def _wall_stress(rep: Report) -> Figure:
    z_s = np.linspace(rep.transition_height_m, rep.silo.height, 200)
    sv = rep.model_janssen(rep.silo.height - z_s)
    fig = Figure(figsize=(12.0, 7.2), layout="constrained")
    ax_n, ax_t = fig.subplots(1, 2, sharey=True)
    _normal(ax_n, rep, z_s, sv)
    _shear(ax_t, rep, z_s, sv)
    ax_n.set_ylabel("height above the outlet z [m]")
    for ax in (ax_n, ax_t):
        _transition(ax, rep)
        ax.set_ylim(0.0, rep.silo.height)
        ax.set_xlim(min(0.0, ax.get_xlim()[0]), None)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper right")
    _depth_axis(ax_t, rep)
    k = rep.numbers.shaft_lateral_pressure_ratio
    fig.suptitle(f"Wall stresses of the filled silo {rep.data.case.name} ({_status(rep)}); "
                 f"ρ$_b$ = {rep.rho_b:.4g} kg/m³; lateral ratio "
                 + (f"{k:.3f}" if k is not None else "n/a") + f", λ = {_lam(rep):.3f}",
                 fontsize=11)
    return fig


def _vertical_stress(rep: Report) -> Figure:
    b = rep.bands
    fig = Figure(figsize=(8.6, 7.2), layout="constrained")
    ax = fig.subplots()
    sig, z_b, _n = _finite(b.vertical_stress_Pa * _KPA, b.height_m)
    ax.plot(sig, z_b, "o-", color=_SIM, ms=3.5, lw=1.2, label="simulation, section mean of "
            "-σ$_{zz}$")
    pre, z_p, _m = _finite(b.pressure_Pa * _KPA, b.height_m)
    ax.plot(pre, z_p, ":", color=_SIM, lw=1.0, label="simulation, section mean of p")
    d_s = np.linspace(0.0, rep.numbers.shaft_height_m, 200)
    z_s = rep.silo.height - d_s
    sv = rep.model_janssen(d_s)
    if sv is not None:
        ax.plot(sv * _KPA, z_s, color=_MODEL, lw=1.6, label=f"Janssen, K = λ = {_lam(rep):.3g}")
    en = rep.en1991_loads(d_s)
    if en is not None:
        ax.plot(en.p_vf * _KPA, z_s, "--", color=_FILL, lw=1.4,
                label=f"EN 1991-4 filling p$_{{vf}}$ ({_en_label(rep, 'vertical')})")
    ax.plot(rep.rho_b * GRAVITY * d_s * _KPA, z_s, color="0.6", lw=1.0, ls=(0, (1, 2)),
            label="ρ$_b$ g × depth (no wall support)")
    _transition(ax, rep)
    ax.set_ylim(0.0, rep.silo.height)
    top = max([float(sig.max()) if sig.size else 0.0,
               *([float(np.max(sv)) * _KPA] if sv is not None else [])])
    ax.set_xlim(min(0.0, float(sig.min()) * 1.05) if sig.size else 0.0, 1.2 * top or 1.0)
    ax.set_xlabel("section-mean vertical stress [kPa]")
    ax.set_ylabel("height above the outlet z [m]")
    _depth_axis(ax, rep)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
    ax.set_title(f"Section-mean vertical stress of the filled silo {rep.data.case.name}\n"
                 f"({_status(rep)})", fontsize=10)
    return fig


def _residuals(rep: Report) -> Figure:
    fig = Figure(figsize=(9.0, 5.0), layout="constrained")
    ax = fig.subplots()
    res = rep.residuals
    if res is None or not len(res.time):
        ax.text(0.5, 0.5, "no residual history found", ha="center", va="center",
                transform=ax.transAxes)
        return fig
    for name, colour, what in (("equilibrium", "C3", "force imbalance over the weight"),
                               ("plastic", "C0", "change of the plastic strain")):
        values = res.initial.get(name)
        if values is None:
            continue
        good = np.isfinite(values) & (values > 0)
        ax.plot(res.time[good], values[good], color=colour, lw=1.2, label=f"{name} ({what})")
    tol = rep.data.run.get("tolerance") or rep.data.value("solver", "tolerance")
    if tol:
        ax.axhline(float(tol), color="k", lw=0.9, ls=":", label=f"tolerance {float(tol):g}")
    ax.set_yscale("log")
    ax.set_xlabel("iteration")
    ax.set_ylabel("residual")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8, loc="upper right")
    ax.set_title(f"bulkStressFoam's residuals, {rep.data.case.name} ({_status(rep)}); the "
                 "jumps are its stiffness sweeps", fontsize=10)
    return fig


def filling_figures(rep: Report) -> dict[str, Figure]:
    """The filling report's plots by file name."""
    makers = (_wall_stress, _vertical_stress, _residuals)
    return {name: make(rep) for name, make in zip(FILLING_PLOTS, makers, strict=True)}


def plot_filling(rep: Report, out_dir: str | Path) -> list[Path]:
    """Draw the filling report's plots into ``out_dir``; their paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    return [save_figure(fig, out / name, dpi=_DPI) for name, fig in filling_figures(rep).items()]
