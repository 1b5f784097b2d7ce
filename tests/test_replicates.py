"""The protocol around the verdict: replicates paired by seed, the resolution floor."""
import json
import math

import pytest

from granmix import config, pipeline, scene


def test_replicate_runs_and_their_seeds(raw):
    raw["profiles"]["smoke"]["replicates"] = 3
    cfg = config.parse(raw, "smoke")
    assert cfg.replicates("4c") == ["4c", "4c+r2", "4c+r3"]
    assert len(cfg.runs()) == 3 * len(cfg.sims())
    seeds = [scene.derive(cfg, run).seed for run in cfg.replicates("4c")]
    assert seeds == [1, 2, 3]
    s1, s2 = scene.derive(cfg, "4c"), scene.derive(cfg, "4c+r2")
    assert s1.sim == s2.sim == "4c" and s1.digest() != s2.digest()
    # nothing but the packing seed differs
    d1, d2 = s1.as_dict(), s2.as_dict()
    assert {k for k in d1 if d1[k] != d2[k]} == {"seed"}
    assert config.split_run("4c+r3") == ("4c", 3) and config.split_run("4c") == ("4c", 1)


def test_replicates_are_validated(raw):
    raw["profiles"]["smoke"]["replicates"] = 0
    with pytest.raises(config.ConfigError, match="profile smoke: replicates = 0: must be >= 1"):
        config.parse(raw, "smoke")


def _is(mean, sem, regime="rolling", stationary=True, flow=None):
    m = {"mean": mean, "sem": sem, "stationary": stationary, "reason": "plateau" if stationary else "trend"}
    return {"IS_cells_corr": m, "flow": flow or {"regime": regime}}


def _case_file(tmp_path, name, reps):
    body = reps[0] | {"replicates": reps}
    (tmp_path / name).write_text(json.dumps(body))
    return tmp_path / name


@pytest.fixture
def cfg(raw):
    return config.parse(raw, "smoke")


def _check(cfg, tmp_path, dry, wet, phase="M"):
    (tmp_path / "phase.json").write_text(json.dumps({"phase": phase}))
    pipeline.check(cfg, "4i", _case_file(tmp_path, "wet.json", wet), _case_file(tmp_path, "dry.json", dry),
                   tmp_path / "phase.json", tmp_path / "check.json")
    return json.loads((tmp_path / "check.json").read_text())


def test_paired_replicates_decide_with_their_spread(cfg, tmp_path):
    # per seed: wet more mixed by 40 %, 50 %, 45 %: clearly M, spread small
    dry = [_is(0.20, 0.01), _is(0.30, 0.01), _is(0.20, 0.01)]
    wet = [_is(0.12, 0.01), _is(0.15, 0.01), _is(0.11, 0.01)]
    ck = _check(cfg, tmp_path, dry, wet)
    assert ck["replicates"] == 3 and ck["per_seed_change_pct"] == pytest.approx([40, 50, 45])
    assert ck["change_pct"] == pytest.approx(45.0) and ck["verdict"] == "agree"
    # the same means with one seed going the other way: the spread makes it inconclusive
    wet[1] = _is(0.36, 0.01)
    ck = _check(cfg, tmp_path, dry, wet)
    assert ck["verdict"] == "inconclusive" and ck["sem_source"] == "replicates"


