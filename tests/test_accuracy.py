"""The fidelity ladder: points, shared runs, references, and a tiny real ladder end to end."""
import csv
import gzip
import json
import math

import pytest

from granmix import accuracy, verdict, config, pipeline
from granmix.engines import lammps


def _raw(raw, ladder, base="smoke", pairs=(("4c", "4i"),)):
    raw["accuracy"] = {"base": base, "pairs": [list(p) for p in pairs], "ladder": ladder}
    if "table" in ladder.get("capillary", ()):     # the table rides on pair granular, not granmix/contact
        raw["profiles"][base]["contact_style"] = "granular"
    return raw


def test_points_change_one_knob_each(raw):
    raw = _raw(raw, {"revolutions": [0.25, 1.0], "capillary": ["table"]})
    cfg = config.parse(raw)
    pts = accuracy.points(raw, cfg)
    assert list(pts) == ["base", "revolutions-0.25", "revolutions-1", "capillary-table"]
    smoke = cfg.profiles["smoke"]
    assert pts["revolutions-1"].cfg.profile.revolutions == 1.0
    assert pts["revolutions-1"].cfg.profile.youngs_modulus == smoke.youngs_modulus
    assert pts["capillary-table"].cfg.profile.capillary == "table"
    assert pts["base"].cfg.profile.revolutions == smoke.revolutions


def test_combo_changes_its_knobs_together_and_shares_the_dry_run(raw):
    raw = _raw(raw, {"capillary": ["table"]})
    raw["accuracy"]["combos"] = [{"revolutions": 1.0, "cohesion_rule": "drum"}]
    cfg = config.parse(raw)
    pts = accuracy.points(raw, cfg)
    name = "revolutions-1+cohesion_rule-drum"
    assert list(pts)[-1] == name and pts[name].knob == accuracy.COMBO
    prof = pts[name].cfg.profile
    assert (prof.revolutions, prof.cohesion_rule) == (1.0, "drum")
    assert prof.youngs_modulus == cfg.profiles["smoke"].youngs_modulus
    runs = accuracy.runs(pts)
    assert runs[(name, "4i")] == (name, "4i")       # wet: cohesion changes the scene
    assert runs[(name, "4c")] == (name, "4c")       # dry: revolutions change it too


@pytest.mark.parametrize("combos,message", [
    ([{"revolutions": 1.0}], r"accuracy: combos\[0\] = .*: must map two or more"),
    ([{"revolutions": 1.0, "colour": 2}], r"accuracy: combos\[0\]: colour: not a profile knob"),
])
def test_bad_combo_gives_one_line(raw, combos, message):
    raw = _raw(raw, {})
    raw["accuracy"]["combos"] = combos
    with pytest.raises(config.ConfigError, match=message):
        config.parse(raw)


def test_another_seed_is_measured_against_the_base_and_shown_as_the_noise_floor(raw, tmp_path):
    raw = _raw(raw, {"seed": [2]})
    pts = accuracy.points(raw, config.parse(raw))
    assert pts["seed-2"].cfg.profile.seed == 2
    rows = [_row("base", "base", -10.0, 3.0) | {"err_change_pct": 0.0, "err_change_sem": 0.0},
            _row("seed-2", "seed", -4.0, 4.0) | {"err_change_pct": 6.0, "err_change_sem": 5.0}]
    for r in rows:
        r |= {"predicted_phase": "M", "replicates": 1, "n_wet": 1, "wall_s": 1.0, "IS_dry": 0.1, "IS_dry_sem": 0.01,
              "IS_wet": 0.1, "IS_wet_sem": 0.01, "verdict": "inconclusive", "regime_dry": "rolling",
              "regime_wet": "rolling"}
    accuracy._write_md(rows, pts, tmp_path / "l.md", accuracy.base_error_budget(rows, pts))
    text = (tmp_path / "l.md").read_text()
    assert "Noise floor" in text and "seed-2 4c/4i differs by 6.0 +- 5.0 points" in text
    assert accuracy.base_error_budget(rows, pts)[0]["knob"] == "all (quadrature)"   # seed is no error


