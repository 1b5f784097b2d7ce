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
    for sim in ("4c", "4i", "3a"):
        s = scene.derive(cfg, sim)
        us = (cost.US_PER_ATOM_STEP[(s.contact_style, s.wet)] * cost.MIXTURE_FACTOR.get(cost.mixture_key(s.radius), 1.0)
              * cost.kernel_ratio(s.contact_style, s.wet))
        assert cost.core_seconds(s, 1000) == pytest.approx(1000 * (s.settle_steps + s.rotate_steps) * us * 1e-6)
        n = config.expected_count(s.drum_radius, cfg.cases[sim], s.slab_depth, s.packing_fraction, s.size_spread)
        assert cost.expected_particles(s) == pytest.approx(n, rel=1e-12)


def test_a_mixture_is_named_by_its_radii_in_mm_and_an_unknown_one_costs_the_median():
    assert cost.mixture_key((0.001, 0.00075)) == (0.75, 1.0)
    assert cost.mixture_factor((0.0123, 0.0456)) == 1.0
    assert cost.us_per_atom_step("granmix", False, (0.0123, 0.0456), kernel=cost.PRICED_KERNEL) == \
        cost.US_PER_ATOM_STEP[("granmix", False)]


def test_todays_pair_loop_is_priced_from_the_fitted_generation_by_the_benchmark_ratio():
    """The costs are fit from PRICED_KERNEL's runs; today's decks (plugin.KERNEL) cost those times
    the side-by-side ratio, a kept run of the fitted generation its fit, other styles no ratio."""
    from granmix.engines.lammps import plugin
    for wet in (False, True):
        fit = cost.US_PER_ATOM_STEP[("granmix", wet)]
        ratio = 1.0 if plugin.KERNEL == cost.PRICED_KERNEL else cost.KERNEL_RATIO[plugin.KERNEL][wet]
        assert cost.us_per_atom_step("granmix", wet) == pytest.approx(fit * ratio, rel=1e-12)
        assert cost.us_per_atom_step("granmix", wet, kernel=cost.PRICED_KERNEL) == fit
        assert cost.us_per_atom_step("granular", wet) == cost.US_PER_ATOM_STEP[("granular", wet)]


def test_costs_are_the_medians_of_the_kept_runs():
    """The factors and costs are the calibration table's (benchmarks/estimate_calibration.py):
    a mixture's factor is the median of its runs' cost over their group's median (style, wet,
    wall, pair-loop generation); a style's cost the median of cost / factor over the runs of
    today's decks. A run's cost is its wall time per atom-step times its CPU share, where known."""
    with open(CALIBRATION) as fh:
        rows = list(csv.DictReader(fh))
    groups = defaultdict(list)
    for r in rows:
        share = float(r["cpu_fraction"]) if r["cpu_fraction"] else 1.0
        assert float(r["us_cost"]) == pytest.approx(float(r["us_per_atom_step"]) * share, rel=1e-9)
        groups[(r["contact_style"], r["wet"], r["drum_wall"], r["kernel"])].append(float(r["us_cost"]))
    rel = defaultdict(list)
    for r in rows:
        rel[r["mixture"]].append(float(r["us_cost"]) /
                                 statistics.median(groups[(r["contact_style"], r["wet"], r["drum_wall"], r["kernel"])]))
    factor = {tuple(float(v) for v in m.split("/")): statistics.median(v) for m, v in rel.items()}
    assert set(factor) == set(cost.MIXTURE_FACTOR)
    for m, f in factor.items():
        assert cost.MIXTURE_FACTOR[m] == pytest.approx(f, abs=5e-4), m
    scaled = defaultdict(list)
    for r in rows:
        if r["priced"] == "True":
            m = tuple(float(v) for v in r["mixture"].split("/"))
            scaled[(r["contact_style"], r["wet"] == "True")].append(float(r["us_cost"]) / factor[m])
    assert set(scaled) <= set(cost.US_PER_ATOM_STEP) and ("granmix", True) in scaled
    for key, values in scaled.items():
        assert cost.US_PER_ATOM_STEP[key] == pytest.approx(statistics.median(values), abs=5e-4), key


