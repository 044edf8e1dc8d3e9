"""The switch band across a refinement series: Richardson extrapolation and its GCI.

A case is part of a refinement series when its scene was also run on coarser mesh levels:
a mesh-sequenced case keeps them in ``CASE/sequence/LEVEL``, each with its own results,
and ``foam-bulk report CASE --series OTHER...`` names finished cases of the same scene on
other levels. :func:`band_series` reads each member's switch band (the mean wall normal
stress within SWITCH_ZONE_DIAMETERS D either side of the transition, as the case's own)
and extrapolates the three finest that converged (:func:`foam_bulk.study.richardson.
grid_convergence`, Roache's GCI in the form of Celik et al. 2008): the band's
discretisation uncertainty, report.json's ``switch_band_gci`` and
``switch_band_extrapolated_Pa``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from foam_bulk.case.geometry import SiloGeometry
from foam_bulk.errors import FoamBulkError, ReportError, StudyError
from foam_bulk.post.loads import SWITCH_ZONE_DIAMETERS, band_mean, wall_profile
from foam_bulk.post.numbers import SwitchBandSeries
from foam_bulk.post.reader import CaseData, read_case
from foam_bulk.post.references import bulk_density, silo_geometry

__all__ = ["SERIES_IGNORED", "Member", "band_of", "band_series", "sequence_members",
           "series_numbers", "summarise"]

#: scene sections and keys a series' members may differ in (the mesh, and how it is run)
SERIES_IGNORED: dict[str, tuple[str, ...]] = {
    "mesh": ("level", "cells_radial", "cells_shaft", "cells_hopper"),
    "solver": ("processors", "mesh_sequence", "iterations", "write_interval", "delta_t"),
}


@dataclass(frozen=True)
class Member:
    """One mesh of the series: where, its level, cells, band [Pa] and whether it counts."""

    case: Path
    level: str
    cells: int
    band: float
    converged: bool


def band_of(data: CaseData, silo: SiloGeometry) -> float:
    """The switch band's mean wall normal stress [Pa] of a read case (NaN: no transition)."""
    if silo.flat_bottom:
        return math.nan
    z_t = silo.hopper_height
    with np.errstate(over="ignore", invalid="ignore"):
        wall, _bottom = wall_profile(data.fields.wall_arrays, bulk_density(data), z_t)
    half = SWITCH_ZONE_DIAMETERS * silo.diameter
    return band_mean(wall.height_m, wall.normal_stress_Pa, z_t - half, z_t + half)


def _member(data: CaseData) -> Member:
    """A read case as a member; it counts when its residuals converged (this write)."""
    return Member(data.case, str(data.value("mesh", "level", "")),
                  int(data.internal.n_cells), band_of(data, silo_geometry(data)),
                  data.converged_write())


def _values(data: CaseData) -> dict[tuple[str, str], Any]:
    """scene.json's values that a member of the series must share with the case."""
    out: dict[tuple[str, str], Any] = {}
    for section, keys in data.scene.get("values", {}).items():
        if not isinstance(keys, dict):
            continue
        for name, entry in keys.items():
            if name in SERIES_IGNORED.get(section, ()) or (section == "material" \
                    and name == "file"):
                continue
            out[(section, name)] = entry.get("value") if isinstance(entry, dict) else entry
    return out


def _differences(case: CaseData, other: CaseData) -> list[str]:
    """The scene values in which ``other`` differs from ``case`` (but the mesh's level)."""
    mine, theirs = _values(case), _values(other)
    return [f"[{s}] {k} = {theirs.get((s, k))!r} (the case: {v!r})"
            for (s, k), v in mine.items() if theirs.get((s, k)) != v]


def sequence_members(case: Path) -> list[Path]:
    """The coarser levels of a mesh-sequenced case that have results, coarse first."""
    root = case / "sequence"
    if not root.is_dir():
        return []
    return sorted(p for p in root.iterdir() if (p / "scene.json").is_file()
                   and (p / "run.json").is_file())


