"""``section.png``: the silo's section with its vertical stress and its flow.

The case is a wedge (or a one-cell slab) of the silo; pyvista cuts it at its middle plane
and the half section is mirrored about the axis, so that the picture looks like the silo.
Two panels share the silo's scale in m (radius across, height z above the outlet up):

- the cells' vertical stress sigma_zz in kPa as they are (no smoothing), with round ticks;
- the speed |U| on a linear scale that ends at the shaft's largest speed, so that the
  plug and the shear zone at the wall show (faster cells in the hopper get the top
  colour, the colour bar's arrow), with the streamlines of the flow; the stagnant zone
  (cells at no more than 1 % of their section's mean velocity,
  :mod:`foam_bulk.post.flow_pattern`) hatched, the wall faces that do not slide drawn
  thick in cyan.

Cells whose values are NaN or Inf are drawn grey and counted in the panel's title. The
drawing is matplotlib's (Agg): it needs no display and no OpenGL.
"""

from __future__ import annotations

import math
import textwrap
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib import colormaps
from matplotlib.axes import Axes
from matplotlib.collections import PolyCollection
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from matplotlib.path import Path as PolyPath
from matplotlib.ticker import FuncFormatter, MaxNLocator
from matplotlib.tri import LinearTriInterpolator, Triangulation
from numpy.typing import NDArray

from foam_bulk._util import save_figure
from foam_bulk.errors import ReportError
from foam_bulk.post.flow_pattern import SLIDE_FRACTION
from foam_bulk.post.report import Report

__all__ = ["RENDER_NAME", "render_section"]

RENDER_NAME = "section.png"
_NAN_GREY = "0.6"
_DPI = 130
_ALPHA = "alpha.powder"  # interFoam's powder fraction (case.two_phase.PHASE)

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Section:
    """The mirrored middle-plane section: one polygon per cut cell, both halves."""

    polygons: list[Array]  # (n, 2) vertices in (x, z) [m]
    centres: Array  # (m, 2) [m]
    sigma_kPa: Array
    speed_m_s: Array
    u_x: Array  # m/s, in the section (mirrored: the sign of x flipped)
    u_z: Array
    speed_ratio: Array  # the speed over the section's mean velocity (NaN: unknown)
    #: the powder's volume fraction (interFoam), None for one phase
    alpha: Array | None = None


def _cut(rep: Report) -> Any:
    grid = rep.data.internal
    pts = np.asarray(grid.points)
    y_mid = float((pts[:, 1].max() + pts[:, 1].min()) / 2)
    half = grid.slice(normal=(0.0, 1.0, 0.0), origin=(0.0, y_mid, 0.0))
    if half.n_cells == 0:
        msg = f"{rep.data.case}: the mid-plane cut of the mesh is empty"
        raise ReportError(msg)
    return half


def section(rep: Report) -> Section:
    """The cut of the mesh at its middle plane, mirrored about the axis."""
    half = _cut(rep)
    pts = np.asarray(half.points, dtype=float)[:, [0, 2]]
    faces = np.asarray(half.faces)
    polygons, i = [], 0
    while i < len(faces):
        n = int(faces[i])
        polygons.append(pts[faces[i + 1: i + 1 + n]])
        i += n + 1
    sigma = np.asarray(half.cell_data["sigma_zz_Pa"], dtype=float) * 1e-3
    u = np.asarray(half.cell_data["U"], dtype=float)
    speed = np.asarray(half.cell_data["U_magnitude_m_s"], dtype=float)
    ratio = (np.asarray(half.cell_data["speed_ratio"], dtype=float)
             if "speed_ratio" in half.cell_data else np.full(len(speed), np.nan))
    centres = np.array([p.mean(axis=0) for p in polygons])
    alpha = (np.asarray(half.cell_data[_ALPHA], dtype=float)
             if _ALPHA in half.cell_data.keys() else None)
    mirrored = [p * np.array([-1.0, 1.0]) for p in polygons]
    return Section(
        polygons=polygons + mirrored,
        centres=np.vstack([centres, centres * np.array([-1.0, 1.0])]),
        sigma_kPa=np.concatenate([sigma, sigma]),
        speed_m_s=np.concatenate([speed, speed]),
        u_x=np.concatenate([u[:, 0], -u[:, 0]]),
        u_z=np.concatenate([u[:, 2], u[:, 2]]),
        speed_ratio=np.concatenate([ratio, ratio]),
        alpha=None if alpha is None else np.concatenate([alpha, alpha]),
    )


