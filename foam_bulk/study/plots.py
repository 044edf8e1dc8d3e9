"""The pictures of ``foam-bulk study`` (matplotlib, Agg, no pyplot state).

- ``pareto.png``: wall time against the error of each case (log-log), marker by mesh,
  colour by nuMax, hollow when not eligible (not converged or not flowing), the Pareto
  front and the cheapest case within 1, 2 and 5 % ringed; with a scene axis (e.g. the
  hopper half-angle) each case is labelled with its value, the cases of the cheapest
  setting are ringed, and a second panel draws the quantity against that axis (a line
  per setting and value of the other scene axes; funnel flow by the velocity field
  crossed, Jenike's mass-flow limit dashed when the axis is the hopper half-angle);
- ``stability.png``: one panel per axis of the stability sweep (phi_i, cohesion, nuMax,
  hopper half-angle, outlet diameter): the share of the volume that flows plastically,
  coloured by the run's class, Jenike's verdict on top, his critical outlet and mass-flow
  limit as lines; and a panel with Jenike's construction (flow function and 1/ff).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib import colormaps
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

from foam_bulk._util import save_figure
from foam_bulk.model.arching import ArchingResult

__all__ = ["CLASS_STYLE", "pareto_plot", "stability_map"]

_DPI = 120
#: colour and marker of each class of run
CLASS_STYLE: dict[str, tuple[str, str]] = {
    "converged": ("#2ca02c", "o"),
    "converged-mesh-sensitive": ("#ff7f0e", "o"),
    "did-not-flow": ("#1f77b4", "s"),
    "not-converged": ("#9467bd", "^"),
    "diverged": ("#d62728", "X"),
    "refused": ("#7f7f7f", "P"),
}
_MESH_MARKER = {"coarse": "o", "medium": "s", "fine": "D"}
_MESH_LINE = {"coarse": ":", "medium": "--", "fine": "-"}


def _g(x: Any) -> str:
    """1000 as 1e3, 0.3 as 0.3 (the study's case names write numbers so)."""
    if isinstance(x, float) and x != 0.0 and not 1e-3 <= abs(x) < 1e3:
        mant, exp = f"{x:.6e}".split("e")
        return f"{float(mant):g}e{int(exp)}"
    return f"{x:g}" if isinstance(x, int | float) else str(x)


class _Style:
    """Marker by mesh, colour by nuMax, hollow when not eligible; errors drawn in %."""

    def __init__(self, pts: Sequence[tuple[Any, float, float]], analysis: Any) -> None:
        self.nus = sorted({r.spec.get("model.nu_max") for r, _, _ in pts
                           if r.spec.get("model.nu_max") is not None})
        cmap = colormaps["viridis"]
        self.colour = {v: cmap(0.1 + 0.8 * i / max(len(self.nus) - 1, 1))
                       for i, v in enumerate(self.nus)}
        positive = [e for _, _, e in pts if e > 0]
        self.floor = (min(positive) / 3.0) if positive else 1e-4
        self.zero_drawn = bool(positive) and min(e for _, _, e in pts) <= 0
        self.analysis = analysis
        self.meshes = [m for m in _MESH_MARKER
                       if any(str(r.spec.get("mesh.level")) == m for r, _, _ in pts)]

    def y(self, error: float) -> float:
        return max(error, self.floor) * 100.0

    def plot(self, ax: Axes, r: Any, x: float, y: float) -> None:
        c = self.colour.get(r.spec.get("model.nu_max"), "0.4")
        m = _MESH_MARKER.get(str(r.spec.get("mesh.level")), "o")
        filled = self.analysis.setting_of(r.spec.name) in set(self.analysis.eligible)
        ax.plot([x], [y], m, ms=9, mec=c if not filled else "k", mew=1.4 if not filled else 0.6,
                mfc=c if filled else "none")

    def handles(self, front: bool) -> list[Line2D]:
        out = [Line2D([], [], ls="", marker=_MESH_MARKER[m], mfc="0.6", mec="k", ms=8,
                      label=f"{m} mesh") for m in self.meshes]
        out += [Line2D([], [], ls="", marker="o", mfc=self.colour[v], mec="k", ms=8,
                       label=f"nuMax {_g(v)} m²/s") for v in self.nus]
        out.append(Line2D([], [], ls="", marker="o", mfc="none", mec="0.3", mew=1.4, ms=8,
                          label="hollow: not eligible"))
        if front:
            out.append(Line2D([], [], color="0.3", lw=1.0, label="Pareto front"))
        return out


def _cases(ax: Axes, pts: Sequence[tuple[Any, float, float]], style: _Style) -> None:
    """Each case at its wall time and error, its other settings written beside it."""
    for r, t, e in pts:
        style.plot(ax, r, t, style.y(e))
        other = r.spec.label(skip=("mesh.level", "model.nu_max"))
        if other and other != "the scene as it is":
            ax.annotate(other, (t, style.y(e)), xytext=(5, -9), textcoords="offset points",
                        fontsize=7, color="0.35")


def _front(ax: Axes, pts: Sequence[tuple[Any, float, float]], style: _Style) -> bool:
    """The Pareto front of the cases (not drawn when it is one of settings over scene
    points); whether it was drawn."""
    if style.analysis.scene_axes:
        return False
    by_name = {r.spec.name: (t, e) for r, t, e in pts}
    front = [by_name[n] for n in style.analysis.pareto if n in by_name]
    if front:
        ax.step([t for t, _ in front], [style.y(e) for _, e in front], where="post",
                color="0.3", lw=1.0, ls="-", zorder=0)
    return True


def _cheapest(ax: Axes, pts: Sequence[tuple[Any, float, float]], style: _Style) -> None:
    """The 1, 2 and 5 % lines; the cases of the cheapest setting within each ringed."""
    a = style.analysis
    marks: dict[str, list[str]] = {}
    for tol, ls in zip(("1%", "2%", "5%"), (":", "--", "-."), strict=True):
        ax.axhline(float(tol[:-1]), color="0.55", lw=0.9, ls=ls, zorder=0)
        ax.text(1.0, float(tol[:-1]), f"{tol} ", transform=ax.get_yaxis_transform(),
                ha="right", va="bottom", fontsize=7, color="0.45")
        name = a.cheapest.get(tol)
        if name is not None:
            marks.setdefault(name, []).append(tol)
    for k, (name, tols) in enumerate(marks.items()):
        ringed = [(r, t, e) for r, t, e in pts if a.setting_of(r.spec.name) == name]
        for _, t, e in ringed:
            ax.plot([t], [style.y(e)], "o", ms=20, mfc="none", mec="C3", mew=1.6)
        if ringed:
            r, t, e = ringed[0]
            label = r.spec.label(skip=tuple(a.scene_axes))
            ax.annotate(f"cheapest within {', '.join(tols)}:\n{label}", (t, style.y(e)),
                        xytext=(14, 10 + 24 * k), textcoords="offset points", fontsize=8,
                        color="C3", arrowprops={"arrowstyle": "-", "color": "C3", "lw": 0.8})


def _log_axes(ax: Axes, quantity: str) -> None:
    for axis in (ax.xaxis, ax.yaxis):
        (ax.set_xscale if axis is ax.xaxis else ax.set_yscale)("log")
        axis.set_major_locator(LogLocator(base=10.0, subs=(1.0, 2.0, 5.0)))
        axis.set_major_formatter(FuncFormatter(lambda v, _p: f"{v:g}"))
        axis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("wall time of the run [s]")
    ax.set_ylabel(f"error of {quantity} [%]")
    ax.grid(alpha=0.3, which="both")


def _scene_line(r: Any, a: Any) -> tuple[str, str]:
    """A line of the scene panel: the case's setting and its other scene axes' values."""
    rest = [(k, r.spec.get(k)) for k in a.scene_axes[1:]]
    label = r.spec.label(skip=tuple(a.scene_axes))
    if rest:
        label += ", " + ", ".join(f"{k.split('.', 1)[1]} {_g(v)}" for k, v in rest)
    return a.setting_of(r.spec.name) + repr(rest), label


def _jenike_limits(ax: Axes, results: Sequence[Any], a: Any) -> None:
    """Jenike's mass-flow limit of each line (the mean over its cases), and the cases the
    velocity field calls funnel flow crossed."""
    if a.scene_axes[0] != "silo.hopper_half_angle_deg":
        return
    limits: dict[str, list[float]] = {}
    for r in results:
        lim = r.numbers.get("jenike_mass_flow_limit_deg")
        if isinstance(lim, int | float) and math.isfinite(lim):
            limits.setdefault(_scene_line(r, a)[1], []).append(float(lim))
    for k, (label, values) in enumerate(limits.items()):
        lim = float(np.mean(values))
        ax.axvline(lim, color=f"C{k}", ls="--", lw=1.0, zorder=0)
        ax.text(lim, 1.0 - 0.06 * (k + 1), f" Jenike {lim:.1f}° ({label})",
                transform=ax.get_xaxis_transform(), fontsize=7, color=f"C{k}")


def _scene_panel(ax: Axes, results: Sequence[Any], style: _Style) -> None:
    """The quantity against the first scene axis, a line per setting of the other axes
    (and per value of the other scene axes); funnel flow crossed, Jenike's limit dashed."""
    a = style.analysis
    key = a.scene_axes[0]
    values = list(dict.fromkeys(r.spec.get(key) for r in results))
    numeric = all(isinstance(v, int | float) and not isinstance(v, bool) for v in values)
    where = {v: (float(v) if numeric else float(i)) for i, v in enumerate(values)}
    lines: dict[str, list[tuple[float, float]]] = {}
    first: dict[str, tuple[Any, str]] = {}
    for r in results:
        q = r.value(a.quantity)
        if q is None:
            continue
        x = where[r.spec.get(key)]
        style.plot(ax, r, x, q)
        if r.numbers.get("flow_pattern") == "funnel":
            ax.plot([x], [q], "x", color="C3", ms=11, mew=1.6, zorder=5)
        name, label = _scene_line(r, a)
        lines.setdefault(name, []).append((x, q))
        first.setdefault(name, (r, label))
    for k, (name, xy) in enumerate(lines.items()):
        xy.sort()
        r, label = first[name]
        colour = (f"C{k}" if len(a.scene_axes) > 1
                  else style.colour.get(r.spec.get("model.nu_max"), "0.5"))
        ax.plot([x for x, _ in xy], [y for _, y in xy], lw=1.0, zorder=0, color=colour,
                ls=_MESH_LINE.get(str(r.spec.get("mesh.level")), "-"))
        ax.annotate(label, xy[-1], xytext=(4, 0), textcoords="offset points", fontsize=7,
                    color="0.35", va="center")
    _jenike_limits(ax, results, a)
    if not numeric:
        ax.set_xticks(list(where.values()), [_g(v) for v in values])
    rest = [k.split(".", 1)[1] for k in a.scene_axes[1:]]
    ax.set_xlabel(key + (f" (and {', '.join(rest)})" if rest else ""))
    ax.set_ylabel(a.quantity)
    ax.set_title("a line per setting (dotted coarse, dashed medium, solid fine mesh); "
                 "x: funnel flow by the velocity field", fontsize=9)
    ax.grid(alpha=0.3)


def pareto_plot(results: Sequence[Any], analysis: Any, path: Path) -> Path:
    """pareto.png of a matrix study (:class:`foam_bulk.study.analysis.MatrixAnalysis`); with
    a scene axis, a second panel: the quantity against it."""
    scene = bool(analysis.scene_axes)
    fig = Figure(figsize=(15.6 if scene else 9.6, 6.2), layout="constrained")
    axes = fig.subplots(1, 2 if scene else 1, squeeze=False)[0]
    ax: Axes = axes[0]
    errors = analysis.errors
    pts = [(r, r.wall_time_s, errors.get(r.spec.name, {}).get("error")) for r in results]
    pts = [(r, t, e) for r, t, e in pts if t is not None and e is not None and t > 0]
    style = _Style(pts, analysis)
    _cases(ax, pts, style)
    front = _front(ax, pts, style)
    _cheapest(ax, pts, style)
    _log_axes(ax, analysis.quantity)
    if scene:
        _scene_panel(axes[1], results, style)
    (fig if scene else ax).legend(
        handles=style.handles(front), fontsize=8,
        **({"loc": "outside right upper"} if scene else
           {"loc": "upper left", "bbox_to_anchor": (1.01, 1.0), "borderaxespad": 0.0}))
    if style.zero_drawn:
        ax.text(0.01, 0.01, f"0 % drawn at {100 * style.floor:.2g} %", transform=ax.transAxes,
                fontsize=7, color="0.4")
    basis = analysis.basis.split(" (Richardson not")[0]
    if len(basis) > 120:
        basis = basis[:117] + "..."
    fig.suptitle(f"Speed against accuracy ({len(pts)} cases; eligible: {analysis.eligibility})"
                 f"\nerror against {basis}", fontsize=9)
    return save_figure(fig, path, dpi=_DPI)


_AXES: dict[str, tuple[str, bool]] = {
    "material.phi_i_deg": ("angle of internal friction φ$_i$ [°]", False),
    "material.cohesion_factor": ("cohesion factor on d$_0$ and m$_d$ [-]", False),
    "model.nu_max": ("nuMax [m²/s]", True),
    "silo.hopper_half_angle_deg": ("hopper half-angle θ [°]", False),
    "silo.outlet_diameter": ("outlet diameter [m]", False),
}


def _jenike_marker(verdict: str | None) -> tuple[str, str, str]:
    if verdict is None:
        return "", "", ""
    if verdict.startswith("flows"):
        return "^", "#2ca02c", "Jenike: flows"
    if verdict.startswith("arches"):
        return "v", "#d62728", "Jenike: arches"
    return "d", "0.5", "Jenike: n/a"


def _panel(ax: Axes, key: str, rows: Sequence[Mapping[str, Any]], base: Mapping[str, Any],
           jenike: ArchingResult, top: float, creep: float) -> None:
    label, log = _AXES[key]
    pts = [r for r in rows if r["axis"] in (key, "base")]
    for r in pts:
        x = r[key] if r[key] is not None else base[key]
        frac = r.get("flowing_fraction")
        y = -0.06 * top if frac is None else 100.0 * float(frac)
        colour, marker = CLASS_STYLE.get(str(r["classification"]), ("0.4", "o"))
        ax.plot([x], [y], marker, color=colour, mec="k", mew=0.6, ms=9,
                zorder=3 if r["axis"] != "base" else 4)
        if r["axis"] == "base":
            ax.plot([x], [y], "o", ms=15, mfc="none", mec="k", mew=1.0, zorder=2)
        jm, jc, _ = _jenike_marker(r.get("jenike_verdict"))
        if jm:
            funnel = r.get("jenike_mass_flow") is False
            ax.plot([x], [1.08 * top], jm, ms=8, mec=jc, mfc="none" if funnel else jc, mew=1.3)
    ax.axhline(top, color="0.8", lw=0.8)
    ax.axhline(100.0 * creep, color="#1f77b4", lw=0.8, ls=":")
    ax.axhspan(-0.11 * top, -0.015 * top, color="0.93", zorder=0)
    ax.text(0.01, 0.03, "no result", transform=ax.transAxes, fontsize=7, color="0.45")
    if key == "silo.outlet_diameter" and jenike.critical_outlet_m:
        b = jenike.critical_outlet_m
        ax.axvline(b, color="#d62728", ls="--", lw=1.0)
        ax.text(b, 0.6 * top, f" Jenike B$_{{crit}}$\n {b:.3g} m", color="#d62728", fontsize=8)
    if key == "silo.hopper_half_angle_deg" and jenike.hopper is not None \
            and jenike.hopper.mass_flow_limit_deg is not None:
        lim = jenike.hopper.mass_flow_limit_deg
        if lim > 0:
            ax.axvline(lim, color="0.4", ls="--", lw=1.0)
            ax.text(lim, 0.6 * top, f" mass-flow\n limit {lim:.1f}°", color="0.3", fontsize=8)
    if log:
        ax.set_xscale("log")
        ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _p: f"{v:g}"))
    ax.set_ylim(-0.12 * top, 1.16 * top)
    ax.set_yticks([t for t in ax.get_yticks() if 0 <= t <= top])
    ax.set_xlabel(label)
    ax.set_ylabel("volume flowing plastically [%]")
    ax.grid(alpha=0.3)


