"""`python -m granmix status` reads the results tree without touching the engine."""
import json

import pytest

from granmix import config, status


def test_states_from_the_results_tree(raw, tmp_path):
    cfg = config.parse(raw, "smoke")
    res = tmp_path
    # 4h done, 4b simulated, 4c failed, 4i running, 4f stopped, others waiting
    (res / "4h").mkdir()
    (res / "4h" / "is.json").write_text(json.dumps({"IS_cells_corr": {"mean": 0.12, "sem": 0.01}, "profile": "smoke"}))
    # 4e's view was made by another profile: not done under smoke
    (res / "4e").mkdir()
    (res / "4e" / "is.json").write_text(json.dumps({"IS_radial": {"mean": 0.2, "sem": 0.01}, "profile": "default"}))
    # 4k's view is damaged: status names the file, it does not crash
    (res / "4k").mkdir()
    (res / "4k" / "is.json").write_text("")
    (res / "4h" / "check.json").write_text(json.dumps({"verdict": "agree"}))
    sims = res / "sims" / "smoke" / "lammps"
    for sim in ("4b", "4c", "4i", "4f", "3a", "4a"):
        (sims / sim).mkdir(parents=True)
    (sims / "4b" / "run.json").write_text(json.dumps({"wall_s": 12.0, "n_particles": 300}))
    (sims / "4c" / "log.lammps").write_text("run 100\nERROR: Lost atoms: original 300 current 299 (src/thermo.cpp:1)\n")
    (sims / "4i" / "scene.json").write_text(json.dumps({"revolutions": 4.0, "max_overlap_fraction": 0.25}))
    (sims / "4i" / "guard_trace.txt").write_text("# Time-averaged data for fix guard_trace\n"
                                               "# TimeStep v_g_overlap1 v_g_overlap2\n0 -3.1 -2.0\n50 0.0412 0.13\n")
    (sims / "4i" / "log.lammps").write_text(
        "   Step Time v_rev Atoms KinEng CPULeft\n 100 0.1 1.5 300 1e-6 90\n")
    (sims / "4f" / "log.lammps").write_text("   Step Time v_rev\n")
    (sims / "3a" / "run.json").write_text("{not json")
    # 4a was resumed: log.lammps is old, the resume log is the one being written
    (sims / "4a" / "log.lammps").write_text("   Step Time v_rev\n")
    (sims / "4a" / "log.resume1.lammps").write_text("   Step Time v_rev Atoms KinEng CPULeft\n 100 0.1 5.25 300 1e-6 60\n")
    (sims / "4a" / "scene.json").write_text(json.dumps({"revolutions": 7.5, "lengthened": {
        "from_revolutions": 5.0, "measure": "IS_cells", "reason": "trend in the window"}}))
    import os
    os.utime(sims / "4f" / "log.lammps", (1, 1))
    os.utime(sims / "4a" / "log.lammps", (1, 1))
    rows = {r["case"]: r for r in status.table(cfg, res)}
    assert rows["4h"]["state"] == "done" and "0.120" in rows["4h"]["detail"] and "agree" in rows["4h"]["detail"]
    assert rows["4b"]["state"] == "simulated"
    assert rows["4c"]["state"] == "failed" and "Lost atoms" in rows["4c"]["detail"]
    assert rows["4i"]["state"] == "running" and "1.50 of 4 revolutions" in rows["4i"]["detail"]
    assert "ETA 1.5 min" in rows["4i"]["detail"] and "overlap guard at most 0.13 of 0.25 so far" in rows["4i"]["detail"]
    assert "overlap guard" not in rows["4a"]["detail"]        # no trace: nothing claimed
    assert rows["7b"]["state"] == "running"                 # 7b shares 4i's simulation
    assert rows["4f"]["state"] == "stopped"
    assert rows["3b"]["state"] == "waiting"
    assert rows["3a"]["state"] == "damaged" and "run.json" in rows["3a"]["detail"]
    assert rows["4k"]["state"] == "damaged" and "4k/is.json" in rows["4k"]["detail"]
    assert rows["4e"]["state"] != "done"
    assert rows["4a"]["state"] == "running" and "log.resume1.lammps" in rows["4a"]["detail"]
    assert "5.25 of 7.5 revolutions" in rows["4a"]["detail"] and "lengthened from 5: no plateau" in rows["4a"]["detail"]
    text = status.render(list(rows.values()), profile="smoke")
    assert text.splitlines()[0] == "profile smoke"
    assert text.splitlines()[1].split() == ["case", "run", "state", "detail"]