def _fake_result(d, IS, sem, n=100, steps=1000, wall=10.0, stationary=True, regime="rolling", flow=None):
    d.mkdir(parents=True, exist_ok=True)
    (d / "is.json").write_text(json.dumps({
        "sim": d.name, "n_particles": n, "wall_s": wall, "flow": flow or {"regime": regime},
        "IS_radial": {"mean": IS, "sem": sem, "stationary": stationary,
                      "reason": "plateau" if stationary else "not levelled off"}}))
    (d / "run.json").write_text(json.dumps({"n_particles": n, "steps": steps, "wall_s": wall}))


def test_a_guard_trip_is_recorded_as_a_failed_point_not_a_crash(raw, tmp_path, monkeypatch):
    raw = _raw(raw, {"youngs_modulus_Pa": [3.0e5, 2.0e6]})
    raw["analysis"]["verdict_measure"] = "IS_radial"
    pts = accuracy.points(raw, config.parse(raw))
    runs = accuracy.runs(pts)
    for point, sim in set(runs.values()):
        _fake_result(accuracy.sim_dir(tmp_path, point, sim), 0.20 if sim == "4c" else 0.10, 0.01)
    # the softest point's wet run trips a guard in the engine: simulate records it ...
    soft = accuracy.sim_dir(tmp_path, "youngs_modulus_Pa-300000", "4i")
    (soft / "scene.json").write_text(json.dumps({"n_particles": 100, "settle_steps": 10, "rotate_steps": 90}))
    trip = "simulation 4i: guard max_overlap tripped at step 55798: a pair overlaps 25.0% ..."
    def tripping(sim_dir, label, ranks=None, cfg=None):
        raise lammps.GuardTripped(trip)
    monkeypatch.setattr(accuracy.pipeline, "simulate", tripping)
    accuracy.simulate_or_record(soft, "soft")
    assert json.loads((soft / "run.json").read_text())["failed"] == trip
    assert gzip.decompress((soft / pipeline.DUMP).read_bytes()) == b""
    # ... and measure passes the record on instead of a measurement
    accuracy.measure_or_record(pts["youngs_modulus_Pa-300000"].cfg, soft, soft / "is.json")
    assert json.loads((soft / "is.json").read_text()) == {"failed": trip, "n_particles": 100}
    # any other engine error still fails the rule
    def crashing(sim_dir, label, ranks=None, cfg=None):
        raise lammps.EngineError("LAMMPS failed (exit 1): ERROR: Unknown pair style")
    monkeypatch.setattr(accuracy.pipeline, "simulate", crashing)
    with pytest.raises(lammps.EngineError, match="Unknown pair style"):
        accuracy.simulate_or_record(soft, "soft")
    (soft / "run.json").write_text(json.dumps({"failed": trip, "n_particles": 100, "steps": 100, "wall_s": None}))
    (soft / "is.json").write_text(json.dumps({"failed": trip, "n_particles": 100}))
    rows = accuracy.build(pts, runs, tmp_path, tmp_path / "l.csv", tmp_path / "l.md", tmp_path / "l.png")
    by = {r["point"]: r for r in rows}
    assert by["youngs_modulus_Pa-300000"]["verdict"] == "failed" and "guard max_overlap" in by[
        "youngs_modulus_Pa-300000"]["failed"]
    assert by["youngs_modulus_Pa-2e+06"]["reference"] == "youngs_modulus_Pa-2e+06"
    assert by["base"]["err_change_pct"] == 0.0                      # 2e6 and base give the same change
    assert "**failed**: 4i: simulation 4i: guard max_overlap tripped at step 55798" in (tmp_path / "l.md").read_text()