def _free_surface(ax: Axes, sec: Section) -> None:
    """The powder's free surface, alpha = 0.5 between the cell centres (interFoam)."""
    if sec.alpha is None:
        return
    ok = np.isfinite(sec.alpha)
    if ok.sum() < 3 or sec.alpha[ok].min() >= 0.5 or sec.alpha[ok].max() <= 0.5:
        return
    tri = Triangulation(sec.centres[ok, 0], sec.centres[ok, 1])
    ax.tricontour(tri, sec.alpha[ok], levels=[0.5], colors="w", linewidths=1.4,
                  linestyles="--")


def _outline(rep: Report) -> Array:
    """The silo's wall, both halves, as one closed polygon in (x, z) [m]."""
    s = rep.silo
    r, r_o, h = s.radius, s.outlet_radius, s.height
    z_t = s.hopper_height if not s.flat_bottom else 0.0
    right = [(r_o, 0.0), (r, 0.0), (r, h)] if s.flat_bottom else [(r_o, 0.0), (r, z_t), (r, h)]
    left = [(-x, z) for x, z in reversed(right)]
    return np.array([*right, *left, right[0]])


def _nice_top(value: float) -> float:
    """The smallest of 1, 1.2, 1.5, 2, 2.5, 3, 4, 5, 6, 8, 10 times a power of ten >= value."""
    if not (math.isfinite(value) and value > 0):
        return 1.0
    power = 10.0 ** math.floor(math.log10(value))
    for step in (1.0, 1.2, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0):
        if step * power >= value * (1 - 1e-9):
            return step * power
    return 10.0 * power