def test_the_loops_cpu_time_is_read_from_lammps_own_report():
    """Each loop's wall core-seconds (time x ranks) and CPU core-seconds (x its "% CPU use"):
    2 loops, 10 s on 1 rank at 50 % and 4 s on 2 ranks at 100 % give 18 and 13 core-seconds."""
    from granmix import engines
    log = ("Loop time of 10 on 1 procs for 100 steps with 5 atoms\n\n50.0% CPU use with 1 MPI tasks x 1 OpenMP threads\n"
           "Loop time of 4 on 2 procs for 100 steps with 5 atoms\n\n100.0% CPU use with 2 MPI tasks x 1 OpenMP threads\n")
    assert engines.loop_cpu(log) == pytest.approx((18.0, 13.0))
    # a loop without its line (LIGGGHTS 3.8 prints none), or no loop: no claim
    liggghts = "Loop time of 0.38 on 1 procs for 2902 steps with 300 atoms, finish time Thu Dec 17 2026\n"
    assert engines.loop_cpu(liggghts) is None and engines.loop_cpu(log + liggghts) is None
    assert engines.loop_cpu("ERROR: nothing ran") is None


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


def test_estimate_names_a_mixture_it_has_never_priced(raw, tmp_path, capsys):
    """A case of a mixture no kept run has simulated costs its style's median: the row says so,
    and the total is the cost with each run's core to itself."""
    import yaml
    from granmix import cli
    raw["cases"]["9x"] = dict(raw["cases"]["4c"], R1_mm=0.6)
    path = tmp_path / "config.yaml"
    path.write_text(yaml.safe_dump(raw))
    assert cli.main(["estimate", "--config", str(path), "--fidelity", "smoke"]) == 0
    rows = {line.split()[0]: line for line in capsys.readouterr().out.splitlines() if line.strip()}
    assert "no kept run of this mixture" in rows["9x"] and "no kept run" not in rows["4c"]
    assert "if nothing else runs" in rows["total"]


def test_a_runs_cpu_share_needs_the_calls_that_report_it_to_hold_90_percent_of_its_time():
    """pipeline.cpu_share: loop CPU over loop wall of the calls that ran to their end; no share
    when a killed call (which never reports) holds more than 10 % of the wall time."""
    from granmix import pipeline
    ok = {"outcome": "ok", "wall_s": 100.0, "loop_core_s": 90.0, "loop_cpu_core_s": 45.0}
    ok2 = {"outcome": "ok", "wall_s": 100.0, "loop_core_s": 90.0, "loop_cpu_core_s": 90.0}
    assert pipeline.cpu_share([ok, ok2]) == pytest.approx(135 / 180)
    assert pipeline.cpu_share([ok, {"outcome": "killed", "wall_s": 10.0}]) == pytest.approx(0.5)
    assert pipeline.cpu_share([ok, {"outcome": "killed", "wall_s": 12.0}]) is None
    assert pipeline.cpu_share([{"outcome": "ok", "wall_s": 5.0}]) is None          # LIGGGHTS: no report
    # the calls of the result start at the last fresh deck
    calls = [{"deck": "in.lammps"}, {"deck": "in.lammps"}, {"deck": "resume.lammps"}]
    assert pipeline.result_calls(calls, "in.lammps") == calls[1:]


def test_the_cli_merges_configfiles_on_config_yaml_as_snakemake_does(raw, tmp_path, capsys):
    """--configfile F: a file holding only a new case is merged on config.yaml (mappings key by
    key), as `snakemake --configfile F` merges it; a value in SI where config.yaml takes the
    paper's units is refused in one line that names the unit."""
    import yaml
    from granmix import cli
    base = tmp_path / "config.yaml"
    base.write_text(yaml.safe_dump(raw))
    extra = tmp_path / "extra.yaml"
    extra.write_text(yaml.safe_dump({"cases": {"6a": dict(raw["cases"]["4c"], R1_mm=0.5)}}))
    assert cli.main(["estimate", "--config", str(base), "--configfile", str(extra), "--fidelity", "smoke"]) == 0
    out = capsys.readouterr().out
    assert any(line.split()[:1] == ["6a"] for line in out.splitlines()) and " 4c " in out
    extra.write_text(yaml.safe_dump({"cases": {"6a": dict(raw["cases"]["4c"], R1_mm=0.0005)}}))
    assert cli.main(["estimate", "--config", str(base), "--configfile", str(extra)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "case 6a: R1_mm = 0.0005: must be >= 0.01 (in mm, not m)" in err[0]
