"""Richardson extrapolation and the grid convergence index (GCI) from three meshes.

The procedure of Roache (*Verification and Validation in Computational Science and
Engineering*, 1998; J. Fluids Eng. 116, 1994) in the form of Celik et al. (J. Fluids Eng.
130, 078001, 2008), which also allows a refinement ratio that differs between the two pairs
of meshes:

1. representative cell size ``h_i = (1/N_i)^(1/dim)`` (relative: the domain is the same),
   meshes ordered fine (1), medium (2), coarse (3); ``r21 = h2/h1``, ``r32 = h3/h2``;
2. ``e21 = f2 - f1``, ``e32 = f3 - f2``; ``R = e21/e32``: ``0 < R < 1`` monotonic
   convergence, ``R < 0`` oscillatory, ``R >= 1`` divergence (Richardson does not apply to
   the last two, nor when ``e21 = e32 = 0`` exactly: then the meshes agree);
3. the apparent order ``p = |ln|e32/e21| + q(p)| / ln r21`` with
   ``q(p) = ln((r21^p - s)/(r32^p - s))``, ``s = sign(e32/e21)``, solved by fixed-point
   iteration (``q = 0`` when ``r21 = r32``: ``p = ln(e32/e21)/ln r``);
4. the extrapolated value ``f_ext = (r21^p f1 - f2)/(r21^p - 1)``;
5. the approximate relative error ``e_a21 = |(f1 - f2)/f1|``, the extrapolated relative
   error ``e_ext21 = |(f_ext - f1)/f_ext|`` and the fine-grid convergence index
   ``GCI_fine = Fs e_a21/(r21^p - 1)`` with the safety factor Fs = 1.25 of three meshes
   (likewise ``GCI_medium`` of the coarse pair); ``GCI_medium/(r21^p GCI_fine)`` close to 1
   says the meshes are in the asymptotic range.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from foam_bulk.errors import StudyError

__all__ = ["SAFETY_FACTOR", "GridConvergence", "grid_convergence"]

#: Roache's safety factor of the GCI for a study of three meshes
SAFETY_FACTOR = 1.25


@dataclass(frozen=True)
class GridConvergence:
    """Richardson extrapolation of one quantity from three meshes (see the module docstring).

    ``values`` and ``cells`` are ordered fine, medium, coarse. Fields that need monotonic
    convergence are None otherwise (``convergence`` says why).
    """

    values: tuple[float, float, float]
    cells: tuple[int, int, int]
    r21: float
    r32: float
    convergence: str  # monotonic | oscillatory | divergent | exact
    order: float | None
    extrapolated: float | None
    relative_error_fine: float  # e_a21
    relative_error_medium: float  # e_a32
    extrapolated_error_fine: float | None  # e_ext21
    gci_fine: float | None  # GCI_21, relative
    gci_medium: float | None  # GCI_32, relative
    asymptotic_ratio: float | None
    safety_factor: float = SAFETY_FACTOR
    notes: list[str] = field(default_factory=list)

    def as_json(self) -> dict[str, object]:
        return {
            "values": list(self.values),
            "cells": list(self.cells),
            "r21": self.r21,
            "r32": self.r32,
            "convergence": self.convergence,
            "order": self.order,
            "extrapolated": self.extrapolated,
            "relative_error_fine": self.relative_error_fine,
            "relative_error_medium": self.relative_error_medium,
            "extrapolated_error_fine": self.extrapolated_error_fine,
            "gci_fine": self.gci_fine,
            "gci_medium": self.gci_medium,
            "asymptotic_ratio": self.asymptotic_ratio,
            "safety_factor": self.safety_factor,
            "method": "Roache's GCI in the form of Celik et al. 2008 (J. Fluids Eng. 130, 078001)",
            "notes": self.notes,
        }


def _relative(a: float, b: float) -> float:
    """|a - b|/|a| (inf when a = 0 and b differs)."""
    if a == 0.0:
        return 0.0 if b == 0.0 else math.inf
    return abs((a - b) / a)


def _order(e21: float, e32: float, r21: float, r32: float) -> float:
    """The apparent order p by fixed-point iteration (Celik et al. 2008, eqs 3-5)."""
    ratio = e32 / e21
    s = 1.0 if ratio > 0 else -1.0
    base = math.log(abs(ratio))
    p = abs(base) / math.log(r21)
    if math.isclose(r21, r32, rel_tol=1e-12):
        return base / math.log(r21) if s > 0 else p
    for _ in range(500):
        q = math.log((r21**p - s) / (r32**p - s))
        new = abs(base + q) / math.log(r21)
        if abs(new - p) <= 1e-12 * max(1.0, abs(new)):
            return new
        p = new
    return p


def _meshes(values: Sequence[float], cells: Sequence[int], dim: int
            ) -> tuple[tuple[int, float], tuple[int, float], tuple[int, float]]:
    """(cells, value) of the fine, medium and coarse mesh, checked."""
    if len(values) != 3 or len(cells) != 3:
        msg = f"Richardson extrapolation: {len(values)} values on {len(cells)} meshes: expected 3"
        raise StudyError(msg)
    if dim not in (1, 2, 3):
        msg = f"Richardson extrapolation: dim = {dim}: expected 1, 2 or 3"
        raise StudyError(msg)
    pairs = sorted(zip(cells, values, strict=True), key=lambda cv: -cv[0])
    (n1, f1), (n2, f2), (n3, f3) = pairs
    if not n1 > n2 > n3 > 0:
        msg = f"Richardson extrapolation: cells {n1}, {n2}, {n3}: expected three different meshes"
        raise StudyError(msg)
    if not all(math.isfinite(f) for f in (f1, f2, f3)):
        msg = f"Richardson extrapolation: values {f1}, {f2}, {f3}: expected finite numbers"
        raise StudyError(msg)
    return (n1, f1), (n2, f2), (n3, f3)


def _not_monotonic(e21: float, e32: float, common: dict[str, Any]) -> GridConvergence | None:
    """The result when the meshes agree exactly, oscillate or diverge; else None."""
    f1 = common["values"][0]
    if e21 == 0.0 and e32 == 0.0:
        return GridConvergence(
            convergence="exact", order=None, extrapolated=f1, extrapolated_error_fine=0.0,
            gci_fine=0.0, gci_medium=0.0, asymptotic_ratio=None,
            notes=["the three meshes give the same value"], **common,
        )
    notes: list[str] = []
    if e21 == 0.0 or e32 == 0.0 or e21 / e32 < 0:
        kind = "oscillatory" if e21 != 0.0 and e32 != 0.0 else "divergent"
        if e21 == 0.0:
            notes.append("fine and medium agree exactly but the coarse mesh differs: "
                         "no order can be measured")
        elif e32 == 0.0:
            notes.append("coarse and medium agree exactly but the fine mesh differs")
        else:
            notes.append("the change reverses sign between the mesh pairs: Richardson "
                         "extrapolation does not apply")
    elif abs(e21) >= abs(e32):
        kind = "divergent"
        notes.append("the change grows with refinement (|f2 - f1| >= |f3 - f2|): the meshes "
                     "are not converging")
    else:
        return None
    return GridConvergence(
        convergence=kind, order=None, extrapolated=None, extrapolated_error_fine=None,
        gci_fine=None, gci_medium=None, asymptotic_ratio=None, notes=notes, **common,
    )


def grid_convergence(
    values: Sequence[float],
    cells: Sequence[int],
    *,
    dim: int = 2,
    safety_factor: float = SAFETY_FACTOR,
) -> GridConvergence:
    """Richardson extrapolation and GCI of a quantity on three meshes.

    ``values`` and ``cells`` in any order (sorted here by cell count, fine first); ``dim``
    is the mesh's dimension (2 for make-case's one-cell-thick wedge or slab).
    """
    (n1, f1), (n2, f2), (n3, f3) = _meshes(values, cells, dim)
    r21 = (n1 / n2) ** (1.0 / dim)
    r32 = (n2 / n3) ** (1.0 / dim)
    e21, e32 = f2 - f1, f3 - f2
    ea21, ea32 = _relative(f1, f2), _relative(f2, f3)
    common: dict[str, Any] = {
        "values": (f1, f2, f3),
        "cells": (n1, n2, n3),
        "r21": r21,
        "r32": r32,
        "relative_error_fine": ea21,
        "relative_error_medium": ea32,
        "safety_factor": safety_factor,
    }
    other = _not_monotonic(e21, e32, common)
    if other is not None:
        return other
    p = _order(e21, e32, r21, r32)
    rp = r21**p
    f_ext = (rp * f1 - f2) / (rp - 1.0)
    gci21 = safety_factor * ea21 / (rp - 1.0)
    gci32 = safety_factor * ea32 / (r32**p - 1.0)
    asym = gci32 / (rp * gci21) if gci21 > 0 else None
    notes: list[str] = []
    if p > 4.0 or p < 0.5:
        notes.append(f"apparent order p = {p:.3g} is far from the schemes' formal order "
                     "(1 to 2): the GCI is not reliable")
    return GridConvergence(
        convergence="monotonic",
        order=p,
        extrapolated=f_ext,
        extrapolated_error_fine=_relative(f_ext, f1),
        gci_fine=gci21,
        gci_medium=gci32,
        asymptotic_ratio=asym,
        notes=notes,
        **common,
    )
