"""The cost model behind `estimate` and the DAG's longest-first order (granmix/cost.py)."""
import csv
import statistics
from collections import defaultdict
from pathlib import Path

import pytest

from granmix import config, cost, scene

@pytest.fixture
def cfg(raw):
    return config.parse(raw, "default")


CALIBRATION = Path(__file__).resolve().parent.parent / "docs" / "benchmarks" / "estimate_calibration.csv"


def test_core_seconds_is_atoms_times_steps_times_the_measured_cost(cfg):
    for sim in ("4c", "4i"):
        s = scene.derive(cfg, sim)
        us = cost.US_PER_ATOM_STEP[(s.contact_style, s.wet)]
        assert cost.core_seconds(s, 1000) == pytest.approx(1000 * (s.settle_steps + s.rotate_steps) * us * 1e-6)
        n = config.expected_count(s.drum_radius, cfg.cases[sim], s.slab_depth, s.packing_fraction, s.size_spread)
        assert cost.expected_particles(s) == pytest.approx(n, rel=1e-12)


def test_costs_are_the_medians_of_the_kept_runs():
    """The constants are the calibration table's medians (benchmarks/estimate_calibration.py)."""
    by = defaultdict(list)
    with open(CALIBRATION) as fh:
        for row in csv.DictReader(fh):
            by[(row["contact_style"], row["wet"] == "True")].append(float(row["us_per_atom_step"]))
    assert set(by) <= set(cost.US_PER_ATOM_STEP)
    for key, values in by.items():
        assert cost.US_PER_ATOM_STEP[key] == pytest.approx(statistics.median(values), abs=5e-4), key


def test_longest_simulation_first(cfg):
    """4e (3,093 particles, wet) outranks 4c (1,372, dry), which outranks 3a (820)."""
    c = {sim: cost.core_seconds(scene.derive(cfg, sim)) for sim in ("3a", "4c", "4e")}
    assert c["4e"] > c["4c"] > c["3a"] > 0


def test_unknown_style_is_refused():
    with pytest.raises(ValueError, match="hertz_history.*wet"):
        cost.us_per_atom_step("hertz_history", True)


def test_estimate_of_a_study_lists_each_run_once(raw, tmp_path, capsys):
    import yaml
    from granmix import cli
    raw["accuracy"] = {"base": "smoke", "pairs": [["4c", "4i"]],
                       "ladder": {"revolutions": [1.0], "cohesion_rule": ["drum"]}}
    del raw["cohesion"]
    path = tmp_path / "config.yaml"
    path.write_text(yaml.safe_dump(raw))
    out = tmp_path / "est.csv"
    assert cli.main(["estimate", "--config", str(path), "--study", "accuracy", "--csv", str(out)]) == 0
    rows = list(csv.DictReader(open(out)))
    # cohesion cannot change the dry 4c: its run is the base's, listed once
    assert [(r["point"], r["run"]) for r in rows] == [("base", "4c"), ("base", "4i"), ("cohesion_rule-drum", "4i"),
                                                       ("revolutions-1", "4c"), ("revolutions-1", "4i")]
    # a point of twice the revolutions costs more, by its extra rotation steps
    est = {(r["point"], r["run"]): float(r["estimated_s"]) for r in rows}
    assert est[("revolutions-1", "4c")] > est[("base", "4c")]
    assert "5 runs" in capsys.readouterr().out
    assert cli.main(["estimate", "--config", str(path), "--study", "cohesion"]) == 2
