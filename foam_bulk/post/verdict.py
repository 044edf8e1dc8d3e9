"""The verdict of a report: the few sentences a silo engineer reads first.

Heights z are above the outlet; a depth is named "below the fill". Each number is said
with how far to trust it where it is said: a diverged or unconverged run's numbers are
not the model's answer, the switch peak at a sharp corner needs about 10 cells per
nonlocal length l (the switch band's mean is the load to design with), a feeder outlet's
discharge is the rate it imposes (Beverloo's is the outlet's free-outflow capacity).
"""

from __future__ import annotations

import math

from foam_bulk.case.geometry import SiloGeometry
from foam_bulk.post.loads import SWITCH_ZONE_DIAMETERS, switch_zone_top
from foam_bulk.post.numbers import ReportNumbers, WriteChange
from foam_bulk.post.verdict_hopper import flow_sentence, hopper_sentences

__all__ = ["PEAK_CELLS_PER_L", "change_label", "finite", "verdict"]

#: cells across the nonlocal length l the switch peak at a sharp corner needs to converge
PEAK_CELLS_PER_L = 10.0


def finite(x: float | None) -> bool:
    return x is not None and math.isfinite(x)


def _kpa(x: float | None) -> str:
    return "n/a" if x is None or not math.isfinite(x) else f"{x / 1e3:.3g} kPa"


def _z(z: float | None) -> str:
    return "z = n/a" if z is None or not math.isfinite(z) else f"z = {z:.2f} m"


def change_label(change: WriteChange) -> str:
    """stationary, still moving, or too few steps (between the two writes) to tell."""
    if change.stationary:
        return "stationary"
    return "too few steps to tell" if change.steps < change.min_steps else "still moving"


def _which_write(n: ReportNumbers) -> str:
    if n.is_last_write:
        return f"the last write ({n.time:g})"
    return f"the write at {n.time:g}, not the run's last ({n.last_written_time:g})"


def _convergence(n: ReportNumbers) -> str:
    change = n.change_since_previous_write
    if n.diverged_at_iteration is not None:
        bad = sum(n.non_finite_values.values())
        return (f"DIVERGED at iteration {n.diverged_at_iteration} ({n.run_reason}): the "
                f"numbers are those of {_which_write(n)}, not a solution, for diagnosis only"
                + (f"; {bad} cell or face values there are NaN or Inf" if bad else "")
                + ". An earlier, sane write: --time T or --latest-finite; to converge: lower "
                "[solver] p_relax and u_relax or [model] nu_relax.")
    if n.converged:
        return f"Converged ({n.run_reason})."
    if not n.is_last_write and n.status == "converged":
        return (f"The run converged, but this is {_which_write(n)}: not its converged state.")
    if change and change.stationary:
        return f"NOT converged by the residuals ({n.status}: {n.run_reason})."
    return (f"NOT converged ({n.status}: {n.run_reason}): the numbers are those of "
            f"{_which_write(n)}, not the model's answer.")


def _change_sentence(change: WriteChange, solver: str) -> str:
    parts = []
    for value, what, l2 in (
            (change.wall_normal_stress_rel_L2, "the wall normal stress", True),
            (change.max_shaft_vertical_stress_rel, "the shaft's largest vertical stress", False),
            (change.switch_stress_peak_rel, "the switch peak", False),
            (change.switch_band_mean_normal_stress_rel, "the switch band", False)):
        if value is not None and math.isfinite(value):
            parts.append(f"{what} by {100 * value:{'' if l2 else '+'}.2f} %"
                         + (" (relative L2)" if l2 else ""))
    steps = "iterations" if solver == "simpleFoam" else "time steps"
    listed = ", ".join(parts[:-1]) + " and " + parts[-1] if len(parts) > 1 else "".join(parts)
    text = (f"From the write at {change.previous_time:g} to this one ({change.steps} "
            f"{steps} later) the loads changed" + (f": {listed}; " if listed else "; "))
    label = change_label(change)
    if label == "stationary":
        return text + (f"stationary (all within {100 * change.threshold:g} %); the "
                       "residuals stall at a floor, the loads no longer move, and the numbers "
                       "are the model's answer to that accuracy.")
    if label == "too few steps to tell":
        return text + (f"too few {steps} between the writes to tell a floor from a drift "
                       f"(at least {change.min_steps}: a larger [solver] write_interval).")
    return text + ("still moving: go on with 'foam-bulk run --continue', or, if the "
                   "residuals oscillate, lower [model] nu_relax or nu_relax_stall.")