def _read_others(data: CaseData, others: Sequence[Path], given: bool
                 ) -> tuple[list[Member], list[str]]:
    """The other members (read), and the notes on those left out."""
    members: list[Member] = []
    notes: list[str] = []
    for path in others:
        try:
            other = read_case(path, previous=False)
        except FoamBulkError as exc:
            if given:
                msg = f"--series {path}: {str(exc).splitlines()[0]}"
                raise ReportError(msg) from None
            notes.append(f"refinement series: {path} left out ({str(exc).splitlines()[0]})")
            continue
        diff = _differences(data, other)
        if diff:
            msg = (f"--series {path}: not the same scene on another mesh: "
                   + "; ".join(diff[:3]))
            if given:
                raise ReportError(msg)
            notes.append(f"refinement series: {path} left out ({msg.split(': ', 1)[1]})")
            continue
        members.append(_member(other))
    return members, notes


def band_series(data: CaseData, others: Sequence[Path] = (), *, given: bool = False
                ) -> tuple[SwitchBandSeries | None, list[str]]:
    """Richardson on the switch band across the case and ``others`` (the same scene on
    other meshes; ``given``: named on the command line, so a bad one is an error, else it
    is left out with a note). None without a transition or without another member."""
    silo = silo_geometry(data)
    if silo.flat_bottom or not others:
        return None, []
    members, notes = _read_others(data, others, given)
    if not members:
        return None, notes
    members.append(_member(data))
    cells = [m.cells for m in members]
    if len(set(cells)) != len(cells):
        msg = (f"refinement series of {data.case}: two members have the same {cells} cells: "
               "expected different mesh levels")
        if given:
            raise ReportError(f"--series: {msg}")
        return None, [*notes, msg]
    return summarise(sorted(members, key=lambda m: m.cells)), notes


def summarise(members: Sequence[Member]) -> SwitchBandSeries:
    """Richardson on the band of the three finest converged members (coarse first)."""
    used = [m for m in members if m.converged and math.isfinite(m.band)][-3:]
    out: dict[str, Any] = {
        "levels": [m.level for m in members], "cells": [m.cells for m in members],
        "band_Pa": [m.band for m in members], "converged": [m.converged for m in members],
        "cases": [str(m.case) for m in members],
    }
    if len(used) < 3 or used[-1] is not members[-1]:
        why = ("the case itself did not converge" if not members[-1].converged
               else f"{len(used)} converged level(s): Richardson needs three")
        return SwitchBandSeries(**out, convergence="too few levels", order=None,
                                extrapolated_Pa=None, gci=None, uncertainty=None, note=why)
    # imported here: foam_bulk.study's package imports the report (a cycle at import time)
    from foam_bulk.study.richardson import grid_convergence

    try:
        g = grid_convergence([m.band for m in used], [m.cells for m in used])
    except StudyError as exc:
        return SwitchBandSeries(**out, convergence="too few levels", order=None,
                                extrapolated_Pa=None, gci=None, uncertainty=None, note=str(exc))
    note = "; ".join(g.notes)
    uncertainty = g.gci_fine
    if g.convergence == "oscillatory":
        # Stern et al. 2001 (J. Fluids Eng. 123, 793): half the range of the solutions
        bands = [m.band for m in used]
        uncertainty = (max(bands) - min(bands)) / 2 / abs(used[-1].band)
    return SwitchBandSeries(**out, convergence=g.convergence, order=g.order,
                            extrapolated_Pa=g.extrapolated, gci=g.gci_fine,
                            uncertainty=uncertainty, note=note)


def series_numbers(data: CaseData, series: Sequence[Path] | None
                   ) -> tuple[dict[str, Any], list[str]]:
    """report.json's series keys and notes: the members named (``series``, from report
    --series), else the case's own coarser levels in CASE/sequence."""
    given = series is not None
    others = list(series) if series is not None else sequence_members(data.case)
    result, notes = band_series(data, others, given=given)
    if result is None:
        return {}, notes
    return {"switch_band_gci": result.gci, "switch_band_extrapolated_Pa": result.extrapolated_Pa,
            "switch_band_series": result}, notes
