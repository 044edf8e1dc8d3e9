"""Reading and checking the lab data that ``foam-bulk fit`` works from.

Two CSV files (comment lines start with ``#``, blank lines are skipped, the first other
line is the header, columns in any order):

- shear test, one row per measured point: ``locus,kind,sigma,tau,rho_b``. ``kind`` is
  ``preshear`` (exactly one per locus; carries ``rho_b`` [kg/m3], the bulk density after
  consolidation) or ``shear`` (at least 2 per locus, at normal stresses below the
  pre-shear one; ``rho_b`` may be empty). Stresses in Pa, or in kPa when the header says
  ``sigma_kPa``/``tau_kPa``.
- lambda-meter, one row per load step: ``sigma_v,sigma_h,rho_b`` (Pa, or ``_kPa``).

Everything read is converted to SI (Pa, kg/m3). Bad data raises :class:`ShearDataError` or
:class:`CompactionDataError` with a one-line ``file:line: ...`` message that names the
value and what was expected.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from foam_bulk.errors import CompactionDataError, ShearDataError
from foam_bulk.model.synthetic import SyntheticLocus

__all__ = [
    "CompactionData",
    "LoadStep",
    "Locus",
    "ShearData",
    "ShearPoint",
    "compaction_csv_text",
    "parse_compaction_csv",
    "parse_shear_csv",
    "read_compaction_csv",
    "read_shear_csv",
    "shear_csv_text",
]

SHEAR_COLUMNS = ("locus", "kind", "sigma", "tau", "rho_b")
COMPACTION_COLUMNS = ("sigma_v", "sigma_h", "rho_b")
_STRESS = {"sigma", "tau", "sigma_v", "sigma_h"}


@dataclass(frozen=True)
class ShearPoint:
    """A point of a yield locus: normal and shear stress [Pa], and its line in the file."""

    sigma: float
    tau: float
    line: int


@dataclass(frozen=True)
class Locus:
    """One yield locus: the pre-shear point, its bulk density and the shear points."""

    name: str
    sigma_pre: float  #: [Pa]
    tau_pre: float  #: [Pa]
    rho_b: float  #: bulk density after consolidation [kg/m3]
    line: int  #: line of the pre-shear row
    shear: tuple[ShearPoint, ...]

    @property
    def sigma(self) -> NDArray[np.float64]:
        """Normal stresses of the shear points [Pa]."""
        return np.array([p.sigma for p in self.shear])

    @property
    def tau(self) -> NDArray[np.float64]:
        """Shear stresses of the shear points [Pa]."""
        return np.array([p.tau for p in self.shear])

    @property
    def lines(self) -> str:
        """The locus' line range in its file, e.g. ``lines 3-7``."""
        nums = [self.line, *(p.line for p in self.shear)]
        return f"lines {min(nums)}-{max(nums)}"


@dataclass(frozen=True)
class ShearData:
    """A shear-test file: its yield loci in file order."""

    source: str
    loci: tuple[Locus, ...]


@dataclass(frozen=True)
class LoadStep:
    """A lambda-meter load step: vertical, horizontal stress [Pa], bulk density [kg/m3]."""

    sigma_v: float
    sigma_h: float
    rho_b: float
    line: int


@dataclass(frozen=True)
class CompactionData:
    """A lambda-meter file: its load steps in file order."""

    source: str
    steps: tuple[LoadStep, ...]

    def array(self, name: str) -> NDArray[np.float64]:
        """One column (``sigma_v``, ``sigma_h`` or ``rho_b``) as an array in SI units."""
        return np.array([getattr(s, name) for s in self.steps], dtype=float)


# --------------------------------------------------------------------------------------
# Generic CSV reading
# --------------------------------------------------------------------------------------

ErrorType = type[ShearDataError] | type[CompactionDataError]