def test_no_verdict_off_the_plateau_or_across_regimes(cfg, tmp_path):
    dry = [_is(0.20, 0.01), _is(0.21, 0.01)]
    wet = [_is(0.10, 0.01), _is(0.10, 0.01, stationary=False)]
    ck = _check(cfg, tmp_path, dry, wet)
    assert ck["verdict"] == "not_stationary" and "wet replicate 2" in ck["reason"]
    wet = [_is(0.10, 0.01), _is(0.10, 0.01, regime="slumping")]
    ck = _check(cfg, tmp_path, dry, wet)
    assert ck["verdict"] == "regime_mismatch" and "replicates [2]" in ck["reason"]
    # the regime compared is the bed's (flow.bed_regime): a wet bed on the angle test's threshold
    # that rests with the drum in 30 % of its frames slumps; one that never rests rolls
    resting = {"regime": "slumping", "angle_regime": "indeterminate", "rest_fraction": 0.30}
    ck = _check(cfg, tmp_path, dry, [_is(0.10, 0.01), _is(0.10, 0.01, flow=resting)])
    assert ck["verdict"] == "regime_mismatch" and "the wet one slumping" in ck["reason"]
    # ... also from records kept before stop 20, whose `regime` is the angle test's
    ck = _check(cfg, tmp_path, dry, [_is(0.10, 0.01), _is(0.10, 0.01, flow={"regime": "indeterminate",
                                                                              "rest_fraction": 0.30})])
    assert ck["verdict"] == "regime_mismatch" and ck["regime"]["per_replicate"][1] == ["rolling", "slumping"]
    ck = _check(cfg, tmp_path, dry, [_is(0.10, 0.01), _is(0.10, 0.01, flow={"regime": "indeterminate",
                                                                              "rest_fraction": 0.0})])
    assert ck["verdict"] == "agree" and ck["regime"]["per_replicate"][1] == ["rolling", "rolling"]
    # a dry bed indistinguishable from mixed leaves the change % undefined (a ratio over noise):
    # the verdict is taken on the paired difference IS_dry - IS_wet instead, which has its sign
    ck = _check(cfg, tmp_path, [_is(0.0, 0.01)], [_is(0.05, 0.01)])
    assert ck["change_pct"] is None and ck["difference"] == pytest.approx(-0.05)
    assert ck["difference_sem"] == pytest.approx(math.hypot(0.01, 0.01))     # K = 1: the in-run sems
    assert ck["verdict"] == "disagree" and "replicates [1]" in ck["judged_on"]   # M predicted, wet segregates
    # ... and so is one within verdict_sigma (2) in-run sems of 0 (stop 17's 3a seed 1: 0.017 +- 0.013),
    # where the ratio would read -1300 %; two seeds whose differences spread by 0.1 are not enough
    ck = _check(cfg, tmp_path, [_is(0.017, 0.013), _is(0.062, 0.003)], [_is(0.40, 0.002), _is(0.34, 0.002)], "E")
    spread = abs(-0.383 - -0.278) / 2                    # std(ddof=1) / sqrt(2) of two values
    assert ck["difference"] == pytest.approx(-0.3305) and ck["difference_sem"] == pytest.approx(spread)
    assert ck["verdict"] == "inconclusive" and ck["change_pct"] is None and "replicates [1]" in ck["judged_on"]
    # three seeds of a mixed dry bed and a clearly segregated wet one: E observed, beyond 2 sigma of
    # the seeds' spread scaled by Student's t with 2 degrees of freedom
    dry = [_is(0.01, 0.01), _is(0.0, 0.01), _is(0.02, 0.01)]
    wet = [_is(0.30, 0.01), _is(0.32, 0.01), _is(0.28, 0.01)]
    ck = _check(cfg, tmp_path, dry, wet, "E")
    assert ck["per_seed_difference"] == pytest.approx([-0.29, -0.32, -0.26])
    assert ck["difference_sem"] == pytest.approx(0.03 / math.sqrt(3))
    assert ck["verdict"] == "agree" and ck["observed"] == "E"
    # a mixed dry bed against a slumping wet one is a regime mismatch, not a difference verdict
    ck = _check(cfg, tmp_path, [_is(0.0, 0.01)], [_is(0.30, 0.01, regime="slumping")], "E")
    assert ck["verdict"] == "regime_mismatch" and "difference" not in ck
    # ... and its unjudged change is no ratio over noise: not given
    assert pipeline.unjudged_change(ck, "IS_cells_corr") == (None, None)
    assert ck["all_measures"]["IS_cells_corr"]["dry_unmixed"] is True
    assert ck["all_measures"]["IS_cells_corr"]["difference"] == pytest.approx(-0.30)
    # a dry IS clear of 0 is judged on the change % as before
    ck = _check(cfg, tmp_path, [_is(0.030, 0.013), _is(0.062, 0.003)], [_is(0.40, 0.002), _is(0.34, 0.002)], "E")
    assert ck["change_pct"] is not None and "difference" not in ck and "judged_on" not in ck