def _jenike_panel(ax: Axes, jenike: ArchingResult) -> None:
    ffun = jenike.flow_function
    s1c = jenike.sigma1_crit_Pa
    s_max = max(4.0 * (s1c or 0.0), 5000.0)
    s = np.linspace(0.0, s_max, 200)
    ax.plot(s / 1e3, np.maximum(ffun.fc0 + ffun.slope * s, 0.0) / 1e3, color="C0", lw=1.6,
            label="model's flow function f$_c$(σ$_1$)")
    if jenike.hopper is not None:
        ff = jenike.hopper.ff
        ax.plot(s / 1e3, s / ff / 1e3, color="C3", lw=1.3, ls="--",
                label=f"σ$_1$/ff, ff = {ff:.2f} (θ = {jenike.hopper.half_angle_deg:g}°, "
                      f"δ = {jenike.hopper.delta_deg:.0f}°, φ$_x$ = "
                      f"{jenike.hopper.wall_friction_deg:.0f}°)")
    if s1c is not None and jenike.fc_crit_Pa is not None:
        ax.plot([s1c / 1e3], [jenike.fc_crit_Pa / 1e3], "o", color="k", ms=7,
                label=f"critical: f$_c$ = {jenike.fc_crit_Pa:.0f} Pa -> B$_{{crit}}$ = "
                      f"{jenike.critical_outlet_m or math.nan:.3g} m")
    ax.set_xlim(0.0, s_max / 1e3)
    ax.set_ylim(0.0, None)
    ax.set_xlabel("consolidation stress σ$_1$ [kPa]")
    ax.set_ylabel("f$_c$, σ$_1$' [kPa]")
    ax.set_title(f"Jenike's arching criterion at the scene's hopper: {jenike.verdict}",
                 fontsize=9)
    ax.legend(fontsize=7, loc="upper left")
    ax.grid(alpha=0.3)


