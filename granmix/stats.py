"""Asymptotic mean of a correlated time series and its honest standard error; equilibration
detection and a plateau test (asymptotic_stationary); floor-corrected IS over a window;
dry-wet change over seed-paired replicates."""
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


def _finite(series) -> tuple[np.ndarray, np.ndarray]:
    """(values, their positions in the series) with None and non-finite entries dropped."""
    pos = [k for k, v in enumerate(series) if v is not None and math.isfinite(v)]
    return np.asarray([series[k] for k in pos], float), np.asarray(pos, int)


def _mean_sem(x: np.ndarray) -> tuple[float, float | None, float | None]:
    """(mean, sem = s * sqrt(2 tau / n), tau) as in `asymptotic`; sem None when n < 2."""
    n = len(x)
    mean = float(np.mean(x))
    if n < 2:
        return mean, None, None
    tau = integrated_autocorrelation_time(x)
    sem = float(np.std(x, ddof=1) / math.sqrt(max(1.0, n / (2.0 * tau))))
    return mean, sem, tau


def detect_equilibration(series, min_tail: int = 3, max_candidates: int = 200) -> dict:
    """Start of the equilibrated part by Chodera's rule (J. Chem. Theory Comput. 12, 1799 (2016)).

    For each candidate start t0 the tail x[t0:] has statistical inefficiency g(t0) = 2 tau_int
    (integrated_autocorrelation_time of the tail alone) and N_eff(t0) = (N - t0) / g(t0)
    effectively independent samples; t0 maximises N_eff (the earliest on ties). Discarding
    a transient lowers N - t0 but removes the slow drift that inflates g, so the maximum sits
    where the remaining bias is comparable to the noise. Candidates: t0 = 0 .. N - min_tail,
    evenly thinned to at most max_candidates. None / NaN entries are dropped first (as in
    `asymptotic`); t0 is returned as a position in the series as given, n_eff and g refer to
    the finite values from t0 on. {"t0": None, ...} when fewer than min_tail finite values."""
    x, pos = _finite(series)
    n = len(x)
    min_tail = max(2, int(min_tail))
    if n < min_tail:
        return {"t0": None, "n_eff": None, "g": None}
    last = n - min_tail
    cand = np.unique(np.linspace(0, last, min(last + 1, max(1, int(max_candidates)))).round().astype(int))
    g = np.array([2.0 * integrated_autocorrelation_time(x[t:]) for t in cand])
    n_eff = (n - cand) / g
    best = int(np.argmax(n_eff))
    return {"t0": int(pos[cand[best]]), "n_eff": float(n_eff[best]), "g": float(g[best])}


def asymptotic_stationary(series, min_frames: int = 8, min_window_fraction: float = 0.25,
                          n_sigma: float = 2.0) -> dict:
    """Mean and sem over the detected equilibrated window, and whether it is a plateau.

    Window: x[t0:] with t0 from `detect_equilibration` (tails of at least min_frames).
    Protocol, fixed before any verdict is looked at: the series has reached a plateau when
      1. the window holds at least min_frames finite frames (at least 4, so that each
         half has a sem);
      2. t0 <= (1 - min_window_fraction) N: the plateau covers at least that fraction of the
         run. Chodera's rule alone would accept a short tail at the very end of a series
         still drifting (a drift is locally flat); requiring a sizeable window makes a run
         that only just levelled off fail rather than pass on its last few frames;
      3. no trend inside the window: the means of its first and second halves differ by at
         most n_sigma combined sems, each half's sem from its own tau (s sqrt(2 tau / n)).
         Under stationarity the difference over its combined sem is ~ N(0, 1), so with
         n_sigma = 2 a genuinely stationary series fails about 5 % of the time (more with
         very short halves, whose tau is underestimated), while a drift of more than ~2
         sems between the halves is caught. It is the same 2-sigma rule the verdict uses.
    mean, sem (s sqrt(2 tau / n), as `asymptotic`), n_frames and tau_frames are those of the
    window whatever the outcome; "reason" says which criterion failed (or "plateau").
    t0 indexes the series as given (None / NaN entries are skipped, as in `asymptotic`)."""
    min_frames = max(4, int(min_frames))
    x, pos = _finite(series)
    n = len(x)
    out = {"mean": None, "sem": None, "n_frames": 0, "tau_frames": None, "t0": None,
           "stationary": False}
    if n == 0:
        return out | {"reason": "no finite values"}
    if n < min_frames:
        mean, sem, tau = _mean_sem(x)
        return out | {"mean": mean, "sem": sem, "n_frames": n, "tau_frames": tau,
                      "t0": int(pos[0]),
                      "reason": f"too short: {n} finite frames < min_frames {min_frames}"}
    det = detect_equilibration(series, min_tail=min_frames)
    k0 = int(np.searchsorted(pos, det["t0"]))          # position of t0 among the finite values
    w = x[k0:]
    mean, sem, tau = _mean_sem(w)
    out |= {"mean": mean, "sem": sem, "n_frames": len(w), "tau_frames": tau, "t0": det["t0"],
            "n_eff": det["n_eff"]}
    if k0 > (1.0 - min_window_fraction) * n:
        return out | {"reason": f"not levelled off: the equilibrated window starts at frame {k0} "
                                f"of {n}, after (1 - min_window_fraction) = {1 - min_window_fraction:g} "
                                "of the run"}
    h = len(w) // 2
    m1, s1, _ = _mean_sem(w[:h])
    m2, s2, _ = _mean_sem(w[h:])
    comb = math.hypot(s1, s2)
    diff = abs(m2 - m1)
    out["halves_sigmas"] = diff / comb if comb > 0 else (0.0 if diff == 0 else math.inf)
    if diff > n_sigma * comb:
        return out | {"reason": f"trend in the window: halves differ by {diff:.3g} > {n_sigma:g} x "
                                f"{comb:.3g} combined sems"}
    return out | {"stationary": True, "reason": "plateau"}


