"""The kernel equivalence check (granmix/equivalence.py) on synthetic runs whose answers are
known in closed form: the fixed window, the floor-corrected value, and the n-sigma rule."""
import json
import math

import numpy as np
import pytest

from granmix import cli, equivalence

FRAMES, REVS = 101, 5.0


def run_json(is_raw=0.30, floor=0.10, angle=27.0, follow=0.97, noise=0.0, seed=0, early=None):
    """An is.json with constant series (+ white noise); `early` replaces the first half's raw IS."""
    rng = np.random.default_rng(seed)
    revs = list(np.linspace(0.0, REVS, FRAMES))
    n = lambda scale: rng.normal(0.0, scale, FRAMES) if noise else np.zeros(FRAMES)  # noqa: E731
    raw = is_raw + n(noise)
    if early is not None:
        raw[: FRAMES // 2] = early
    rad = 0.5 * is_raw + n(noise)
    d = {"revolutions": REVS, "revolution_series": revs, "n_particles": 1000, "wall_s": 60.0,
         "IS_cells": {"series": list(raw)}, "IS_cells_floor": {"series": [floor] * FRAMES},
         "IS_radial": {"series": list(rad)}, "IS_radial_floor": {"series": [floor] * FRAMES},
         "surface_angle_deg": list(angle + 100 * n(noise)), "wall_following": list(follow + n(noise))}
    return d


def test_window_is_the_second_half():
    j = run_json()
    t0 = equivalence.window_start(j, 0.5)
    assert j["revolution_series"][t0] == pytest.approx(2.5)
    assert j["revolution_series"][t0 - 1] < 2.5


def test_run_values_closed_form_and_window():
    # a transient before the window (raw IS 0.9 in the first half) must not reach the mean
    v = equivalence.run_values(run_json(is_raw=0.30, floor=0.10, early=0.9))
    assert v["IS_cells_corr"][0] == pytest.approx(math.sqrt(0.30 ** 2 - 0.10 ** 2), rel=1e-12)
    assert v["IS_radial_corr"][0] == pytest.approx(math.sqrt(0.15 ** 2 - 0.10 ** 2), rel=1e-12)
    assert v["surface_angle_deg"][0] == pytest.approx(27.0)
    assert v["regime"] == "rolling"


def test_family_sigma_closed_form():
    assert equivalence.family_sigma(2.0, 1) == pytest.approx(2.0)
    alpha = math.erfc(2.0 / math.sqrt(2.0))              # two-sided rate of 2 sigma
    z = equivalence.family_sigma(2.0, 12)
    assert math.erfc(z / math.sqrt(2.0)) == pytest.approx(alpha / 12, rel=1e-9)
    assert 2.8 < z < 2.9


def test_false_alarm_rate_of_identical_kernels():
    # 200 tables of identical kernels (K = 2, 4 measures each, white noise: no seed-to-seed
    # offset, which the K = 2 spread would see with one degree of freedom, see the module): the
    # share of tables with any false difference at the family z stays near alpha (4.6 %)
    rng = np.random.default_rng(7)
    z = equivalence.family_sigma(2.0, 4)
    fails_family = 0
    for t in range(200):
        seeds = rng.integers(0, 2 ** 31, 4)
        ref = [run_json(noise=0.01, seed=int(s)) for s in seeds[:2]]
        cand = [run_json(noise=0.01, seed=int(s)) for s in seeds[2:]]
        rows = equivalence.compare_runs(ref, cand, z)[:-1]
        fails_family += not all(r["equivalent"] for r in rows)
    # binomial: 200 tables at alpha = 4.6 % give 9 +- 3 failures; 4 lines at 2 sigma would give ~17 %
    assert fails_family / 200 < 0.10


def test_same_runs_are_equivalent_and_a_shift_is_not():
    ref = [run_json(noise=0.01, seed=s) for s in (1, 2)]
    same = list(reversed(ref))[::-1]
    rows = {r["measure"]: r for r in equivalence.compare_runs(ref, same, 2.0)}
    assert all(r["equivalent"] for r in rows.values())
    assert rows["IS_cells_corr"]["difference"] == 0.0
    # the combined uncertainty is the hypot of both sides' replicate uncertainties
    r = rows["IS_cells_corr"]
    assert r["combined_u"] == pytest.approx(math.hypot(r["reference_u"], r["candidate_u"]))
    # a candidate whose raw IS sits 0.05 higher (many combined sems for this noise) fails
    shifted = [run_json(is_raw=0.35, noise=0.01, seed=s) for s in (1, 2)]
    rows = {r["measure"]: r for r in equivalence.compare_runs(ref, shifted, 2.0)}
    assert not rows["IS_cells_corr"]["equivalent"]
    assert rows["IS_cells_corr"]["difference"] == pytest.approx(
        math.sqrt(0.35 ** 2 - 0.01) - math.sqrt(0.30 ** 2 - 0.01), abs=0.01)
    assert rows["surface_angle_deg"]["equivalent"] and rows["surface_angle_deg"]["difference"] == 0.0


def test_regime_is_compared_seed_by_seed():
    rolling, slumping = run_json(noise=0.01, seed=1), run_json(noise=0.01, seed=2)
    slumping["surface_angle_deg"] = [27.0 + (15.0 if k % 2 else -15.0) for k in range(FRAMES)]
    rows = equivalence.compare_runs([rolling, slumping], [rolling, slumping], 2.0)
    assert rows[-1]["measure"] == "regime" and rows[-1]["equivalent"]
    rows = equivalence.compare_runs([rolling, slumping], [slumping, rolling], 2.0)
    assert not rows[-1]["equivalent"]


def test_cli_reads_replicate_folders(tmp_path, capsys):
    for side, shift in (("ref", 0.0), ("cand", 0.0)):
        for run, seed in (("4c", 1), ("4c+r2", 2)):
            d = tmp_path / side / run
            d.mkdir(parents=True)
            (d / "is.json").write_text(json.dumps(run_json(is_raw=0.3 + shift, noise=0.01, seed=seed)))
    md = tmp_path / "eq.md"
    rc = cli.main(["equivalence", "--reference", str(tmp_path / "ref"), "--candidate", str(tmp_path / "cand"),
                   "--sims", "4c", "--md", str(md)])
    assert rc == 0 and "equivalent on every measure" in capsys.readouterr().out
    assert "| 4c | 2/2 | IS_cells_corr |" in md.read_text()
    rc = cli.main(["equivalence", "--reference", str(tmp_path / "ref"), "--candidate", str(tmp_path / "cand"),
                   "--sims", "4i"])
    assert rc == 2 and "no finished run of 4i" in capsys.readouterr().err