def stability_map(rows: Sequence[Mapping[str, Any]], jenike: ArchingResult,
                  base: Mapping[str, Any], path: Path, creep_fraction: float = 0.01,
                  subtitle: str = "") -> Path:
    """stability.png from the rows of stability.csv."""
    fig = Figure(figsize=(15.0, 8.6), layout="constrained")
    axes = fig.subplots(2, 3)
    flat = [a for row in axes for a in row]
    fracs = [100.0 * float(r["flowing_fraction"]) for r in rows
             if r.get("flowing_fraction") is not None]
    top = min(100.0, max(10.0, 1.2 * max(fracs, default=0.0)))
    for ax, key in zip(flat, _AXES, strict=False):
        _panel(ax, key, rows, base, jenike, top, creep_fraction)
    _jenike_panel(flat[5], jenike)
    seen = {str(r["classification"]) for r in rows}
    handles = [Line2D([], [], ls="", marker=m, color=c, mec="k", ms=9, label=name)
               for name, (c, m) in CLASS_STYLE.items() if name in seen]
    handles.append(Line2D([], [], ls="", marker="o", ms=13, mfc="none", mec="k",
                          label="the scene itself"))
    handles.append(Line2D([], [], color="#1f77b4", lw=0.8, ls=":",
                          label=f"did-not-flow below {100 * creep_fraction:g} %"))
    for verdict in ("flows", "arches"):
        m, c, lab = _jenike_marker(verdict)
        handles.append(Line2D([], [], ls="", marker=m, mfc=c, mec=c, ms=8, label=lab))
    handles.append(Line2D([], [], ls="", marker="v", mfc="none", mec="#d62728", ms=8,
                          label="Jenike, hollow: funnel flow (beyond the mass-flow limit)"))
    fig.legend(handles=handles, loc="outside lower center", ncols=5, fontsize=8)
    fig.suptitle("Stability map: each run's class against one setting at a time "
                 f"(base: φ$_i$ = {base['material.phi_i_deg']:.1f}°, nuMax "
                 f"{_g(base['model.nu_max'])} m²/s, θ = {_g(base['silo.hopper_half_angle_deg'])}°,"
                 f" outlet {_g(base['silo.outlet_diameter'])} m)"
                 + (f"\n{subtitle}" if subtitle else ""), fontsize=11)
    return save_figure(fig, path, dpi=_DPI)
