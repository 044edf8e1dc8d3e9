"""The plots of ``foam-bulk report`` (matplotlib, Agg, no pyplot state).

- ``wall_stress.png``: wall normal and wall shear stress against the height z above the
  outlet, beside the model-consistent Janssen curves (K = 1, the case's wall law) and
  EN 1991-4's filling and discharge loads of the shaft;
- ``vertical_stress.png``: the section-averaged vertical stress against the same height z
  (the depth below the fill on the right-hand axis), with the same references, the
  hydrostatic line rho_b g depth (Janssen's limit near the top) and the limits deep down;
- ``residuals.png``: the initial residuals of the run, the tolerance, the judged fields.

Only finite values are drawn (a diverged run's NaN and Inf are left out, and the title
says how many).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from numpy.typing import ArrayLike, NDArray

from foam_bulk._util import save_figure
from foam_bulk.model.janssen import GRAVITY
from foam_bulk.post.plots_hopper import bottom_panel, hopper_normal, hopper_panel, hopper_shear
from foam_bulk.post.report import SWITCH_ZONE_DIAMETERS, Report

__all__ = ["PLOT_NAMES", "figures", "plot_report"]

PLOT_NAMES = ("wall_stress.png", "vertical_stress.png", "residuals.png")
_KPA = 1e-3
_DPI = 120
_SIM = "C0"
_MODEL = "0.1"
_FILL = "C1"
_DISCH = "C3"
_JUDGED = ("p", "Ux", "Uz")
_HEIGHT = "height above the outlet z [m]"

Array = NDArray[np.float64]


def _status(rep: Report) -> str:
    n = rep.numbers
    at = "" if n.is_last_write else f", the write at {n.time:g}"
    if n.diverged_at_iteration is not None:
        return f"DIVERGED at iteration {n.diverged_at_iteration}{at}"
    if n.converged:
        return f"converged, {n.iterations} iterations"
    return f"NOT converged ({n.status}, {n.iterations} iterations{at})"


def _finite(x: Array, y: Array) -> tuple[Array, Array, int]:
    """The points where both are finite, and how many were left out."""
    ok = np.isfinite(x) & np.isfinite(y)
    return x[ok], y[ok], int((~ok).sum())


def _left_out(count: int, what: str) -> str:
    return f" ({count} {what} with NaN or Inf not drawn)" if count else ""


def _ok(x: float | None) -> bool:
    return x is not None and math.isfinite(x)


def _transition(ax: Axes, rep: Report) -> None:
    z_t = rep.transition_height_m
    if z_t <= 0:
        return
    ax.axhspan(0.0, z_t, color="0.5", alpha=0.08, lw=0)
    ax.axhline(z_t, color="0.45", lw=0.9, ls=":")
    ax.text(0.99, z_t, "shaft-hopper transition ", transform=ax.get_yaxis_transform(),
            ha="right", va="bottom", fontsize=8, color="0.35")
    ax.text(0.99, z_t / 2, "hopper ", transform=ax.get_yaxis_transform(), ha="right",
            va="center", fontsize=8, color="0.45", style="italic")


def _depth_axis(ax: Axes, rep: Report) -> None:
    """The depth below the fill on the right-hand axis (height z on the left)."""
    h = rep.silo.height

    def flip(z: ArrayLike) -> Array:
        return h - np.asarray(z, dtype=float)

    right = ax.secondary_yaxis("right", functions=(flip, flip))
    right.set_ylabel("depth below the fill [m]")


def _wall_normal(ax: Axes, rep: Report, z_s: Array, mj: Array | None) -> int:
    wf, n = rep.wall_faces, rep.numbers
    x, z, dropped = _finite(wf.normal_stress_Pa * _KPA, wf.height_m)
    ax.plot(x, z, "o-", color=_SIM, ms=3.5, lw=1.2, label="simulation, wall faces")
    if mj is not None:
        ax.plot(mj * _KPA, z_s, color=_MODEL, lw=1.6,
                label="Janssen, model-consistent (K = 1, the wall law at right)")
    en = rep.en1991_loads(rep.silo.height - z_s)
    if en is not None and rep.en_params is not None:
        c = rep.en_params.load_cases()["wall_normal"]
        ax.plot(en.p_hf * _KPA, z_s, "--", color=_FILL, lw=1.4,
                label=f"EN 1991-4 filling p$_{{hf}}$ (K = {c.K:.3g}, μ = {c.mu:.3g})")
        ax.plot(en.p_he * _KPA, z_s, "-.", color=_DISCH, lw=1.4,
                label="EN 1991-4 discharge p$_{he}$ = 1.15 p$_{hf}$")
    zp, sp = n.switch_stress_peak_height_m, n.switch_stress_peak_Pa
    if not rep.silo.flat_bottom and _ok(zp) and _ok(sp):
        ax.plot([sp * _KPA], [zp], "v", color="C3", mec="k", ms=9, zorder=5,
                label=f"switch-stress peak {sp * _KPA:.3g} kPa at z = {zp:.2f} m")
    band = n.switch_band_mean_normal_stress_Pa
    if band is not None and math.isfinite(band):
        half = SWITCH_ZONE_DIAMETERS * rep.silo.diameter
        z_t = rep.transition_height_m
        ax.plot([band * _KPA] * 2, [z_t - half, z_t + half], color="C3", lw=3, alpha=0.6,
                label=f"switch band mean {band * _KPA:.3g} kPa (the load to design with)")
    ax.set_xlabel("wall normal stress σ$_n$ [kPa]")
    ax.set_title("normal stress on the wall" + _left_out(dropped, "faces"), fontsize=10)
    return dropped


def _wall_shear(ax: Axes, rep: Report, z_s: Array, mj: Array | None) -> int:
    wf = rep.wall_faces
    x, z, dropped = _finite(wf.shear_stress_Pa * _KPA, wf.height_m)
    ax.plot(x, z, "o-", color=_SIM, ms=3.5, lw=1.2, label="simulation, wall faces")
    if mj is not None and rep.janssen_wall is not None:
        w = rep.janssen_wall
        ax.plot((w.cohesion + w.slope * mj) * _KPA, z_s, color=_MODEL, lw=1.6,
                label=f"Janssen, model-consistent τ$_w$ = {w.cohesion:.0f} Pa + "
                      f"{w.slope:.3f} σ")
    en = rep.en1991_loads(rep.silo.height - z_s)
    if en is not None and rep.en_params is not None:
        c = rep.en_params.load_cases()["wall_friction"]
        ax.plot(en.p_wf * _KPA, z_s, "--", color=_FILL, lw=1.4,
                label=f"EN 1991-4 filling p$_{{wf}}$ (K = {c.K:.3g}, μ = {c.mu:.3g})")
        ax.plot(en.p_we * _KPA, z_s, "-.", color=_DISCH, lw=1.4,
                label="EN 1991-4 discharge p$_{we}$ = 1.10 p$_{wf}$")
    ax.set_xlabel("wall shear stress τ$_w$ [kPa] (> 0: the solid drags the wall down)")
    ax.set_title("shear stress on the wall" + _left_out(dropped, "faces"), fontsize=10)
    return dropped


def _wall_stress(rep: Report) -> Figure:
    z_s = np.linspace(rep.transition_height_m, rep.silo.height, 200)
    mj = rep.model_janssen(rep.silo.height - z_s)
    flat = rep.silo.flat_bottom
    fig = Figure(figsize=(17.0, 7.2), layout="constrained")
    axes = fig.subplots(1, 3, width_ratios=[1, 1, 0.8])
    ax_n, ax_t = axes[0], axes[1]
    ax_t.sharey(ax_n)
    ax_t.tick_params(labelleft=False)
    _wall_normal(ax_n, rep, z_s, mj)
    _wall_shear(ax_t, rep, z_s, mj)
    hopper_normal(ax_n, rep)
    hopper_shear(ax_t, rep)
    if flat and len(rep.bottom_faces.radius_m):
        bottom_panel(axes[2], rep)
    elif not flat:
        hopper_panel(axes[2], rep)
    else:
        axes[2].set_axis_off()
    ax_n.set_ylabel(_HEIGHT if not rep.silo.flat_bottom else "height above the bottom z [m]")
    for ax in (ax_n, ax_t):
        _transition(ax, rep)
        ax.set_ylim(0.0, rep.silo.height)
        ax.set_xlim(min(0.0, ax.get_xlim()[0]), None)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper right")
    _depth_axis(ax_t, rep)
    en_txt = ""
    if rep.en_params is not None:
        name = rep.en_params.material or "no Annex E solid named"
        en_txt = f"; EN 1991-4: {name}, wall {rep.en_params.wall_class}"
    fig.suptitle(f"Wall stresses of {rep.data.case.name} ({_status(rep)}); "
                 f"ρ$_b$ = {rep.rho_b:.4g} kg/m³{en_txt}", fontsize=11)
    return fig


def _references(ax: Axes, rep: Report, d_s: Array) -> list[float]:
    """Janssen, EN 1991-4 and the hydrostatic line against height; their largest values."""
    z_s = rep.silo.height - d_s
    mj, en = rep.model_janssen(d_s), rep.en1991_loads(d_s)
    tops = []
    if mj is not None:
        ax.plot(mj * _KPA, z_s, color=_MODEL, lw=1.6, label="Janssen, model-consistent (K = 1)")
        tops.append(float(np.max(mj)))
        jm = rep.numbers.janssen_model_consistent
        asym = jm.asymptote_Pa if jm is not None else None
        if asym is not None and math.isfinite(asym):
            ax.axvline(asym * _KPA, color=_MODEL, lw=0.8, ls=(0, (4, 4)),
                       label=f"its limit deep down (ρ$_b$ g A/U − c$_w$)/k = {asym * _KPA:.3g} kPa")
    if en is not None and rep.en_params is not None:
        c = rep.en_params.load_cases()["vertical"]
        ax.plot(en.p_vf * _KPA, z_s, "--", color=_FILL, lw=1.4,
                label=f"EN 1991-4 filling p$_{{vf}}$ (K = {c.K:.3g}, μ = {c.mu:.3g})")
        tops.append(float(np.max(en.p_vf)))
        lim = rep.rho_b * GRAVITY * rep.silo.hydraulic_ratio / (c.K * c.mu)
        ax.axvline(lim * _KPA, color=_FILL, lw=0.8, ls=(0, (4, 4)),
                   label=f"its limit γ A/(U K μ) = {lim * _KPA:.3g} kPa")
    ax.plot(rep.rho_b * GRAVITY * d_s * _KPA, z_s, color="0.6", lw=1.0, ls=(0, (1, 2)),
            label="ρ$_b$ g × depth (no wall support; Janssen near the top)")
    return tops


def _largest_marks(ax: Axes, rep: Report) -> None:
    n = rep.numbers
    top, z_top_v = n.max_shaft_vertical_stress_Pa, n.max_shaft_vertical_stress_height_m
    if _ok(top) and _ok(z_top_v):
        ax.plot([top * _KPA], [z_top_v], "D", color="C3", mec="k", ms=8, zorder=5,
                label=f"largest in the shaft {top * _KPA:.3g} kPa at z = {z_top_v:.2f} m")
    above = n.max_shaft_vertical_stress_above_switch_Pa
    z_above = n.max_shaft_vertical_stress_above_switch_height_m
    if above is not None and z_above is not None and _ok(above) and _ok(z_above) \
            and rep.transition_height_m > 0:
        z_t, z_top = rep.switch_zone_m
        ax.axhspan(z_t, z_top, color="C3", alpha=0.07, lw=0,
                   label=f"switch zone ({'rounding + ' if rep.silo.transition_radius > 0 else ''}"
                         f"{SWITCH_ZONE_DIAMETERS:g} D)")
        ax.plot([above * _KPA], [z_above], "o", color="C3", mfc="none", ms=8, zorder=5,
                label=f"largest above it {above * _KPA:.3g} kPa")


def _vertical_stress(rep: Report) -> Figure:
    b = rep.bands
    fig = Figure(figsize=(8.6, 7.2), layout="constrained")
    ax = fig.subplots()
    sig, z_b, dropped = _finite(b.vertical_stress_Pa * _KPA, b.height_m)
    ax.plot(sig, z_b, "o-", color=_SIM, ms=3.5, lw=1.2,
            label="simulation, section average of σ$_{zz}$")
    pre, z_p, _n = _finite(b.pressure_Pa * _KPA, b.height_m)
    ax.plot(pre, z_p, ":", color=_SIM, lw=1.0, label="simulation, section average of ρ$_b$ p")
    tops = _references(ax, rep, np.linspace(0.0, rep.numbers.shaft_height_m, 200))
    _largest_marks(ax, rep)
    _transition(ax, rep)
    ax.set_ylim(0.0, rep.silo.height)
    sim_top = float(sig.max()) / _KPA if sig.size else 0.0
    right = max([sim_top, *tops, 1.0])  # Pa
    left = min(0.0, float(sig.min()) * 1.05) if sig.size else 0.0  # kPa
    ax.set_xlim(left, right * _KPA * 1.15)
    ax.set_xlabel("section-averaged vertical stress [kPa]")
    ax.set_ylabel(_HEIGHT)
    _depth_axis(ax, rep)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
    ratio = rep.numbers.ratio_to_janssen
    r_txt = f", {ratio:.3f} × Janssen" if _ok(ratio) else ""
    ax.set_title(f"Section-averaged vertical stress of {rep.data.case.name}{r_txt}\n"
                 f"({_status(rep)}){_left_out(dropped, 'cell layers')}", fontsize=10)
    return fig


def _residuals(rep: Report) -> Figure:
    fig = Figure(figsize=(9.0, 5.0), layout="constrained")
    ax = fig.subplots()
    res = rep.residuals
    tol = rep.data.run.get("tolerance") or rep.data.value("solver", "tolerance")
    if res is None or not len(res.time):
        ax.text(0.5, 0.5, "no residual history found", ha="center", va="center",
                transform=ax.transAxes)
        return fig
    cols = {"p": "C3", "Ux": "C0", "Uz": "C2", "Uy": "0.6"}
    names = [k for k in _JUDGED if k in res.initial] + sorted(
        k for k in res.initial if k not in _JUDGED)
    for name in names:
        values = res.initial[name]
        good = np.isfinite(values) & (values > 0)
        if not good.any():
            continue
        judged = name in _JUDGED
        ax.plot(res.time[good], values[good], color=cols.get(name, None), lw=1.3 if judged
                else 0.9, ls="-" if judged else "--",
                label=name + ("" if judged else " (wedge's out-of-plane: not judged)"))
    if tol:
        ax.axhline(float(tol), color="k", lw=0.9, ls=":", label=f"tolerance {float(tol):g}")
    ax.set_yscale("log")
    ax.set_xlabel("iteration" if rep.data.solver() == "simpleFoam" else "time [s]")
    ax.set_ylabel("initial residual")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8, loc="upper right")
    ax.set_title(f"Residuals of {rep.data.case.name} ({_status(rep)}; from {res.source})",
                 fontsize=10)
    return fig


def figures(rep: Report) -> dict[str, Figure]:
    """The report's plots by file name."""
    makers = (_wall_stress, _vertical_stress, _residuals)
    return {name: make(rep) for name, make in zip(PLOT_NAMES, makers, strict=True)}


def plot_report(rep: Report, out_dir: str | Path) -> list[Path]:
    """Draw the report's plots into ``out_dir`` (created if needed); their paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    return [save_figure(fig, out / name, dpi=_DPI) for name, fig in figures(rep).items()]
