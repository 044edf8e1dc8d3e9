"""Least-squares lines with their 95 % statistics, for the laws the fit determines.

Standard errors are the larger of the classical and the heteroscedasticity-consistent
(HC3) ones; intervals use Student t with n - 2 degrees of freedom.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy import stats

from foam_bulk.errors import FitError

__all__ = ["CONFIDENCE", "LineFit", "ci", "line_fit", "mean_interval", "se"]

CONFIDENCE = 0.95


@dataclass(frozen=True, eq=False)
class LineFit:
    """Least-squares line ``y = intercept + slope x`` with its 95 % statistics.

    Standard errors are the larger of the classical and the heteroscedasticity-consistent
    (HC3) ones (see :data:`CI_METHOD`). Standard errors, intervals and the confidence band
    are None/NaN when n = 2 (no degrees of freedom left); ``r_squared`` is None when y does
    not vary.
    """

    intercept: float
    slope: float
    n: int
    r_squared: float | None
    se_intercept: float | None
    se_slope: float | None
    ci_intercept: tuple[float, float] | None
    ci_slope: tuple[float, float] | None
    x: NDArray[np.float64]
    residuals: NDArray[np.float64]
    t: float | None  #: the t quantile used

    def __call__(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """The line at x."""
        return self.intercept + self.slope * np.asarray(x, dtype=float)

    def band(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """Half width of the 95 % confidence band of the line at x (NaN when n = 2)."""
        xa = np.asarray(x, dtype=float)
        if self.t is None:
            return np.full_like(xa, np.nan)
        var_ols, var_hc3 = _line_variance(self.x, self.residuals, xa)
        return self.t * np.sqrt(np.maximum(var_ols, var_hc3))


def _line_variance(x: NDArray[np.float64], e: NDArray[np.float64], at: NDArray[np.float64]
                   ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Classical and HC3 variance of the fitted line's value at ``at`` (n > 2)."""
    n = x.size
    xm = x.mean()
    sxx = float(((x - xm) ** 2).sum())
    s2 = float((e**2).sum()) / (n - 2)
    var_ols = s2 * (1.0 / n + (at - xm) ** 2 / sxx)
    h = 1.0 / n + (x - xm) ** 2 / sxx  # leverages
    e2 = e**2 / (1.0 - h) ** 2
    # value at ``at`` = sum_i (1/n + (at - xm)(x_i - xm)/sxx) y_i
    w = 1.0 / n + np.multiply.outer(np.atleast_1d(at) - xm, x - xm) / sxx
    var_hc3 = (w**2 * e2).sum(axis=-1).reshape(np.shape(at))
    return var_ols, var_hc3


def line_fit(x: Sequence[float] | NDArray[np.float64],
             y: Sequence[float] | NDArray[np.float64]) -> LineFit:
    """Ordinary least squares of y on x; x must take at least 2 different values."""
    xa, ya = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    n = xa.size
    xm, ym = float(xa.mean()), float(ya.mean())
    sxx = float(((xa - xm) ** 2).sum())
    if n < 2 or not sxx > 1e-300:
        msg = "least-squares line through points that share one x; expected 2 different x"
        raise FitError(msg)
    slope = float(((xa - xm) * (ya - ym)).sum() / sxx)
    intercept = ym - slope * xm
    res = ya - (intercept + slope * xa)
    ss_res = float((res**2).sum())
    ss_tot = float(((ya - ym) ** 2).sum())
    r2 = 1.0 - ss_res / ss_tot if ss_tot > 1e-28 * max(1.0, ym * ym) * n else None
    if n == 2:
        return LineFit(intercept, slope, n, r2, None, None, None, None, xa, res, None)
    t = float(stats.t.ppf(0.5 + CONFIDENCE / 2.0, n - 2))
    var0 = _line_variance(xa, res, np.array(0.0))  # the intercept is the value at x = 0
    se_a = math.sqrt(max(float(var0[0]), float(var0[1])))
    s2 = ss_res / (n - 2)
    h = 1.0 / n + (xa - xm) ** 2 / sxx
    se_b_hc3 = math.sqrt(float((((xa - xm) / sxx) ** 2 * res**2 / (1.0 - h) ** 2).sum()))
    se_b = max(math.sqrt(s2 / sxx), se_b_hc3)
    ci_a = (intercept - t * se_a, intercept + t * se_a)
    return LineFit(intercept, slope, n, r2, se_a, se_b, ci_a,
                   (slope - t * se_b, slope + t * se_b), xa, res, t)


def ci(fit: LineFit | None, which: str, scale: float = 1.0) -> list[float] | None:
    """The 95 % interval of the intercept or the slope, divided by ``scale`` (None without
    a fit or degrees of freedom)."""
    if fit is None:
        return None
    ci = fit.ci_intercept if which == "intercept" else fit.ci_slope
    return None if ci is None else [ci[0] / scale, ci[1] / scale]


def se(fit: LineFit | None, which: str, scale: float = 1.0) -> float | None:
    """The standard error of the intercept or the slope, divided by ``scale`` (None without
    a fit or degrees of freedom)."""
    if fit is None:
        return None
    se = fit.se_intercept if which == "intercept" else fit.se_slope
    return None if se is None else se / scale


def mean_interval(values: NDArray[np.float64]) -> tuple[float | None, list[float] | None]:
    """Standard error and 95 % t interval of the mean of ``values`` (None for n <= 2)."""
    n = values.size
    if n <= 2:
        return None, None
    mean = float(values.mean())
    t = float(stats.t.ppf(0.5 + CONFIDENCE / 2.0, n - 1))
    err = float(values.std(ddof=1)) / math.sqrt(n)
    return err, [mean - t * err, mean + t * err]