def asymptotic_corrected(raw_series, floor_series, t0: int = 0) -> dict:
    """Floor-corrected IS over a window: sqrt(max(<IS^2 - floor^2>, 0)) from t0 on.

    The excess variance d = IS^2 - floor^2 of one frame is unbiased for the structural
    IS^2 (mixing module docstring) but noisy, and in a mixed bed negative half the time:
    clipping and rooting it frame by frame (IS_<grid>_corr) biases the mean upwards by
    ~ floor (2/(N-1))^(1/4). Averaging d first and rooting once keeps the bias to the
    window's noise. mean = sqrt(max(m, 0)) for the window mean m of d (sem s from its
    tau, as `asymptotic`); sem = (sqrt(max(m + s, 0)) - sqrt(max(m - s, 0))) / 2, the
    1-sigma interval of d mapped through the root: s / (2 sqrt m) when s << m, sqrt(s)/2
    at m = 0 (the resolution of a bed indistinguishable from mixed). Frames where either
    value is None / NaN are skipped."""
    d = [(r * r - f * f) if (r is not None and f is not None and math.isfinite(r)
                             and math.isfinite(f)) else None
         for r, f in zip(list(raw_series)[t0:], list(floor_series)[t0:])]
    x, _ = _finite(d)
    if len(x) == 0:
        return {"mean": None, "sem": None, "n_frames": 0, "tau_frames": None,
                "excess_mean": None, "excess_sem": None}
    m, s, tau = _mean_sem(x)
    root = math.sqrt(max(m, 0.0))
    sem = None if s is None else (math.sqrt(max(m + s, 0.0)) - math.sqrt(max(m - s, 0.0))) / 2
    if s is not None and m <= 0.0:       # indistinguishable from mixed: the resolution, never 0
        sem = max(sem, math.sqrt(s) / 2)
    return {"mean": root, "sem": sem, "n_frames": len(x), "tau_frames": tau,
            "excess_mean": m, "excess_sem": s}


def replicate_mean(means, sems) -> tuple[float, float | None]:
    """The mean of K replicate means and its uncertainty: the larger of the between-seed
    standard error std(ddof=1) / sqrt(K) (K >= 2) and the propagated in-run sem
    sqrt(sum sem_k^2) / K (None when any in-run sem is None), as `paired_change` takes the
    larger of the two for a change."""
    m = np.asarray(list(means), float)
    if len(m) == 0:
        raise ValueError("replicate_mean: no replicates")
    sems = list(sems)
    prop = None if any(v is None for v in sems) else math.sqrt(sum(v * v for v in sems)) / len(m)
    spread = float(np.std(m, ddof=1) / math.sqrt(len(m))) if len(m) > 1 else None
    options = [v for v in (prop, spread) if v is not None]
    return float(m.mean()), (max(options) if options else None)


