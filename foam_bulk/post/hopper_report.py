"""The hopper's part of a report: EN 1991-4 section 6, the flow pattern, Jenike's limit.

:func:`hopper_and_flow` gathers what :mod:`foam_bulk.post.hopper` and
:mod:`foam_bulk.post.flow_pattern` need from a read case and its references.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from foam_bulk.case.geometry import SiloGeometry
from foam_bulk.model.material import phi_i_of_tan_phi_beta
from foam_bulk.post.flow_pattern import FlowPattern, JenikeFlow, flow_pattern, jenike_flow
from foam_bulk.post.hopper import HopperReport, hopper_report
from foam_bulk.post.loads import Bands, WallFaces
from foam_bulk.post.numbers import En1991Numbers
from foam_bulk.post.reader import CaseData
from foam_bulk.post.references import References, material_of

__all__ = ["hopper_and_flow"]


def hopper_and_flow(data: CaseData, silo: SiloGeometry, rho_b: float, dp: Mapping[str, float],
                    refs: References, en: En1991Numbers | None, bands: Bands,
                    wall: WallFaces) -> tuple[HopperReport, FlowPattern, JenikeFlow]:
    """EN 1991-4's hopper loads with the hopper's means, the flow pattern of the write
    and Jenike's mass-flow limit of the case's hopper and wall."""
    phi_i = math.degrees(phi_i_of_tan_phi_beta(dp["tan_phi_beta"]))
    hop = hopper_report(refs.en, None if en is None else en.at_transition.p_vf_Pa, silo,
                        rho_b, phi_i, refs.law, bands, wall)
    cond = data.wall_condition
    flow = flow_pattern(data.fields.cells, data.fields.wall_arrays, silo, cond.kind)
    friction = cond.kind == "friction" and cond.mu is not None
    jen = jenike_flow(material_of(data, dp), rho_b, silo, cond.mu if friction else None,
                      cond.adhesion_Pa if friction else 0.0)
    if friction and cond.normal_stress == "total":
        flow.notes.append("the friction wall acts on its whole normal stress p - 2 nu D_nn "
                          "(normalStress total), not on p: Janssen's wall law is an "
                          "approximation where the two differ")
    return hop, flow, jen
