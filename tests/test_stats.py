"""Equilibration detection, the plateau test, floor-corrected IS and seed-paired changes,
on synthetic series whose answers are known."""
import math

import numpy as np
import pytest

from granmix import verdict, stats


def ar1(n, phi, sd, rng):
    """Stationary AR(1) with marginal standard deviation sd (started in equilibrium)."""
    e = rng.normal(0.0, sd * math.sqrt(1 - phi ** 2), n)
    x = np.empty(n)
    x[0] = rng.normal(0.0, sd)
    for k in range(1, n):
        x[k] = phi * x[k - 1] + e[k]
    return x


def test_detects_the_end_of_a_step():
    """1.0 for 50 frames then 0.0, white noise 0.05: any tail starting before frame 50 holds
    the step's many frames, whose 20-sigma offset makes g huge; N_eff peaks at the step (a
    frame or two either side: one outlier frame barely correlates with its neighbours)."""
    rng = np.random.default_rng(0)
    x = np.r_[np.ones(50), np.zeros(150)] + rng.normal(0, 0.05, 200)
    det = stats.detect_equilibration(x)
    assert abs(det["t0"] - 50) <= 5
    assert det["g"] == pytest.approx(1.0, abs=0.5)
    assert det["n_eff"] == pytest.approx((200 - det["t0"]) / det["g"])
    assert stats.detect_equilibration([1.0, 2.0], min_tail=3)["t0"] is None


def test_relaxation_to_a_plateau():
    """0.3 + e^(-t/T) + AR(1) noise of sd 0.02 (phi 0.5), T = 20 frames, 400 frames. The
    transient falls to the noise at t ~ T ln(1/0.02) = 3.9 T: t0 lies after ~3 T, the
    window is most of the run and its mean is the plateau within 3 sems."""
    T, n, plateau = 20, 400, 0.3
    rng = np.random.default_rng(3)
    x = plateau + np.exp(-np.arange(n) / T) + ar1(n, 0.5, 0.02, rng)
    res = stats.asymptotic_stationary(x)
    assert 3 * T <= res["t0"] <= 0.75 * n
    assert res["stationary"] and res["reason"] == "plateau"
    assert res["n_frames"] == n - res["t0"]
    assert abs(res["mean"] - plateau) <= 3 * res["sem"]
    # the fixed-fraction mean over the last half agrees (the transient is gone by then)
    assert res["mean"] == pytest.approx(stats.asymptotic(x, 0.5)["mean"], abs=3 * res["sem"])


def test_a_ramp_is_not_stationary():
    """A rise of 50 noise sds over the run: any window of a quarter of the run still rises by
    ~12 sds, so either the window is pushed to the end or its halves differ."""
    rng = np.random.default_rng(1)
    x = np.linspace(0.0, 1.0, 200) + ar1(200, 0.5, 0.02, rng)
    res = stats.asymptotic_stationary(x)
    assert res["stationary"] is False and res["reason"] != "plateau"
    assert res["mean"] is not None


def test_a_gentle_ramp_is_mostly_caught_and_noise_mostly_passes():
    """Rates over seeds: a rise of 5 sds over 400 white-noise frames fails the protocol
    (window or halves) far more often than not; stationary AR(1) passes ~95 % of the time
    (2-sigma halves test), so at least 85 % of 40 seeds."""
    ramp = sum(stats.asymptotic_stationary(np.linspace(0, 0.1, 400)
                                           + np.random.default_rng(s).normal(0, 0.02, 400))["stationary"]
               for s in range(40))
    assert ramp <= 8
    noise = sum(stats.asymptotic_stationary(0.3 + ar1(100, 0.5, 0.02, np.random.default_rng(s)))["stationary"]
                for s in range(40))
    assert noise >= 34


