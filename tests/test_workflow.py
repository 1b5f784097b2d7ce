"""The Snakemake DAG as planned (dry runs): every case for `all`, one chain for one target."""
import re
import subprocess
import sys

import pytest

from granmix import config
from conftest import ROOT


def _plan(*targets: str) -> dict[str, int]:
    """Job counts per rule of a forced dry run (independent of what results/ holds)."""
    proc = subprocess.run([sys.executable, "-m", "snakemake", "-n", "--forceall", "--nolock", "--rerun-incomplete",
                           "--config", "fidelity=smoke", "--", *targets],
                          cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-2000:]
    out = proc.stdout + proc.stderr
    stats = out.split("Job stats:")[1]
    return {m[0]: int(m[1]) for m in re.findall(r"^(\w+)\s+(\d+)\s*$", stats, re.M) if m[0] != "total"}


@pytest.fixture(scope="module")
def cfg(raw_config):
    return config.parse(raw_config, "smoke")


def test_all_plans_every_case_and_each_simulation_once(cfg):
    jobs = _plan("all")
    sims, cases, wet = len(cfg.sims()), len(cfg.cases), len(cfg.wet_cases())
    assert (sims, cases, wet) == (17, 20, 13)           # 7a/7b/7c reuse 4c/4i/5a
    assert jobs["prepare"] == jobs["simulate"] == jobs["measure"] == sims
    assert jobs["case_is"] == jobs["phase"] == cases
    assert jobs["check"] == wet
    assert jobs["summary"] == jobs["report"] == jobs["all"] == 1


def test_one_target_runs_only_its_own_chain():
    jobs = _plan("results/4h/is.json")
    assert jobs == {"prepare": 1, "simulate": 1, "measure": 1, "case_is": 1}
    jobs = _plan("results/4h/check.json")      # a verdict also needs the dry partner 4b
    assert jobs["simulate"] == 2 and jobs["check"] == 1 and jobs["case_is"] == 2


def test_accuracy_target_plans_each_distinct_run_once(cfg):
    from granmix import accuracy
    raw = config.load_raw(ROOT / "config.yaml")
    runs = accuracy.runs(accuracy.points(raw, config.parse(raw)))
    jobs = _plan("accuracy")
    n = len(set(runs.values()))
    # around default every knob changes the dry scene too: no run is shared, each planned once
    assert n == len(runs) == (1 + sum(len(v) for v in raw["accuracy"]["ladder"].values())) * 2 * 2 * 2
    assert jobs == {"study_prepare": n, "study_simulate": n, "study_measure": n, "study_table": 1, "accuracy": 1}
    assert "study_simulate" not in _plan("all")


def test_switch_study_plans_only_the_runs_its_base_affords():
    """4c/4i and 5a/5b with 2 seeds: 8 base runs and 4 wet runs per switch, except the wetting
    rule, which 4i (equal angles) cannot see: 2; the 4:1 pair 4a/4d is beyond default's
    affordable_particles and is never planned."""
    jobs = _plan("switches")
    assert jobs["study_simulate"] == 8 + 4 + 4 + 2 and jobs["study_table"] == 1


def test_replicates_multiply_the_simulations_not_the_cases(tmp_path):
    """replicates: 2 (merged over config.yaml by --configfile): every simulation runs twice,
    with seeds 1 and 2; cases, checks and shared simulations stay as they are."""
    extra = tmp_path / "replicates.yaml"
    extra.write_text("fidelity: smoke\nprofiles:\n  smoke:\n    replicates: 2\n")
    proc = subprocess.run([sys.executable, "-m", "snakemake", "-n", "--forceall", "--nolock",
                           "--configfile", str(extra), "--", "all"], cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-2000:]
    stats = (proc.stdout + proc.stderr).split("Job stats:")[1]
    jobs = {m[0]: int(m[1]) for m in re.findall(r"^(\w+)\s+(\d+)\s*$", stats, re.M) if m[0] != "total"}
    assert jobs["simulate"] == jobs["prepare"] == jobs["measure"] == 2 * 17
    assert jobs["case_is"] == 20 and jobs["check"] == 13
    assert "results/sims/smoke/lammps/4c+r2/data.init" in proc.stdout + proc.stderr


def test_the_workflow_is_lint_clean_and_every_rule_says_what_it_does():
    """`snakemake --lint` has nothing to say (a log on every rule, no long run blocks, functions
    in rules/common.smk), and `--list-rules` gives every rule its docstring."""
    lint = subprocess.run([sys.executable, "-m", "snakemake", "--lint"], cwd=ROOT, capture_output=True, text=True)
    assert "Congratulations, your workflow is in a good condition!" in lint.stdout + lint.stderr, \
        (lint.stdout + lint.stderr)[-3000:]
    rules = subprocess.run([sys.executable, "-m", "snakemake", "--list-rules"], cwd=ROOT, capture_output=True,
                           text=True).stdout
    listed = [ln for ln in rules.splitlines() if re.match(r"^\w+( |$)", ln)]
    assert len(listed) >= 18 and all(re.match(r"^\w+ \(.+\)$", ln) for ln in listed), listed


def test_engines_target_plans_both_engines_on_the_same_runs():
    jobs = _plan("engines")
    # 2 pairs x 2 cases x 2 seeds (default's replicates) on each of 2 engines
    assert jobs["study_simulate"] == jobs["study_prepare"] == 16 and jobs["engines_table"] == 1


def test_a_cluster_job_asks_for_what_the_estimate_says(raw_config):
    """`resources:` of a simulation come from the cost model: a 16-rank cluster run asks for 16
    tasks, twice its estimated wall minutes and memory for its particles."""
    from granmix import cost, scene
    proc = subprocess.run([sys.executable, "-m", "snakemake", "-n", "--forceall", "--nolock", "--config",
                           "fidelity=cluster", "--", "results/4d/is.json"], cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-2000:]
    job = proc.stdout.split("rule simulate:")[1].split("\n\n")[0]
    got = dict(re.findall(r"(\w+)=(\d+)", re.search(r"resources: (.*)", job)[1]))
    s = scene.derive(config.parse(raw_config, "cluster"), "4d")
    assert int(got["tasks"]) == s.mpi_ranks == 16
    assert int(got["runtime"]) == cost.runtime_minutes(s) == int(2 * cost.core_seconds(s) / 16 / 60) + 1
    assert int(got["mem_mb"]) == cost.memory_mb(s) > 16 * 400