def test_switch_study_pairs_replicates_by_seed_and_judges_as_all(raw, tmp_path):
    """A study on a base with 2 seeds runs every case twice and pairs dry and wet by seed: the
    change is the mean of the per-seed changes (closed form below), its sem the larger of the
    between-seed error and the propagated in-run sems, and the verdict follows check's rule."""
    raw["profiles"]["smoke"]["replicates"] = 2
    raw["switches"] = {"base": "smoke", "pairs": [["4c", "4i"]], "ladder": {"bridge_volume": ["pair"]}}
    raw["analysis"]["verdict_measure"] = "IS_radial"
    cfg = config.parse(raw)
    assert "switches" in cfg.studies
    pts = accuracy.points(raw, cfg, "switches")
    assert pts["bridge_volume-pair"].cfg.fidelity == "switches-bridge_volume-pair"
    runs = accuracy.runs(pts)
    assert set(runs) == {(p, r) for p in pts for r in ("4c", "4c+r2", "4i", "4i+r2")}
    assert runs[("bridge_volume-pair", "4c+r2")] == ("base", "4c+r2")     # dry: the switch is not seen
    assert runs[("bridge_volume-pair", "4i+r2")] == ("bridge_volume-pair", "4i+r2")
    values = {("base", "4c"): 0.20, ("base", "4c+r2"): 0.25, ("base", "4i"): 0.10, ("base", "4i+r2"): 0.15,
              ("bridge_volume-pair", "4i"): 0.30, ("bridge_volume-pair", "4i+r2"): 0.25}
    for (point, run), v in values.items():
        _fake_result(accuracy.sim_dir(tmp_path, point, run), v, 0.001)
    rows = accuracy.build(pts, runs, tmp_path, tmp_path / "l.csv", tmp_path / "l.md", tmp_path / "l.png")
    by = {r["point"]: r for r in rows}
    c1, c2 = (0.20 - 0.10) / 0.20 * 100, (0.25 - 0.15) / 0.25 * 100          # 50 %, 40 %
    base = by["base"]
    assert base["replicates"] == 2 and base["change_pct"] == pytest.approx((c1 + c2) / 2)
    assert base["change_sem"] == pytest.approx(abs(c1 - c2) / 2)          # std(ddof=1)/sqrt(2) of two values
    # 45 +- 5 is 9 sigma of a sem from two seeds' spread (one degree of freedom): under the 14.0
    # of Student's t that give 2 normal sigmas' coverage, so not claimed
    assert base["IS_dry"] == pytest.approx(0.225) and base["verdict"] == "inconclusive"
    assert base["regime_dry"] == "rolling,rolling" and base["wall_s"] == pytest.approx(40.0)
    switched = by["bridge_volume-pair"]
    c1, c2 = (0.20 - 0.30) / 0.20 * 100, (0.25 - 0.25) / 0.25 * 100          # -50 %, 0 %
    assert switched["change_pct"] == pytest.approx((c1 + c2) / 2) and switched["reference"] == "base"
    assert switched["verdict"] == "inconclusive"           # -25 +- 25: within 2 sigma of 0 is not claimed
    assert switched["err_change_pct"] == pytest.approx(45.0 + 25.0)
    md = (tmp_path / "l.md").read_text()
    assert "| bridge_volume-pair | 4c/4i | M | 2 |" in md and "Error the base profile carries" not in md


def test_the_wetting_rule_switch_reruns_only_pairs_of_unlike_angles(raw, tmp_path):
    """mean and min cosine are one rule for equal angles (4i: 20/20 deg): that run is the base's;
    5b (50/70 deg) is another scene."""
    raw["switches"] = {"base": "smoke", "pairs": [["4c", "4i"], ["5a", "5b"]], "ladder": {"wetting_rule": ["mean"]}}
    raw["analysis"]["verdict_measure"] = "IS_radial"
    pts = accuracy.points(raw, config.parse(raw), "switches")
    runs = accuracy.runs(pts)
    assert runs[("wetting_rule-mean", "4i")] == ("base", "4i")
    assert runs[("wetting_rule-mean", "5b")] == ("wetting_rule-mean", "5b")
    for (point, run) in set(runs.values()):
        _fake_result(accuracy.sim_dir(tmp_path, point, run), 0.2 if run in ("4c", "5a") else 0.1, 0.01)
    by = {(r["point"], r["pair"]): r for r in accuracy.build(pts, runs, tmp_path, tmp_path / "l.csv",
                                                            tmp_path / "l.md", tmp_path / "l.png")}
    same, other = by[("wetting_rule-mean", "4c/4i")], by[("wetting_rule-mean", "5a/5b")]
    assert same["err_change_pct"] == 0.0 and same["err_change_sem"] == 0.0     # the same runs
    assert other["err_change_pct"] == 0.0 and other["err_change_sem"] > 0      # other runs, same numbers


