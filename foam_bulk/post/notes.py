"""What a report notes about its case: the run's divergence, the write reported, NaN and
Inf in it, the nonlocal length and a sharp corner (what they mean for the switch loads)."""

from __future__ import annotations

import re
from collections.abc import Mapping
from typing import Any

from foam_bulk.case.geometry import SiloGeometry
from foam_bulk.post.reader import CaseData

__all__ = ["cells_per_length", "diverged_at", "model_notes", "read_notes"]


def cells_per_length(data: CaseData, silo: SiloGeometry) -> float | None:
    """Cells across the nonlocal length l at the wall ([model] length_scale over the
    radial cell size; None without a length or a radial count)."""
    length = float(data.value("model", "length_scale", 0.0) or 0.0)
    radial = data.value("mesh", "cells_radial")
    if not (length > 0 and radial):
        return None
    return length / (silo.radius / float(radial))


def model_notes(data: CaseData, silo: SiloGeometry) -> list[str]:
    """What the model's nonlocal length and a sharp corner mean for the switch loads."""
    notes = []
    length = float(data.value("model", "length_scale", 0.0) or 0.0)
    if length > 0:
        notes.append(f"nonlocal strain rate: [model] length_scale = {length:g} m spreads the "
                     "flow's strain rate (eq 2 takes the larger of the local and the smoothed "
                     "one); the hopper's and the switch's stresses depend on it")
    if not silo.flat_bottom and silo.transition_radius <= 0:
        per_l = cells_per_length(data, silo)
        if per_l is not None:
            notes.append(
                "sharp shaft-hopper corner: the switch peak converges with the mesh only "
                f"once about 10 cells resolve the length l (this mesh: {per_l:.2g}; on the "
                "paper silo from 6.4 to 12.8 cells per l it still moved by 2-5 %); the switch "
                "band's mean changes less; [silo] transition_radius rounds the corner")
        else:
            notes.append("sharp shaft-hopper corner: with the local strain rate the switch "
                         "peak grows with the mesh; [silo] transition_radius rounds it")
    return notes


#: how run.json's reason names a divergence (foam_bulk.run.runner)
_DIVERGED = re.compile(r"diverging|NaN or Inf|floating-point exception")


def diverged_at(run: Mapping[str, Any]) -> int | None:
    """The iteration at which the run diverged, from run.json (None: it did not)."""
    reason = str(run.get("reason") or "")
    if run.get("status") != "failed" or not _DIVERGED.search(reason):
        return None
    at = re.findall(r"iteration (\d+)", reason)
    if at:
        return int(at[-1])
    return int(run["iterations"]) if run.get("iterations") is not None else None


def read_notes(data: CaseData, non_finite: Mapping[str, int]) -> list[str]:
    """Which write is reported, and which of its values are not finite."""
    notes = []
    if data.time != data.last_written_time:
        notes.append(f"the write at {data.time:g} is reported, not the run's last "
                     f"({data.last_written_time:g})")
    if non_finite:
        cells, faces = int(data.internal.n_cells), len(data.fields.wall_arrays.p)
        parts = [f"{name} on {count} of {faces} wall faces" if name.startswith("wall")
                 or name == "wallShearStress" else f"{name} in {count} of {cells} cells"
                 for name, count in non_finite.items()]
        notes.append(f"NaN or Inf at {data.time:g}: " + ", ".join(parts) + "; the numbers "
                     "and plots leave them out (null in report.json), a picture shows them grey")
    return notes
