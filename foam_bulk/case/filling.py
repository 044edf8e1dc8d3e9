"""The load cases of a scene: what the filled silo at rest needs, and a discharge that starts
from it.

``[load] case = "filling"`` is the silo at rest after filling (bulkStressFoam, docs/filling.md):
a solid whose lateral ratio is the lambda-meter's (eq 9), whose stiffness is the compaction
law's (eq 10), on the cone (eqs 3, 6) and a Coulomb wall. It needs a friction wall and a
material with lambda; its bulk density is eq 10's at Janssen's mean vertical stress with
K = lambda (:class:`foam_bulk.model.janssen.FilledShaft`). The viscous model's keys
([model]) and the outlet's ([outlet]) do not apply: the gate is closed and nothing flows.

``[load] initial_state`` names a filling case whose p becomes a discharge's initial p_e
(state history only); foam-bulk run maps it (writing a case never starts a process).
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path
from typing import Any

from foam_bulk.case.derive import Draft
from foam_bulk.case.geometry import SiloGeometry
from foam_bulk.case.schema import Setting
from foam_bulk.case.settings import FillingSettings, SolverSettings, WallSettings
from foam_bulk.errors import FitError, SceneError
from foam_bulk.model.drucker_prager import confined_lateral_ratio
from foam_bulk.model.janssen import FilledShaft
from foam_bulk.model.material import Material
from foam_bulk.openfoam import FILLING_SOLVER

__all__ = [
    "CAP_WHY",
    "drop_unused",
    "filled_shaft",
    "filling_active_parts",
    "filling_settings",
    "filling_solver",
    "initial_state",
]

#: why the cap is off at rest
CAP_WHY = ("the filling solver has no cap (eq 4): the compaction it describes is the "
           "eq 10 stiffness, loading only (docs/filling.md)")
#: the sections whose keys the filling case does not use, and why
_UNUSED = {
    "model": "the viscous model of the discharge (bulkStressFoam is a solid at rest)",
    "outlet": "the outlet of the discharge (the filled silo's gate is closed)",
}


def _check(d: Draft, material: Material, wall: WallSettings) -> None:
    """A friction wall and a material with lambda; else one line that says what to give."""
    if wall.type != "friction" or wall.mu is None:
        msg = (f'{d.where("wall.type")} = "{wall.type}": the filling case needs a friction '
               'wall: expected type = "friction" with friction_angle_deg (the wall yield '
               "locus of EN 1991-4; Annex E gives mu = tan(phi_w))")
        raise SceneError(msg)
    if material.compaction is None:
        msg = (f"{d.where('material.file')} = {d.values['material.file']!r}: no compaction "
               "(lambda): the filling case needs the lambda-meter's lambda and rho_b_lambda "
               "(eqs 9, 10): expected a material fitted with 'foam-bulk fit ... --compaction "
               "LAMBDA.csv'")
        raise SceneError(msg)


def filled_shaft(material: Material, silo: SiloGeometry, wall: WallSettings) -> FilledShaft:
    """The shaft of the scene filled with its material at rest (lambda and eq 10 checked)."""
    comp = material.compaction
    if comp is None or wall.mu is None:
        msg = "the filled shaft needs the material's compaction and a friction wall"
        raise SceneError(msg)
    return FilledShaft(
        shaft_height=silo.shaft_height, hydraulic_ratio=silo.hydraulic_ratio,
        lambda_=comp.lambda_, rho_b_lambda=comp.rho_b_lambda, rho_s=material.rho_s,
        Gamma=material.drucker_prager.Gamma, p0=material.p0, mu=wall.mu,
        adhesion_Pa=wall.adhesion)


def filling_settings(d: Draft, material: Material, silo: SiloGeometry,
                     wall: WallSettings) -> FillingSettings:
    """The filled silo: checks, the bulk density (given, or eq 10 at Janssen's mean vertical
    stress with K = lambda, solved together, to 6 digits), Janssen's estimate, the notes."""
    _check(d, material, wall)
    shaft = filled_shaft(material, silo, wall)
    rho = d.values["material.bulk_density"]
    if rho is None:
        try:
            rho = float(f"{shaft.bulk_density():.6g}")  # kg/m3, to 6 digits
        except FitError as exc:
            raise SceneError(f"{d.name}: {exc}\ngive [material] bulk_density in kg/m3") from None
        est = shaft.estimate(rho)
        p_lambda = (1 + 2 * shaft.K) * est.sigma_mean / 3
        d.records["material.bulk_density"] = Setting(
            rho, "kg/m3",
            f"derived: eq 10 at Janssen's mean vertical stress {est.sigma_mean:.6g} Pa of the "
            f"bed at rest (K = lambda = {shaft.K:.4g}, p_lambda = (1 + 2 lambda) sigma_v/3 = "
            f"{p_lambda:.6g} Pa; solved together; tau_w = adhesion + tan(phi_w) sigma_n)")
    est = shaft.estimate(rho)
    _cone_note(d, material, shaft, est.sigma_max)
    comp = material.compaction
    assert comp is not None and wall.mu is not None  # _check
    return FillingSettings(K=shaft.K, mu=wall.mu, adhesion=wall.adhesion, janssen=est,
                           max_wall_normal_stress=shaft.K * est.sigma_max,
                           rho_b_lambda=comp.rho_b_lambda)


