"""A silo's gravity discharge: powder and air ([solver] name = "interFoam") through a free
outlet ([outlet] type = "free").

The silo starts full at rest and empties under gravity alone: no feeder sets the rate.
What this module adds to the two-phase silo of :mod:`foam_bulk.case.two_phase`:

- the numerics of the verified discharge (cases/verification/gravity-discharge,
  docs/numerics/2026-12-17-gravity-discharge.md) where the scene sets none:
  :data:`DISCHARGE_DEFAULTS` (PISO, nuMax 0.1 m2/s, the local strain rate), a hopper's
  :data:`HOPPER_NON_ORTHOGONAL` non-orthogonal correctors, maxCo and
  maxAlphaCo :data:`MAX_COURANT`, the step Courant MAX_COURANT at Beverloo's velocity
  scale sqrt(g D_o) in the smallest cell, at most :data:`VISCOUS_STEP` dx_min^2/nuMax;
- the mesh: ``LEVELS[level]`` cells across the outlet's radius (8 at ``coarse``): a flat
  bottom's ``[mesh] cells_radial`` is that times R/r_out where the scene gives none (a
  hopper's radial cells all cross its outlet); a hopper's cells are about square at its
  outlet (:data:`OUTLET_ASPECT`, ``[mesh] outlet_grading`` R/r_out and
  the ``cells_hopper`` that go with it);
- the outlet: p_rgh prghTotalPressure 0 (the atmosphere below the outlet), U and
  alpha.powder inletOutlet (the powder leaves freely, nothing enters).

The outflow and the powder in the silo are measured every step by controlDict's
``outletPowder`` and ``siloPowder`` (templates/system/controlDict.interFoam); foam-bulk run
stops an emptied silo (or at ``[outlet] stop_fraction``), foam-bulk report turns them into
the rate and fill-level histories. Nothing here starts a process.
"""

from __future__ import annotations

import math
from typing import Any

from foam_bulk.case.derive import Draft
from foam_bulk.case.geometry import MeshCounts, SiloGeometry
from foam_bulk.case.mesh import smallest_cell, viscous_step
from foam_bulk.case.schema import LEVELS, MAX_GRADING, Setting
from foam_bulk.case.settings import Scene
from foam_bulk.model.janssen import GRAVITY
from foam_bulk.openfoam import TWO_PHASE_SOLVER

__all__ = ["DISCHARGE_DEFAULTS", "DISCHARGE_SOLUTION", "HOPPER_NON_ORTHOGONAL", "MAX_COURANT",
           "ORTHOGONAL_SCHEMES", "OUTLET_ASPECT", "STEP_CHECKED_NU_MAX", "VISCOUS_STEP",
           "discharge_fields", "discharge_numerics", "discharge_time_step",
           "hopper_correctors", "is_gravity_discharge", "outlet_aspect", "outlet_resolution"]

