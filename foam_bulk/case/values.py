"""Reading a scene file against its schema: TOML, typed values, unknown keys.

:func:`read_toml` reads the file, :func:`scene_values` checks every section and key of it
against :data:`foam_bulk.case.schema.SPEC` (an unknown one gets a did-you-mean) and types
and checks each value (:func:`typed_value`), with the overrides of the command line; the
result is each key's value (None where the scene derives it) and its
:class:`~foam_bulk.case.schema.Setting` record. :func:`parse_set` reads one
``SECTION.KEY=VALUE`` override of the command line.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from foam_bulk._util import did_you_mean
from foam_bulk.case.schema import REQUIRED, SPEC, Key, Setting
from foam_bulk.errors import SceneError

__all__ = ["parse_set", "parse_value", "read_toml", "scene_key", "scene_values", "typed_value"]


def typed_value(where: str, key: Key, value: Any) -> Any:
    kind = key.kind
    ok: bool
    if kind == "float":
        ok = isinstance(value, int | float) and not isinstance(value, bool)
        value = float(value) if ok else value
        what = f"a number in {key.unit}" if key.unit not in ("", "-") else "a number"
        if ok and not math.isfinite(value):
            msg = f"{where} = {value}: expected a finite number" + what.removeprefix("a number")
            raise SceneError(msg)
    elif kind == "int":
        ok = isinstance(value, int) and not isinstance(value, bool)
        what = "a whole number"
    elif kind == "bool":
        ok = isinstance(value, bool)
        what = "true or false"
    elif kind == "cap":
        ok = isinstance(value, bool) or value == "auto"
        what = key.expect
    else:
        ok = isinstance(value, str)
        what = "a string"
    if not ok:
        msg = f"{where} = {value!r}: expected {what}"
        raise SceneError(msg)
    if key.choices and value not in key.choices:
        msg = f"{where} = {value!r}: expected one of {', '.join(repr(c) for c in key.choices)}"
        hint = did_you_mean(str(value), list(key.choices), fallback=False)
        raise SceneError(f"{msg}\n{hint}" if hint else msg)
    if key.check is not None and not key.check(value):
        unit = f" {key.unit}" if key.unit not in ("", "-", "cells", "iterations") else ""
        msg = f"{where} = {value}{unit}: expected {key.expect}"
        raise SceneError(msg)
    return value


def read_toml(path: Path) -> dict[str, Any]:
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        msg = f"{path}: scene file not found"
        raise SceneError(msg) from None
    except OSError as exc:
        msg = f"{path}: cannot read the scene file ({exc.strerror})"
        raise SceneError(msg) from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        msg = f"{path}: not valid TOML: {exc}"
        raise SceneError(msg) from None


def scene_values(
    path: Path, raw: Mapping[str, Any], overrides: Mapping[str, Any]
) -> tuple[dict[str, Any], dict[str, Setting]]:
    """Checked values of every key (None where derived later) and their records."""
    name = path.name
    _check_known(name, raw)
    values: dict[str, Any] = {}
    records: dict[str, Setting] = {}
    skip = _other_geometry(name, raw)
    for section, keys in SPEC.items():
        given = raw.get(section, {})
        if section == skip:
            values.update({f"{section}.{key}": None for key in keys})
            continue
        for key, spec in keys.items():
            dotted = f"{section}.{key}"
            if dotted in overrides:
                value, source = overrides[dotted]
                value = typed_value(f"{source}: {section}.{key}", spec, value)
            elif key in given:
                value = typed_value(f"{name}: [{section}] {key}", spec, given[key])
                source = name
            elif spec.default is REQUIRED:
                what = f"a number in {spec.unit}" if spec.kind == "float" else f"a {spec.kind}"
                msg = f"{name}: [{section}] {key} is missing: expected {what}"
                raise SceneError(msg)
            else:
                value, source = spec.default, "default"
            values[dotted] = value
            if value is not None:
                records[dotted] = Setting(value, spec.unit, source)
    return values, records


def _other_geometry(name: str, raw: Mapping[str, Any]) -> str:
    """The geometry section a scene does not have: [column] in place of [silo], or not."""
    if "column" in raw and "silo" in raw:
        msg = f"{name}: [silo] and [column]: expected one of them (a silo or a column)"
        raise SceneError(msg)
    return "silo" if "column" in raw else "column"


def _check_known(name: str, raw: Mapping[str, Any]) -> None:
    """Every section and key of the file is in the schema (else a did-you-mean)."""
    for section in raw:
        if section not in SPEC:
            msg = f"{name}: unknown section [{section}]"
            raise SceneError(f"{msg}\n{did_you_mean(section, list(SPEC))}")
        if not isinstance(raw[section], Mapping):
            msg = f"{name}: {section} = {raw[section]!r}: expected a table [{section}]"
            raise SceneError(msg)
        for key in raw[section]:
            if key not in SPEC[section]:
                msg = f"{name}: [{section}] unknown key '{key}'"
                raise SceneError(f"{msg}\n{did_you_mean(key, list(SPEC[section]))}")


def scene_key(key: str, where: str, extra: Mapping[str, Key] | None = None) -> Key:
    """The schema entry of a dotted ``SECTION.KEY`` (or of one of ``extra``'s keys), else a
    one-line SceneError with the closest key."""
    if extra and key in extra:
        return extra[key]
    if "." not in key:
        msg = f"{where}: key {key!r}: expected SECTION.KEY, e.g. solver.iterations"
        raise SceneError(msg)
    section, name = key.split(".", 1)
    if section not in SPEC:
        msg = f"{where}: unknown section [{section}]"
        raise SceneError(f"{msg}\n{did_you_mean(section, list(SPEC))}")
    if name not in SPEC[section]:
        own = [k.split(".", 1)[1] for k in extra or {} if k.startswith(f"{section}.")]
        known = [*SPEC[section], *own]
        msg = f"{where}: unknown key '{name}' in [{section}]"
        raise SceneError(f"{msg}\n{did_you_mean(name, known)}")
    return SPEC[section][name]


def parse_value(where: str, key: Key, raw: str) -> Any:
    """A value given as text on the command line, typed and checked as ``key``'s: a TOML
    value (a number, true or false, a quoted string), else the text itself
    (``outlet.type=free``)."""
    text = raw.strip()
    if key.kind in ("bool", "cap") and text.lower() in ("yes", "on", "no", "off"):
        text = "true" if text.lower() in ("yes", "on") else "false"
    try:
        value: Any = tomllib.loads(f"value = {text}")["value"]
    except tomllib.TOMLDecodeError:
        value = text
    if key.kind == "str" and not isinstance(value, str):
        value = text
    if key.kind == "int" and isinstance(value, float) and value.is_integer():
        value = int(value)  # 2e3 iterations
    return typed_value(where, key, value)


def parse_set(text: str, flag: str = "--set") -> tuple[str, Any]:
    """``SECTION.KEY=VALUE`` (the ``--set`` option) as the dotted key and its typed value;
    unknown sections and keys get a did-you-mean."""
    where = f"{flag} {text}"
    if "=" not in text:
        msg = f"{where}: expected SECTION.KEY=VALUE, e.g. mesh.level=medium"
        raise SceneError(msg)
    key, raw = (part.strip() for part in text.split("=", 1))
    return key, parse_value(f"{flag} {key}", scene_key(key, where), raw)
