"""A gravity discharge's rate measures, plain numbers (no OpenFOAM): binning of a flux
history, the steady part of a rate history, and the fits of Beverloo's correlation.

Beverloo, Leniger and van de Velde (Chem. Eng. Sci. 15, 1961):
``W = C rho_b sqrt(g) (D_o - k d)^(5/2)``, C = 0.58 and k = 1.5 (foam_bulk.model.beverloo).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from foam_bulk.model.beverloo import BEVERLOO_C, BEVERLOO_K, beverloo
from foam_bulk.model.janssen import GRAVITY

__all__ = ["STEADY_MIN_S", "STEADY_TOL", "Steady", "beverloo_rate", "binned", "fitted_c_k",
           "fitted_exponent", "loss_rate", "steady_part"]

#: the steady part: every bin within this share of the part's mean rate ...
STEADY_TOL = 0.05
#: ... for at least this long [s] (and 4 bins)
STEADY_MIN_S = 0.2


def beverloo_rate(rho_b: float, d_o: float, d: float, c: float = BEVERLOO_C,
                  k: float = BEVERLOO_K) -> float:
    """Beverloo's W [kg/s] for bulk density rho_b [kg/m3], outlet diameter d_o [m] and
    particle size d [m]; 0 where d_o <= k d (foam_bulk.model.beverloo without its checks)."""
    return beverloo(rho_b, d_o, d, c=c, k=k).mass_flow_rate_kg_s or 0.0


def binned(t: np.ndarray, q: np.ndarray, width: float) -> np.ndarray:
    """Rows (bin centre [s], mean of q over the bin) of a history q(t) sampled at t
    (piecewise linear between samples), bins of ``width`` [s] from t[0]; the last,
    incomplete bin is dropped."""
    if t.size < 2:
        return np.zeros((0, 2))
    cumulative = np.concatenate([[0.0], np.cumsum(0.5 * (q[1:] + q[:-1]) * np.diff(t))])
    n = math.floor((t[-1] - t[0]) / width + 1e-9)
    edges = t[0] + width * np.arange(n + 1)
    at = np.interp(edges, t, cumulative)
    return np.column_stack([0.5 * (edges[1:] + edges[:-1]), np.diff(at) / width])


def loss_rate(t: np.ndarray, v: np.ndarray, width: float) -> np.ndarray:
    """Rows (bin centre [s], -(v(end) - v(start))/width) of a content history v(t)
    (linear between samples), bins of ``width`` [s] from t[0]; the last, incomplete bin
    is dropped."""
    if t.size < 2:
        return np.zeros((0, 2))
    n = math.floor((t[-1] - t[0]) / width + 1e-9)
    edges = t[0] + width * np.arange(n + 1)
    return np.column_stack([0.5 * (edges[1:] + edges[:-1]),
                            -np.diff(np.interp(edges, t, v)) / width])


@dataclass(frozen=True)
class Steady:
    """The steady part of a rate history: start and end [s] (bin edges), the mean rate
    over it, the samples in it; ``steady`` False (and no mean) where none is found."""

    steady: bool
    start: float | None = None
    end: float | None = None
    mean: float | None = None
    samples: int = 0


def steady_part(t: np.ndarray, w: np.ndarray, width: float, tol: float = STEADY_TOL,
                min_duration: float = STEADY_MIN_S) -> Steady:
    """The longest run of consecutive bins (centres t, rates w, bin ``width``) that all lie
    within tol of the run's mean rate, the mean positive; the earliest of equally long
    runs. Not steady if no such run lasts min_duration [s] (and 4 bins)."""
    best: tuple[int, int] | None = None
    w = np.asarray(w, dtype=float)
    for i in range(t.size):
        for j in range(i + (best[1] - best[0] + 1 if best else 0), t.size):
            part = w[i:j + 1]
            mean = float(part.mean())
            if mean > 0 and np.all(np.abs(part - mean) <= tol * mean):
                best = (i, j)
    if best is None:
        return Steady(False)
    i, j = best
    count = j - i + 1
    if count * width < min_duration - 1e-12 or count < 4:
        return Steady(False)
    return Steady(True, float(t[i] - width / 2), float(t[j] + width / 2),
                  float(np.mean(w[i:j + 1])), count)


def fitted_exponent(d_o: np.ndarray, w: np.ndarray, d: float, k: float = BEVERLOO_K) -> float:
    """The exponent n of W ~ (D_o - k d)^n, least squares in log-log."""
    x = np.log(np.asarray(d_o) - k * d)
    slope, _ = np.polyfit(x, np.log(np.asarray(w)), 1)
    return float(slope)


def fitted_c_k(d_o: np.ndarray, w: np.ndarray, d: float, rho_b: float) -> tuple[float, float]:
    """C and k of Beverloo's form with its exponent 5/2: W^(2/5) is linear in D_o,
    slope a = (C rho_b sqrt(g))^(2/5) and intercept -a k d (least squares)."""
    slope, intercept = np.polyfit(np.asarray(d_o), np.asarray(w) ** 0.4, 1)
    c = slope ** 2.5 / (rho_b * math.sqrt(GRAVITY))
    return float(c), float(-intercept / (slope * d))
