"""The stability map's runs against Jenike's arching criterion
(:func:`foam_bulk.model.arching.critical_outlet`)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from foam_bulk.case.scene import Scene
from foam_bulk.model.arching import ArchingResult, critical_outlet
from foam_bulk.study.classify import CaseResult

__all__ = ["FEEDER_NOTE", "agreement", "agreement_summary", "imposed", "jenike", "jenike_columns"]

#: why a run with a feeder outlet is not compared with Jenike
FEEDER_NOTE = ("feeder outlet: the discharge is imposed, so the run cannot arch; compare "
               "with Jenike with --set outlet.type=free")


def jenike(scene: Scene) -> ArchingResult:
    """Jenike's verdict on the scene's hopper and outlet, with its wall: the friction
    wall's yield locus, or for make-case's no-slip wall the model's own."""
    friction = scene.wall.type == "friction" and scene.wall.mu is not None
    return critical_outlet(scene.material, scene.rho_b, scene.silo.hopper_half_angle_deg,
                           scene.silo.outlet_diameter, shape=scene.silo.shape,
                           wall_mu=scene.wall.mu if friction else None,
                           wall_adhesion_Pa=scene.wall.adhesion if friction else 0.0)


def imposed(scene: Scene) -> bool:
    """The outlet imposes the discharge (a feeder): the run cannot arch."""
    rec = scene.records.get("outlet.type")
    return rec is not None and rec.value == "feeder"


def agreement(r: CaseResult, jen: ArchingResult | None, creep: float) -> str:
    """The run against Jenike's verdict: agree, disagree or n/a (why).

    A run flowed when it converged flowing, or when it did not converge but at least
    ``creep`` of its volume flows plastically at its end (a gravity discharge that was still
    accelerating: ``agree (not converged, flowing)``); it did not flow when it is
    ``did-not-flow``. Diverged and refused runs, flat bottoms and feeder outlets are n/a.
    """
    if jen is None:
        return "n/a"
    if FEEDER_NOTE in jen.notes:
        return "n/a (feeder outlet)"
    j = jen.verdict
    cls = r.classification
    unsteady = (cls == "not-converged" and r.flow is not None
                and r.flow.flowing_fraction >= creep)
    cfd_flow = cls in ("converged", "converged-mesh-sensitive") or unsteady
    cfd_stop = cls == "did-not-flow"
    if not (cfd_flow or cfd_stop) or not (j.startswith("flows") or j.startswith("arches")):
        return "n/a"
    verdict = "agree" if cfd_flow == j.startswith("flows") else "disagree"
    return f"{verdict} (not converged, flowing)" if unsteady else verdict


def agreement_summary(results: Sequence[CaseResult], verdicts: Mapping[str, ArchingResult],
                      creep: float) -> dict[str, Any]:
    """How many runs agree with Jenike, disagree, or cannot be compared."""
    agree = [agreement(r, verdicts.get(r.spec.name), creep) for r in results]
    n_agree = sum(a.startswith("agree") for a in agree)
    n_disagree = sum(a.startswith("disagree") for a in agree)
    summary: dict[str, Any] = {
        "agree": n_agree,
        "disagree": n_disagree,
        "not_comparable": len(agree) - n_agree - n_disagree,
    }
    if any(a == "n/a (feeder outlet)" for a in agree):
        summary["note"] = FEEDER_NOTE
    return summary


def jenike_columns(r: CaseResult, j: ArchingResult | None, creep: float) -> dict[str, Any]:
    """The Jenike columns of a row of stability.csv."""
    return {
        "jenike_verdict": None if j is None else j.verdict,
        "jenike_critical_outlet_m": None if j is None else j.critical_outlet_m,
        "jenike_flow_factor": None if j is None or j.hopper is None else j.hopper.ff,
        "jenike_mass_flow": None if j is None else j.mass_flow,
        "jenike_mass_flow_limit_deg": (None if j is None or j.hopper is None
                                       else j.hopper.mass_flow_limit_deg),
        "agreement": agreement(r, j, creep),
    }
