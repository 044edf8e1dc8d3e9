"""ReportNumbers: report.json as typed records (no OpenFOAM).

The fixture is a report.json as foam-bulk report wrote it (the paper silo, coarse mesh,
480 cells). Reading it typed and writing it again must give the same JSON, every key it
holds must be a field with a unit and a description, and a missing key must be named.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from foam_bulk.errors import ReportError
from foam_bulk.post.numbers import ReportNumbers, WallProfile

FIXTURE = Path(__file__).parent / "data" / "report-paper.json"


@pytest.fixture()
def report() -> dict[str, Any]:
    return dict(json.loads(FIXTURE.read_text()))


def _keys(obj: Any, prefix: str = "") -> set[str]:
    """Every key of a JSON object, nested ones as a.b (a mapping of records as a.*.b)."""
    out: set[str] = set()
    if not isinstance(obj, dict):
        return out
    for k, v in obj.items():
        name = f"{prefix}{k}"
        out.add(name)
        if prefix.endswith("load_cases.") or prefix.endswith("units."):
            continue
        if k == "load_cases":
            for case in v.values():
                out |= _keys(case, f"{name}.*.")
        elif k not in ("sources", "units"):
            out |= _keys(v, f"{name}.")
    return out


def test_read_and_written_again_is_the_same_json(report: dict[str, Any]) -> None:
    numbers = ReportNumbers.from_json(report)
    again = numbers.as_json()
    assert again == report
    assert list(again) == list(report)  # the same order of keys, units too
    assert list(again["units"]) == list(report["units"])


def test_typed_values(report: dict[str, Any]) -> None:
    n = ReportNumbers.from_json(report)
    assert n.converged is True and n.cells == 480 and isinstance(n.time, float)
    assert n.ratio_to_janssen == pytest.approx(n.max_shaft_vertical_stress_Pa
                                               / n.janssen_model_consistent_max_vertical_stress_Pa)
    assert n.en1991 is not None and n.en1991.load_cases["vertical"].K == pytest.approx(
        report["en1991"]["load_cases"]["vertical"]["K"])
    assert n.profiles is not None
    wall = n.profiles.wall
    assert isinstance(wall, WallProfile) and wall.height_m.dtype == float
    assert len(wall.height_m) == len(wall.part) == 60
    # the hopper has no Janssen curve: null in JSON, NaN in the array
    hopper = np.array(wall.part) == "hopper"
    assert wall.janssen_model_consistent_normal_Pa is not None
    assert np.isnan(wall.janssen_model_consistent_normal_Pa[hopper]).all()
    assert np.isfinite(wall.janssen_model_consistent_normal_Pa[~hopper]).all()


def test_null_is_nan_for_a_number_and_none_where_it_does_not_apply(
        report: dict[str, Any]) -> None:
    report["transition_wall_normal_stress_Pa"] = None  # a float field: no finite number
    n = ReportNumbers.from_json(report)
    assert math.isnan(n.transition_wall_normal_stress_Pa)
    assert n.beverloo_mass_flow_rate_kg_s is None  # float | None: no particle size
    assert n.as_json()["transition_wall_normal_stress_Pa"] is None


def test_every_key_is_a_field_with_unit_and_description(report: dict[str, Any]) -> None:
    table = {name: (unit, doc) for name, unit, doc in ReportNumbers.keys_table()}
    table["units"] = ("", "derived")
    missing = _keys(report) - set(table)
    assert not missing, missing
    assert all(doc for _unit, doc in table.values())
    for name, (unit, _doc) in table.items():  # the units the key names say
        if name.endswith("_Pa"):
            assert unit == "Pa", name
        elif name.endswith("_m") and not name.endswith((".K_m", ".mu_m")):  # means, not m
            assert unit == "m", name
    # report.json's units are the fields' own
    units = ReportNumbers.from_json(report).units
    assert units == report["units"]
    assert all(units[k] == "Pa" for k in units if k.endswith("_Pa"))


def test_a_mapping_of_the_json_keys_for_readers_by_name(report: dict[str, Any]) -> None:
    n = ReportNumbers.from_json(report)
    assert n["ratio_to_janssen"] == report["ratio_to_janssen"]
    assert n["en1991"] == report["en1991"] and n.get("no such key") is None
    assert list(n) == [k for k in report if k != "schema"]
    scalars = {k for k, v in n.items() if isinstance(v, int | float | str | bool)}
    assert "max_shaft_vertical_stress_Pa" in scalars and "schema" not in scalars


def test_a_report_of_an_earlier_foam_bulk_reads(report: dict[str, Any]) -> None:
    """report.json before the keys of the write, divergence, NaN, mesh and outlet."""
    for name in ("last_written_time", "diverged_at_iteration", "non_finite_values",
                 "cells_per_length_scale", "outlet"):
        del report[name]
    n = ReportNumbers.from_json(report)
    assert n.is_last_write and n.diverged_at_iteration is None and n.non_finite_values == {}
    assert n.outlet is None and n.cells_per_length_scale is None
    assert n.max_shaft_vertical_stress_Pa == report["max_shaft_vertical_stress_Pa"]


def test_a_missing_or_wrong_key_is_named(report: dict[str, Any]) -> None:
    del report["profiles"]["section"]["depth_m"]
    with pytest.raises(ReportError, match=r"no key 'profiles\.section\.depth_m'"):
        ReportNumbers.from_json(report)
    report = json.loads(FIXTURE.read_text())
    report["cells"] = "many"
    with pytest.raises(ReportError, match=r"^cells = 'many': "):
        ReportNumbers.from_json(report)
