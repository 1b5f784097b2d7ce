"""IS on the polar grid against configurations whose IS is known in closed form."""
import math

import numpy as np
import pytest

from granmix import mixing, stats, compare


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
    v = compare.verdict(0.25, 0.01, 0.10, 0.01, "M", 2.0)
    assert v["verdict"] == "agree" and v["observed"] == "M"
    assert v["change_pct"] == pytest.approx(60.0)
    # change = 100 (1 - w/d): sem = 100 sqrt((sw/d)^2 + (w sd / d^2)^2)
    assert v["change_sem"] == pytest.approx(100 * math.hypot(0.01 / 0.25, 0.10 * 0.01 / 0.25 ** 2))
    assert compare.verdict(0.25, 0.01, 0.10, 0.01, "E", 2.0)["verdict"] == "disagree"
    # within 2 combined sems: inconclusive, never agreement from noise
    assert compare.verdict(0.25, 0.02, 0.21, 0.02, "M", 2.0)["verdict"] == "inconclusive"
    assert compare.verdict(0.25, None, 0.1, 0.01, "M", 2.0)["verdict"] == "inconclusive"
    assert compare.verdict(0.1, 0.005, 0.2, 0.005, "E", 2.0)["verdict"] == "agree"


def test_overlaps_across_the_periodic_boundary():
    from granmix import contacts
    L = 1.0
    pos = np.array([[0.0, 0.0, 0.05], [0.0, 0.0, 0.90], [0.5, 0.0, 0.5], [0.5, 0.19, 0.5]])
    r = np.array([0.1, 0.1, 0.1, 0.1])
    ov = np.sort(contacts.overlaps(pos, r, L, 1.0))
    # pair 0-1 across z: distance 0.15, overlap 0.05 / 0.1; pair 2-3: distance 0.19 -> 0.01 / 0.1
    assert ov == pytest.approx([0.1, 0.5])
    s = contacts.overlap_summary([ov, np.zeros(0)])
    assert s["max_overlap"] == pytest.approx(0.5) and s["frames_sampled"] == 2


def test_last_thermo_row_of_a_log():
    from granmix.engine.lammps import last_thermo
    log = """   Step          Time          v_rev          Atoms         KinEng       c_bridges    c_bridges[1]   CPULeft
         0   0              0                   300   1e-06          -1e-08         0              0
       100   0.01           0.5                 300   2e-06          -2e-08         512            3.5
Loop time of 1.0 on 1 procs for 100 steps with 300 atoms
"""
    row = last_thermo(log)
    assert row["Step"] == 100 and row["c_bridges[1]"] == 512 and row["v_rev"] == 0.5
