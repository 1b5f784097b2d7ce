"""Asymptotic mean of a correlated time series and its honest standard error."""
from __future__ import annotations

import math

import numpy as np


def integrated_autocorrelation_time(x: np.ndarray) -> float:
    """tau_int = 1/2 + sum_k rho_k, summed while rho_k stays positive (initial positive sequence)."""
    x = np.asarray(x, float) - np.mean(x)
    n = len(x)
    var = float(np.dot(x, x) / n)
    if n < 3 or var == 0.0:
        return 0.5
    tau = 0.5
    for k in range(1, n // 2):
        rho = float(np.dot(x[:-k], x[k:]) / ((n - k) * var))
        if rho <= 0:
            break
        tau += rho
    return tau


def asymptotic(series, last_fraction: float) -> dict:
    """Mean over the last part of the series with sem = s * sqrt(2 tau / n)."""
    x = np.asarray([v for v in series if v is not None and math.isfinite(v)], float)
    if len(x) == 0:
        return {"mean": None, "sem": None, "n_frames": 0, "tau_frames": None}
    tail = x[len(x) - max(1, int(round(last_fraction * len(x)))):]
    n = len(tail)
    mean = float(np.mean(tail))
    if n < 2:
        return {"mean": mean, "sem": None, "n_frames": n, "tau_frames": None}
    tau = integrated_autocorrelation_time(tail)
    n_eff = max(1.0, n / (2.0 * tau))
    sem = float(np.std(tail, ddof=1) / math.sqrt(n_eff))
    return {"mean": mean, "sem": sem, "n_frames": n, "tau_frames": tau}