def _from_scene(d: Draft, dotted: str) -> bool:
    """The scene file or the command line gave ``section.key`` (not a default, not derived)."""
    source = d.records[dotted].source if dotted in d.records else "default"
    return source == d.name or source.startswith("command line")


def drop_unused(d: Draft) -> None:
    """The [model] and [outlet] keys (and the friction wall's regularisation) leave
    scene.json; the ones the scene gave are noted."""
    for section, why in _UNUSED.items():
        keys = [k for k in d.records if k.startswith(f"{section}.")]
        given = [k.split(".", 1)[1] for k in keys if _from_scene(d, k)]
        for k in keys:
            d.records.pop(k, None)
        if given:
            d.notes.append(f"[{section}] {', '.join(given)}: not used by the filling case: "
                           f"{why}")
    unused = [k for k in ("solver.name", "solver.mesh_sequence", "solver.consistent",
                          "solver.p_relax", "solver.u_relax", "solver.divergence_window",
                          "wall.slip_velocity") if _from_scene(d, k)]
    if unused:
        d.notes.append(f"{', '.join(unused)}: not used by the filling case ({FILLING_SOLVER} "
                       "on one mesh, a Coulomb wall without regularisation)")
    d.records.pop("wall.slip_velocity", None)


def _cone_note(d: Draft, material: Material, shaft: FilledShaft, sigma_v: float) -> None:
    """A note where the cone, not lambda, sets the lateral ratio at rest (a weak powder)."""
    dp = material.drucker_prager
    pe_over_p = math.exp((shaft.rho_b_lambda - dp.rho_b0) / (material.rho_s * dp.Gamma))
    k = confined_lateral_ratio(sigma_v, shaft.K, dp.tan_phi_beta, dp.d0, dp.md, pe_over_p)
    if k > shaft.K * (1 + 1e-6):
        d.notes.append(
            f"at Janssen's largest vertical stress {sigma_v:.4g} Pa the K_o state (lambda = "
            f"{shaft.K:.4g}) lies outside the cone (eq 3): confined, the cone holds the "
            f"lateral ratio at {k:.4g}; the bed yields there and its wall stresses exceed "
            "Janssen's with K = lambda")


def filling_solver(d: Draft, solver: SolverSettings) -> SolverSettings:
    """bulkStressFoam in iterations on the scene's one mesh ([solver] iterations,
    tolerance, processors, write_interval apply)."""
    d.records["solver.name"] = Setting(
        FILLING_SOLVER, "", '[load] case = "filling": the static solver of the bed at rest')
    d.records["solver.mesh_sequence"] = Setting(
        False, "", '[load] case = "filling": the solver starts from the unloaded bed')
    for key in ("solver.consistent", "solver.p_relax", "solver.u_relax",
                "solver.divergence_window"):
        d.records.pop(key, None)
    return dataclasses.replace(solver, name="bulkStressFoam", mesh_sequence=False)