def _rows(text: str) -> Iterable[tuple[int, list[str]]]:
    """(line number, stripped fields) of the lines that are neither blank nor comments."""
    for num, raw in enumerate(text.splitlines(), start=1):
        stripped = raw.strip()
        if not stripped or stripped.startswith("#"):
            continue
        fields = next(csv.reader([stripped]))
        yield num, [f.strip() for f in fields]


def _header(num: int, fields: list[str], wanted: Sequence[str], source: str,
            err: ErrorType) -> dict[str, tuple[int, float]]:
    """Map each wanted column to (index, unit factor to SI)."""
    expected = ",".join(wanted) + " (stresses in Pa, or with a _kPa suffix in kPa)"
    found: dict[str, tuple[int, float]] = {}
    spelled: dict[str, str] = {}
    for i, name in enumerate(fields):
        key, factor = name.lower(), 1.0
        for suffix, f in (("_kpa", 1000.0), ("_pa", 1.0)):
            if key.endswith(suffix) and key[: -len(suffix)] in _STRESS:
                key, factor = key[: -len(suffix)], f
        if key not in wanted:
            msg = f"{source}:{num}: unknown column {name!r}; expected {expected}"
            raise err(msg)
        if key in found:
            msg = (f"{source}:{num}: column {key!r} given twice (as {spelled[key]!r} and "
                   f"{name!r}); expected each of {','.join(wanted)} once")
            raise err(msg)
        found[key], spelled[key] = (i, factor), name
    missing = [w for w in wanted if w not in found]
    if missing:
        msg = (f"{source}:{num}: header {','.join(fields)!r} lacks column(s) "
               f"{', '.join(repr(m) for m in missing)}; expected {expected}")
        raise err(msg)
    return found


def _value(text: str, column: str, factor: float, num: int, source: str, err: ErrorType,
           what: str) -> float:
    unit = "kPa" if factor == 1000.0 else ("Pa" if column in _STRESS else "kg/m3")
    shown = f"{column}_kPa" if factor == 1000.0 else column
    try:
        value = float(text)
    except ValueError:
        msg = (f"{source}:{num}: column {shown!r}: {text!r} is not a number; "
               f"expected {what} in {unit}")
        raise err(msg) from None
    if not math.isfinite(value):
        msg = f"{source}:{num}: column {shown!r}: {text!r} is not finite; expected {what} in {unit}"
        raise err(msg)
    if value <= 0.0:
        msg = (f"{source}:{num}: column {shown!r}: {text} {unit} is not positive; "
               f"expected {what} > 0")
        raise err(msg)
    return value * factor


def _num(x: float) -> str:
    """Shortest text that reads back as the same float (also for numpy scalars)."""
    return repr(float(x))


def _read(path: str | Path, err: ErrorType, what: str) -> str:
    try:
        return Path(path).read_text(encoding="utf-8-sig")
    except OSError as exc:
        msg = f"{path}: cannot read the file ({exc.strerror or exc}); expected {what}"
        raise err(msg) from exc
    except UnicodeDecodeError as exc:
        msg = f"{path}: not a UTF-8 text file ({exc.reason}); expected {what}"
        raise err(msg) from exc


# --------------------------------------------------------------------------------------
# Shear test
# --------------------------------------------------------------------------------------


