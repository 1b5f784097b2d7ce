"""IS on the polar grid against configurations whose IS is known in closed form."""
import math

import numpy as np
import pytest

from granmix import mixing, stats, verdict


def test_equal_area_annuli():
    R = 1.0
    r = np.sqrt((np.arange(6) + 0.5) / 6)       # centre of each equal-area annulus
    ring, _ = mixing.polar_cells(r, np.zeros(6), R, 6, 4)
    assert list(ring) == [0, 1, 2, 3, 4, 5]


def test_sectors_counter_clockwise_from_x():
    ang = np.radians([10, 100, 190, 280])
    _, sec = mixing.polar_cells(np.cos(ang) * 0.5, np.sin(ang) * 0.5, 1.0, 2, 4)
    assert list(sec) == [0, 1, 2, 3]


def test_is_of_fully_segregated_and_perfectly_mixed_cells():
    # 4 cells, 10 equal particles each; cells 0,1 all type 1, cells 2,3 all type 2
    cell = np.repeat(np.arange(4), 10)
    vol = np.ones(40)
    c1 = (cell < 2).astype(float)
    val, n = mixing.intensity(cell, 4, c1, vol, 8)
    # C = 1,1,0,0, C_avg = 0.5: IS = sqrt(4 * 0.25 / 3)
    assert n == 4 and val == pytest.approx(math.sqrt(1 / 3))
    mixed = (np.arange(40) % 2 == 0).astype(float)
    assert mixing.intensity(cell, 4, mixed, vol, 8)[0] == pytest.approx(0.0)


def test_is_uses_solid_volume_and_drops_sparse_cells():
    # cell 0: one big (volume 8) type-1 and 8 small (volume 1) type-2 -> C = 8/16 = 0.5
    # cell 1: 10 small type 2 -> C = 0; cell 2: 3 particles -> not useful
    cell = np.array([0] * 9 + [1] * 10 + [2] * 3)
    vol = np.array([8.0] + [1.0] * 8 + [1.0] * 10 + [1.0] * 3)
    c1 = np.array([1.0] + [0.0] * 8 + [0.0] * 10 + [1.0] * 3)
    val, n = mixing.intensity(cell, 3, c1, vol, 8)
    c_avg = (8 + 3) / (16 + 10 + 3)                      # over the whole bed, sparse cells included
    assert n == 2
    assert val == pytest.approx(math.sqrt(((0.5 - c_avg) ** 2 + c_avg ** 2) / 1))


def test_frame_is_of_a_radially_segregated_bed():
    """Type 1 inside r < R/sqrt(2), type 2 outside: radial IS is that of two pure rings."""
    rng = np.random.default_rng(3)
    n = 4000
    r = np.sqrt(rng.uniform(0, 1, n)) * 0.999
    phi = rng.uniform(np.pi, 2 * np.pi, n)                # lower half only
    x, y = r * np.cos(phi), r * np.sin(phi)
    t = np.where(r < 1 / math.sqrt(2), 1, 2)
    res = mixing.frame_is(x, y, np.ones(n), t, 1.0, 2, 4, 8)
    assert res["IS_radial"][1] == 2
    c_avg = np.mean(t == 1)
    assert res["IS_radial"][0] == pytest.approx(math.sqrt((1 - c_avg) ** 2 + c_avg ** 2), rel=1e-9)
    assert res["IS_sector"][0] < 0.1                    # each sector holds both rings equally


def test_autocorrelation_time_of_ar1():
    """AR(1) with phi: tau_int = (1 + phi) / (2 (1 - phi))."""
    rng = np.random.default_rng(0)
    phi, n = 0.8, 200000
    e = rng.normal(size=n)
    x = np.empty(n)
    x[0] = 0
    for k in range(1, n):
        x[k] = phi * x[k - 1] + e[k]
    assert stats.integrated_autocorrelation_time(x) == pytest.approx((1 + phi) / (2 * (1 - phi)), rel=0.1)


def test_sem_of_independent_samples():
    rng = np.random.default_rng(1)
    x = rng.normal(0.3, 0.05, 4000)
    res = stats.asymptotic(x, 1.0)
    assert res["mean"] == pytest.approx(0.3, abs=0.005)
    assert res["sem"] == pytest.approx(0.05 / math.sqrt(4000), rel=0.15)


def test_asymptotic_uses_the_last_part_only():
    x = [1.0] * 50 + [0.2, 0.3] * 25
    res = stats.asymptotic(x, 0.5)
    assert res["mean"] == pytest.approx(0.25) and res["n_frames"] == 50