def test_study_keeps_the_numbers_but_not_the_verdict_off_the_plateau(raw, tmp_path):
    raw["switches"] = {"base": "smoke", "pairs": [["4c", "4i"]], "ladder": {"bridge_volume": ["pair"]}}
    raw["analysis"]["verdict_measure"] = "IS_radial"
    pts = accuracy.points(raw, config.parse(raw), "switches")
    runs = accuracy.runs(pts)
    for point, run in set(runs.values()):
        _fake_result(accuracy.sim_dir(tmp_path, point, run), 0.2 if run == "4c" else 0.1, 0.001,
                     stationary=not (point == "bridge_volume-pair"),
                     regime="slumping" if run == "4i" and point == "base" else "rolling")
    by = {r["point"]: r for r in accuracy.build(pts, runs, tmp_path, tmp_path / "l.csv", tmp_path / "l.md",
                                                 tmp_path / "l.png")}
    assert by["base"]["verdict"] == "regime_mismatch" and by["base"]["change_pct"] == pytest.approx(50.0)
    assert by["base"]["regime_wet"] == "slumping"
    assert by["bridge_volume-pair"]["verdict"] == "not_stationary"
    assert by["bridge_volume-pair"]["change_pct"] == pytest.approx(50.0)
    assert "not levelled off" in by["bridge_volume-pair"]["reason"]


def test_study_rows_keep_the_bed_regime_and_the_angle_tests_answer_apart(raw, tmp_path):
    """A wet run measured since stop 20 holds the bed regime under `regime` and the angle test
    under `angle_regime`: the row's regime columns carry the first, the angle criterion's
    column the second, and the continuous criterion reads the angle test and the rest fraction."""
    raw["switches"] = {"base": "smoke", "pairs": [["4c", "4i"]], "ladder": {"bridge_volume": ["pair"]}}
    raw["analysis"]["verdict_measure"] = "IS_radial"
    pts = accuracy.points(raw, config.parse(raw), "switches")
    runs = accuracy.runs(pts)
    resting = {"regime": "slumping", "angle_regime": "indeterminate", "rest_fraction": 0.3}
    steady = {"regime": "rolling", "angle_regime": "indeterminate", "rest_fraction": 0.0}
    for point, run in set(runs.values()):
        _fake_result(accuracy.sim_dir(tmp_path, point, run), 0.2 if run == "4c" else 0.1, 0.001,
                     flow=resting if run == "4i" and point == "base" else steady)
    by = {r["point"]: r for r in accuracy.build(pts, runs, tmp_path, tmp_path / "l.csv", tmp_path / "l.md",
                                                 tmp_path / "l.png")}
    base, other = by["base"], by["bridge_volume-pair"]
    assert (base["regime_wet"], base["angle_regime_wet"], base["continuous_wet"]) == ("slumping", "indeterminate", "no")
    assert base["verdict"] == "regime_mismatch" and base["rest_wet"] == "0.300"
    assert (other["regime_wet"], other["angle_regime_wet"], other["continuous_wet"]) == ("rolling", "indeterminate", "yes")


def test_a_pair_the_base_cannot_afford_is_unresolved_and_never_built(raw, tmp_path):
    raw["profiles"]["smoke"]["affordable_particles"] = 100     # smoke runs unresolved scenes, but not these
    raw["switches"] = {"base": "smoke", "pairs": [["4c", "4i"]], "ladder": {"bridge_viscosity": [True]}}
    pts = accuracy.points(raw, config.parse(raw), "switches")
    scns = accuracy.scenes(pts)
    assert len(scns) == 4 and accuracy.runs(pts, scns) == {}
    rows = accuracy.build(pts, {}, tmp_path, tmp_path / "l.csv", tmp_path / "l.md", tmp_path / "l.png", scns)
    assert [r["verdict"] for r in rows] == ["unresolved", "unresolved"]
    assert rows[0]["reason"] == "; ".join(f"{run}: {scns[('base', run)].unresolved}" for run in ("4c", "4i"))
    assert rows[0]["reason"].count("large diameters < 30") == 2 and rows[0]["n_wet"] > 100
    assert "**unresolved**: 4c:" in (tmp_path / "l.md").read_text()


@pytest.mark.parametrize("study", config.STUDIES)
def test_a_bad_study_section_names_its_section(raw, study):
    raw[study] = {"base": "nope", "pairs": [["4c", "4i"]]}
    with pytest.raises(config.ConfigError, match=f"^config.yaml: {study}: base = 'nope': no such profile$"):
        config.parse(raw)