class _ShearRows:
    """The rows of a shear-test file, gathered by locus as they are read."""

    def __init__(self, source: str, cols: dict[str, tuple[int, float]], header: list[str]
                 ) -> None:
        self.source, self.cols, self.header = source, cols, header
        self.order: list[str] = []
        self.pre: dict[str, tuple[float, float, float, int]] = {}
        self.shear: dict[str, list[ShearPoint]] = {}
        self.first_line: dict[str, int] = {}

    def add(self, num: int, fields: list[str]) -> None:
        """One row: a locus' preshear point (with rho_b) or one of its shear points."""
        source, cols, err = self.source, self.cols, ShearDataError
        if len(fields) != len(cols):
            msg = (f"{source}:{num}: {len(fields)} fields; expected {len(cols)} "
                   f"({','.join(self.header)})")
            raise err(msg)
        get = {name: fields[index] for name, (index, _) in cols.items()}
        name = get["locus"]
        if not name:
            msg = f"{source}:{num}: column 'locus' is empty; expected a label of the yield locus"
            raise err(msg)
        kind = get["kind"].lower()
        if kind not in ("preshear", "shear"):
            msg = f"{source}:{num}: column 'kind': {get['kind']!r}; expected 'preshear' or 'shear'"
            raise err(msg)
        sigma = _value(get["sigma"], "sigma", cols["sigma"][1], num, source, err,
                       "a normal stress")
        tau = _value(get["tau"], "tau", cols["tau"][1], num, source, err, "a shear stress")
        if name not in self.first_line:
            self.order.append(name)
            self.first_line[name] = num
            self.shear[name] = []
        if kind == "preshear":
            if name in self.pre:
                msg = (f"{source}:{num}: a second preshear row for locus {name!r} (the first is "
                       f"on line {self.pre[name][3]}); expected exactly one per locus")
                raise err(msg)
            if not get["rho_b"]:
                msg = (f"{source}:{num}: column 'rho_b' is empty on a preshear row; expected "
                       "the bulk density after consolidation in kg/m3")
                raise err(msg)
            rho = _value(get["rho_b"], "rho_b", 1.0, num, source, err, "a bulk density")
            self.pre[name] = (sigma, tau, rho, num)
        else:
            if get["rho_b"]:
                _value(get["rho_b"], "rho_b", 1.0, num, source, err, "a bulk density")
            self.shear[name].append(ShearPoint(sigma, tau, num))

    def locus(self, name: str) -> Locus:
        """A gathered locus, checked: one preshear row, 2 or more shear points below it."""
        source, err = self.source, ShearDataError
        points, first = self.shear[name], self.first_line[name]
        if name not in self.pre:
            last = max([first, *(p.line for p in points)])
            msg = (f"{source}: locus {name!r} (lines {first}-{last}) has no preshear "
                   "row; expected exactly one per locus, with its rho_b")
            raise err(msg)
        sigma_pre, tau_pre, rho, line = self.pre[name]
        if len(points) < 2:
            msg = (f"{source}:{line}: locus {name!r} has {len(points)} shear point(s); "
                   "expected at least 2 to draw its yield locus")
            raise err(msg)
        for p in points:
            if p.sigma >= sigma_pre:
                msg = (f"{source}:{p.line}: locus {name!r}: shear point at sigma = {p.sigma:g} Pa "
                       f">= the pre-shear normal stress {sigma_pre:g} Pa (line {line}); "
                       "expected shear points below it")
                raise err(msg)
        if len({p.sigma for p in points}) < 2:
            msg = (f"{source}:{points[0].line}: locus {name!r}: all shear points at sigma = "
                   f"{points[0].sigma:g} Pa; expected at least 2 different normal stresses")
            raise err(msg)
        return Locus(name, sigma_pre, tau_pre, rho, line, tuple(points))


def parse_shear_csv(text: str, source: str = "<shear>") -> ShearData:
    """Parse and check a shear-test CSV (see the module docstring); SI units out."""
    err = ShearDataError
    rows = iter(_rows(text))
    first = next(rows, None)
    if first is None:
        msg = f"{source}: no header line; expected columns {','.join(SHEAR_COLUMNS)}"
        raise err(msg)
    gathered = _ShearRows(source, _header(*first, SHEAR_COLUMNS, source, err), first[1])
    for num, fields in rows:
        gathered.add(num, fields)
    loci = [gathered.locus(name) for name in gathered.order]
    if len(loci) < 2:
        names = ", ".join(repr(lo.name) for lo in loci) or "none"
        msg = (f"{source}: {len(loci)} yield locus ({names}); expected at least 2 at different "
               "consolidation stresses to fit eqs 5-7")
        raise err(msg)
    return ShearData(source, tuple(loci))