def paired_change(dry_means, wet_means, dry_sems, wet_sems) -> dict:
    """change % = (dry - wet) / dry * 100 over K replicates paired by seed.

    Per seed k: c_k = (d_k - w_k) / d_k * 100, in-run sem e_k = 100 sqrt((sw_k/d_k)^2 +
    (w_k sd_k / d_k^2)^2) (as verdict.change_pct). Estimate: the mean of c_k. Its sem is the
    larger of
      (a) the between-seed standard error std(c, ddof=1) / sqrt(K) (K >= 2): it contains
          every source of run-to-run scatter, including what the in-run sems cannot see
          (the initial packing, a slow mode longer than the run), but from K values it is
          itself uncertain by ~ 1/sqrt(2(K-1)) and can come out small by chance;
      (b) the propagated in-run sem sqrt(sum e_k^2) / K: a floor that a lucky agreement of
          a few seeds cannot undercut.
    Taking the larger is conservative: a verdict is never claimed on less uncertainty than
    either estimate admits. For K = 1 only (b) exists ("replicate_spread": None). When any
    in-run sem is None, (b) is None and K >= 2 falls back on (a) alone; K = 1 then has no sem.
    "sem_source" names the term used ("replicates", "in_run" or None)."""
    d, w, sd, sw = _paired_lists("paired_change", dry_means, wet_means, dry_sems, wet_sems)
    k = len(d)
    for i in range(k):
        if d[i] is None or w[i] is None or not math.isfinite(d[i]) or not math.isfinite(w[i]) or d[i] == 0:
            raise ValueError(f"paired_change: replicate {i}: dry {d[i]}, wet {w[i]}: need finite means, "
                             "dry != 0")
    c = [(d[i] - w[i]) / d[i] * 100.0 for i in range(k)]
    e = None if any(v is None for v in sd + sw) else [
        100.0 * math.hypot(sw[i] / d[i], w[i] * sd[i] / d[i] ** 2) for i in range(k)]
    est = _paired_estimate(c, e)
    return {"change_pct": est["mean"], "change_sem": est["sem"]} | est["terms"] | {
        "per_seed_change_pct": est["per_seed"], "per_seed_sem": e}


def paired_difference(dry_means, wet_means, dry_sems, wet_sems) -> dict:
    """IS_dry - IS_wet over K replicates paired by seed, with the sem rule of paired_change
    (the larger of the seeds' spread and the propagated in-run sems, per seed hypot(sd, sw)).
    Defined where the change % is not: a dry bed that does not segregate (IS_dry about 0),
    whose relative change is a ratio over noise; positive means more mixed when wet."""
    d, w, sd, sw = _paired_lists("paired_difference", dry_means, wet_means, dry_sems, wet_sems)
    k = len(d)
    if any(v is None or not math.isfinite(v) for v in d + w):
        raise ValueError(f"paired_difference: dry {d}, wet {w}: need finite means")
    c = [d[i] - w[i] for i in range(k)]
    e = None if any(v is None for v in sd + sw) else [math.hypot(sd[i], sw[i]) for i in range(k)]
    est = _paired_estimate(c, e)
    return {"difference": est["mean"], "difference_sem": est["sem"]} | est["terms"] | {
        "per_seed_difference": est["per_seed"], "per_seed_sem": e}


def _paired_lists(name: str, *lists) -> tuple[list, ...]:
    """The four per-seed lists (dry, wet means; dry, wet sems), checked equally long, K >= 1."""
    out = tuple(list(v) for v in lists)
    if len({len(v) for v in out}) != 1 or not out[0]:
        raise ValueError(f"{name}: need K >= 1 equally long lists, got " + ", ".join(str(len(v)) for v in out))
    return out


def _paired_estimate(c: list[float], e: list[float] | None) -> dict:
    """Mean of K per-seed values c and its sem: the larger of the between-seed standard error
    (K >= 2) and the propagated in-run sems e (None: not known), named by sem_source."""
    k = len(c)
    prop = None if e is None else math.sqrt(sum(v * v for v in e)) / k
    spread = float(np.std(c, ddof=1) / math.sqrt(k)) if k >= 2 else None
    options = [(v, name) for v, name in ((spread, "replicates"), (prop, "in_run")) if v is not None]
    sem, source = max(options) if options else (None, None)
    return {"mean": float(np.mean(c)), "sem": sem, "per_seed": [float(v) for v in c],
            "terms": {"sem_source": source, "replicate_spread": spread, "propagated_sem": prop,
                      "n_replicates": k}}