#: the verified discharge's numerics, where the scene leaves them (key -> value)
DISCHARGE_DEFAULTS: dict[str, Any] = {
    "solver.outer_correctors": 1, "model.nu_max": 0.1, "model.gamma_dot_min": 1e-6,
    "model.eta": 0.0, "model.length_scale": 0.0, "model.nu_relax": 1.0,
}
#: maxCo and maxAlphaCo of a gravity discharge: at 0.5 its outflow scatters from one
#: 0.02 s bin to the next by 18 %, at 0.2 by a few per cent (measured)
MAX_COURANT = 0.2
_WHY = "gravity discharge default: the verified case's (cases/verification/gravity-discharge)"
#: a hopper's pressure correctors for its non-orthogonal cells (up to 45 deg): without
#: them a 45 deg hopper on 32 cells across the radius pours out at 28 times Beverloo's rate
#: and diverges (measured, docs/numerics/2026-12-18-gravity-discharge-scene.md)
HOPPER_NON_ORTHOGONAL = 2
#: a discharge's step, at most VISCOUS_STEP dx_min^2/nuMax: PISO evaluates the powder's
#: viscosity once per step, from the step before's strain rate, and treats part of the
#: viscous stress explicitly, so a larger step changes the rate. Measured (the coarse 25 d
#: flat silo, nuMax 0.1 m2/s; K = dt nuMax/dx_min^2): 0.186 kg/s at K 37 (the Courant
#: step), 0.272 at 8.6 and at 2.6 (0.1 % apart); the cohesive example powder bursts out
#: and blows up at K 2500 (docs/numerics/2026-12-18-gravity-discharge-scene.md)
VISCOUS_STEP = 8.0
#: the largest nuMax [m2/s] at which VISCOUS_STEP was found enough, the discharge's default:
#: at nuMax 1 the coarse 25 d flat silo filled to 2 D_s ran at 0.44 of Beverloo at that cap
#: and at 1.22 at half of it (docs/numerics/2026-12-18-hopper-20-friction-wall.md)
STEP_CHECKED_NU_MAX: float = DISCHARGE_DEFAULTS["model.nu_max"]
#: a hopper's bottom cell height over its width at the outlet, at most: the powder
#: accelerates within about an outlet's width above it. Measured (the coarse 20 deg
#: hopper, D_o 45 d, 0.4 s): 0.154 of Beverloo's flat rate with the default 10 cells up the
#: hopper (bottom cells about 4 times as tall as wide), 1.64 with square ones, 1.66 with
#: square ones on twice as many cells (docs/numerics/2026-12-18-hopper-outlet-cells.md)
OUTLET_ASPECT = 1.0
#: fvSolution of a gravity discharge through a flat bottom: its step is the viscous one,
#: Courant about 0.03, where one explicit MULES pass bounds alpha and the first pressure
#: correctors need no 1e-3 (the viscosity takes p_rgh's final solution): a fifth less CPU,
#: the coarse 25 d rate the same to 7 digits. A hopper keeps the semi-implicit MULES: the
#: explicit one moves the 20 deg hopper's 25 d rate by 5 % (measured,
#: docs/numerics/2026-12-18-discharge-cost.md)
DISCHARGE_SOLUTION: dict[tuple[str, ...], Any] = {
    ("solvers", '"alpha.powder.*"', "MULESCorr"): False,
    ("solvers", '"alpha.powder.*"', "nAlphaCorr"): 1,
    ("solvers", '"alpha.powder.*"', "nLimiterIter"): 3,
    ("solvers", "p_rgh", "relTol"): 0.05,
}
#: fvSchemes of a gravity discharge through a flat bottom: its cells are rectangles in the
#: section (checkMesh: non-orthogonality 0), where "corrected" computes a full gradient
#: for a correction of zero in every snGrad and laplacian: a fifth of the coarse 25 d
#: case's CPU, its rate the same to every printed digit
#: (docs/numerics/2026-12-18-discharge-cost.md)
ORTHOGONAL_SCHEMES: dict[tuple[str, ...], Any] = {
    ("laplacianSchemes", "default"): ("Gauss", "linear", "uncorrected"),
    ("snGradSchemes", "default"): "uncorrected",
}
_NON_ORTHOGONAL = "solver.non_orthogonal_correctors"
_WHY_HOPPER = ("gravity discharge through a hopper: its cells are up to 45 deg "
               "non-orthogonal, uncorrected the pressure breaks down over the outlet")


def is_gravity_discharge(values: dict[str, Any]) -> bool:
    """Powder and air through a free outlet (a discharge, not a filling)."""
    return (values["solver.name"] == TWO_PHASE_SOLVER and values["outlet.type"] == "free"
            and values["load.case"] != "filling")


def discharge_numerics(d: Draft) -> None:
    """DISCHARGE_DEFAULTS where the scene gives none ([outlet] stop_fraction dropped from
    every other scene)."""
    if not is_gravity_discharge(d.values):
        if d.given("outlet.stop_fraction"):
            d.notes.append("[outlet] stop_fraction is not used: it ends a gravity discharge "
                           f'([outlet] type = "free", [solver] name = "{TWO_PHASE_SOLVER}")')
        d.records.pop("outlet.stop_fraction", None)
        return
    for key, value in DISCHARGE_DEFAULTS.items():
        if not d.given(key):
            d.values[key] = value
            unit = d.records[key].unit if key in d.records else ""
            d.records[key] = Setting(value, unit, _WHY)


def hopper_correctors(d: Draft, silo: SiloGeometry) -> None:
    """``[solver] non_orthogonal_correctors`` of a gravity discharge through a hopper:
    HOPPER_NON_ORTHOGONAL, where the scene gives none."""
    if (not is_gravity_discharge(d.values) or silo.flat_bottom
            or d.given(_NON_ORTHOGONAL)):
        return
    d.values[_NON_ORTHOGONAL] = HOPPER_NON_ORTHOGONAL
    d.records[_NON_ORTHOGONAL] = Setting(HOPPER_NON_ORTHOGONAL, "", _WHY_HOPPER)


