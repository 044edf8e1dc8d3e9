"""A bulk solid of the seed paper's cone-cap model and its file, ``material.json``.

:class:`Material` holds the parameters of eqs 3-7 (:class:`DruckerPrager`), the
lambda-meter's results (eqs 9, 10) and where they came from (the yield loci, the fit's
quality and warnings). ``foam-bulk fit`` writes it as JSON of schema
``foam-bulk/material/1`` and the rest of foam-bulk reads it with :func:`load_material`.
The equations themselves are :mod:`foam_bulk.model.drucker_prager`'s; this module offers
the ones other layers use (eq 2's viscosity, eq 5 inverted, eq 11) under its name too.

Units are SI throughout: stresses and pressures in Pa, densities in kg/m3, angles in rad
(except keys ending in ``_deg``).

A material may have no cap: when no cap (eq 13) passes through the lambda-meter's
compaction points (the uniaxial compaction of a free-flowing, cohesionless material runs
close to the cone, so its compaction point lies as high as the top of any cap, the cone at
p_e, or higher), ``foam-bulk fit``
writes ``drucker_prager.R0`` and ``GammaR`` (and each locus' ``R``) as null and the key
``cap_undetermined`` with which loci and why. Such a material is the cone alone (eqs 3,
5, 6): it runs in every scene that does not need the cap (state critical, or the cap off).
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, cast

import numpy as np
from numpy.typing import NDArray

from foam_bulk._util import json_safe
from foam_bulk.errors import FitError
from foam_bulk.model.drucker_prager import (
    Real,
    apparent_viscosity,
    cap_R,
    cohesion_d,
    p_of_rho_b,
    phi_i_of_tan_phi_beta,
    q0_cone_cap,
    rho_b_of_p,
    tan_phi_beta_of_phi_i,
)

__all__ = [
    "SCHEMA",
    "Compaction",
    "DruckerPrager",
    "LocusParameters",
    "Material",
    "apparent_viscosity",
    "load_material",
    "material_from_json",
    "material_to_json",
    "p_of_rho_b",
    "pe_range",
    "phi_i_of_tan_phi_beta",
    "tan_phi_beta_of_phi_i",
]

#: value of the ``schema`` key of material.json
SCHEMA = "foam-bulk/material/1"


@dataclass(frozen=True)
class DruckerPrager:
    """Parameters of the cone-cap model (eqs 3-7): cone, hardening of d, density, cap."""

    tan_phi_beta: float  #: cone slope [-] (eq 3, 11)
    d0: float  #: equivalent cohesion at p_e = 0 [Pa] (eq 6)
    md: float  #: slope of d over p_e [-] (eq 6)
    rho_b0: float  #: steady-state bulk density at p0 [kg/m3] (eq 5)
    Gamma: float  #: compressibility [-] (eq 5)
    R0: float | None  #: cap parameter at p0 [-] (eq 7); None: not determined
    GammaR: float | None  #: slope of R over ln(p_e/p0) [-] (eq 7); None: not determined


@dataclass(frozen=True)
class Compaction:
    """Lambda-meter results (eqs 9, 10)."""

    lambda_: float  #: horizontal to vertical stress ratio [-] (eq 9); JSON key "lambda"
    rho_b_lambda: float  #: compaction bulk density at p_lambda = p0 [kg/m3] (eq 10)
    Gamma_lambda_only: float  #: Gamma from the lambda-meter alone [-] (consistency check)


@dataclass(frozen=True)
class LocusParameters:
    """What one yield locus gives (sec 3.1, 4); stresses in Pa, rho_b in kg/m3."""

    locus: str
    phi_i_deg: float
    c: float
    sigma1: float
    sigma2: float
    fc: float
    ffc: float | None  #: sigma1/fc; None when fc <= 0 (cohesionless within the data)
    tan_phi_beta: float
    d: float
    p_e: float
    rho_b: float
    p_lambda: float
    q_lambda: float
    R: float | None  #: None: no cap passes through this locus' compaction point (eq 13)
    sigma_pre: float = math.nan
    tau_pre: float = math.nan


_LOCUS_KEYS = ("phi_i_deg", "c", "sigma1", "sigma2", "fc", "ffc", "tan_phi_beta", "d", "p_e",
               "rho_b", "p_lambda", "q_lambda", "R")
_DP_KEYS = ("tan_phi_beta", "d0", "md", "rho_b0", "Gamma", "R0", "GammaR")


@dataclass(frozen=True)
class Material:
    """A bulk solid described by the cone-cap model, as stored in material.json.

    ``compaction``, ``loci``, ``fit_quality`` and ``warnings`` record where the parameters
    came from (``foam-bulk fit``); a hand-written material may leave them out.
    ``cap_undetermined`` says why the fit could not determine the cap (R0, GammaR None).
    """

    rho_s: float  #: particle (solid) density [kg/m3]
    p0: float  #: reference pressure of eqs 5, 7, 10 [Pa]
    drucker_prager: DruckerPrager
    compaction: Compaction | None = None
    loci: tuple[LocusParameters, ...] = ()
    fit_quality: Mapping[str, Any] = field(default_factory=dict)
    warnings: tuple[str, ...] = ()
    cap_undetermined: str | None = None

    @property
    def has_cap(self) -> bool:
        """The material has a cap (eqs 4, 7): R0 and GammaR are known."""
        return self.drucker_prager.R0 is not None and self.drucker_prager.GammaR is not None

    def d(self, p_e: Real) -> Real:
        """Equivalent cohesion [Pa] at steady-state pressure p_e [Pa] (eq 6)."""
        dp = self.drucker_prager
        return cohesion_d(p_e, dp.d0, dp.md)

    def R(self, p_e: Real) -> Real:
        """Cap parameter [-] at p_e [Pa] (eq 7); :class:`FitError` without a cap."""
        dp = self.drucker_prager
        if dp.R0 is None or dp.GammaR is None:
            msg = f"the material has no cap: {self.cap_undetermined or 'R0 and GammaR are null'}"
            raise FitError(msg)
        return cap_R(p_e, dp.R0, dp.GammaR, self.p0)

    def rho_b(self, p_e: Real) -> Real:
        """Steady-state bulk density [kg/m3] at p_e [Pa] (eq 5)."""
        dp = self.drucker_prager
        return rho_b_of_p(p_e, dp.rho_b0, self.rho_s, dp.Gamma, self.p0)

    def p_e(self, rho_b: Real) -> Real:
        """Steady-state pressure p_e [Pa] that belongs to bulk density rho_b [kg/m3] (eq 5)."""
        dp = self.drucker_prager
        return p_of_rho_b(rho_b, dp.rho_b0, self.rho_s, dp.Gamma, self.p0)

    def q0(self, p: Real, p_e: float | NDArray[np.float64]) -> Real:
        """Static yield stress q0 [Pa] at mean stress p [Pa] and state p_e [Pa] (eqs 3-7);
        without a cap the cone (eq 3) at every p, with d of p_e (eq 6)."""
        pe = np.asarray(p_e, dtype=float)
        tpb = self.drucker_prager.tan_phi_beta
        if not self.has_cap:
            # p <= max(p, p_e) always: the cone branch of eqs 3-4 (R unused)
            return q0_cone_cap(p, np.maximum(np.asarray(p, dtype=float), pe), tpb,
                               self.d(pe), 1.0)
        return q0_cone_cap(p, pe, tpb, self.d(pe), self.R(pe))


def material_to_json(material: Material) -> dict[str, Any]:
    """The material as the JSON object of schema ``foam-bulk/material/1``."""
    dp = material.drucker_prager
    out: dict[str, Any] = {
        "schema": SCHEMA,
        "rho_s": material.rho_s,
        "p0": material.p0,
        "drucker_prager": {k: getattr(dp, k) for k in _DP_KEYS},
    }
    if material.cap_undetermined is not None:
        out["cap_undetermined"] = material.cap_undetermined
    if material.compaction is not None:
        cp = material.compaction
        out["compaction"] = {"lambda": cp.lambda_, "rho_b_lambda": cp.rho_b_lambda,
                             "Gamma_lambda_only": cp.Gamma_lambda_only}
    out["loci"] = [
        {"locus": lp.locus, **{k: getattr(lp, k) for k in _LOCUS_KEYS},
         "sigma_pre": lp.sigma_pre, "tau_pre": lp.tau_pre}
        for lp in material.loci
    ]
    out["fit_quality"] = dict(material.fit_quality)
    out["warnings"] = list(material.warnings)
    return cast(dict[str, Any], json_safe(out))


def _number(obj: Mapping[str, Any], key: str, where: str, source: str, what: str,
            *, positive: bool = False, optional: bool = False) -> float:
    full = f"{where}.{key}" if where else key
    if key not in obj:
        if optional:
            return math.nan
        msg = f"{source}: key '{full}' is missing; expected {what}"
        raise FitError(msg)
    value = obj[key]
    if value is None and optional:
        return math.nan
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        msg = f"{source}: key '{full}': {value!r} is not a finite number; expected {what}"
        raise FitError(msg)
    if positive and value <= 0:
        msg = f"{source}: key '{full}': {value!r} is not positive; expected {what} > 0"
        raise FitError(msg)
    return float(value)


def _section(obj: Mapping[str, Any], key: str, source: str, *, optional: bool = False
             ) -> Mapping[str, Any] | None:
    if key not in obj and optional:
        return None
    value = obj.get(key)
    if not isinstance(value, Mapping):
        got = "missing" if key not in obj else f"{type(value).__name__} {value!r:.40}"
        msg = f"{source}: key '{key}' is {got}; expected a JSON object"
        raise FitError(msg)
    return value


def _cap_number(dps: Mapping[str, Any], key: str, source: str, what: str, capless: bool
                ) -> float | None:
    """R0 or GammaR: a number, or null (or absent) when ``cap_undetermined`` says why."""
    if capless:
        if dps.get(key) is not None:
            msg = (f"{source}: key 'drucker_prager.{key}': {dps[key]!r} with 'cap_undetermined' "
                   "given; expected null (no cap) or no 'cap_undetermined'")
            raise FitError(msg)
        return None
    if key in dps and dps[key] is None:
        msg = (f"{source}: key 'drucker_prager.{key}' is null; expected {what}, or null with "
               "the key 'cap_undetermined' saying why the cap is not determined")
        raise FitError(msg)
    return _number(dps, key, "drucker_prager", source, what)


def _capless(obj: Mapping[str, Any], source: str) -> str | None:
    """The ``cap_undetermined`` reason, if the file has one (a non-empty string)."""
    if "cap_undetermined" not in obj:
        return None
    why = obj["cap_undetermined"]
    if not isinstance(why, str) or not why.strip():
        msg = (f"{source}: key 'cap_undetermined': {why!r:.60}; expected a sentence saying why "
               "the cap is not determined")
        raise FitError(msg)
    return why


def _drucker_prager(obj: Mapping[str, Any], source: str, capless: bool) -> DruckerPrager:
    dps = _section(obj, "drucker_prager", source)
    assert dps is not None
    w = "drucker_prager"
    tpb = _number(dps, "tan_phi_beta", w, source, "the cone slope tan(phi_beta) in [0, 1.5)")
    if not 0.0 <= tpb < 1.5:
        msg = (f"{source}: key 'drucker_prager.tan_phi_beta': {tpb!r} is outside [0, 1.5); "
               "expected the cone slope of eq 11")
        raise FitError(msg)
    return DruckerPrager(
        tan_phi_beta=tpb,
        d0=_number(dps, "d0", w, source, "the equivalent cohesion d0 in Pa"),
        md=_number(dps, "md", w, source, "the slope md of d over p_e"),
        rho_b0=_number(dps, "rho_b0", w, source, "the bulk density rho_b0 in kg/m3",
                       positive=True),
        Gamma=_number(dps, "Gamma", w, source, "the compressibility Gamma", positive=True),
        R0=_cap_number(dps, "R0", source, "the cap parameter R0", capless),
        GammaR=_cap_number(dps, "GammaR", source, "the slope GammaR of R over ln(p_e/p0)",
                           capless),
    )


def _compaction(obj: Mapping[str, Any], source: str) -> Compaction | None:
    cps = _section(obj, "compaction", source, optional=True)
    if cps is None:
        return None
    w = "compaction"
    lam = _number(cps, "lambda", w, source, "the stress ratio lambda in (0, 1)")
    if not 0.0 < lam < 1.0:
        msg = f"{source}: key 'compaction.lambda': {lam!r} is outside (0, 1); expected eq 9"
        raise FitError(msg)
    return Compaction(
        lambda_=lam,
        rho_b_lambda=_number(cps, "rho_b_lambda", w, source,
                             "the compaction bulk density in kg/m3", positive=True),
        Gamma_lambda_only=_number(cps, "Gamma_lambda_only", w, source,
                                  "Gamma from the lambda-meter", optional=True),
    )


def _loci(obj: Mapping[str, Any], source: str) -> tuple[LocusParameters, ...]:
    loci: list[LocusParameters] = []
    raw_loci = obj.get("loci", [])
    if not isinstance(raw_loci, list):
        msg = f"{source}: key 'loci' is {type(raw_loci).__name__}; expected a JSON list"
        raise FitError(msg)
    for i, lo in enumerate(raw_loci):
        w = f"loci[{i}]"
        if not isinstance(lo, Mapping):
            msg = f"{source}: key '{w}' is {type(lo).__name__}; expected a JSON object"
            raise FitError(msg)
        vals = {k: _number(lo, k, w, source, f"the locus' {k} (SI units)",
                           optional=k in ("ffc", "R")) for k in _LOCUS_KEYS}
        ffc, R = vals.pop("ffc"), vals.pop("R")
        loci.append(LocusParameters(
            locus=str(lo.get("locus", i + 1)), ffc=None if math.isnan(ffc) else ffc,
            R=None if math.isnan(R) else R,
            sigma_pre=_number(lo, "sigma_pre", w, source, "Pa", optional=True),
            tau_pre=_number(lo, "tau_pre", w, source, "Pa", optional=True), **vals))
    return tuple(loci)


def material_from_json(obj: Any, source: str = "<material>") -> Material:
    """Build and check a :class:`Material` from a parsed material.json.

    Raises :class:`FitError` with a one-line message naming ``source`` and the key.
    """
    if not isinstance(obj, Mapping):
        msg = f"{source}: top level is {type(obj).__name__}; expected a JSON object"
        raise FitError(msg)
    if obj.get("schema") != SCHEMA:
        msg = f"{source}: key 'schema': {obj.get('schema')!r}; expected {SCHEMA!r}"
        raise FitError(msg)
    rho_s = _number(obj, "rho_s", "", source, "the particle density in kg/m3", positive=True)
    p0 = _number(obj, "p0", "", source, "the reference pressure in Pa", positive=True)
    capless = _capless(obj, source)
    dp = _drucker_prager(obj, source, capless is not None)
    compaction = _compaction(obj, source)
    loci = _loci(obj, source)
    fq = _section(obj, "fit_quality", source, optional=True) or {}
    warns = obj.get("warnings", [])
    if not isinstance(warns, list) or not all(isinstance(x, str) for x in warns):
        msg = f"{source}: key 'warnings': {warns!r:.60}; expected a list of strings"
        raise FitError(msg)
    return Material(rho_s=rho_s, p0=p0, drucker_prager=dp, compaction=compaction,
                    loci=loci, fit_quality=dict(fq), warnings=tuple(warns),
                    cap_undetermined=capless)


def load_material(path: str | Path) -> Material:
    """Read and check material.json; one-line :class:`FitError` naming the file and key."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        msg = f"{p}: cannot read the material file ({exc.strerror or exc}); expected material.json"
        raise FitError(msg) from exc
    try:
        obj = json.loads(text)
    except json.JSONDecodeError as exc:
        msg = f"{p}:{exc.lineno}: not valid JSON ({exc.msg}); expected a foam-bulk material file"
        raise FitError(msg) from exc
    return material_from_json(obj, str(p))


def pe_range(material: Material) -> tuple[float, float] | None:
    """The smallest and largest p_e of the shear test's loci [Pa], if the file has them."""
    values = [locus.p_e for locus in material.loci if math.isfinite(locus.p_e)]
    return (min(values), max(values)) if values else None