def filling_active_parts(material: Material, fill: FillingSettings) -> dict[str, dict[str, Any]]:
    """Which parts of the model act at rest, and why (``scene.json``'s model_active)."""
    dp = material.drucker_prager
    nu = fill.K / (1 + fill.K)
    return {
        "elasticity": {"active": True, "why": (
            f"eq 9: K_o = nu/(1 - nu) = lambda = {fill.K:.4g}, so Poisson's ratio nu = "
            f"{nu:.4g}: the lambda-meter's lateral ratio at rest")},
        "stiffness": {"active": True, "why": (
            "eq 10: E = 3 rho_b p (1 - lambda)/((1 + lambda) rho_s Gamma) at the current "
            "stress, the confined compaction's tangent")},
        "cone": {"active": True, "why": "eq 3, q0 = d + p tan(phi_beta): the return where the "
                 "bed yields (near the wall and the transition)"},
        "cohesion_hardening": {"active": dp.md != 0, "why": (
            f"eq 6, d = d0 + md p_e with md = {dp.md:g}, p_e of the compacted bed (eqs 5, 10)")},
        "wall_friction": {"active": True, "why": (
            f"bulkCoulombWallDisplacement: tau_w = {fill.adhesion:g} Pa + {fill.mu:.4g} "
            "sigma_n where the bed slides, stick below")},
        "cap": {"active": False, "why": CAP_WHY},
        "plastic_viscosity": {"active": False, "why": (
            "a bed at rest has no strain rate: no viscosity (eq 2)")},
        "feeder": {"active": False, "why": "the gate is closed: nothing flows"},
    }


def initial_state(d: Draft, scene_path: Path, silo: SiloGeometry) -> Path | None:
    """[load] initial_state: a filling case of the same silo, for a discharge in state
    history (None when not given)."""
    value = d.values["load.initial_state"]
    if value is None:
        return None
    where = d.where("load.initial_state")
    if d.values["load.case"] != "discharge":
        msg = f"{where} = {value!r}: the initial state is a discharge's: expected no " \
              'initial_state with case = "filling"'
        raise SceneError(msg)
    if d.values["model.state"] != "history":
        msg = (f'{where} = {value!r} with [model] state = "{d.values["model.state"]}": the '
               'filling state becomes p_e only in state history: expected state = "history"')
        raise SceneError(msg)
    path = (scene_path.parent / value).resolve()
    _check_filling_case(where, value, path, silo)
    d.records["load.initial_state"] = Setting(str(path), "", d.records[
        "load.initial_state"].source)
    return path


def _check_filling_case(where: str, value: str, path: Path, silo: SiloGeometry) -> None:
    """``path`` is a filling case (its scene.json) of the same silo."""
    record = path / "scene.json"
    try:
        scene = json.loads(record.read_text(encoding="utf-8"))
        load = scene.get("load_case") or scene["values"]["load"]["case"]["value"]
        values = scene["values"]["silo"]
    except (OSError, ValueError, KeyError, TypeError):
        msg = (f"{where} = {value!r}: {path} is no foam-bulk case (no readable scene.json): "
               "expected a case of make-case --load-case filling")
        raise SceneError(msg) from None
    if load != "filling":
        msg = (f"{where} = {value!r}: {path} is a {load} case: expected a case of make-case "
               "--load-case filling")
        raise SceneError(msg)
    ours = dataclasses.asdict(silo)
    for key, mine in ours.items():
        theirs = values.get(key, {}).get("value") if isinstance(values.get(key), dict) else None
        same = theirs == mine if isinstance(mine, str) else (
            theirs is not None and math.isclose(float(theirs), float(mine), rel_tol=1e-9))
        if not same:
            msg = (f"{where} = {value!r}: its [silo] {key} = {theirs!r}, this scene's "
                   f"{mine!r}: expected the same silo")
            raise SceneError(msg)