def test_stationary_ar1_window_and_sem():
    """AR(1): Var(mean) = sd^2 / n * (1 + phi) / (1 - phi)."""
    phi, sd, n = 0.5, 0.02, 2000
    rng = np.random.default_rng(5)
    x = 0.3 + ar1(n, phi, sd, rng)
    res = stats.asymptotic_stationary(x)
    assert res["stationary"] and res["t0"] <= 0.1 * n
    expect = sd / math.sqrt(res["n_frames"]) * math.sqrt((1 + phi) / (1 - phi))
    assert res["sem"] == pytest.approx(expect, rel=0.3)
    assert res["tau_frames"] == pytest.approx((1 + phi) / (2 * (1 - phi)), rel=0.3)


def test_too_short_and_window_fraction():
    res = stats.asymptotic_stationary([0.3, 0.31, 0.29, 0.3, 0.3], min_frames=8)
    assert res["stationary"] is False and "too short" in res["reason"]
    assert res["mean"] == pytest.approx(0.3) and res["n_frames"] == 5
    assert stats.asymptotic_stationary([])["reason"] == "no finite values"
    assert stats.asymptotic_stationary([None, float("nan")])["mean"] is None
    # a drift that levels off only in the last 10 % of the run: Chodera's window is short
    rng = np.random.default_rng(2)
    x = np.r_[np.linspace(1.0, 0.0, 180), np.zeros(20)] + rng.normal(0, 0.01, 200)
    res = stats.asymptotic_stationary(x, min_frames=8, min_window_fraction=0.25)
    assert res["t0"] > 0.75 * 200
    assert res["stationary"] is False and "not levelled off" in res["reason"]


def test_none_and_nan_are_skipped_and_t0_indexes_the_series():
    rng = np.random.default_rng(4)
    T = 10
    clean = list(0.3 + np.exp(-np.arange(200) / T) + ar1(200, 0.3, 0.02, rng))
    holes = [3, 60, 61, 150]
    series = list(clean)
    for k in sorted(holes, reverse=True):
        series.insert(k, None if k % 2 else float("nan"))
    a, b = stats.asymptotic_stationary(clean), stats.asymptotic_stationary(series)
    for key in ("mean", "sem", "n_frames", "tau_frames", "stationary"):
        assert a[key] == b[key]
    assert series[b["t0"]] == clean[a["t0"]]             # t0 points at the same frame
    assert stats.detect_equilibration(series)["t0"] == b["t0"]


def test_corrected_is_over_frames():
    # constant frames: sqrt(0.5^2 - 0.3^2) = 0.4 exactly, no scatter
    res = stats.asymptotic_corrected([0.5] * 10, [0.3] * 10)
    assert res["mean"] == pytest.approx(0.4) and res["sem"] == pytest.approx(0.0)
    assert res["excess_mean"] == pytest.approx(0.16)
    # the root of the 1-sigma interval: s / (2 sqrt m) when s << m
    rng = np.random.default_rng(0)
    raw = np.sqrt(0.16 + 0.09 + rng.normal(0, 0.004, 400))
    res = stats.asymptotic_corrected(list(raw) + [None], [0.3] * 401)
    assert res["n_frames"] == 400
    assert res["mean"] == pytest.approx(0.4, abs=3 * res["sem"])
    assert res["sem"] == pytest.approx(res["excess_sem"] / (2 * 0.4), rel=0.05)
    assert res["excess_sem"] == pytest.approx(0.004 / 20, rel=0.2)
    # a mixed bed: excess ~ 0, the sem is sqrt(s)/2-like, not infinite
    res = stats.asymptotic_corrected([0.3] * 5 + [0.31, 0.29] * 5, [0.3] * 15)
    assert res["sem"] is not None and 0 < res["sem"] < 0.1
    # t0 skips the transient
    assert stats.asymptotic_corrected([0.9] * 5 + [0.5] * 5, [0.3] * 10, t0=5)["mean"] == pytest.approx(0.4)


