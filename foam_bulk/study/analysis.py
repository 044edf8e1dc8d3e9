"""The analysis of a speed-accuracy matrix (:func:`analyse_matrix`), on one quantity
(default the shaft's largest section-averaged vertical stress):

- per group of cases that differ only in the mesh, Richardson extrapolation and the GCI
  from the three meshes (:mod:`foam_bulk.study.richardson`);
- the *most accurate case*: the finest mesh, the largest nuMax and, of every other axis,
  the value listed last (list values from cheap to accurate); if it did not converge, the
  most accurate one that did (noted);
- the best estimate of the model's answer: the Richardson-extrapolated value of the most
  accurate case's group when its meshes converge monotonically, else that case's value;
  every case's error is taken against it (``error``), and also against the most accurate
  case itself (``error_vs_best``);
- the cases eligible for the recommendation are those classified ``converged``
  (:func:`foam_bulk.study.classify.classify`); the Pareto front (wall time against
  error) and the cheapest case within 1, 2 and 5 %; the recommendation is the cheapest
  within 2 %.

**Scene axes** (:func:`foam_bulk.study.axes.is_scene_axis`: a key of [material], [silo],
[wall] or [outlet], e.g. ``--vary silo.hopper_half_angle_deg=15,25``) describe another
silo, not another accuracy. Each combination of their values is a *scene point* with its
own most accurate case and best estimate, and each case's error is taken against its own
point's. The recommendation is then about *settings* (the values of the other axes): a
setting's error is its largest over the scene points, its time the sum of its cases', and
it is eligible when its case at every point is. Without scene axes a setting is a case.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from foam_bulk._util import did_you_mean
from foam_bulk.errors import StudyError
from foam_bulk.study.axes import Axis, case_name
from foam_bulk.study.classify import CREEP_FRACTION, CaseResult
from foam_bulk.study.estimates import (
    Errors,
    GroupConvergence,
    PointEstimate,
    points,
    richardson_groups,
    usable,
)

__all__ = [
    "QUANTITY",
    "TOLERANCES",
    "GroupConvergence",
    "MatrixAnalysis",
    "PointEstimate",
    "analyse_matrix",
]

#: the default quantity of the analysis (a key of report.json)
QUANTITY = "max_shaft_vertical_stress_Pa"
#: tolerances of the cheapest-case marks
TOLERANCES = (0.01, 0.02, 0.05)
#: the tolerance of the recommendation, a key of ``MatrixAnalysis.cheapest``
RECOMMENDED = "2%"

@dataclass
class MatrixAnalysis:
    """The matrix's errors, Pareto front, cheapest settings and recommendation.

    ``eligible``, ``pareto`` and ``cheapest`` name settings (:meth:`setting_of`), which
    are the cases themselves when the matrix has no scene axis.
    """

    quantity: str
    groups: list[GroupConvergence]
    reference: str | None
    reference_note: str
    best_estimate: float | None
    basis: str
    errors: Errors
    eligible: list[str]
    eligibility: str
    pareto: list[str]
    cheapest: dict[str, str | None]
    recommendation: list[str]
    scene_axes: list[str] = field(default_factory=list)
    points: list[PointEstimate] = field(default_factory=list)
    settings: dict[str, str] = field(default_factory=dict)  # case -> its setting

    def group_of(self, name: str) -> GroupConvergence | None:
        return next((g for g in self.groups if name in g.cases), None)

    def setting_of(self, case: str) -> str:
        return self.settings.get(case, case)

    def cases_of(self, setting: str) -> list[str]:
        return [c for c, s in self.settings.items() if s == setting] or [setting]

    def as_json(self) -> dict[str, Any]:
        return {
            "quantity": self.quantity,
            "groups": [g.as_json() for g in self.groups],
            "reference_case": self.reference,
            "reference_note": self.reference_note,
            "best_estimate": self.best_estimate,
            "error_basis": self.basis,
            "eligible": self.eligible,
            "eligibility": self.eligibility,
            "pareto_front": self.pareto,
            "cheapest_within": self.cheapest,
            "recommendation": self.recommendation,
            "scene_axes": self.scene_axes,
            "points": [p.as_json() for p in self.points],
            "case_settings": self.settings,
        }


def _check_quantity(results: Sequence[CaseResult], quantity: str) -> None:
    known = sorted({k for r in results for k, v in r.numbers.items()
                    if isinstance(v, int | float) and not isinstance(v, bool)})
    if known and quantity not in known:
        msg = f"--quantity {quantity}: no case's report.json has this number"
        hint = did_you_mean(quantity, known, n=3)
        raise StudyError(f"{msg}\n{hint} (the cases are kept: the same command with another "
                         "--quantity reuses them)")



# --------------------------------------------------------------------------- the trade


@dataclass
class _Setting:
    """The values of the accuracy axes, its cases (one per scene point), error and time."""

    name: str
    label: str
    cases: list[CaseResult]
    error: float  # the largest of its cases'
    time: float  # the sum of its cases' wall times [s]


def _eligible_cases(results: Sequence[CaseResult], errors: Errors, quantity: str,
                    creep_fraction: float) -> tuple[list[CaseResult], str, list[str]]:
    """(eligible cases, what they are, warnings): converged and flowing, with a time."""
    def timed(r: CaseResult) -> bool:
        return r.wall_time_s is not None and errors[r.spec.name]["error"] is not None

    eligible = [r for r in results if r.classification == "converged" and timed(r)]
    if eligible:
        return eligible, "cases classified converged (residuals converged and the silo flows)", []
    eligible = [r for r in results if usable(r, quantity) is not None and timed(r)]
    if not eligible:
        return [], "no case converged", []
    warn = (f"WARNING: no case flowed (every converged run is creeping: fewer than "
            f"{100 * creep_fraction:g} % of the volume flows plastically); the trade below "
            "is that of a creeping state at the viscosity limit, not of the discharge.")
    return eligible, ("no case flowed: cases whose residuals converged (all of them "
                      "creeping, did-not-flow)"), [warn]


def _setting_names(results: Sequence[CaseResult], scene: Sequence[str]) -> dict[str, str]:
    """Each case's setting: its name without the scene axes (itself when there are none)."""
    if not scene:
        return {r.spec.name: r.spec.name for r in results}
    return {r.spec.name: case_name([(k, v) for k, v in r.spec.settings if k not in scene])
            for r in results}


