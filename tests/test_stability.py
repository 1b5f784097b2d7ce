"""Hard scenes stay numerically sane; a broken run stops on a guard; a killed run resumes."""
import json
import math
import re

import pytest

from granmix import config, pipeline, scene

from granmix.engines import lammps
from conftest import run_and_kill

pytestmark = pytest.mark.engine

# The hard corners of Table I and beyond, as short real runs (smoke scale, a tenth of a turn).
# case fields: R1, R2 (mm), rho1, rho2 (g/cm^3), theta1, theta2 (deg or None), profile overrides
HARD = {
    "size_ratio_0.25_wet": (0.25, 1.0, 2.5, 2.5, 20, 20, {"revolutions": 0.04}),
    "density_ratio_0.56": (0.9, 1.0, 1.4, 2.5, 20, 60, {}),
    "density_ratio_1.78": (0.9, 1.0, 2.5, 1.4, 20, 60, {}),
    "wetting_near_0": (0.4, 0.75, 2.5, 2.5, 1, 1, {}),
    # the reference kernel's overlay (pair granular + granmix/bridge), longest ruptures: its list sharing
    "wetting_near_0_overlay": (0.4, 0.75, 2.5, 2.5, 1, 1, {"contact_style": "granular"}),
    "wetting_near_90": (0.4, 0.75, 2.5, 2.5, 85, 88, {}),
    "equal_sizes_wet": (0.4, 0.4, 2.5, 2.5, 20, 60, {}),
    "light_fine_pulled_by_heavy": (0.25, 1.0, 0.5, 7.8, 10, 10, {"revolutions": 0.03, "settle_s": 0.04}),
    "very_soft": (0.4, 0.75, 2.5, 2.5, 20, 20, {"youngs_modulus_Pa": 3.0e5}),
    "very_stiff": (0.4, 0.75, 2.5, 2.5, 20, 20, {"youngs_modulus_Pa": 1.0e8, "settle_s": 0.03,
                                                 "revolutions": 0.02}),
}


def _config(raw_config, name, spec):
    r1, r2, rho1, rho2, th1, th2, over = spec
    raw = json.loads(json.dumps(raw_config))
    raw["cases"] = {"dry": {"R1_mm": r1, "R2_mm": r2, "rho1_g_cm3": rho1, "rho2_g_cm3": rho2},
                    name: {"R1_mm": r1, "R2_mm": r2, "rho1_g_cm3": rho1, "rho2_g_cm3": rho2,
                           "theta1_deg": th1, "theta2_deg": th2, "liquid": "water", "dry_partner": "dry"}}
    for study in config.STUDIES:
        raw.pop(study, None)                       # their pairs name cases this config drops
    prof = raw["profiles"]["smoke"]
    prof.update({"revolutions": 0.1, "settle_s": 0.06, "dumps_per_revolution": 100} | over)
    return config.parse(raw, "smoke")


@pytest.mark.parametrize("name", list(HARD))
def test_hard_scene_runs_without_tripping_a_guard(tmp_path, raw_config, name):
    cfg = _config(raw_config, name, HARD[name])
    pipeline.prepare(cfg, name, tmp_path)
    pipeline.simulate(tmp_path, f"hard scene {name}")           # raises if any guard trips
    pipeline.measure(cfg, tmp_path, tmp_path / "is.json")       # raises on an overlap above the bound
    s = json.loads((tmp_path / "scene.json").read_text())
    out = json.loads((tmp_path / "is.json").read_text())
    run = json.loads((tmp_path / "run.json").read_text())
    assert out["contacts"]["max_overlap"] < cfg.guards.max_overlap_fraction
    ke = run["final_thermo"]["KinEng"]
    assert math.isfinite(ke) and 0 <= ke < s["ke_limit"]
    assert run["final_thermo"]["Atoms"] == s["n_particles"]
    assert run["timestep_limit"].split(":")[0] in run["timestep_limits"]
    trace = run["deck_overlap"]                                 # the in-run guards at every check
    assert trace["checks"] == run["steps"] // s["guard_every"] + 1
    largest = [trace[f"overlap_type{t}"]["max"] for t in (1, 2)]
    assert max(largest) < cfg.guards.max_overlap_fraction
    if s["youngs_modulus"] <= 1e7:   # a soft settled bed presses some like pair past what the radius spread hides
        assert max(largest) > 0.0
    log = (tmp_path / "log.lammps").read_text()
    if s["contact_style"] == "granmix":            # one pair style, one neighbour list for contact and bridge
        assert "pair granmix/contact, perpetual" in log and "granmix/bridge" not in log
        return
    # the overlay: the bridge style shares the contact list exactly when the skin covers every rupture
    nominal = max(b["law"]["rupture_distance"] for b in s["bridges"])
    shared = "pair granular, perpetual, copy from" in log
    if s["skin"] >= nominal * (1 + s["size_spread"]):
        assert shared
    elif s["skin"] < nominal:
        assert not shared