def test_every_seed_of_a_case_gets_its_row_until_the_case_is_done(raw, tmp_path):
    raw["profiles"]["smoke"]["replicates"] = 2
    cfg = config.parse(raw, "smoke")
    sims = tmp_path / "sims" / "smoke" / "lammps"
    (sims / "4i+r2").mkdir(parents=True)
    (sims / "4i+r2" / "scene.json").write_text(json.dumps({"revolutions": 4.0}))
    (sims / "4i+r2" / "log.lammps").write_text("   Step Time v_rev Atoms KinEng CPULeft\n 100 0.1 2.5 300 1e-6 90\n")
    rows = [r for r in status.table(cfg, tmp_path) if r["case"] == "4i"]
    assert [(r["sim"], r["state"]) for r in rows] == [("4i", "waiting"), ("4i+r2", "running")]
    assert "2.50 of 4 revolutions" in rows[1]["detail"]
    (tmp_path / "4i").mkdir()
    (tmp_path / "4i" / "is.json").write_text(json.dumps({"IS_cells_corr": {"mean": 0.1, "sem": 0.01}, "profile": "smoke"}))
    assert [r["state"] for r in status.table(cfg, tmp_path) if r["case"] == "4i"] == ["done"]


def test_a_large_scene_is_not_called_stopped_between_its_log_lines():
    """The quiet time that marks a run stopped follows the scene: 120 s for a small one, three
    thermo intervals for a scene whose thermo lines come minutes apart (a 16-rank cluster run)."""
    from granmix import cost
    small = {"n_particles": 300, "thermo_every": 100, "contact_style": "granmix", "wet": False,
             "radius": [0.00075, 0.001], "mpi_ranks": 1}
    assert status.quiet_limit(small) == status.RUNNING_WITHIN_S
    big = small | {"n_particles": 2_000_000, "thermo_every": 20_000, "mpi_ranks": 16}
    us = cost.us_per_atom_step("granmix", False, big["radius"])
    assert status.quiet_limit(big) == pytest.approx(3 * 20_000 * 2_000_000 * us * 1e-6 / 16)
    assert status.quiet_limit(big) > 600
    assert status.quiet_limit({}) == status.RUNNING_WITHIN_S          # no scene.json yet


def test_a_case_the_profile_never_simulates_is_unresolved_not_waiting(raw, tmp_path):
    cfg = config.parse(raw, "default")                  # 4a-4j: beyond affordable_particles
    rows = {r["case"]: r for r in status.table(cfg, tmp_path)}
    assert rows["4d"]["state"] == "unresolved" and "affordable_particles" in rows["4d"]["detail"]
    assert rows["4i"]["state"] == "waiting"


def test_a_tree_without_this_profiles_runs_says_so(raw, tmp_path):
    cfg = config.parse(raw, "default")
    assert "there is no" in status.nothing_found(cfg, tmp_path / "none")
    assert "nothing has run under it yet" in status.nothing_found(cfg, tmp_path)
    (tmp_path / "sims" / "overnight" / "lammps" / "4a").mkdir(parents=True)
    assert status.nothing_found(cfg, tmp_path).endswith("it holds runs of overnight (--fidelity overnight)")
    (tmp_path / "sims" / "default" / "lammps").mkdir(parents=True)
    assert status.nothing_found(cfg, tmp_path) is None


def test_a_refused_case_gets_its_row_and_the_others_theirs(raw, tmp_path):
    raw["profiles"]["default"]["affordable_particles"] = 100000     # 4a-4j built, and refused at 1 MPa
    rows = {r["case"]: r for r in status.table(config.parse(raw, "default"), tmp_path)}
    assert rows["4d"]["state"] == "refused" and "youngs_modulus_rule: bed_load" in rows["4d"]["detail"]
    assert rows["4i"]["state"] == "waiting"
