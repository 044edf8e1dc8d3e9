"""The column's rest watch: low kinetic energy alone is not rest while the front moves."""

from __future__ import annotations

from pathlib import Path

from foam_bulk.run.rest import FLOOR_OBJECT, FRONT_WINDOW, KE_OBJECT, REST_RATIO, RestWatch


def _case(tmp_path: Path, floor: bool) -> Path:
    (tmp_path / "system").mkdir()
    objects = KE_OBJECT + (f"\n{FLOOR_OBJECT}" if floor else "")
    (tmp_path / "system/controlDict").write_text(f"functions {{ {objects} }}\n")
    for name in (KE_OBJECT, FLOOR_OBJECT):
        (tmp_path / "postProcessing" / name / "0").mkdir(parents=True)
    return tmp_path


def _append(case: Path, name: str, rows: list[tuple[float, float]]) -> None:
    dat = case / "postProcessing" / name / "0" / "values.dat"
    header = "" if dat.exists() else "# Time value\n"
    with dat.open("a") as f:
        f.write(header)
        f.writelines(f"{t:.6g}\t{v:.8g}\n" for t, v in rows)


def _collapse(t_end: float, dt: float = 2e-3) -> list[tuple[float, float]]:
    """A kinetic energy that peaks at 0.1 s and falls 1e4-fold by 0.4 s."""
    n = round(t_end / dt)
    return [(i * dt, (i * dt / 0.1) if i * dt < 0.1 else 10 ** (-(i * dt - 0.1) / 0.075))
            for i in range(1, n + 1)]


def test_a_moving_front_is_not_at_rest(tmp_path: Path) -> None:
    case = _case(tmp_path, floor=True)
    watch = RestWatch.of(case)
    assert watch is not None
    energy = _collapse(0.5)
    _append(case, KE_OBJECT, energy)
    assert energy[-1][1] < REST_RATIO * max(v for _t, v in energy)
    # the front spreads at a steady rate to 0.5 s: the energy is low, the area grows 4 %/0.05 s
    _append(case, FLOOR_OBJECT, [(t, 1.0 + 0.8 * t) for t, _v in energy])
    assert not watch.at_rest()
    # then it stands: once a window's worth of standing rows follows, the watch says rest
    later = [(0.5 + i * 2e-3, 1e-6) for i in range(1, 31)]
    _append(case, KE_OBJECT, later)
    _append(case, FLOOR_OBJECT, [(t, 1.4) for t, _v in later])
    assert later[-1][0] - 0.5 > FRONT_WINDOW
    assert watch.at_rest()
    assert "area on the floor changed by 0 %" in watch.reason()


def test_without_the_floor_object_the_energy_decides(tmp_path: Path) -> None:
    case = _case(tmp_path, floor=False)
    watch = RestWatch.of(case)
    assert watch is not None
    _append(case, KE_OBJECT, _collapse(0.5))
    assert watch.at_rest() and "floor" not in watch.reason()