def test_too_large_timestep_trips_a_guard_with_a_clear_message(tmp_path, raw_config):
    cfg = config.parse(json.loads(json.dumps(raw_config)), "smoke")
    s = scene.derive(cfg, "4i")
    s.timestep *= 3.0                                    # deliberately past every limit
    lammps.write(s, tmp_path)
    (tmp_path / "scene.json").write_text(json.dumps(s.as_dict() | {"n_particles": 0, "digest": "x"}))
    with pytest.raises(lammps.GuardTripped) as err:       # a guard, not an engine failure
        pipeline.simulate(tmp_path, "simulation 4i")
    msg = str(err.value)
    assert "simulation 4i" in msg and re.search(r"guard \w+ tripped (at|after) step \d+", msg), msg
    assert "\n" not in msg
    assert not (tmp_path / "run.json").exists() and not (tmp_path / pipeline.DUMP).exists()


@pytest.mark.parametrize("capillary", ["bridge", "table"])
def test_killed_run_resumes_from_its_checkpoint(tmp_path, raw_config, capillary):
    raw = json.loads(json.dumps(raw_config))
    raw["guards"]["checkpoints_per_revolution"] = 16
    raw["profiles"]["smoke"]["revolutions"] = 1.0
    raw["profiles"]["smoke"]["capillary"] = capillary
    if capillary == "table":                      # the table rides on pair granular
        raw["profiles"]["smoke"]["contact_style"] = "granular"
    cfg = config.parse(raw, "smoke")
    whole, killed = tmp_path / "whole", tmp_path / "killed"
    for d in (whole, killed):
        pipeline.prepare(cfg, "4i", d)
    pipeline.simulate(whole, "uninterrupted")
    assert run_and_kill(killed, 4) >= 4
    assert not (killed / pipeline.DUMP).exists() and not (killed / "run.json").exists()
    pipeline.simulate(killed, "resumed")
    run = json.loads((killed / "run.json").read_text())
    assert run["resumed"] and run["resumed"][-1]["frames_kept"] > 0
    # the re-run steps after the checkpoint are checked twice, counted once
    assert run["deck_overlap"]["checks"] == json.loads((whole / "run.json").read_text())["deck_overlap"]["checks"]
    for d in (whole, killed):
        pipeline.measure(cfg, d, d / "is.json")
    a, b = (json.loads((d / "is.json").read_text()) for d in (whole, killed))
    assert a["n_particles"] == b["n_particles"]
    assert len(a["IS_radial"]["series"]) == len(b["IS_radial"]["series"])
    if capillary == "bridge":
        na, nb = a["final_thermo"]["c_bridges[1]"], b["final_thermo"]["c_bridges[1]"]
        assert abs(na - nb) < 0.05 * na                      # the bridges came back with the atoms
    for key in ("IS_radial", "IS_sector"):
        ma, sa, mb, sb = a[key]["mean"], a[key]["sem"], b[key]["mean"], b[key]["sem"]
        assert abs(ma - mb) < 3 * math.hypot(sa, sb) + 1e-3, (key, ma, sa, mb, sb)
    assert not any((killed / c).exists() for c in (*pipeline.CHECKPOINTS, "frames.part"))


def test_unreadable_newest_checkpoint_falls_back_to_the_older(tmp_path, raw_config):
    raw = json.loads(json.dumps(raw_config))
    raw["guards"]["checkpoints_per_revolution"] = 16
    cfg = config.parse(raw, "smoke")
    pipeline.prepare(cfg, "4c", tmp_path)
    assert run_and_kill(tmp_path, 3) >= 3
    newest = max((tmp_path / c for c in pipeline.CHECKPOINTS), key=lambda p: p.stat().st_mtime)
    newest.write_bytes(newest.read_bytes()[:200])           # as if killed while writing it
    pipeline.simulate(tmp_path, "resumed")
    resumed = json.loads((tmp_path / "run.json").read_text())["resumed"]
    assert resumed[0]["checkpoint"] == newest.name and "unreadable" in resumed[0]
    assert resumed[-1]["checkpoint"] != newest.name and resumed[-1]["frames_kept"] > 0