def _cells(ax: Axes, sec: Section, values: Array, norm: Normalize, cmap: str) -> int:
    """Fill the section's polygons by value (non-finite: grey); how many are grey."""
    ok = np.isfinite(values)
    colours = colormaps[cmap](norm(np.where(ok, values, norm.vmin or 0.0)))
    colours[~ok] = (0.6, 0.6, 0.6, 1.0)
    ax.add_collection(PolyCollection(sec.polygons, facecolors=colours, edgecolors="none",
                                     antialiased=False))
    return int((~ok).sum() // 2)  # each cell is drawn twice (mirrored)


def _frame(ax: Axes, rep: Report) -> None:
    """The wall, the transition, the axis; both scales in m."""
    wall = _outline(rep)
    ax.plot(wall[:, 0], wall[:, 1], color="k", lw=2.2, solid_joinstyle="miter")
    z_t = rep.transition_height_m
    if z_t > 0:
        ax.plot([-rep.silo.radius, rep.silo.radius], [z_t, z_t], color="k", lw=0.8, ls=":")
    ax.axvline(0.0, color="0.25", lw=0.6, ls=(0, (6, 4)))
    pad = 0.06 * rep.silo.radius
    ax.set_xlim(-rep.silo.radius - pad, rep.silo.radius + pad)
    ax.set_ylim(-0.01 * rep.silo.height, rep.silo.height * 1.01)
    ax.set_aspect("equal")
    ax.xaxis.set_major_locator(MaxNLocator(4, symmetric=True, steps=[1, 2, 2.5, 5, 10]))
    ax.xaxis.set_major_formatter(FuncFormatter(lambda x, _pos: f"{abs(x):g}"))
    ax.yaxis.set_major_locator(MaxNLocator(10, steps=[1, 2, 2.5, 5, 10]))
    ax.set_xlabel("distance from the axis r [m]" if rep.silo.shape == "axisymmetric"
                  else "distance from the mid-plane x [m]")
    ax.tick_params(labelsize=10)


def _colour_bar(fig: Figure, ax: Axes, cmap: str, norm: Normalize, label: str,
                extend: str = "neither") -> None:
    from matplotlib.cm import ScalarMappable

    cax = ax.inset_axes((1.05, 0.0, 0.08, 1.0))  # beside the field, as high as the silo
    bar = fig.colorbar(ScalarMappable(norm=norm, cmap=cmap), cax=cax, extend=extend)
    bar.set_label(label, fontsize=11)
    bar.locator = MaxNLocator(8, steps=[1, 2, 2.5, 5, 10])
    bar.update_ticks()
    bar.ax.tick_params(labelsize=10)


def _stress_panel(fig: Figure, ax: Axes, rep: Report, sec: Section) -> None:
    finite = sec.sigma_kPa[np.isfinite(sec.sigma_kPa)]
    lo = min(0.0, float(finite.min())) if finite.size else 0.0
    hi = _nice_top(float(finite.max())) if finite.size else 1.0
    norm = Normalize(lo, hi)
    grey = _cells(ax, sec, sec.sigma_kPa, norm, "viridis")
    _free_surface(ax, sec)
    _frame(ax, rep)
    ax.set_ylabel("height above the outlet z [m]")
    ax.set_title("vertical stress" + _grey_note(grey), fontsize=12)
    _colour_bar(fig, ax, "viridis", norm, "vertical stress σ$_{zz}$ [kPa] (compression > 0)")


def _grey_note(grey: int) -> str:
    return f"\n({grey} cells NaN/Inf: grey)" if grey else ""


def _speed_scale(rep: Report, sec: Section) -> tuple[float, float, str]:
    """The colour scale's top [m/s] (the shaft's largest speed, rounded up), the largest
    speed anywhere, and the unit shown."""
    ok = np.isfinite(sec.speed_m_s)
    shaft = ok & (sec.centres[:, 1] >= rep.transition_height_m)
    peak = float(sec.speed_m_s[ok].max()) if ok.any() else 0.0
    top = float(sec.speed_m_s[shaft].max()) if shaft.any() else peak
    unit = "mm/s" if peak < 0.1 else "m/s"
    scale = 1e3 if unit == "mm/s" else 1.0
    return _nice_top(top * scale) / scale, peak, unit


def _streamlines(ax: Axes, rep: Report, sec: Section) -> None:
    """Streamlines of the section's flow (interpolated between the cell centres)."""
    ok = np.isfinite(sec.u_x) & np.isfinite(sec.u_z)
    if ok.sum() < 3:
        return
    tri = Triangulation(sec.centres[ok, 0], sec.centres[ok, 1])
    r, h = rep.silo.radius, rep.silo.height
    nx = 41
    nz = max(int(nx * h / (2 * r)), 41)
    x, z = np.linspace(-r, r, nx), np.linspace(0.0, h, nz)
    gx, gz = np.meshgrid(x, z)
    inside = PolyPath(_outline(rep)).contains_points(np.column_stack([gx.ravel(), gz.ravel()]))
    ux = np.asarray(LinearTriInterpolator(tri, sec.u_x[ok])(gx, gz).filled(np.nan))
    uz = np.asarray(LinearTriInterpolator(tri, sec.u_z[ok])(gx, gz).filled(np.nan))
    ux[~inside.reshape(gx.shape)] = np.nan
    uz[~inside.reshape(gx.shape)] = np.nan
    if not np.isfinite(ux).any():
        return
    ax.streamplot(x, z, ux, uz, color="0.1", linewidth=0.6, density=(0.6, 1.8),
                  arrowsize=0.8, broken_streamlines=True)


def _stagnant(ax: Axes, rep: Report, sec: Section) -> None:
    """The stagnant zone hatched, and the wall faces that do not slide."""
    still = np.isfinite(sec.speed_ratio) & (sec.speed_ratio <= SLIDE_FRACTION)
    if still.any():
        ax.add_collection(PolyCollection([sec.polygons[i] for i in np.flatnonzero(still)],
                                         facecolors="none", edgecolors="cyan", hatch="///",
                                         linewidths=0.0, zorder=3))
    flow = rep.flow
    if flow is None or not flow.stagnant.any():
        return
    pts = np.asarray(rep.data.wall.points, dtype=float)
    faces = np.asarray(rep.data.wall.faces)
    i = k = 0
    while i < len(faces):
        n = int(faces[i])
        if flow.stagnant[k]:
            p = pts[faces[i + 1: i + 1 + n]]
            rz = np.column_stack([np.hypot(p[:, 0], p[:, 1]), p[:, 2]])
            dist = np.linalg.norm(rz[:, None, :] - rz[None, :, :], axis=2)
            ia, ib = np.unravel_index(int(np.argmax(dist)), dist.shape)
            a, b = rz[ia], rz[ib]
            for sign in (1.0, -1.0):
                ax.plot([sign * a[0], sign * b[0]], [a[1], b[1]], color="cyan", lw=4.5,
                        solid_capstyle="butt", zorder=6)
        i += n + 1
        k += 1


def _stagnant_note(rep: Report, sec: Section) -> str:
    """What the speed panel marks: the stagnant cells, the wall at rest."""
    parts = []
    if (np.isfinite(sec.speed_ratio) & (sec.speed_ratio <= SLIDE_FRACTION)).any():
        parts.append("hatched: stagnant")
    if rep.flow is not None and rep.flow.stagnant.any():
        parts.append("cyan: wall at rest")
    return "".join(f"\n({part})" for part in parts)


def _speed_panel(fig: Figure, ax: Axes, rep: Report, sec: Section) -> None:
    top, peak, unit = _speed_scale(rep, sec)
    scale = 1e3 if unit == "mm/s" else 1.0
    norm = Normalize(0.0, top * scale)
    grey = _cells(ax, sec, sec.speed_m_s * scale, norm, "magma")
    _streamlines(ax, rep, sec)
    _stagnant(ax, rep, sec)
    _free_surface(ax, sec)
    _frame(ax, rep)
    over = peak > top * (1 + 1e-9)
    ax.set_title("speed, streamlines" + _stagnant_note(rep, sec) + _grey_note(grey),
                 fontsize=12)
    _colour_bar(fig, ax, "magma", norm, f"speed |U| [{unit}]", extend="max" if over else "neither")


def _status(rep: Report) -> str:
    n = rep.numbers
    if n.diverged_at_iteration is not None:
        return f"DIVERGED at iteration {n.diverged_at_iteration}"
    if n.converged:
        return f"converged in {n.iterations} iterations"
    return f"NOT converged ({n.status})"


def _figure(rep: Report) -> Figure:
    """Two panels of the silo's proportions, about 1300 px high."""
    fig = Figure(figsize=(fig_width(rep), 10.5), layout="constrained")
    n = rep.numbers
    step = "iteration" if rep.data.solver() == "simpleFoam" else "t ="
    when = f"{step} {n.time:g}" + ("" if n.is_last_write else
                                   f" (the run's last: {n.last_written_time:g})")
    fig.suptitle(f"{rep.data.case.name}: mirrored section at {when}\n{_status(rep)}",
                 fontsize=13)
    return fig


def _caption(rep: Report, sec: Section) -> str:
    top_kpa = rep.numbers.max_shaft_vertical_stress_Pa / 1e3
    top, peak, unit = _speed_scale(rep, sec)
    scale = 1e3 if unit == "mm/s" else 1.0
    text = ("Left: each cell's vertical stress" + (
        f"; the shaft's largest section average is {top_kpa:.3g} kPa." if math.isfinite(top_kpa)
        else "."))
    text += f" Right: the speed on a linear scale up to the shaft's {top * scale:g} {unit}"
    if peak > top * (1 + 1e-9):
        text += f"; the hopper is faster, up to {peak * scale:.3g} {unit} (the bar's arrow)"
    return textwrap.fill(text + ".", width=int(9 * fig_width(rep)))


def fig_width(rep: Report) -> float:
    """The figure's width [in]: two panels of the silo's proportions (about 8.6 in high),
    each with its colour bar and labels (about 1.5 in)."""
    s = rep.silo
    panel = 8.6 * (2.0 * s.radius * 1.12) / (s.height * 1.02)
    return 2 * (float(np.clip(panel, 1.0, 5.5)) + 1.55) + 0.5


def render_section(rep: Report, out_dir: str | Path) -> Path:
    """Draw ``section.png`` in ``out_dir``: vertical stress and speed in the mirrored section."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    sec = section(rep)
    fig = _figure(rep)
    ax_s, ax_u = fig.subplots(1, 2, sharey=True)
    with np.errstate(invalid="ignore", over="ignore"):
        _stress_panel(fig, ax_s, rep, sec)
        _speed_panel(fig, ax_u, rep, sec)
        fig.supxlabel(_caption(rep, sec), fontsize=10, ha="left", x=0.02)
    return save_figure(fig, out / RENDER_NAME, dpi=_DPI)