def read_shear_csv(path: str | Path) -> ShearData:
    """Read and check a shear-test CSV file."""
    return parse_shear_csv(_read(path, ShearDataError, "a shear-test CSV"), str(path))


def shear_csv_text(loci: Sequence[SyntheticLocus] | ShearData, comment: str = "",
                   kPa: bool = False) -> str:
    """A shear-test CSV (Pa, or kPa) of forward-model loci or of read data; exact round trip.

    ``comment`` lines are written as ``# ...`` above the header.
    """
    f = 1000.0 if kPa else 1.0
    lines = [f"# {c}".rstrip() for c in comment.splitlines()]
    lines.append("locus,kind,sigma_kPa,tau_kPa,rho_b" if kPa else "locus,kind,sigma,tau,rho_b")
    if isinstance(loci, ShearData):
        items = [(lo.name, lo.sigma_pre, lo.tau_pre, lo.rho_b, [(p.sigma, p.tau) for p in lo.shear])
                 for lo in loci.loci]
    else:
        items = [(sl.name, sl.sigma_pre, sl.tau_pre, sl.rho_b, list(sl.shear)) for sl in loci]
    for name, sigma_pre, tau_pre, rho_b, points in items:
        lines.append(f"{name},preshear,{_num(sigma_pre / f)},{_num(tau_pre / f)},{_num(rho_b)}")
        lines += [f"{name},shear,{_num(s / f)},{_num(t / f)}," for s, t in points]
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------------------
# Lambda-meter
# --------------------------------------------------------------------------------------


def parse_compaction_csv(text: str, source: str = "<lambda>") -> CompactionData:
    """Parse and check a lambda-meter CSV (see the module docstring); SI units out."""
    err = CompactionDataError
    rows = iter(_rows(text))
    first = next(rows, None)
    if first is None:
        msg = f"{source}: no header line; expected columns {','.join(COMPACTION_COLUMNS)}"
        raise err(msg)
    cols = _header(*first, COMPACTION_COLUMNS, source, err)
    steps = []
    what = {"sigma_v": "a vertical stress", "sigma_h": "a horizontal stress",
            "rho_b": "a bulk density"}
    for num, fields in rows:
        if len(fields) != len(cols):
            msg = (f"{source}:{num}: {len(fields)} fields; expected {len(cols)} "
                   f"({','.join(first[1])})")
            raise err(msg)
        v = {k: _value(fields[i], k, fac, num, source, err, what[k])
             for k, (i, fac) in cols.items()}
        steps.append(LoadStep(v["sigma_v"], v["sigma_h"], v["rho_b"], num))
    if not steps:
        msg = f"{source}: no load steps after the header; expected one row per load step"
        raise err(msg)
    return CompactionData(source, tuple(steps))


def read_compaction_csv(path: str | Path) -> CompactionData:
    """Read and check a lambda-meter CSV file."""
    return parse_compaction_csv(_read(path, CompactionDataError, "a lambda-meter CSV"),
                                str(path))


def compaction_csv_text(steps: Sequence[tuple[float, float, float]] | CompactionData,
                        comment: str = "", kPa: bool = False) -> str:
    """A lambda-meter CSV of ``(sigma_v, sigma_h, rho_b)`` rows (SI in); exact round trip."""
    f = 1000.0 if kPa else 1.0
    lines = [f"# {c}".rstrip() for c in comment.splitlines()]
    lines.append("sigma_v_kPa,sigma_h_kPa,rho_b" if kPa else "sigma_v,sigma_h,rho_b")
    rows = ([(s.sigma_v, s.sigma_h, s.rho_b) for s in steps.steps]
            if isinstance(steps, CompactionData) else steps)
    lines += [f"{_num(sv / f)},{_num(sh / f)},{_num(rho)}" for sv, sh, rho in rows]
    return "\n".join(lines) + "\n"