def test_replicate_mean_of_a_case(cfg):
    isj = _is(0.2, 0.01) | {"replicates": [_is(0.2, 0.01), _is(0.3, 0.01)]}
    mean, sem = pipeline.replicate_mean(isj, "IS_cells_corr")
    assert mean == pytest.approx(0.25) and sem == pytest.approx(0.05)     # spread: std 0.0707 / sqrt 2


def test_resolution_floor_marks_small_scenes_unresolved(raw):
    """A drum under 30 large diameters or 300 large particles measures its walls: unresolved.
    In a 12 large-diameter drum grown to 3100 particles (stop 9's default) only the 4:1 cases
    (~65 large particles) fall below."""
    raw["profiles"]["default"].update(drum_diameter_in_large_d=12, min_particles=3100, affordable_particles=0)
    cfg = config.parse(raw, "default")
    small = {sim for sim in cfg.sims() if scene.derive(cfg, sim).unresolved}
    assert small == {"4a", "4d", "4g", "4j"}
    why = scene.derive(cfg, "4a").unresolved
    assert "drum 12 large diameters < 30" in why and "large particles < 300" in why
    assert scene.resolving_drum_in_large_d(cfg, cfg.cases["4a"]) == pytest.approx(30.0, abs=1.0)


def test_shipped_default_sits_at_the_floor_and_overnight_resolves_everything(raw):
    """default: every drum at 30 large diameters, the 4:1 cases unaffordable (unresolved, not
    built); overnight: the same scenes with nothing left out."""
    cfg = config.parse(raw, "default")
    for sim in cfg.sims():
        s = scene.derive(cfg, sim)
        assert s.drum_radius / max(s.radius) == pytest.approx(30.0)
        assert s.cohesion_scale == 1.0                       # the paper's material: no scaling rule
    small = {sim: scene.derive(cfg, sim).unresolved for sim in cfg.sims() if scene.derive(cfg, sim).unresolved}
    assert set(small) == {"4a", "4d", "4g", "4j"}
    assert all("> affordable_particles" in why for why in small.values())
    over = config.parse(raw, "overnight")
    assert not any(scene.derive(over, sim).unresolved for sim in over.sims())


def test_unresolved_case_is_recorded_not_simulated(raw, tmp_path):
    cfg = config.parse(raw, "default")
    pipeline.case_is(cfg, "4d", [], tmp_path / "wet.json", "drum 12 large diameters < 30")
    pipeline.case_is(cfg, "4a", [], tmp_path / "dry.json", "drum 12 large diameters < 30")
    rec = json.loads((tmp_path / "wet.json").read_text())
    assert rec["unresolved"] and rec["replicates"] == [] and rec["profile"] == "default"
    (tmp_path / "phase.json").write_text(json.dumps({"phase": "E"}))
    pipeline.check(cfg, "4d", tmp_path / "wet.json", tmp_path / "dry.json", tmp_path / "phase.json",
                   tmp_path / "check.json")
    ck = json.loads((tmp_path / "check.json").read_text())
    assert ck["verdict"] == "unresolved" and ck["change_pct"] is None and "drum 12" in ck["reason"]


def test_the_resolution_floor_is_no_engine_input(raw):
    """Moving the floor re-judges cases; it must not re-prepare (or rerun) a simulation."""
    raw["profiles"]["default"].update(drum_diameter_in_large_d=12, min_particles=3100, affordable_particles=0)
    before = scene.derive(config.parse(raw, "default"), "4a")
    raw["analysis"]["resolution_min_drum_in_large_d"] = 10
    raw["analysis"]["resolution_min_large_particles"] = 50
    after = scene.derive(config.parse(raw, "default"), "4a")
    assert before.unresolved and not after.unresolved
    assert before.digest() == after.digest()



def _run_summary(mean, sem, angle="indeterminate", rest=0.0, plateau=4.0):
    """A replicate summary as a case is.json of before stop 20 kept it: the angle test under
    `regime`, no angle_regime, the rest fraction beside it (flow.regime_of re-reads it)."""
    return _is(mean, sem, flow={"regime": angle, "rest_fraction": rest}) | {
        "revolutions": 12.0, "plateau_revolution": plateau, "n_particles": 900, "wall_s": 60.0}


