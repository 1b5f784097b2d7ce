"""The cross-engine table from synthetic runs: replicate means, differences in standard errors,
same regimes and verdicts (no engine needed)."""
import json
import math

import pytest

from granmix import accuracy, config, crossengine


def _isj(mean, sem, regime, angle, follow, n=1000):
    m = {"mean": mean, "sem": sem, "stationary": True, "reason": ""}
    return {"sim": "x", "n_particles": n, "wall_s": 10.0, "flow": {"regime": regime, "angle_mean_deg": angle,
                                                       "wall_following_mean": follow},
            **{k: dict(m) for k in config.IS_MEASURES}}


def _write(d, isj, us):
    d.mkdir(parents=True)
    (d / "is.json").write_text(json.dumps(isj))
    (d / "run.json").write_text(json.dumps({"wall_s": 10.0, "us_per_atom_step": us}))


def test_the_table_pairs_engines_by_scene(raw, tmp_path):
    raw["engines"]["pairs"] = [["4c", "4i"]]
    cfg = config.parse(raw, "default")
    pts = accuracy.points(raw, cfg, "engines")
    assert {p.cfg.profile.engine for p in pts.values()} == {"lammps", "liggghts"}
    assert all(p.cfg.profile.bridge_volume == "pair" for p in pts.values())     # `common` on every point
    run_map = accuracy.runs(pts)
    # dry IS 0.30 on lammps, 0.36 on liggghts (seeds 0.29/0.31 and 0.35/0.37); wet the same 0.10
    values = {("base", "4c"): (0.29, 0.31), ("engine-liggghts", "4c"): (0.35, 0.37),
              ("base", "4i"): (0.10, 0.10), ("engine-liggghts", "4i"): (0.10, 0.10)}
    for (point, run), (rp, rs) in run_map.items():
        sim = run.split("+")[0]
        k = 1 if "+r" in run else 0
        regime = "rolling" if sim == "4c" else "slumping"
        _write(tmp_path / rp / "sims" / rs, _isj(values[(point, sim)][k], 0.005, regime, 30.0 + k, 0.9),
               0.3 if point == "base" else 0.6)
    table = crossengine.build(pts, run_map, tmp_path, tmp_path / "engines.csv", tmp_path / "engines.md")
    lam, lig = (next(r for r in table if r["engine"] == e) for e in ("lammps", "liggghts"))
    assert lam["IS_dry"] == pytest.approx(0.30) and lig["IS_dry"] == pytest.approx(0.36)
    # the between-seed s.e. (0.01) beats the propagated in-run sem (0.005 / sqrt 2)
    assert lam["IS_dry_sem"] == pytest.approx(0.01)
    assert lam["angle_dry_deg"] == pytest.approx(30.5) and lam["angle_dry_sem"] == pytest.approx(0.5)
    assert lig["us_per_atom_step_dry"] == pytest.approx(0.6)
    (agree,) = crossengine.agreement(table)
    assert agree["engines"] == "liggghts - lammps"
    assert agree["IS_dry_z"] == pytest.approx(0.06 / math.hypot(0.01, 0.01))
    assert agree["IS_wet_z"] == pytest.approx(0.0, abs=1e-9) and agree["same_regimes"]
    assert agree["same_verdict"] == (lam["verdict"] == lig["verdict"])
    md = (tmp_path / "engines.md").read_text()
    assert "| 4c/4i | liggghts - lammps | +4.2 |" in md
    assert (tmp_path / "agreement.csv").read_text().startswith("pair,engines,IS_dry_z")


def test_a_failed_run_is_a_row_without_numbers(raw, tmp_path):
    raw["engines"]["pairs"] = [["4c", "4i"]]
    cfg = config.parse(raw, "default")
    pts = accuracy.points(raw, cfg, "engines")
    run_map = accuracy.runs(pts)
    for (point, run), (rp, rs) in run_map.items():
        isj = ({"failed": "guard lost_atoms tripped", "n_particles": 10} if point != "base" and run == "4i"
               else _isj(0.2, 0.01, "rolling", 30.0, 0.9))
        _write(tmp_path / rp / "sims" / rs, isj, 0.3)
    table = crossengine.build(pts, run_map, tmp_path, tmp_path / "e.csv", tmp_path / "e.md")
    lig = next(r for r in table if r["engine"] == "liggghts")
    assert lig["verdict"] == "failed" and "lost_atoms" in lig["failed"]
    assert crossengine.agreement(table) == []


def test_a_mixed_dry_bed_is_compared_on_its_difference_not_a_ratio_over_noise(raw, tmp_path):
    """Dry IS 0.005 +- 0.005 (within 2 sems of 0) on both engines: the table gives no change %
    (it would be a ratio over noise) but IS dry - wet, and the agreement compares that."""
    raw["engines"]["pairs"] = [["4c", "4i"]]
    cfg = config.parse(raw, "default")
    pts = accuracy.points(raw, cfg, "engines")
    run_map = accuracy.runs(pts)
    wet = {"base": (0.20, 0.22), "engine-liggghts": (0.26, 0.28)}
    for (point, run), (rp, rs) in run_map.items():
        k = 1 if "+r" in run else 0
        mean = 0.005 if run.startswith("4c") else wet[point][k]
        _write(tmp_path / rp / "sims" / rs, _isj(mean, 0.005, "rolling", 30.0, 0.9), 0.3)
    table = crossengine.build(pts, run_map, tmp_path, tmp_path / "e.csv", tmp_path / "e.md")
    lam, lig = (next(r for r in table if r["engine"] == e) for e in ("lammps", "liggghts"))
    assert lam["change_pct"] is None and lam["difference"] == pytest.approx(-0.205)
    # per seed -0.195 and -0.215: their spread std / sqrt(2) = 0.01 beats the in-run 0.005
    assert lam["difference_sem"] == pytest.approx(0.01) and lig["difference"] == pytest.approx(-0.265)
    (agree,) = crossengine.agreement(table)
    assert agree["difference_z"] == pytest.approx(-0.06 / math.hypot(0.01, 0.01))
    assert math.isnan(agree["change_z"])
    assert "| IS -0.205 +- 0.010 |" in (tmp_path / "e.md").read_text()