def test_identical_scenes_run_once(raw):
    raw = _raw(raw, {"capillary": ["table"], "cohesion_rule": ["drum"], "revolutions": [0.25]})
    pts = accuracy.points(raw, config.parse(raw))
    runs = accuracy.runs(pts)
    # the dry case does not see the capillary model or the cohesion rule: base's run serves
    assert runs[("capillary-table", "4c")] == ("base", "4c")
    assert runs[("cohesion_rule-drum", "4c")] == ("base", "4c")
    assert runs[("capillary-table", "4i")] == ("capillary-table", "4i")
    assert runs[("revolutions-0.25", "4c")] == ("revolutions-0.25", "4c")
    assert len(set(runs.values())) == 6


def test_drum_rule_weakens_cohesion_by_the_drum_ratio(raw):
    from granmix.scene import derive
    raw["profiles"]["default"]["cohesion_rule"] = "drum"
    cfg = config.parse(raw, "default")
    s = derive(cfg, "4i")
    assert s.cohesion_scale == pytest.approx(s.drum_radius / 0.070)
    assert s.gamma == pytest.approx(0.072 * s.drum_radius / 0.070)


def test_bond_rule_caps_the_cases_largest_bond_number_and_never_raises_cohesion(raw):
    from granmix.scene import derive
    raw["profiles"]["default"].update(cohesion_rule="bond", bond_number_cap=2.0)
    cfg = config.parse(raw, "default")
    (p1, p2), g = cfg.cases["4i"].particles, 9.81
    gamma = cfg.cases["4i"].liquid.surface_tension
    cos = min(math.cos(p1.contact_angle), math.cos(p2.contact_angle))
    # Bo_ij = 3 gamma R_e cos / (2 g m_min / (4/3 pi)), R_e the harmonic mean radius (2 R1 R2 / (R1 + R2))
    def bo(a, b):
        r_e = 2 * a.radius * b.radius / (a.radius + b.radius)
        return 3 * gamma * r_e * cos / (2 * g * min(a.radius ** 3 * a.density, b.radius ** 3 * b.density))
    bo_max = max(bo(p1, p1), bo(p2, p2), bo(p1, p2))
    assert bo_max > 2.0                                   # 4i is capped (Bo_12 of about 8.4)
    s = derive(cfg, "4i")
    assert s.cohesion_scale == pytest.approx(2.0 / bo_max)
    assert s.gamma == pytest.approx(gamma * 2.0 / bo_max)
    raw["profiles"]["default"].update(bond_number_cap=100.0, cohesion_scale=0.1)
    assert derive(config.parse(raw, "default"), "4i").cohesion_scale == pytest.approx(0.1)   # never raised
    raw["profiles"]["default"].update(bond_number_cap=0.5, cohesion_scale=1.0)
    assert derive(config.parse(raw, "default"), "4i").cohesion_scale == pytest.approx(0.5 / bo_max)


@pytest.mark.parametrize("over,message", [
    ({"cohesion_rule": "bond"}, "profile default: bond_number_cap: required with cohesion_rule bond"),
    ({"bond_number_cap": 2.0}, "profile default: bond_number_cap = 2: only means something with cohesion_rule bond"),
    ({"cohesion_rule": "bond", "bond_number_cap": 0.0}, "profile default: bond_number_cap = 0"),
])
def test_bond_rule_needs_its_cap_and_the_cap_its_rule(raw, over, message):
    raw["profiles"]["default"].update(over)
    with pytest.raises(config.ConfigError, match=message):
        config.parse(raw, "default")


@pytest.mark.parametrize("ladder,message", [
    ({"colour": [1]}, "accuracy: ladder: colour: not a profile knob"),
    ({"revolutions": 3}, "accuracy: ladder: revolutions = 3: must be a list"),
])
def test_bad_ladder_gives_one_line(raw, ladder, message):
    with pytest.raises(config.ConfigError, match=message):
        config.parse(_raw(raw, ladder))


def test_bad_ladder_value_is_caught_when_its_profile_is_built(raw):
    raw = _raw(raw, {"timestep_fraction": [2.0]})
    with pytest.raises(config.ConfigError, match="profile accuracy-timestep_fraction-2: timestep_fraction = 2.0"):
        accuracy.points(raw, config.parse(raw))


def _row(point, knob, change, sem, pair="4c/4i"):
    return {"point": point, "knob": knob, "pair": pair, "change_pct": change, "change_sem": sem, "verdict": "agree"}


