"""Typed JSON records: dataclasses whose fields carry their unit and description.

A field of a :class:`Record` is declared with :func:`key` (unit, one-line description;
``omit_none``: left out of the JSON when None). :meth:`Record.as_json` writes the fields
in their declared order (nested records, numpy arrays and NaN made JSON-safe);
:meth:`Record.from_json` reads them back, typed: a ``float`` field that JSON holds as
null (NaN has no JSON form) becomes NaN, a ``float | None`` one stays None, an array
field becomes a float array with NaN for null.
"""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from collections.abc import Mapping
from typing import Any, ClassVar, Self

import numpy as np

from foam_bulk._util import json_safe
from foam_bulk.errors import ReportError

__all__ = ["Record", "key"]

SCHEMA_HINT = "foam-bulk report (schema foam-bulk/report/1)"


def key(unit: str, doc: str, *, listed: bool = False, text: str = "", omit_none: bool = False,
        default: Any = dataclasses.MISSING) -> Any:
    """A record field: its ``unit`` ("-" for a ratio, "" for text or a record) and a
    one-line ``doc``; ``listed``: named in report.json's ``units``, there as ``text`` (else
    the unit)."""
    meta = {"unit": unit, "doc": doc, "listed": listed, "text": text or unit,
            "omit_none": omit_none}
    if default is dataclasses.MISSING:
        return dataclasses.field(metadata=meta)
    if isinstance(default, list | dict):
        return dataclasses.field(metadata=meta, default_factory=lambda: type(default)(default))
    return dataclasses.field(metadata=meta, default=default)


class Record:
    """Base of the typed records of report.json (see the module)."""

    __dataclass_fields__: ClassVar[dict[str, dataclasses.Field[Any]]]

    def as_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if value is None and f.metadata.get("omit_none"):
                continue
            out[f.name] = _to_json(value)
        return out

    @classmethod
    def from_json(cls, obj: Mapping[str, Any], where: str = "") -> Self:
        """The record of its JSON object ``obj`` (``where``: its key, for messages)."""
        if not isinstance(obj, Mapping):
            msg = f"{where or cls.__name__}: {type(obj).__name__}, expected a JSON object"
            raise ReportError(msg)
        hints = typing.get_type_hints(cls)
        kwargs: dict[str, Any] = {}
        for f in dataclasses.fields(cls):
            name = f"{where}.{f.name}" if where else f.name
            if f.name in obj:
                try:
                    kwargs[f.name] = _from_json(hints[f.name], obj[f.name], name)
                except (TypeError, ValueError) as exc:
                    msg = f"{name} = {obj[f.name]!r:.60}: {exc}"
                    raise ReportError(msg) from None
            elif f.metadata.get("omit_none"):
                kwargs[f.name] = None
            elif f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
                msg = f"no key {name!r}: expected a report.json of {SCHEMA_HINT}"
                raise ReportError(msg)
        return cls(**kwargs)

    @classmethod
    def keys_table(cls, prefix: str = "") -> list[tuple[str, str, str]]:
        """(key, unit, description) of every field; a nested record's fields as ``a.b``,
        those of a mapping of records as ``a.*.b``."""
        hints = typing.get_type_hints(cls)
        rows: list[tuple[str, str, str]] = []
        for f in dataclasses.fields(cls):
            name = f"{prefix}{f.name}"
            rows.append((name, f.metadata.get("unit", ""), f.metadata.get("doc", "")))
            nested = _record_type(hints[f.name])
            if nested is not None:
                mapping = typing.get_origin(hints[f.name]) is dict
                rows += nested.keys_table(name + (".*." if mapping else "."))
        return rows


def _to_json(value: Any) -> Any:
    if isinstance(value, Record):
        return value.as_json()
    if isinstance(value, Mapping):
        return {str(k): _to_json(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_to_json(v) for v in value]
    return json_safe(value)


def _record_type(tp: Any) -> type[Record] | None:
    """The Record class of a field's type (also of ``X | None``, ``dict[str, X]``)."""
    for arg in (tp, *typing.get_args(tp)):
        if isinstance(arg, type) and issubclass(arg, Record):
            return arg
    return None


def _from_json(tp: Any, value: Any, where: str) -> Any:
    origin, args = typing.get_origin(tp), typing.get_args(tp)
    if origin in (typing.Union, types.UnionType):
        rest = [a for a in args if a is not type(None)]
        return None if value is None else _from_json(rest[0], value, where)
    if isinstance(tp, type) and issubclass(tp, Record):
        return tp.from_json(value, where)
    if origin is np.ndarray:
        return np.array([math.nan if v is None else v for v in value], dtype=float)
    if origin is list:
        return [_from_json(args[0], v, f"{where}[{i}]") for i, v in enumerate(value)]
    if origin is dict:
        return {k: _from_json(args[1], v, f"{where}.{k}") for k, v in value.items()}
    if tp is float:
        return math.nan if value is None else float(value)
    if tp is int:
        return int(value)
    return value
