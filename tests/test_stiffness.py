"""The bed-load overlap, its measured tail, and the stiffness rule built on them."""
from __future__ import annotations

import csv
import math
import statistics
from pathlib import Path

import pytest

from granmix import config, scene, stiffness

ROOT = Path(__file__).resolve().parent.parent
G = 9.81


def test_load_overlap_is_hertz_under_a_large_particles_share_of_the_bottom_pressure():
    # 0.25 / 1 mm, densities 2.5 and 1.4 g/cm^3 (the bed's mean weighs), phi 0.55, 30 mm drum,
    # E 1 MPa, nu 0.25, plus 1e-4 N of bridges
    r_small, r_large, phi, R, E, nu, pull = 0.25e-3, 1e-3, 0.55, 0.03, 1e6, 0.25, 1e-4
    rho = (2500.0 + 1400.0) / 2                                    # equal solid volumes
    force = rho * phi * G * R * (2 * r_large) ** 2 + pull          # bed one drum radius deep
    e_star = E / (2 * (1 - nu ** 2))
    delta = (3 * force / (4 * e_star * math.sqrt(r_small / 2))) ** (2 / 3)   # R* of two equal spheres
    got = stiffness.load_overlap((r_small, r_large), r_large, (2500.0, 1400.0), phi, R, E, nu, pull)
    assert got == pytest.approx(delta / r_small, rel=1e-12)
    # at a fixed load an overlap falls as E^(-2/3)
    assert stiffness.load_overlap((r_small, r_large), r_large, (2500.0, 1400.0), phi, R, 8 * E, nu, pull) == \
        pytest.approx(got / 4, rel=1e-12)


def test_a_wet_case_adds_the_bridges_on_the_loads_path(raw):
    cfg = config.parse(raw, "overnight")
    s = scene.derive(cfg, "4d")                    # 0.25 / 1 mm, fines 20 deg, large 60 deg
    law = {(b.i, b.j): b.law.contact_force for b in s.bridges}
    assert law[(2, 2)] > law[(1, 2)]              # the large-large bridge is not on the path
    r_min = [r * (1 - s.size_spread) for r in s.radius]
    want = stiffness.load_overlap(tuple(r_min), s.radius[1], s.density, s.packing_fraction, s.drum_radius,
                                  1e6, s.poisson, law[(1, 2)] + law[(1, 1)])
    assert scene.load_overlap(cfg, cfg.cases["4d"], 1e6) == pytest.approx(want, rel=1e-12)
    dry = stiffness.load_overlap(tuple(r_min), s.radius[1], s.density, s.packing_fraction, s.drum_radius,
                                 1e6, s.poisson)
    assert scene.load_overlap(cfg, cfg.cases["4a"], 1e6) == pytest.approx(dry, rel=1e-12)


@pytest.mark.parametrize("overlap_at, bound", [(0.58, 0.25), (0.26, 0.25), (0.9, 0.1)])
def test_modulus_for_is_the_softest_two_figure_modulus_that_meets_the_bound(overlap_at, bound):
    e = stiffness.modulus_for(overlap_at, 1e6, bound)
    assert overlap_at * (1e6 / e) ** (2 / 3) <= bound * (1 + 1e-12)
    step = 10.0 ** (math.floor(math.log10(e)) - 1)
    assert overlap_at * (1e6 / (e - step)) ** (2 / 3) > bound        # one step softer breaks it
    assert stiffness.modulus_for(0.1, 1e6, 0.25) == 1e6               # never softens


def test_the_tails_are_those_the_kept_runs_measured(raw):
    with open(ROOT / "docs" / "benchmarks" / "overlap_calibration.csv") as fh:
        rows = list(csv.DictReader(fh))
    tails = [float(r["tail"]) for r in rows]
    assert len(tails) >= 50
    assert abs(statistics.median(tails) - stiffness.TAIL_TYPICAL) <= 0.05
    assert max(tails) <= stiffness.TAIL_ENVELOPE < max(tails) + 0.1
    ratios = [float(r["size_ratio"]) for r in rows]
    assert (min(ratios), max(ratios)) == stiffness.MEASURED_SIZE_RATIOS
    assert stiffness.beyond_measured(4.0) == "" and "size ratio 5 beyond" in stiffness.beyond_measured(5.0)
    # the csv is today's formula: its default rows' load overlaps recomputed
    cfg = config.parse(raw, "default")
    for r in [r for r in rows if r["tree"] == "default"][::5]:
        x = scene.load_overlap(cfg, cfg.cases[r["run"].split("+")[0]], float(r["youngs_modulus_Pa"]))
        assert x == pytest.approx(float(r["load_overlap"]), abs=1e-5)
        assert float(r["tail"]) == pytest.approx(float(r["max_overlap"]) / x, rel=2e-3)


def test_bed_load_stiffens_the_fines_beds_alike_and_no_other(raw):
    cfg = config.parse(raw, "overnight")
    assert cfg.profile.youngs_modulus_rule == "bed_load"
    fines = {s: scene.derive(cfg, s) for s in ("4a", "4d", "4g", "4j")}
    e = {s.youngs_modulus for s in fines.values()}
    assert e == {3.7e6}                           # a wet case and its dry partner share E
    worst = max(scene.load_overlap(cfg, cfg.cases[s], 1e6) for s in fines)
    assert stiffness.TAIL_ENVELOPE * worst * (1e6 / 3.6e6) ** (2 / 3) > cfg.guards.max_overlap_fraction  # softer fails
    for s in fines.values():
        assert s.youngs_modulus_why.startswith("bed_load: at 1e+06 Pa")
        x = scene.load_overlap(cfg, cfg.cases[s.sim], s.youngs_modulus)
        assert stiffness.TAIL_ENVELOPE * x <= cfg.guards.max_overlap_fraction
    for sim in ("3b", "4e", "4i", "5b"):
        s = scene.derive(cfg, sim)
        assert s.youngs_modulus == cfg.profile.youngs_modulus and s.youngs_modulus_why == ""