def _tree(root, cases: dict):
    """A results tree of kept case is.json only (no phase.json or check.json), profile smoke."""
    for case, reps in cases.items():
        (root / case).mkdir(parents=True)
        (root / case / "is.json").write_text(json.dumps(reps[0] | {"profile": "smoke", "replicates": reps,
                                                                    "wall_s_all_replicates": 60.0 * len(reps)}))
    return root


def test_trees_are_rejudged_in_memory_and_shown_side_by_side(cfg, tmp_path):
    """report.beside_rows with rejudge puts two trees' wet cases side by side, each verdict
    judged by this code from the kept case is.json alone (the bed regime from the rest fraction
    of records whose angle test could not decide) and nothing written into either tree; each
    shows the number its verdict read, the unjudged difference of a mixed dry bed in brackets,
    and "not run" where a tree lacks the case."""
    from granmix import report
    full = _tree(tmp_path / "full", {
        "4c": [_run_summary(0.20, 0.01), _run_summary(0.30, 0.01)],
        "4i": [_run_summary(0.10, 0.01, rest=0.30), _run_summary(0.15, 0.01, rest=0.20)],
        "5a": [_run_summary(0.01, 0.01), _run_summary(0.0, 0.01)],
        "5b": [_run_summary(0.30, 0.01), _run_summary(0.32, 0.01) | {"IS_cells_corr": {
            "mean": 0.32, "sem": 0.01, "stationary": False, "reason": "trend"}}]})
    weak = _tree(tmp_path / "weak", {"4c": [_run_summary(0.20, 0.01), _run_summary(0.30, 0.01)],
                                     "4i": [_run_summary(0.12, 0.01), _run_summary(0.15, 0.01)]})
    before = sorted(p.name for p in tmp_path.rglob("*"))
    rows = {r["case"]: r for r in report.beside_rows([("full", cfg, full), ("weak", cfg, weak)], rejudge=True)}
    assert sorted(p.name for p in tmp_path.rglob("*")) == before           # no file written
    # both seeds change by 50 %: no spread, so the propagated in-run sems, per seed 100 x
    # hypot(s / d, w s / d^2) = 5.59 and 3.73 %, over 2 seeds: hypot(5.59, 3.73) / 2 = 3.36 %
    prop = math.hypot(100 * math.hypot(0.01 / 0.2, 0.1 * 0.01 / 0.2 ** 2),
                      100 * math.hypot(0.01 / 0.3, 0.15 * 0.01 / 0.3 ** 2)) / 2
    assert rows["4i"]["full: verdict"] == "regime_mismatch"               # rests 30 % and 20 % of frames
    assert rows["4i"]["full: judged on"] == f"(+50.0 +- {prop:.1f} %)" == "(+50.0 +- 3.4 %)"
    assert rows["4i"]["full: regime dry/wet"] == "rolling;rolling/slumping;slumping"
    assert rows["4i"]["full: rest fraction dry/wet"] == "0.000;0.000/0.300;0.200"
    # weak: paired changes 40 % and 50 %: +45 +- 5 %, 2 seeds (Student's t, 1 dof: 14 x 5 > 45)
    assert rows["4i"]["weak: verdict"] == "inconclusive" and rows["4i"]["weak: judged on"] == "+45.0 +- 5.0 %"
    assert rows["4i"]["weak: K"] == 2 and rows["4i"]["weak: threshold"] == "69.8"       # 13.97 x 5.0
    assert rows["4i"]["weak: window from (rev) of run length, dry/wet"] == \
        "4.00 of 12.00;4.00 of 12.00/4.00 of 12.00;4.00 of 12.00"
    # 5b: off its plateau, over a dry bed within 2 sems of 0: the difference, unjudged, in brackets
    assert rows["5b"]["full: verdict"] == "not_stationary"
    # per seed -0.29 and -0.32: their spread std / sqrt(2) = 0.015 beats the in-run 0.01
    assert rows["5b"]["full: judged on"] == "(IS dry-wet -0.305 +- 0.015)"
    assert rows["5b"]["weak: verdict"] == "not run" and rows["5b"]["weak: judged on"] == ""
    # without rejudge a tree is shown as its own check.json says: these trees have none
    assert {r["full: verdict"] for r in report.beside_rows([("full", cfg, full)])} == {"not run"}
