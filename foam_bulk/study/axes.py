"""The axes of a study and its cases: ``--vary``/``--set`` parsing, case specs and names.

An axis is a dotted scene key (any key of :data:`foam_bulk.case.scene.SPEC`, or one of the
study's own :data:`STUDY_KEYS`, which change the material) and its values, typed as the
scene key's and listed from cheap (least accurate) to accurate. Every combination of the
axes is a :class:`CaseSpec`; its name is made of its values (``medium_nu_max-1e4_eta-10``).
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from itertools import product
from typing import Any

from foam_bulk.case.schema import Key
from foam_bulk.case.values import parse_value, scene_key
from foam_bulk.errors import SceneError, StudyError

__all__ = [
    "SCENE_SECTIONS",
    "STUDY_KEYS",
    "Axis",
    "CaseSpec",
    "case_name",
    "format_value",
    "is_scene_axis",
    "matrix_specs",
    "parse_axis",
    "parse_set",
    "parse_vary",
]

#: the study's own keys (not scene keys): changes of the material file
STUDY_KEYS: dict[str, tuple[str, str]] = {
    "material.phi_i_deg": ("deg", "phi_i of the material; tan(phi_beta) from eq 11"),
    "material.cohesion_factor": ("-", "factor on the material's d0 and md (eq 6); 0: "
                                      "cohesionless"),
}

#: sections whose keys describe another silo or powder, not another accuracy: the analysis
#: of a matrix takes each combination of their values as a problem of its own
SCENE_SECTIONS = ("material", "silo", "wall", "outlet")


def is_scene_axis(key: str) -> bool:
    """The key changes the problem (silo, material, wall, outlet), not its accuracy."""
    return key.split(".", 1)[0] in SCENE_SECTIONS


@dataclass(frozen=True)
class Axis:
    """One axis of a study: a dotted key and its values, cheapest (least accurate) first."""

    key: str
    values: tuple[Any, ...]
    flag: str  # where it came from, for messages and records

    @property
    def short(self) -> str:
        return self.key.split(".", 1)[1]

    @property
    def scene(self) -> bool:
        """A scene axis (:func:`is_scene_axis`), not an accuracy setting."""
        return is_scene_axis(self.key)


# --------------------------------------------------------------------------- parsing


#: the study's own keys as schema entries, so that one parser types every axis value
_STUDY_SPECS = {key: Key("float", unit, None, check=lambda x: x >= 0, expect=">= 0", doc=doc)
                for key, (unit, doc) in STUDY_KEYS.items()}


def _value(key: str, text: str, flag: str) -> Any:
    """One value, typed and checked as the scene key's (case.values, the one parser)."""
    try:
        return parse_value(f"{flag}: {key}", scene_key(key, flag, _STUDY_SPECS), text)
    except SceneError as exc:
        raise StudyError(str(exc)) from None


def parse_axis(key: str, text: str, flag: str) -> Axis:
    """An axis from a comma-separated list of values, typed as the scene key's."""
    try:
        scene_key(key, flag, _STUDY_SPECS)
    except SceneError as exc:
        raise StudyError(str(exc)) from None
    parts = text.split(",")
    if not text.strip() or any(not p.strip() for p in parts):
        msg = f"{flag}: {key} values {text!r}: expected a comma-separated list, e.g. 0,10,100"
        raise StudyError(msg)
    values = tuple(_value(key, p, flag) for p in parts)
    if len(set(map(repr, values))) != len(values):
        msg = f"{flag}: {key} values {text!r}: a value is listed twice"
        raise StudyError(msg)
    return Axis(key, values, flag)


def parse_vary(text: str) -> Axis:
    """``section.key=v1,v2,...`` (the ``--vary`` option) as an axis."""
    flag = f"--vary {text}"
    if "=" not in text:
        msg = f"{flag}: expected section.key=v1,v2,..., e.g. model.eta=0,10,100"
        raise StudyError(msg)
    key, values = text.split("=", 1)
    return parse_axis(key.strip(), values, flag)


def parse_set(text: str) -> tuple[str, Any]:
    """``section.key=value`` (the ``--set`` option): a scene override of every case."""
    flag = f"--set {text}"
    if "=" not in text:
        msg = f"{flag}: expected section.key=value, e.g. outlet.type=free"
        raise StudyError(msg)
    key, value = text.split("=", 1)
    axis = parse_axis(key.strip(), value, flag)
    if len(axis.values) != 1:
        msg = f"{flag}: expected one value (--vary takes a list)"
        raise StudyError(msg)
    return axis.key, axis.values[0]


# --------------------------------------------------------------------------- cases


def format_value(value: Any) -> str:
    """A value as case names and labels write it: 1e3, 0.3, true."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        if value != 0.0 and not 1e-3 <= abs(value) < 1e3:
            mant, exp = f"{value:.6e}".split("e")
            return f"{float(mant):g}e{int(exp)}"
        return f"{value:g}"
    return str(value)


@dataclass(frozen=True)
class CaseSpec:
    """One case of a study: its name and the value of each axis."""

    name: str
    settings: tuple[tuple[str, Any], ...]
    axis: str = ""  # stability: the axis this point varies ("base" for the scene itself)
    effort: float = 1.0  # multiplies the iteration and wall-time bounds (the mesh check's 2)

    def get(self, key: str, default: Any = None) -> Any:
        return dict(self.settings).get(key, default)

    def label(self, skip: Sequence[str] = ()) -> str:
        """Readable settings: ``medium mesh, nuMax 1e4, eta 10``."""
        parts = []
        for key, value in self.settings:
            if key in skip:
                continue
            if key == "mesh.level":
                parts.append(f"{value} mesh")
            elif key == "model.nu_max":
                parts.append(f"nuMax {format_value(value)}")
            else:
                parts.append(f"{key.split('.', 1)[1]} {format_value(value)}")
        return ", ".join(parts) if parts else "the scene as it is"


def case_name(settings: Sequence[tuple[str, Any]], prefix: str = "") -> str:
    """The directory name of a case: its values, a key's section added where two axes
    share a short name."""
    shorts = [k.split(".", 1)[1] for k, _ in settings]
    parts = [prefix] if prefix else []
    for key, value in settings:
        short = key.split(".", 1)[1]
        if key == "mesh.level":
            parts.append(str(value))
            continue
        tag = short if shorts.count(short) == 1 else key.replace(".", "-")
        parts.append(f"{tag}-{format_value(value)}")
    return re.sub(r"[^A-Za-z0-9.+=_-]", "_", "_".join(parts))


def matrix_specs(axes: Sequence[Axis]) -> list[CaseSpec]:
    """Every combination of the axes, in order (the first axis varies slowest)."""
    keys = [a.key for a in axes]
    if len(set(keys)) != len(keys):
        dup = next(k for k in keys if keys.count(k) > 1)
        msg = f"{dup} is given twice (--mesh, --nu-max and --vary each set one key)"
        raise StudyError(msg)
    out = []
    for combo in product(*(a.values for a in axes)):
        settings = tuple(zip(keys, combo, strict=True))
        out.append(CaseSpec(case_name(settings), settings))
    return out