def test_base_error_budget_adds_knobs_in_quadrature(raw):
    raw = _raw(raw, {"revolutions": [0.25, 1.0], "capillary": ["table"]})
    raw["accuracy"]["combos"] = [{"revolutions": 1.0, "cohesion_rule": "drum"}]
    pts = accuracy.points(raw, config.parse(raw))
    rows = [_row("base", "base", -10.0, 3.0), _row("revolutions-0.25", "revolutions", 5.0, 4.0),
            _row("revolutions-1", "revolutions", -13.0, 4.0), _row("capillary-table", "capillary", 20.0, 1.0),
            _row("revolutions-1+cohesion_rule-drum", "combo", 50.0, 1.0)]
    budget = accuracy.base_error_budget(rows, pts)
    # revolutions: finest is 1 turn (error 3 +- 5); capillary: the bridge base is finest (no
    # entry); combos are no knob of their own
    assert [b["knob"] for b in budget] == ["revolutions", "all (quadrature)"]
    rev, total = budget
    assert rev["finest"] == "revolutions-1" and rev["err"] == pytest.approx(3.0)
    assert rev["err_sem"] == pytest.approx(5.0)
    assert total["err"] == pytest.approx(3.0)


def test_answer_needs_both_phases_beyond_uncertainty():
    m = {"predicted_phase": "M", "verdict": "agree"}
    e = {"predicted_phase": "E", "verdict": "agree"}
    assert accuracy.answer_right([m, e])
    assert not accuracy.answer_right([m, e | {"verdict": "inconclusive"}])
    assert not accuracy.answer_right([m])


@pytest.mark.engine
def test_tiny_ladder_end_to_end(tmp_path, raw):
    raw = _raw(raw, {"revolutions": [0.25], "capillary": ["table"]})
    cfg = config.parse(raw)
    pts = accuracy.points(raw, cfg)
    runs = accuracy.runs(pts)
    for point, sim in sorted(set(runs.values())):
        d = accuracy.sim_dir(tmp_path, point, sim)
        pcfg = pts[point].cfg
        pipeline.prepare(pcfg, sim, d)
        pipeline.simulate(d, f"accuracy {point} {sim}")
        pipeline.measure(pcfg, d, d / "is.json")
    out = tmp_path / "ladder.csv"
    rows = accuracy.build(pts, runs, tmp_path, out, tmp_path / "ladder.md", tmp_path / "pareto.png")
    assert [r["point"] for r in rows] == ["base", "revolutions-0.25", "capillary-table"]
    by = {r["point"]: r for r in rows}
    # revolutions: the base (0.5 turns) is finer than 0.25; capillary: the bridge base is the reference
    assert by["revolutions-0.25"]["reference"] == "base" and by["capillary-table"]["reference"] == "base"
    assert by["base"]["err_change_pct"] == 0.0
    assert by["revolutions-0.25"]["steps_wet"] < by["base"]["steps_wet"]
    for r in rows:
        assert r["wall_s"] > 0 and r["n_wet"] > 0 and r["verdict"] in verdict.VERDICTS
    with open(out) as fh:
        assert len(list(csv.DictReader(fh))) == 3
    assert (tmp_path / "pareto.png").stat().st_size > 5000
    md = (tmp_path / "ladder.md").read_text()
    assert "| capillary-table | 4c/4i |" in md
    # the base is its own revolutions reference here (0.5 > 0.25 turns), so only the
    # quadrature line is left in its budget, and it is zero
    assert "| 4c/4i | all (quadrature) |  |" in md and by["base"]["err_change_sem"] == 0.0


def _flow_row(point, pair, factor, regimes, verdict="not_stationary", rests="0.00,0.00"):
    """A study row as accuracy.build writes it, from each wet run's angle regime and rest fraction."""
    from granmix import flow
    values = [None if v == "-" else float(v) for v in rests.split(",")]
    angles = regimes.split(",")
    return {"point": point, "pair": pair, "cohesion_factor": factor, "angle_regime_wet": regimes,
            "regime_wet": ",".join(flow.bed_regime(g, v) for g, v in zip(angles, values)), "verdict": verdict,
            "rest_wet": rests, "continuous_wet": ",".join("yes" if flow.flows_continuously(g, v) else "no"
                                                          for g, v in zip(angles, values))}


