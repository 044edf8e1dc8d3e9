"""report.json's record of the switch band across a refinement series.

A record of :class:`foam_bulk.post.numbers.ReportNumbers` (which re-exports it); made by
:mod:`foam_bulk.post.series`.
"""

# ruff: noqa: RUF009  (record.key is dataclasses.field with the unit and description)
from __future__ import annotations

from dataclasses import dataclass

from foam_bulk.post.record import Record, key

__all__ = ["SwitchBandSeries"]


@dataclass(frozen=True)
class SwitchBandSeries(Record):
    """The switch band across a refinement series: the case and the same scene on other
    meshes (CASE/sequence, or report --series), coarse first, and Richardson on the three
    finest that converged."""

    levels: list[str] = key("", "each member's mesh level")
    cells: list[int] = key("-", "each member's cells")
    band_Pa: list[float] = key("Pa", "each member's switch band mean")
    converged: list[bool] = key("-", "each member's residuals converged (only those count)")
    cases: list[str] = key("", "each member's case directory")
    convergence: str = key("", "monotonic, oscillatory, divergent, exact or too few levels")
    order: float | None = key("-", "the apparent order p of the three finest")
    extrapolated_Pa: float | None = key("Pa", "the Richardson-extrapolated band")
    gci: float | None = key("-", "the finest level's grid convergence index (Fs = 1.25)")
    uncertainty: float | None = key(
        "-", "relative: the GCI, or for oscillatory convergence half the three levels' range "
        "(Stern et al. 2001); null: divergent or too few levels")
    note: str = key("", "what limits the estimate (an order far from 1-2, too few levels)")
