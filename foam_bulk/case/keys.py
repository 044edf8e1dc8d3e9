"""The types of the scene's schema (:mod:`foam_bulk.case.schema`): :class:`Key`, one key's
type, unit, default and check; :class:`Setting`, one resolved value with its unit and
source; :data:`REQUIRED`; and the checks the keys use."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

__all__ = ["REQUIRED", "Key", "Setting", "Source", "at_least", "in_range", "nonneg", "pos"]

Source = str


@dataclass(frozen=True)
class Setting:
    """One value of a scene with its unit and where it came from."""

    value: Any
    unit: str
    source: Source

    def as_json(self) -> dict[str, Any]:
        return {"value": self.value, "unit": self.unit, "source": self.source}


@dataclass(frozen=True)
class Key:
    """One key of a scene: its type, unit (SI), default, allowed values and meaning.

    ``default`` is :data:`REQUIRED`, a value, or None (the scene derives it, ``doc`` says
    how); ``check`` tests a number, ``expect`` says in words what it allows.
    """

    kind: str  # "float", "int", "str", "bool", "cap"
    unit: str = "-"
    default: Any = None  # REQUIRED, a value, or None (derived)
    choices: tuple[str, ...] = ()
    check: Callable[[float], bool] | None = None
    expect: str = ""
    doc: str = ""


#: the default of a key the scene must give
REQUIRED = object()


def pos(x: float) -> bool:
    return x > 0


def nonneg(x: float) -> bool:
    return x >= 0


def in_range(low: float, high: float, *, low_open: bool = False, high_open: bool = False
           ) -> Callable[[float], bool]:
    """A check that x lies in [low, high], either end open when asked."""
    def check(x: float) -> bool:
        above = x > low if low_open else x >= low
        below = x < high if high_open else x <= high
        return above and below
    return check


def at_least(low: float) -> Callable[[float], bool]:
    return lambda x: x >= low
