"""An interFoam case's p as the report reads a single-phase one: kinematic, the powder's.

interFoam's p is in Pa and includes the air's hydrostatic pressure rho_air gh (gh = g & C -
ghRef, 0 at constant/hRef); the report's loads take the single-phase solvers' kinematic p
times rhoB. :func:`effective_kinematic` turns the cells' and the wall faces' p into
(p - rho_air gh)/rhoB, the plug-in's effective pressure (docs/two-phase.md) over the
bulk density, in place. The densities are the case's (constant/transportProperties), g and
hRef its own. Reading only: this module writes nothing.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from foam_bulk.errors import ReportError

__all__ = ["AIR_PHASE", "POWDER_PHASE", "effective_kinematic", "is_two_phase"]

POWDER_PHASE = "powder"
AIR_PHASE = "air"


def is_two_phase(case: Path) -> bool:
    """The case is a mixture of powder and air (its transportProperties lists phases)."""
    path = case / "constant" / "transportProperties"
    return path.is_file() and "phases" in path.read_text(encoding="utf-8")


def _numbers(case: Path) -> tuple[float, float, float, float]:
    """(rho_powder, rho_air [kg/m3], |g| [m/s2], hRef [m]) of the case."""
    from foamlib import FoamFile

    try:
        tp = FoamFile(case / "constant" / "transportProperties")
        rho_p, rho_a = float(tp[POWDER_PHASE, "rho"]), float(tp[AIR_PHASE, "rho"])  # type: ignore[arg-type]
        g = np.asarray(FoamFile(case / "constant" / "g")["value"], dtype=float)
        href_file = case / "constant" / "hRef"
        href = float(FoamFile(href_file)["value"]) if href_file.is_file() else 0.0  # type: ignore[arg-type]
    except (KeyError, OSError, ValueError, TypeError) as exc:
        msg = (f"{case}/constant: cannot read the phases' rho, g or hRef ({exc}): expected "
               "make-case's interFoam case")
        raise ReportError(msg) from None
    return rho_p, rho_a, float(np.linalg.norm(g)), href


def effective_kinematic(case: Path, internal: Any, wall: Any) -> None:
    """The cells' and the wall faces' p [Pa] replaced by (p - rho_air gh)/rho_powder with
    gh = |g| (hRef - z) (g along -z, as make-case writes it)."""
    rho_p, rho_a, g, href = _numbers(case)
    for grid in (internal, wall):
        if "p" not in grid.cell_data:
            continue
        z = np.asarray(grid.cell_centers().points[:, 2], dtype=float)
        p = np.asarray(grid.cell_data["p"], dtype=float)
        grid.cell_data["p"] = (p - rho_a * g * (href - z)) / rho_p