def test_verdicts():
    # wet clearly more mixed than dry, predicted M: agree
    v = verdict.verdict(0.25, 0.01, 0.10, 0.01, "M", 2.0)
    assert v["verdict"] == "agree" and v["observed"] == "M"
    assert v["change_pct"] == pytest.approx(60.0)
    # change = 100 (1 - w/d): sem = 100 sqrt((sw/d)^2 + (w sd / d^2)^2)
    assert v["change_sem"] == pytest.approx(100 * math.hypot(0.01 / 0.25, 0.10 * 0.01 / 0.25 ** 2))
    assert verdict.verdict(0.25, 0.01, 0.10, 0.01, "E", 2.0)["verdict"] == "disagree"
    # within 2 combined sems: inconclusive, never agreement from noise
    assert verdict.verdict(0.25, 0.02, 0.21, 0.02, "M", 2.0)["verdict"] == "inconclusive"
    assert verdict.verdict(0.25, None, 0.1, 0.01, "M", 2.0)["verdict"] == "inconclusive"
    assert verdict.verdict(0.1, 0.005, 0.2, 0.005, "E", 2.0)["verdict"] == "agree"


def test_overlaps_across_the_periodic_boundary():
    from granmix import overlaps
    L = 1.0
    pos = np.array([[0.0, 0.0, 0.05], [0.0, 0.0, 0.90], [0.5, 0.0, 0.5], [0.5, 0.19, 0.5]])
    r = np.array([0.1, 0.1, 0.1, 0.1])
    ov = np.sort(overlaps.overlaps(pos, r, L, 1.0))
    # pair 0-1 across z: distance 0.15, overlap 0.05 / 0.1; pair 2-3: distance 0.19 -> 0.01 / 0.1
    assert ov == pytest.approx([0.1, 0.5])
    st = overlaps.OverlapStats()
    st.add(ov)
    st.add(np.zeros(0))
    s = st.summary()
    assert s["max_overlap"] == pytest.approx(0.5) and s["frames_sampled"] == 2


def test_overlap_percentile_in_bounded_memory_is_the_pooled_percentile():
    """The 99th percentile over every frame's overlaps, from a histogram that does not grow with
    the frames, equals numpy's over the pooled values to its 0.5 % bins; the largest exactly."""
    from granmix import overlaps
    rng = np.random.default_rng(3)
    frames = [rng.lognormal(-6, 1.2, rng.integers(0, 4000)) for _ in range(50)]
    st = overlaps.OverlapStats()
    for v in frames:
        st.add(v)
    pooled = np.concatenate(frames)
    s = st.summary()
    assert s["max_overlap"] == pooled.max() and s["frames_sampled"] == 50
    assert s["p99_overlap"] == pytest.approx(np.percentile(pooled, 99), rel=0.005)


def test_last_thermo_row_of_a_log():
    from granmix.engines.lammps import last_thermo
    log = """   Step          Time          v_rev          Atoms         KinEng       c_bridges    c_bridges[1]   CPULeft
         0   0              0                   300   1e-06          -1e-08         0              0
       100   0.01           0.5                 300   2e-06          -2e-08         512            3.5
Loop time of 1.0 on 1 procs for 100 steps with 300 atoms
"""
    row = last_thermo(log)
    assert row["Step"] == 100 and row["c_bridges[1]"] == 512 and row["v_rev"] == 0.5


# --- square cells, finite-sample floor and its correction -------------------------------

def _half_disc(n, radius, rng, centre=0.0):
    """n centres uniform over the lower half of a disc of `radius` about (centre, 0)."""
    r = np.sqrt(rng.uniform(0, 1, n)) * radius
    phi = rng.uniform(np.pi, 2 * np.pi, n)
    return centre + r * np.cos(phi), r * np.sin(phi)


def _random_bed(n_large, bed_radius, rng, ratio=2.0):
    """Large (type 1, radius 0.5) and small (type 2, radius 0.5/ratio) particles of equal total
    volume (ratio^3 small per large), (type, radius) pairs placed at random positions."""
    n_small = int(round(n_large * ratio ** 3))
    x, y = _half_disc(n_large + n_small, bed_radius, rng)
    rad = np.r_[np.full(n_large, 0.5), np.full(n_small, 0.5 / ratio)]
    t = np.r_[np.ones(n_large, int), np.full(n_small, 2)]
    p = rng.permutation(len(t))
    return x, y, rad[p], t[p]