def test_flow_primary_is_the_strongest_cohesion_whose_wet_beds_all_roll(raw):
    raw = _raw(raw, {"cohesion_rule": ["drum"], "revolutions": [1.0]}, pairs=(("4c", "4i"), ("5a", "5b")))
    raw["accuracy"]["combos"] = [{"cohesion_rule": "bond", "bond_number_cap": c} for c in (2.0, 1.0)]
    pts = accuracy.points(raw, config.parse(raw))
    bond2, bond1 = "cohesion_rule-bond+bond_number_cap-2", "cohesion_rule-bond+bond_number_cap-1"
    rows = [_flow_row("base", "4c/4i", 1.0, "slumping,slumping"), _flow_row("base", "5a/5b", 1.0, "rolling,rolling"),
            _flow_row("cohesion_rule-drum", "4c/4i", 0.43, "rolling,indeterminate"),
            _flow_row("cohesion_rule-drum", "5a/5b", 0.43, "rolling,rolling"),
            # rolls everywhere, but changes no cohesion: never a candidate
            _flow_row("revolutions-1", "4c/4i", 1.0, "rolling,rolling"),
            _flow_row("revolutions-1", "5a/5b", 1.0, "rolling,rolling"),
            _flow_row(bond2, "4c/4i", 0.24, "rolling,rolling"), _flow_row(bond2, "5a/5b", 0.32, "rolling,rolling"),
            _flow_row(bond1, "4c/4i", 0.12, "rolling,rolling"), _flow_row(bond1, "5a/5b", 0.16, "rolling,rolling")]
    # drum fails on one indeterminate seed; of the two bond caps that roll, 2 is the stronger
    assert accuracy.flow_primary(rows, pts) == bond2
    rows[6]["angle_regime_wet"] = "rolling,slumping"
    assert accuracy.flow_primary(rows, pts) == bond1
    rows[8] |= {"verdict": "failed", "regime_wet": ""}          # a failed pair has no regime to read
    assert accuracy.flow_primary(rows, pts) is None
    rows[2]["angle_regime_wet"] = "rolling,rolling"
    assert accuracy.flow_primary(rows, pts) == "cohesion_rule-drum"


def test_continuous_flow_criterion_reads_the_rest_fraction_where_the_angle_test_cannot_decide(raw):
    raw = _raw(raw, {"cohesion_rule": ["drum"]}, pairs=(("4c", "4i"), ("5a", "5b")))
    raw["accuracy"]["combos"] = [{"cohesion_rule": "bond", "bond_number_cap": 2.0}]
    pts = accuracy.points(raw, config.parse(raw))
    bond2 = "cohesion_rule-bond+bond_number_cap-2"
    rows = [_flow_row("base", "4c/4i", 1.0, "slumping,slumping", rests="0.30,0.24"),
            _flow_row("base", "5a/5b", 1.0, "indeterminate,slumping", rests="0.01,0.04"),
            # the angle test sits on its threshold, the velocities say the bed never rests
            _flow_row("cohesion_rule-drum", "4c/4i", 0.43, "indeterminate,indeterminate", rests="0.12,0.00"),
            _flow_row("cohesion_rule-drum", "5a/5b", 0.43, "rolling,rolling"),
            _flow_row(bond2, "4c/4i", 0.24, "rolling,rolling"), _flow_row(bond2, "5a/5b", 0.32, "indeterminate,rolling")]
    assert accuracy.flow_primary(rows, pts, "angle") is None                # 5b is indeterminate at bond 2
    assert accuracy.flow_primary(rows, pts, "continuous") == bond2          # drum: one 4i seed rests 12 %
    drum_4i = ("cohesion_rule-drum", "4c/4i", 0.43, "indeterminate,indeterminate")
    rows[2] = _flow_row(*drum_4i, rests="0.05,0.00")                        # at REST_ROLLING: still continuous
    assert accuracy.flow_primary(rows, pts, "continuous") == "cohesion_rule-drum"
    rows[2] = _flow_row(*drum_4i, rests="-,0.00")                           # no velocities: not known to roll
    assert accuracy.flow_primary(rows, pts, "continuous") == bond2
    # the base's 5b+r2 is called slumping by the angle test: no rest fraction overrules that
    rows[0] = _flow_row("base", "4c/4i", 1.0, "rolling,rolling", rests="0,0")
    assert accuracy.flow_primary(rows, pts, "continuous") == bond2
