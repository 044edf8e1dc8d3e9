"""The hopper's curves in ``wall_stress.png``: EN 1991-4 section 6 beside the simulation.

In the hopper part of the normal and shear stress panels: EN 1991-4's filling (p_nf,
p_tf) and discharge (p_ne, p_te) loads with Table 3.1's characteristic values, and the
model-consistent discharge curve (the simulated solid, wall and vertical stress at the
transition). A flat bottom gets a panel of its own: the bottom's normal stress against
the radius with EN's p_vft = C_b p_vf (6.2).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

import numpy as np
from matplotlib.axes import Axes

from foam_bulk.model.en1991_hopper import HopperLoads

if TYPE_CHECKING:
    from foam_bulk.post.report import Report

__all__ = ["bottom_panel", "hopper_normal", "hopper_panel", "hopper_shear"]

_KPA = 1e-3
_FILL = "C1"
_DISCH = "C3"
_MODEL = "C2"


def _heights(rep: Report) -> np.ndarray:
    return np.linspace(0.0, rep.transition_height_m, 120)


def _curves(ax: Axes, rep: Report, shear: bool) -> None:
    hop = rep.hopper
    if hop is None or rep.silo.flat_bottom:
        return
    z = _heights(rep)
    x = hop.x_m(z)

    def draw(loads: HopperLoads | None, case: Literal["filling", "discharge"], style: str,
             colour: str, label: str) -> None:
        if loads is None:
            return
        values = loads.friction_Pa(x, case) if shear else loads.normal_Pa(x, case)
        ax.plot(values * _KPA, z, style, color=colour, lw=1.5, label=label)

    en, m = hop.en, hop.model
    if en is not None:
        what = "p$_{tf}$, p$_{te}$" if shear else "p$_{nf}$, p$_{ne}$"
        draw(en, "filling", "--", _FILL,
             f"EN 1991-4 hopper filling {what.split(',')[0]} (K {en.K:.3g}, μ$_h$ "
             f"{en.mu_h:.3g}{'' if en.steep else ', shallow'})")
        draw(en, "discharge", "-.", _DISCH,
             f"EN 1991-4 hopper discharge {what.split(', ')[1]} (φ$_i$ {en.phi_i_deg:.3g}°, "
             f"F$_e$ {en.F_e:.3g})")
    if m is not None:
        name = "p$_{te}$" if shear else "p$_{ne}$"
        draw(m, "discharge", "-", _MODEL,
             f"EN's hopper {name}, model-consistent (φ$_i$ {m.phi_i_deg:.3g}°, μ$_h$ "
             f"{m.mu_h:.3g}, p$_{{vft}}$ {m.p_vft_Pa * _KPA:.3g} kPa)")


def hopper_normal(ax: Axes, rep: Report) -> None:
    """EN 1991-4's hopper normal pressures in the hopper part of the normal-stress panel."""
    _curves(ax, rep, shear=False)


def hopper_shear(ax: Axes, rep: Report) -> None:
    """EN 1991-4's hopper friction tractions in the shear-stress panel."""
    _curves(ax, rep, shear=True)


def hopper_panel(ax: Axes, rep: Report) -> None:
    """The hopper enlarged: its faces' normal stress and EN 1991-4's curves, up to D/2
    above the transition (the switch peak and band are drawn in the left panel)."""
    wf = rep.wall_faces
    z_t = rep.transition_height_m
    top = z_t + 0.5 * rep.silo.diameter
    ok = np.isfinite(wf.normal_stress_Pa) & (wf.height_m <= top)
    ax.plot(wf.normal_stress_Pa[ok] * _KPA, wf.height_m[ok], "o-", color="C0", ms=3.5, lw=1.2,
            label="simulation, wall faces")
    _curves(ax, rep, shear=False)
    hop = rep.hopper
    if hop is not None and hop.heights_m is not None and hop.mean_Pa is not None:
        lo, hi = hop.heights_m
        ratio = "" if hop.ratio is None else f", {hop.ratio:.3f} × the model-consistent curve"
        ax.plot([hop.mean_Pa * _KPA] * 2, [lo, hi], color="C0", lw=3, alpha=0.5,
                label=f"hopper mean {hop.mean_Pa * _KPA:.3g} kPa{ratio}")
    ax.axhline(z_t, color="0.45", lw=0.9, ls=":")
    ax.set_ylim(0.0, top)
    ax.set_xlim(0.0, None)
    ax.set_xlabel("wall normal stress σ$_n$ [kPa]")
    ax.set_ylabel("height above the outlet z [m] (dotted: the transition)")
    ax.set_title("the hopper, enlarged", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper right")


def bottom_panel(ax: Axes, rep: Report) -> None:
    """A flat bottom: its normal stress against the radius, EN 1991-4's p_vft."""
    b = rep.bottom_faces
    ok = np.isfinite(b.normal_stress_Pa)
    ax.plot(b.radius_m[ok], b.normal_stress_Pa[ok] * _KPA, "o-", color="C0", ms=3.5, lw=1.2,
            label="simulation, bottom faces")
    rec = None if rep.hopper is None else rep.hopper.record
    if rec is not None and rec.bottom == "flat bottom":
        p_vft = rec.p_vft_Pa * _KPA
        ax.axhline(p_vft, color=_FILL, ls="--", lw=1.5,
                   label=f"EN 1991-4 p$_{{vft}}$ = C$_b$ p$_{{vf}}$ = {p_vft:.3g} kPa")
    ax.axvline(rep.silo.outlet_radius, color="0.45", lw=0.9, ls=":")
    ax.set_xlim(0.0, rep.silo.radius)
    ax.set_ylim(0.0, None)
    ax.set_xlabel("distance from the axis r [m] (dotted: the outlet's edge)")
    ax.set_ylabel("bottom normal stress σ$_n$ [kPa]")
    ax.set_title("normal stress on the flat bottom", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
