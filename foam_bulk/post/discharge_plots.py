"""A gravity discharge's pictures: its histories, the fill at several times, an animation.

- ``discharge_history.png``: the mass flow rate through the outlet against time, its
  steady part and mean, Beverloo's rate; below it the fill level;
- ``discharge_fill.png``: the powder (alpha.powder) in the mirrored section at up to
  :data:`PANELS` written times, the stagnant powder grey: the flow pattern over time
  (a cell is stagnant where its speed is at most SLIDE_FRACTION of the shaft's mean
  downward velocity at that time, W(t)/(rho_b A), the flow pattern's criterion of
  :mod:`foam_bulk.post.flow_pattern`);
- ``discharge.gif``: every written time as a frame (matplotlib's Pillow writer, off screen).

The section is drawn from the cells' extent in the x-z plane (the wedge's cells as their
radial and vertical extent), mirrored about the axis; alpha of each write is read with
foamlib (:func:`foam_bulk.post.foam_fields.cell_values`, OpenFOAM's cell order).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.animation import PillowWriter
from matplotlib.axes import Axes
from matplotlib.collections import PolyCollection
from matplotlib.figure import Figure
from numpy.typing import NDArray

from foam_bulk._util import replace_atomically, save_figure
from foam_bulk.post.flow_pattern import SLIDE_FRACTION
from foam_bulk.post.foam_fields import cell_values
from foam_bulk.post.gravity_discharge import cell_extents
from foam_bulk.post.numbers import ReportNumbers
from foam_bulk.post.times import written_times

__all__ = ["PANELS", "discharge_pictures"]

Array = NDArray[np.float64]
#: the most fill pictures side by side
PANELS = 6
_DPI = 120
_ALPHA = "alpha.powder"


def _history_figure(n: ReportNumbers, name: str) -> Figure:
    rate = np.asarray(n.mass_flow_rate_history or [], dtype=float).reshape(-1, 2)
    level = np.asarray(n.fill_level_history or [], dtype=float).reshape(-1, 2)
    fig = Figure(figsize=(7.5, 6.0))
    top, bottom = fig.subplots(2, 1, sharex=True)
    top.plot(rate[:, 0], rate[:, 1], "o-", ms=3, color="tab:blue", label="simulated (bins)")
    if n.mass_flow_rate_steady_s is not None and n.mass_flow_rate_kg_s is not None:
        t0, t1 = n.mass_flow_rate_steady_s
        top.axvspan(t0, t1, color="tab:blue", alpha=0.08, label="steady part")
        top.hlines(n.mass_flow_rate_kg_s, t0, t1, colors="tab:blue", linestyles="--",
                   label=f"steady mean {n.mass_flow_rate_kg_s:.4g} kg/s")
    if n.beverloo_mass_flow_rate_kg_s is not None:
        top.axhline(n.beverloo_mass_flow_rate_kg_s, color="tab:red", ls=":",
                    label=f"Beverloo {n.beverloo_mass_flow_rate_kg_s:.4g} kg/s")
    hopper = n.beverloo.hopper_mass_flow_rate_kg_s
    if hopper is not None and (n.beverloo.hopper_factor or 1.0) > 1.0:
        top.axhline(hopper, color="tab:red", ls="-.",
                    label=f"times Rose and Tanaka's hopper factor "
                          f"{n.beverloo.hopper_factor:.3g}: {hopper:.4g} kg/s")
    verdict = "" if n.discharge_steady else " (not steady)"
    top.set(ylabel="mass flow rate [kg/s]", title=f"Gravity discharge: {name}{verdict}")
    top.set_ylim(bottom=0)
    top.grid(alpha=0.3)
    top.legend(fontsize=8, loc="lower right")
    bottom.plot(level[:, 0], level[:, 1], "-", color="tab:brown")
    share = n.mass_discharged_fraction
    bottom.set(xlabel="time t [s]", ylabel="fill level [m]",
               title="fill level (the powder's volume as a flat surface's height)"
               + (f"; {100 * share:.1f} % discharged" if share is not None else ""))
    bottom.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def _section(grid: Any) -> Array:
    """The cells as quads of their x-z extent, then mirrored about the axis."""
    a, b, c, d = cell_extents(grid)
    quads = np.stack([np.column_stack(p) for p in ((a, c), (b, c), (b, d), (a, d))], axis=1)
    return np.concatenate([quads, quads * np.array([-1.0, 1.0])])


@dataclass(frozen=True)
class _Frame:
    t: float
    alpha: Array
    stagnant: Array  # bool per cell: powder that does not move


def _frame(ax: Axes, quads: Array, f: _Frame) -> None:
    values = np.concatenate([f.alpha, f.alpha])
    coll = PolyCollection(list(quads), array=values, cmap="YlOrBr", edgecolors="none")
    coll.set_clim(0.0, 1.0)
    ax.add_collection(coll)
    still = np.concatenate([f.stagnant, f.stagnant])
    if still.any():
        ax.add_collection(PolyCollection(list(quads[still]), facecolors="0.55",
                                         edgecolors="none", alpha=0.85))
    ax.autoscale_view()
    ax.set_aspect("equal")
    ax.set_title(f"t = {f.t:.3g} s", fontsize=9)
    ax.set_xticks([])
    ax.tick_params(labelsize=7)


def _frames(n: ReportNumbers, case: Path, grid: Any) -> list[_Frame]:
    """The start and every write: alpha of the cells and their stagnant powder."""
    cells = int(grid.n_cells)
    rate = np.asarray(n.mass_flow_rate_history or [[0.0, 0.0]], dtype=float).reshape(-1, 2)
    radius = float(np.max(np.asarray(grid.points[:, 0], dtype=float)))
    area = np.pi * radius**2 if n.mass_flow_rate_kg_m_s is None else 2 * radius
    frames = []
    for t, name in [(0.0, "0"), *written_times(case)]:
        if not (case / name / _ALPHA).is_file():
            continue
        alpha = cell_values(case, name, _ALPHA, cells)
        still = np.zeros(cells, dtype=bool)
        if t > 0 and (case / name / "U").is_file():
            speed = np.linalg.norm(cell_values(case, name, "U", cells).reshape(cells, -1), axis=1)
            mean = float(np.interp(t, rate[:, 0], rate[:, 1])) / (n.bulk_density_kg_m3 * area)
            still = (alpha > 0.5) & (speed <= SLIDE_FRACTION * mean)
        frames.append(_Frame(t, alpha, still))
    return frames


def _fill_figure(frames: list[_Frame], quads: Array) -> Figure:
    pick = np.unique(np.linspace(0, len(frames) - 1, min(PANELS, len(frames))).round()).astype(int)
    width, height = np.ptp(quads[..., 0]), np.ptp(quads[..., 1])
    panel = float(np.clip(1.9 * height / max(width, 1e-12), 1.0, 6.0))  # in, as the section
    fig = Figure(figsize=(1.9 * len(pick) + 0.8, panel + 1.2))
    axes = np.atleast_1d(fig.subplots(1, len(pick), sharey=True))
    for ax, i in zip(axes, pick, strict=True):
        _frame(ax, quads, frames[i])
    axes[0].set_ylabel("z [m]")
    fig.suptitle("powder (alpha.powder, 1 = powder, 0 = air) in the mirrored section; grey: "
                 f"stagnant (speed <= {SLIDE_FRACTION:g} of the shaft's mean)", fontsize=10)
    fig.tight_layout()
    return fig


def _animation(frames: list[_Frame], quads: Array, path: Path) -> Path:
    fig = Figure(figsize=(3.2, 4.6))
    ax = fig.subplots()
    writer = PillowWriter(fps=4)

    def write(tmp: str) -> None:
        with writer.saving(fig, tmp, dpi=80):
            for f in frames:
                ax.clear()
                _frame(ax, quads, f)
                writer.grab_frame()

    replace_atomically(path, write, ".gif")
    return path


def discharge_pictures(n: ReportNumbers, case: Path, grid: Any, out: Path) -> list[Path]:
    """The gravity discharge's pictures in ``out`` ([] for any other report)."""
    if n.mass_flow_rate_history is None:
        return []
    images = [save_figure(_history_figure(n, case.name), out / "discharge_history.png",
                          dpi=_DPI)]
    frames = _frames(n, case, grid)
    if frames:
        quads = _section(grid)
        images.append(save_figure(_fill_figure(frames, quads), out / "discharge_fill.png",
                                  dpi=_DPI))
        images.append(_animation(frames, quads, out / "discharge.gif"))
    return images