def test_square_cells_have_edges_on_multiples_of_the_side():
    s, R = 1.0, 2.5                                     # m = 3 cells either side: 6 x 6
    x = np.array([0.5, -0.5, 2.4, -2.4, 0.0, 3.0])
    y = np.array([0.5, -0.5, 0.1, -0.1, -1e-12, 0.0])
    cell, n = mixing.square_cells(x, y, R, s)
    assert n == 36
    ix, iy = cell % 6, cell // 6
    assert list(ix) == [3, 2, 5, 0, 3, 5]               # x = 3.0 (in the wall) clipped to the edge
    assert list(iy) == [3, 2, 3, 2, 2, 3]
    with pytest.raises(ValueError):
        mixing.square_cells(x, y, R, 0.0)


def test_registry_names_every_measure_frame_is_returns():
    rng = np.random.default_rng(0)
    x, y, rad, t = _random_bed(30, 5.5, rng)
    old = mixing.frame_is(x, y, rad, t, 6.0, 6, 12, 8)
    assert list(old) == ["IS_radial", "IS_sector", "IS_polar"] == mixing.measure_names(False, False)
    ring, sector = mixing.polar_cells(x, y, 6.0, 6, 12)
    assert old["IS_radial"] == mixing.intensity(ring, 6, (t == 1).astype(float), rad ** 3, 8)
    full = mixing.frame_is(x, y, rad, t, 6.0, 6, 12, 8, cell_size=2.0, n_shuffles=4, seed=1)
    assert list(full) == mixing.measure_names()
    assert set(full) == set(mixing.MEASURES) and len(full) == 12
    for k in old:                                        # raw values unchanged by the options
        assert full[k] == old[k]
    for g in ("radial", "sector", "polar", "cells"):
        raw, floor, corr = (full[mixing.measure_name(g, k)] for k in ("raw", "floor", "corr"))
        assert raw[1] == floor[1] == corr[1]             # same useful cells for all three
        assert corr[0] == pytest.approx(math.sqrt(max(raw[0] ** 2 - floor[0] ** 2, 0.0)))
    again = mixing.frame_is(x, y, rad, t, 6.0, 6, 12, 8, cell_size=2.0, n_shuffles=4, seed=1)
    assert again == full                                 # seeded: deterministic
    other = mixing.frame_is(x, y, rad, t, 6.0, 6, 12, 8, cell_size=2.0, n_shuffles=4, seed=2)
    assert other["IS_cells_floor"] != full["IS_cells_floor"]


def test_floor_of_equal_cells_is_the_hypergeometric_variance():
    """N cells of n equal particles, M1 of the M = N n of type 1. A shuffle deals each cell n
    particles without replacement: Var C_i = p (1-p) / n * (M - n) / (M - 1), p = M1 / M, so
    E[IS^2] = N / (N - 1) * p (1 - p) / n * (M - n) / (M - 1)."""
    n_cells, n, m1 = 20, 25, 150
    cell = np.repeat(np.arange(n_cells), n)
    m = n_cells * n
    c1 = (np.arange(m) < m1).astype(float)              # fully segregated to start with
    p = m1 / m
    expect = n_cells / (n_cells - 1) * p * (1 - p) / n * (m - n) / (m - 1)
    perms = mixing.shuffles(m, 2000, seed=4)
    floor, useful = mixing.intensity_floor(cell, n_cells, c1, np.ones(m), 8, perms)
    assert useful == n_cells
    # the estimate of E[IS^2] from 2000 shuffles scatters by sqrt(2 / (N-1) / 2000) = 0.7 %
    assert floor ** 2 == pytest.approx(expect, rel=0.04)


def test_random_bed_corrected_is_vanishes_small_and_big_drum():
    """Labels at random: the structural IS is 0. Raw IS is clearly > 0 (finite cells), the
    excess IS^2 - floor^2 averages to 0 within its standard error, so the corrected IS over
    the frames is below sqrt(3 sem) of the excess, far under the raw value."""
    for n_large, R, frames in ((30, 6.0, 200), (1000, 40.0, 60)):  # 12 and 80 large diameters
        rng = np.random.default_rng(7)
        raw, floor = [], []
        for k in range(frames):
            x, y, rad, t = _random_bed(n_large, R - 0.5, rng)
            res = mixing.frame_is(x, y, rad, t, R, 6, 12, 8, cell_size=2.0, n_shuffles=8, seed=k)
            raw.append(res["IS_cells"][0])
            floor.append(res["IS_cells_floor"][0])
        corr = stats.asymptotic_corrected(raw, floor)
        mean_raw2 = float(np.mean(np.square(raw)))
        assert np.mean(raw) > 0.1                        # the finite-sample floor is large
        assert abs(corr["excess_mean"]) <= 3 * corr["excess_sem"]
        assert mean_raw2 > 20 * corr["excess_sem"]       # resolution far below the raw IS^2
        assert corr["mean"] <= math.sqrt(3 * corr["excess_sem"])
        if R > 20:
            assert corr["mean"] < 0.05            # sqrt(3 x 4e-4): the big drum resolves ~0.03