def _depth(z: float, silo: SiloGeometry) -> str:
    return f"{silo.height - z:.2f} m below the fill" if finite(z) else "n/a"


def _shaft(n: ReportNumbers, silo: SiloGeometry) -> list[str]:
    out = []
    mc, ratio = n.janssen_model_consistent_max_vertical_stress_Pa, n.ratio_to_janssen
    z = n.max_shaft_vertical_stress_height_m
    if ratio is not None and math.isfinite(ratio):
        dev = 100 * (ratio - 1)
        within = "within" if abs(dev) <= 5 else "outside"
        j_frac = n.janssen_wall_carried_weight_fraction
        carried = ""
        if j_frac is not None and finite(n.wall_carried_weight_fraction):
            carried = (f"; the wall carries {100 * n.wall_carried_weight_fraction:.0f} % of "
                       f"the shaft's weight, Janssen {100 * j_frac:.0f} %")
        out.append(
            f"The shaft's largest section-averaged vertical stress is "
            f"{_kpa(n.max_shaft_vertical_stress_Pa)} at {_z(z)} above the outlet "
            f"({_depth(z, silo)}), {ratio:.3f} times the model-consistent Janssen value "
            f"{_kpa(mc)} ({dev:+.1f} %, {within} 5 %){carried}.")
    above = n.ratio_to_janssen_above_switch
    zone_top = switch_zone_top(silo)
    if finite(ratio) and above is not None and math.isfinite(above) and z < zone_top:
        out.append(
            f"That largest value lies in the switch zone (up to z = {zone_top:.2f} m, "
            f"{SWITCH_ZONE_DIAMETERS:g} D above the "
            f"{'rounded ' if silo.transition_radius > 0 else ''}transition), where the "
            "hopper disturbs the shaft; above the zone the largest "
            f"is {_kpa(n.max_shaft_vertical_stress_above_switch_Pa)}, {above:.3f} times "
            "Janssen at its depth.")
    mob = n.shaft_wall_friction_mobilised
    if mob is not None and math.isfinite(mob):
        state = "at yield" if abs(mob - 1) <= 0.05 else ("below yield" if mob < 1 else
                                                          "above the wall law")
        out.append(f"The shaft's wall shear stress is {100 * mob:.0f} % of the model's wall "
                   f"strength c_w + k sigma_n (median): the wall is {state}"
                   + ("." if state == "at yield" else ", unlike Janssen's assumption."))
    return out


def _peak_trust(n: ReportNumbers, silo: SiloGeometry) -> str:
    """How far the switch peak can be trusted on this mesh."""
    if silo.transition_radius > 0:
        return ""
    per_l = n.cells_per_length_scale
    if per_l is None:
        return (" (at a sharp corner with the local strain rate the peak grows with every "
                "refinement: not a load to design with)")
    if per_l < PEAK_CELLS_PER_L:
        return (f" (this mesh resolves the nonlocal length l with {per_l:.2g} cells, about "
                f"{PEAK_CELLS_PER_L:g} are needed: the peak is not converged, trust it only "
                "as an order of magnitude)")
    return f" ({per_l:.2g} cells per nonlocal length l: the peak is resolved)"