def test_a_fines_bed_too_soft_for_its_load_is_refused_in_one_line(raw):
    raw["profiles"]["overnight"]["youngs_modulus_rule"] = "fixed"
    with pytest.raises(config.ConfigError) as err:
        scene.derive(config.parse(raw, "overnight"), "4d")
    msg = str(err.value)
    assert msg.startswith("config.yaml: case 4d: profile overnight: youngs_modulus_Pa = 1e+06: the bed's load")
    assert "guards.max_overlap_fraction" in msg and "youngs_modulus_rule: bed_load" in msg and "\n" not in msg
    assert "at least 1.8e+06" in msg                                            # the median tail
    # the E bed_load gives, as derive would give it: one for every case of these particles
    raw["profiles"]["overnight"]["youngs_modulus_rule"] = "bed_load"
    e = scene.derive(config.parse(raw, "overnight"), "4d").youngs_modulus
    assert e == 3.7e6 and f"bed_load ({e:.2g} Pa for these particles" in msg
    raw["profiles"]["overnight"]["youngs_modulus_rule"] = "fixed"
    with pytest.raises(config.ConfigError) as err:                    # the dry 4a: its wet siblings' E
        scene.derive(config.parse(raw, "overnight"), "4a")
    assert f"bed_load ({e:.2g} Pa for these particles" in str(err.value)


def test_a_scene_that_is_never_built_is_not_refused_for_its_load(raw):
    s = scene.derive(config.parse(raw, "default"), "4d")          # unresolved in default: not simulated
    assert s.unresolved and s.youngs_modulus == 1e6


def test_the_reason_is_not_physics(raw):
    cfg = config.parse(raw, "overnight")
    s = scene.derive(cfg, "4d")
    import dataclasses
    assert dataclasses.replace(s, youngs_modulus_why="other words").digest() == s.digest()
    assert dataclasses.replace(s, youngs_modulus=s.youngs_modulus * 1.01).digest() != s.digest()


def test_estimate_prices_resolving_a_fines_case_at_the_stiffness_its_bed_needs(capsys):
    from granmix import cli
    assert cli.main(["estimate", "--config", str(ROOT / "config.yaml"), "--fidelity", "default"]) == 0
    rows = {line.split()[0]: line for line in capsys.readouterr().out.splitlines() if line.strip()}
    assert "UNRESOLVED" in rows["4d"] and "E 3.7e+06 Pa (its bed load)" in rows["4d"]
    assert rows["4d"].split()[6] == "-"           # not built: no cost of its own, only the resolving one
    assert float(rows["4i"].split()[6]) > 0
    assert "its bed load" not in rows["4i"]


def test_the_order_of_a_cases_particles_does_not_change_its_stiffness(raw):
    a = raw["cases"]["4a"]                        # 4a written large first: another simulation, same particles
    raw["cases"]["9a"] = dict(a, R1_mm=a["R2_mm"], R2_mm=a["R1_mm"], rho1_g_cm3=a["rho2_g_cm3"],
                              rho2_g_cm3=a["rho1_g_cm3"])
    cfg = config.parse(raw, "overnight")
    assert scene.derive(cfg, "9a").youngs_modulus == scene.derive(cfg, "4d").youngs_modulus == 3.7e6


def test_cluster_stiffens_the_fines_beds_of_its_larger_drum_more(raw):
    cfg = config.parse(raw, "cluster")
    assert scene.derive(cfg, "4d").youngs_modulus == 7.9e6 and scene.derive(cfg, "4i").youngs_modulus == 5e6


def test_estimate_shows_a_refused_case_in_its_row_and_says_no(raw, tmp_path, capsys):
    import yaml
    from granmix import cli
    raw["profiles"]["overnight"]["youngs_modulus_rule"] = "fixed"
    path = tmp_path / "config.yaml"
    path.write_text(yaml.safe_dump(raw))
    assert cli.main(["estimate", "--config", str(path), "--fidelity", "overnight"]) == 2
    out = capsys.readouterr()
    rows = {line.split()[0]: line for line in out.out.splitlines() if line.strip()}
    assert all(rows[s].split()[1] == "REFUSED:" and "the bed's load" in rows[s] for s in ("4a", "4d", "4g", "4j"))
    assert "resolved" in rows["4i"] and "total" in rows
    assert "refused before any simulation: 4a, 4d, 4g, 4j" in out.err


def test_estimate_says_which_cases_the_rule_stiffened(capsys):
    from granmix import cli
    assert cli.main(["estimate", "--config", str(ROOT / "config.yaml"), "--fidelity", "overnight"]) == 0
    rows = {line.split()[0]: line for line in capsys.readouterr().out.splitlines() if line.strip()}
    assert all("E 3.7e+06 Pa (its bed load" in rows[s] for s in ("4a", "4d", "4g", "4j"))
    assert "its bed load" not in rows["4h"]


def test_the_summary_names_each_cases_modulus(raw):
    from granmix import pipeline
    kept = ROOT / "docs" / "results" / "long_bond_k4"
    row = pipeline.summary_row(config.parse(raw, "long_bond"), kept, "4i")     # from its runs' scene.json
    assert row["youngs_modulus_Pa"] == 1e6
    # a case without runs: what its profile would give
    assert pipeline._scene_of(config.parse(raw, "overnight"), kept, "4d", {})["youngs_modulus"] == 3.7e6