def _settings(results: Sequence[CaseResult], names: dict[str, str], eligible: Sequence[CaseResult],
              errors: Errors, scene: Sequence[str], n_points: int) -> list[_Setting]:
    """The settings whose case at every scene point is eligible, in the matrix's order."""
    ok = {r.spec.name for r in eligible}
    members: dict[str, list[CaseResult]] = {}
    for r in results:
        members.setdefault(names[r.spec.name], []).append(r)
    out = []
    for name, cases in members.items():
        if len(cases) != n_points or any(c.spec.name not in ok for c in cases):
            continue
        error = max(errors[c.spec.name]["error"] or 0.0 for c in cases)
        time = sum(c.wall_time_s or 0.0 for c in cases)
        out.append(_Setting(name, cases[0].spec.label(skip=scene), cases, error, time))
    return out


def _pareto(settings: Sequence[_Setting]) -> list[str]:
    """The settings no faster one beats in error, fastest first."""
    pareto: list[str] = []
    lowest = math.inf
    for s in sorted(settings, key=lambda s: s.time):
        if s.error < lowest:
            pareto.append(s.name)
            lowest = s.error
    return pareto


def _cheapest(settings: Sequence[_Setting]) -> dict[str, str | None]:
    """The fastest eligible setting within each of :data:`TOLERANCES`."""
    cheapest: dict[str, str | None] = {}
    for tol in TOLERANCES:
        within = [s for s in settings if s.error <= tol]
        pick = min(within, key=lambda s: s.time) if within else None
        cheapest[f"{100 * tol:g}%"] = None if pick is None else pick.name
    return cheapest


def _recommendation(settings: Sequence[_Setting], cheapest: dict[str, str | None],
                    refs: Sequence[CaseResult], scene: Sequence[str]) -> list[str]:
    """A line per tolerance and the recommendation: the cheapest within 2 %."""
    by_name = {s.name: s for s in settings}
    t_ref = sum(r.wall_time_s or 0.0 for r in refs)
    labels = {r.spec.label(skip=scene) for r in refs}
    ref_label = labels.pop() if len(labels) == 1 else "the most accurate cases"
    worst = "" if not scene else f" at worst over {len(refs)} scene points,"
    whose = "case's" if not scene else "cases'"
    lines = []
    for tag, name in cheapest.items():
        if name is None:
            lines.append(f"within {tag}: no eligible case")
            continue
        s = by_name[name]
        share = s.time / t_ref if t_ref > 0 else math.nan
        lines.append(f"within {tag}: {s.label} ({100 * s.error:.2g} %{worst} at "
                     f"{100 * share:.0f} % of the most accurate {whose} time)")
    chosen = cheapest[RECOMMENDED]
    if chosen is None:
        lines.append("recommendation: none of the eligible cases is within 2 % of the best "
                     "estimate" + (" at every scene point" if scene else "") + ": refine further")
        return lines
    s = by_name[chosen]
    share = s.time / t_ref if t_ref > 0 else math.nan
    lines.append(f"recommendation: {s.label}: within {100 * s.error:.2g} %"
                 + (" at every scene point" if scene else "")
                 + f" at {100 * share:.0f} % of the time of {ref_label}")
    return lines


def _bases(estimates: Sequence[PointEstimate], quantity: str) -> list[str]:
    """What the errors are taken against, a line per scene point."""
    if len(estimates) == 1 and not estimates[0].settings:
        return [f"(error of {quantity} against {estimates[0].basis})"]
    return [f"(at {p.label()}: error of {quantity} against {p.basis})" for p in estimates]


def analyse_matrix(results: Sequence[CaseResult], axes: Sequence[Axis],
                   quantity: str = QUANTITY, creep_fraction: float = CREEP_FRACTION
                   ) -> MatrixAnalysis:
    """Richardson per mesh group, errors, Pareto front, cheapest within 1/2/5 %."""
    _check_quantity(results, quantity)
    scene = [a.key for a in axes if a.scene]
    groups = richardson_groups(results, any(a.key == "mesh.level" for a in axes), quantity)
    estimates, errors, refs = points(results, axes, groups, quantity)
    eligible, eligibility, lines = _eligible_cases(results, errors, quantity, creep_fraction)
    names = _setting_names(results, scene)
    settings = _settings(results, names, eligible, errors, scene, len(estimates))
    cheapest = _cheapest(settings)
    if refs and eligible:
        lines += _recommendation(settings, cheapest, list(refs.values()), scene)
        lines += _bases(estimates, quantity)
    elif not eligible:
        lines.append("recommendation: none: no case converged")
    one = estimates[0] if len(estimates) == 1 else None
    return MatrixAnalysis(
        quantity, groups, None if one is None else one.reference,
        one.note if one is not None else "one most accurate case per scene point (points)",
        None if one is None else one.best_estimate,
        one.basis if one is not None else "the best estimate of each scene point (points)",
        errors, [s.name for s in settings], eligibility, _pareto(settings), cheapest, lines,
        scene, estimates, names)