def _wall(n: ReportNumbers, silo: SiloGeometry) -> str:
    z_t = n.transition_height_m
    zk = n.max_wall_normal_stress_height_m
    largest = f"The largest wall normal stress is {_kpa(n.max_wall_normal_stress_Pa)}"
    if silo.flat_bottom:
        return f"{largest} on the vertical wall at {_z(zk)} above the flat bottom."
    band = n.switch_band_mean_normal_stress_Pa
    where = "in the hopper" if zk < z_t - 1e-9 else "in the shaft"
    rel = zk - z_t
    is_peak = finite(zk) and abs(zk - n.switch_stress_peak_height_m) < 1e-9
    text = (f"{largest} {where}, at {_z(zk)}" + (f" ({abs(rel):.2f} m "
            f"{'below' if rel < 0 else 'above'} the transition)" if finite(zk) else "")
            + (": the switch-stress peak" if is_peak else "")
            + f"; at the transition it is {_kpa(n.transition_wall_normal_stress_Pa)}")
    if not is_peak:
        text += (f", the switch-stress peak {_kpa(n.switch_stress_peak_Pa)} at "
                 f"{_z(n.switch_stress_peak_height_m)}")
    text += _peak_trust(n, silo)
    if band is not None:
        text += (f". The switch load to design with is the mean over "
                 f"{SWITCH_ZONE_DIAMETERS:g} D either side of the transition, {_kpa(band)}: "
                 "it converges with the mesh")
    return text + "."


def _codes(n: ReportNumbers, silo: SiloGeometry) -> list[str]:
    out = []
    en = n.en1991
    if en:
        at = en.at_transition
        name = en.material or "no named solid"
        out.append(
            f"EN 1991-4 ({name}, wall {en.wall_class}) at the "
            f"{'bottom' if silo.flat_bottom else 'transition'}: wall normal pressure, "
            f"filling p_hf {_kpa(at.p_hf_Pa)}, discharge p_he {_kpa(at.p_he_Pa)}; "
            f"vertical stress p_vf {_kpa(at.p_vf_Pa)}.")
    rate = n.mass_flow_rate_kg_s
    if rate is not None:
        out.append(_discharge(n, rate))
    return out


def _discharge(n: ReportNumbers, rate: float) -> str:
    bev = n.beverloo_mass_flow_rate_kg_s
    shown = f"{rate:.4g} kg/s" if finite(rate) else "n/a"
    if n.outlet == "feeder":
        text = (f"Discharge {shown} through the outlet: the rate the feeder outlet imposes "
                "([outlet] shaft_velocity), not a prediction")
        if bev is not None:
            text += (f"; Beverloo's free-outflow capacity of this outlet is {bev:.4g} kg/s, "
                     "the most it could discharge without a feeder")
    elif n.outlet == "free":
        text = f"Discharge {shown} through the free outlet, the model's prediction"
        if bev is not None:
            text += f"; Beverloo's free-outflow rate {bev:.4g} kg/s"
    else:  # an earlier report.json does not say which outlet
        text = f"Discharge {shown} through the outlet" + (
            f"; Beverloo {bev:.4g} kg/s" if bev is not None else "")
    if bev is not None and not n.beverloo.valid:
        text += " (its conditions do not hold: " + "; ".join(n.beverloo.notes) + ")"
    return text + "."


def _bad_values(n: ReportNumbers) -> str:
    if not n.non_finite_values or n.diverged_at_iteration is not None:
        return ""
    listed = ", ".join(f"{name} {count}" for name, count in n.non_finite_values.items())
    return (f" But this write holds NaN or Inf ({listed} cells or faces): the numbers leave "
            "them out and are not the whole silo's.")


def verdict(n: ReportNumbers, silo: SiloGeometry, solver: str) -> list[str]:
    """A few sentences a silo engineer reads first."""
    out = [_convergence(n) + _bad_values(n)]
    if n.diverged_at_iteration is not None:  # its loads are not the silo's: the codes only
        return out + _codes(n, silo)[:1] if n.en1991 else out
    if n.change_since_previous_write:
        out.append(_change_sentence(n.change_since_previous_write, solver))
    return (out + _shaft(n, silo) + [_wall(n, silo)] + _codes(n, silo)
            + hopper_sentences(n, silo) + flow_sentence(n))