def outlet_resolution(d: Draft, silo: SiloGeometry) -> None:
    """``[mesh] cells_radial`` of a flat-bottomed gravity discharge: LEVELS[level] cells
    across the outlet's radius (the shaft's cells as wide), where the scene gives none. A
    hopper's section narrows to the outlet, so all its radial cells cross it already; its
    ``[mesh] outlet_grading`` is R/r_out (at most 20), where the scene gives none, so that
    its cells are as tall as wide all the way down (with :func:`outlet_aspect`)."""
    if not is_gravity_discharge(d.values):
        return
    if not silo.flat_bottom:
        if not d.given("mesh.outlet_grading"):
            grading = float(f"{min(MAX_GRADING, silo.radius / silo.outlet_radius):.3g}")
            d.values["mesh.outlet_grading"] = grading
            d.records["mesh.outlet_grading"] = Setting(
                grading, "-", "gravity discharge through a hopper: R/r_out (at most "
                f"{MAX_GRADING:g}), the hopper's cells as much finer at the outlet as it is "
                "narrower")
        return
    if d.given("mesh.cells_radial"):
        return
    level = d.values["mesh.level"]
    across = LEVELS[level]
    radial = max(across, math.ceil(across * silo.radius / silo.outlet_radius - 1e-9))
    d.values["mesh.cells_radial"] = radial
    d.records["mesh.cells_radial"] = Setting(
        radial, "cells", f"gravity discharge at level {level!r}: {across} cells across the "
        f"outlet's radius ({silo.outlet_radius:g} m), {across} R/r_out across the shaft's")


def outlet_aspect(values: dict[str, Any], silo: SiloGeometry) -> float | None:
    """OUTLET_ASPECT for a gravity discharge through a hopper (its derived cells up the
    hopper keep the bottom ones that square), None for any other scene."""
    if is_gravity_discharge(values) and not silo.flat_bottom:
        return OUTLET_ASPECT
    return None


def discharge_time_step(d: Draft, silo: SiloGeometry, mesh: MeshCounts) -> None:
    """``[solver] delta_t`` of a gravity discharge, the first step and the largest: Courant
    MAX_COURANT at sqrt(g D_o) in the smallest cell, at most VISCOUS_STEP dx_min^2/nuMax,
    where the scene gives none; a given step above that cap is noted."""
    if not is_gravity_discharge(d.values):
        return
    dx, nu_max = smallest_cell(silo, mesh), d.values["model.nu_max"]
    cap = viscous_step(dx, nu_max, VISCOUS_STEP)
    given = d.values["solver.delta_t"]
    if given is not None:
        if given > cap:
            d.notes.append(
                f"{d.where('solver.delta_t')} = {given:g} s is above {VISCOUS_STEP:g} "
                f"dx_min^2/nuMax = {cap:.3g} s: the discharge's rate depends on the step "
                "there (the powder's viscosity lags a step behind its strain rate)")
        return
    speed = math.sqrt(GRAVITY * silo.outlet_diameter)
    dt = float(f"{MAX_COURANT * dx / speed:.3g}")
    why = (f"gravity discharge: Courant {MAX_COURANT:g} at sqrt(g D_o) = {speed:.3g} m/s in "
           f"the smallest cell ({dx:.4g} m)")
    if cap < dt:
        dt, why = cap, (f"gravity discharge: {VISCOUS_STEP:g} dx_min^2/nuMax with dx_min = "
                        f"{dx:.4g} m and nuMax {nu_max:g} m2/s, below Courant {MAX_COURANT:g} "
                        "(the powder's viscosity lags a step behind its strain rate: the "
                        "rate is step-converged there)")
    d.values["solver.delta_t"] = dt
    d.records["solver.delta_t"] = Setting(
        dt, "s", f"{why}; the step adapts to maxCo {MAX_COURANT:g} below it")
    if nu_max > STEP_CHECKED_NU_MAX:
        d.notes.append(
            f"{d.where('model.nu_max')} = {nu_max:g} m2/s is above {STEP_CHECKED_NU_MAX:g}, "
            f"where the step cap of {VISCOUS_STEP:g} dx_min^2/nuMax was checked: a rate "
            "there may depend on the step; compare it with a run at half of "
            f"solver.delta_t ({dt:.3g} s)")


def discharge_fields(scene: Scene) -> dict[str, dict[Any, Any]]:
    """The free outlet's entries of 0/p_rgh, 0/U and 0/alpha.powder, controlDict's
    Courant numbers and, through a flat bottom, fvSolution's DISCHARGE_SOLUTION and
    fvSchemes' ORTHOGONAL_SCHEMES ({} for any other scene)."""
    if scene.solver.name != TWO_PHASE_SOLVER or scene.outlet.type != "free":
        return {}
    zero = [0.0, 0.0, 0.0]
    flat = scene.silo.flat_bottom
    return {
        "0/p_rgh": {("boundaryField", "outlet"): {
            "type": "prghTotalPressure", "p0": 0.0, "value": 0.0}},
        "0/U": {("boundaryField", "outlet"): {
            "type": "inletOutlet", "inletValue": zero, "value": zero}},
        "0/alpha.powder": {("boundaryField", "outlet"): {
            "type": "inletOutlet", "inletValue": 0.0, "value": 0.0}},
        "system/controlDict": {"maxCo": MAX_COURANT, "maxAlphaCo": MAX_COURANT},
        "system/fvSolution": DISCHARGE_SOLUTION if flat else {},
        "system/fvSchemes": ORTHOGONAL_SCHEMES if flat else {},
    }