def test_paired_difference_over_seeds():
    """IS_dry - IS_wet per seed, its mean, and the larger of the seeds' standard error and the
    propagated in-run sems sqrt(sum(sd^2 + sw^2)) / K: defined at a dry IS of 0, where the
    change % is not."""
    dry, wet = [0.0, 0.01, 0.02], [0.30, 0.25, 0.32]
    sd, sw = [0.01, 0.01, 0.02], [0.02, 0.01, 0.01]
    res = stats.paired_difference(dry, wet, sd, sw)
    c = [-0.30, -0.24, -0.30]
    assert res["per_seed_difference"] == pytest.approx(c) and res["difference"] == pytest.approx(-0.28)
    spread = np.std(c, ddof=1) / math.sqrt(3)
    prop = math.sqrt(0.01 ** 2 + 0.02 ** 2 + 0.01 ** 2 + 0.01 ** 2 + 0.02 ** 2 + 0.01 ** 2) / 3
    assert res["replicate_spread"] == pytest.approx(spread) and res["propagated_sem"] == pytest.approx(prop)
    assert res["difference_sem"] == pytest.approx(max(spread, prop)) and res["sem_source"] == "replicates"
    with pytest.raises(ValueError):
        stats.paired_change(dry, wet, sd, sw)                 # a dry IS of exactly 0: no ratio
    res = stats.paired_difference([0.1], [0.1], [None], [0.01])
    assert res["difference"] == 0.0 and res["difference_sem"] is None      # K = 1 without an in-run sem
    with pytest.raises(ValueError):
        stats.paired_difference([0.1, None], [0.1, 0.2], [0.01] * 2, [0.01] * 2)


def test_paired_change_over_seeds():
    dry, wet = [0.20, 0.25, 0.30], [0.10, 0.15, 0.15]
    sd, sw = [0.01] * 3, [0.01] * 3
    res = stats.paired_change(dry, wet, sd, sw)
    c = [50.0, 40.0, 50.0]
    assert res["per_seed_change_pct"] == pytest.approx(c)
    assert res["change_pct"] == pytest.approx(140 / 3)
    spread = np.std(c, ddof=1) / math.sqrt(3)            # 10 / 3
    assert res["replicate_spread"] == pytest.approx(spread) == pytest.approx(10 / 3)
    e = [verdict.change_pct(d, s1, w, s2)[1] for d, s1, w, s2 in zip(dry, sd, wet, sw)]
    assert res["per_seed_sem"] == pytest.approx(e)
    assert res["propagated_sem"] == pytest.approx(math.sqrt(sum(v * v for v in e)) / 3)
    assert res["change_sem"] == pytest.approx(max(spread, res["propagated_sem"]))
    assert res["sem_source"] == "replicates" and res["n_replicates"] == 3
    # seeds that agree by luck: the in-run sems are the floor
    res = stats.paired_change([0.2, 0.2], [0.1, 0.1], [0.02, 0.02], [0.02, 0.02])
    assert res["replicate_spread"] == pytest.approx(0.0) and res["sem_source"] == "in_run"
    one = verdict.change_pct(0.2, 0.02, 0.1, 0.02)[1]
    assert res["change_sem"] == pytest.approx(one / math.sqrt(2))
    # K = 1: the in-run sem only
    res = stats.paired_change([0.25], [0.10], [0.01], [0.01])
    assert res["replicate_spread"] is None and res["sem_source"] == "in_run"
    assert (res["change_pct"], res["change_sem"]) == pytest.approx(verdict.change_pct(0.25, 0.01, 0.10, 0.01))
    # a missing in-run sem: K >= 2 falls back on the spread, K = 1 has none
    res = stats.paired_change([0.2, 0.3], [0.1, 0.1], [None, 0.01], [0.01, 0.01])
    assert res["propagated_sem"] is None and res["sem_source"] == "replicates"
    res = stats.paired_change([0.2], [0.1], [None], [0.01])
    assert res["change_sem"] is None and res["sem_source"] is None
    with pytest.raises(ValueError):
        stats.paired_change([0.2, 0.3], [0.1], [0.01], [0.01])
    with pytest.raises(ValueError):
        stats.paired_change([0.0], [0.1], [0.01], [0.01])