def test_left_right_segregated_bed_closed_form():
    """Left half component 1, right half component 2, equal volumes (8 small per large of half
    the diameter): every useful cell away from the interface has C = 0 or 1, C_avg = 1/2, so
    IS = 0.5 sqrt(N / (N-1)); straddling cells (N_s) bring it down to at least
    0.5 sqrt((N - N_s) / (N - 1)). The floor correction removes little."""
    R, s, bed = 40.0, 4.0, 32.0
    for shift in (0.0, 0.37 * s):                         # interface on a cell edge / inside a column
        rng = np.random.default_rng(11)
        xl, yl = _half_disc(20000, bed, rng, centre=shift)
        left = xl < shift
        xl, yl = xl[left][:1000], yl[left][:1000]
        xr, yr = _half_disc(20000, bed, rng, centre=shift)
        right = xr >= shift
        xr, yr = xr[right][:8000], yr[right][:8000]
        x, y = np.r_[xl, xr], np.r_[yl, yr]
        rad = np.r_[np.full(1000, 0.5), np.full(8000, 0.25)]
        t = np.r_[np.ones(1000, int), np.full(8000, 2)]
        res = mixing.frame_is(x, y, rad, t, R, 6, 12, 8, cell_size=s, n_shuffles=8, seed=0)
        val, n = res["IS_cells"]
        # useful cells in the column holding the interface, counted independently
        col = (x >= np.floor(shift / s) * s) & (x < (np.floor(shift / s) + 1) * s)
        per_row = np.bincount(np.floor(y[col] / s).astype(int) + 20)
        n_s = int(np.sum(per_row >= 8)) if shift > 0 else 0
        hi = 0.5 * math.sqrt(n / (n - 1))
        lo = 0.5 * math.sqrt((n - n_s) / (n - 1))
        if shift == 0:
            assert val == pytest.approx(hi, rel=1e-12)
        else:
            assert n_s >= 3 and lo - 1e-12 <= val <= hi + 1e-12
        corr, floor = res["IS_cells_corr"][0], res["IS_cells_floor"][0]
        # ~10 large per mixed cell: floor ~ 0.15; corr / raw = sqrt(1 - (floor / raw)^2) > 0.9
        assert 0 < floor < 0.4 * val
        assert corr == pytest.approx(math.sqrt(val ** 2 - floor ** 2)) and corr > 0.9 * val


def test_radially_segregated_bed_seen_by_cells_and_radial():
    """Small core (component 2, r < r_c enclosing half the bed's area) and large outside, equal
    volumes. Annuli about the axis: rings 0, 1 pure core, ring 2 straddles r_c, rings 3-5 pure
    outside, so IS_radial lies in [0.5, 0.5 sqrt(6/5)]. Square cells see the same structure;
    every sector holds core and outside alike, so the corrected sector IS is near 0."""
    R = 20.0
    bed = 0.95 * R
    rc = bed / math.sqrt(2)
    rng = np.random.default_rng(2)
    xc, yc = _half_disc(40000, bed, rng)
    core = np.hypot(xc, yc) < rc
    xs, ys = xc[core][:4000], yc[core][:4000]
    xl, yl = xc[~core][:500], yc[~core][:500]
    x, y = np.r_[xs, xl], np.r_[ys, yl]
    rad = np.r_[np.full(4000, 0.25), np.full(500, 0.5)]
    t = np.r_[np.full(4000, 2), np.ones(500, int)]
    res = mixing.frame_is(x, y, rad, t, R, 6, 12, 8, cell_size=3.0, n_shuffles=8, seed=0)
    assert 0.5 - 1e-9 <= res["IS_radial"][0] <= 0.5 * math.sqrt(6 / 5) + 1e-9
    assert res["IS_radial_corr"][0] > 0.45
    assert res["IS_cells_corr"][0] > 0.35
    assert res["IS_sector_corr"][0] < 0.1


def test_frame_is_is_fast():
    import time
    rng = np.random.default_rng(0)
    x, y, rad, t = _random_bed(1120, 39.5, rng)          # 10 080 particles
    assert len(t) > 10000
    best = math.inf
    for k in range(5):
        t0 = time.perf_counter()
        mixing.frame_is(x, y, rad, t, 40.0, 6, 12, 8, cell_size=2.0, n_shuffles=8, seed=k)
        best = min(best, time.perf_counter() - t0)
    assert best < 0.05
