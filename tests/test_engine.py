"""Short real LAMMPS runs (select with `-m engine`, skip with `-m "not engine"`)."""
import csv
import json
import re
import shutil
import subprocess
import sys

import pytest

from granmix import verdict, config, pipeline
from granmix.engines import lammps
from conftest import ROOT, run_and_kill, workflow_copy

pytestmark = pytest.mark.engine

FLOW_PROFILE = {
    "drum_diameter_in_large_d": 14, "min_particles": 600, "slab_depth_in_large_d": 2.2,
    "youngs_modulus_Pa": 2.0e5, "timestep_fraction": 0.25, "revolutions": 1.5, "froude": 0.01,
    "dumps_per_revolution": 24, "settle_s": 0.25, "packing_fraction": 0.55, "size_spread": 0.05,
    "cohesion_scale": 1.0, "capillary": "table", "seed": 7,
}


@pytest.fixture(scope="module")
def flowing_drum(tmp_path_factory, raw_config):
    """A dry 4c-like drum (1.0 / 0.75 mm glass), ~600 particles, 1.5 revolutions."""
    raw = json.loads(json.dumps(raw_config))
    raw["profiles"]["flowtest"] = FLOW_PROFILE
    cfg = config.parse(raw, "flowtest")
    d = tmp_path_factory.mktemp("flow")
    pipeline.prepare(cfg, "4c", d)
    pipeline.simulate(d, "flowtest 4c")
    pipeline.measure(cfg, d, d / "is.json")
    return json.loads((d / "is.json").read_text()), json.loads((d / "run.json").read_text())


def test_dry_bed_turns_with_the_wall(flowing_drum):
    res, _ = flowing_drum
    # the steady second half (0.75-1.5 revolutions): at 0.5 revolution the bed is still in its
    # first avalanche, where one frame can dip (0.61 under granmix/contact, whose chaotic
    # trajectory parts from pair granular's; both means 0.94-0.96 over the last two thirds)
    follow = res["wall_following"][len(res["wall_following"]) // 2:]
    # the bottom shell moves with the wall: tangential speed close to omega r
    assert min(follow) > 0.7, follow
    assert res["flow"]["wall_following_mean"] == pytest.approx(1.0, abs=0.2)


def test_a_run_records_whether_the_engine_had_its_core(flowing_drum):
    """run.json's cpu_fraction: LAMMPS's own CPU time over wall time of its loops, a share of
    one core (0 < f <= 1; a rounding above 1 allowed) whatever else the machine runs."""
    _, run = flowing_drum
    assert 0.05 < run["cpu_fraction"] <= 1.02, run["cpu_fraction"]
    calls = [a for a in run["engine_calls"] if a.get("loop_core_s")]
    assert calls and all(0 < a["loop_cpu_core_s"] <= 1.02 * a["loop_core_s"] for a in calls)
    assert sum(a["loop_core_s"] for a in calls) <= run["wall_s"] * run["mpi_ranks"]   # loops are part of the calls


def test_dry_surface_angle_settles(flowing_drum):
    res, _ = flowing_drum
    angles = res["surface_angle_deg"]
    late = angles[len(angles) // 2:]
    # rises from ~0 (settled flat) to a steady dynamic angle of repose
    assert abs(angles[0]) < 10
    # a short run (a few frames in its window): its spread is below the threshold, but the graded
    # regime may not claim rolling on so few frames; it must not find a slumping bed
    assert res["flow"]["regime"] in ("rolling", "indeterminate"), res["flow"]
    assert res["flow"]["angle_spread_deg"] <= res["flow"]["threshold_deg"], res["flow"]
    assert 15 < res["flow"]["angle_mean_deg"] < 45
    assert max(late) - min(late) < 12


def test_dry_drum_segregates_radially(flowing_drum):
    res, run = flowing_drum
    radial = res["IS_radial"]["series"]
    sector = res["IS_sector"]["series"]
    # start: left/right halves, strong sector segregation; the drum mixes that away
    assert sector[0] > 0.3
    assert res["IS_sector"]["mean"] < sector[0]
    assert run["n_particles"] >= 600 and res["n_particles"] == run["n_particles"]
    assert all(v is None or 0 <= v <= 1 for v in radial)


def test_two_rank_wet_drum_is_tiled_balanced_and_resumable(tmp_path, raw_config):
    """mpi_ranks 2: RCB evens the load, the resume deck reads a checkpoint on 2 ranks, and the
    bed comes out like the serial one (same particles, bridges within 10 %)."""
    raw = json.loads(json.dumps(raw_config))
    raw["guards"]["checkpoints_per_revolution"] = 8
    out = {}
    for ranks in (1, 2):
        raw["profiles"]["smoke"]["mpi_ranks"] = ranks
        cfg = config.parse(raw, "smoke")
        d = tmp_path / f"r{ranks}"
        pipeline.prepare(cfg, "4i", d)
        if ranks == 2:      # a 2-rank run killed after its checkpoints: simulate resumes it on 2 ranks
            assert run_and_kill(d, 2, ranks=2) >= 2
        pipeline.simulate(d, f"smoke 4i {ranks} ranks")
        pipeline.measure(cfg, d, d / "is.json")
        out[ranks] = (json.loads((d / "is.json").read_text()), json.loads((d / "run.json").read_text()),
                      (d / "log.lammps").read_text())   # the fresh deck's log
    (one, run1, _), (two, run2, log2) = out[1], out[2]
    assert (run1["mpi_ranks"], run2["mpi_ranks"]) == (1, 2)
    assert run2["resumed"] and "log" in run2["resumed"][-1]
    assert "1 by 2 by 1" in log2 or "2 by 1 by 1" in log2
    # the one-off `balance` reports the imbalance before and after the RCB cut
    before, after = (float(x) for x in re.search(
        r"initial/final imbalance factor += (\S+) (\S+)", log2).groups())
    assert after <= 1.1 + 1e-6 and after <= before
    assert one["n_particles"] == two["n_particles"]
    nb1, nb2 = one["final_thermo"]["c_bridges[1]"], two["final_thermo"]["c_bridges[1]"]
    assert abs(nb1 - nb2) < 0.1 * nb1
    assert len(one["IS_radial"]["series"]) == len(two["IS_radial"]["series"])


def test_multi_rank_profile_books_its_cores(tmp_path, raw_config):
    """mpi_ranks 2 through Snakemake: the simulate job asks for 2 cores and runs on 2 ranks."""
    import yaml
    workflow_copy(tmp_path)
    raw = json.loads(json.dumps(raw_config))
    raw["profiles"]["smoke"]["mpi_ranks"] = 2
    (tmp_path / "config.yaml").write_text(yaml.safe_dump(raw))
    proc = subprocess.run([sys.executable, "-m", "snakemake", "-j2", "--config", "fidelity=smoke", "--",
                           "results/sims/smoke/lammps/4c/run.json"], cwd=tmp_path, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-3000:]
    job = (proc.stdout + proc.stderr).split("rule simulate:")[1].split("\n\n")[0]
    assert re.search(r"^\s+threads: 2$", job, re.M), job
    assert json.loads((tmp_path / "results/sims/smoke/lammps/4c/run.json").read_text())["mpi_ranks"] == 2
    # -j1 grants one core: the same profile then runs on the one rank it was given (the
    # finished run is removed first: a rerun of the same deck would be kept, not redone)
    shutil.rmtree(tmp_path / "results/sims/smoke/lammps/4c")
    proc = subprocess.run([sys.executable, "-m", "snakemake", "-j1", "--config", "fidelity=smoke",
                           "--", "results/sims/smoke/lammps/4c/run.json"],
                          cwd=tmp_path, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert json.loads((tmp_path / "results/sims/smoke/lammps/4c/run.json").read_text())["mpi_ranks"] == 1


def test_engine_error_reaches_the_user(tmp_path):
    (tmp_path / "in.lammps").write_text("units si\natom_style sphere\nfrobnicate all\n")
    with pytest.raises(lammps.EngineError, match=r"LAMMPS failed for broken deck .*ERROR.*frobnicate") as err:
        lammps.run(tmp_path / "in.lammps", tmp_path, label="broken deck")
    assert not isinstance(err.value, lammps.GuardTripped)      # a broken deck is no guard finding


def test_incomplete_dump_is_never_taken(tmp_path, raw_config):
    raw = json.loads(json.dumps(raw_config))
    cfg = config.parse(raw, "smoke")
    pipeline.prepare(cfg, "3a", tmp_path)
    deck = (tmp_path / "in.lammps").read_text()
    # stop the run half way: the engine exits cleanly but the dump is short
    steps = int(deck.rsplit("run             ", 1)[1].split()[0])
    (tmp_path / "in.lammps").write_text(deck.replace(f"run             {steps} upto\n",
                                                     f"run             {steps // 2} upto\n"))
    with pytest.raises(lammps.EngineError, match="frames, the scene has"):
        pipeline.simulate(tmp_path, "short run")
    assert not (tmp_path / "run.json").exists() and not (tmp_path / pipeline.DUMP).exists()


def test_smoke_all_target(smoke_all, tmp_path):
    """The whole `all` target under the smoke profile, real engine runs, every output."""
    cfg = config.load(smoke_all / "config.yaml", "smoke")
    res = smoke_all / "results"
    for case, c in cfg.cases.items():
        isj = json.loads((res / case / "is.json").read_text())
        for key in ("IS_radial", "IS_sector", "IS_polar"):
            assert set(isj[key]) >= {"mean", "sem", "series"}
            assert len(isj[key]["series"]) == len(isj["revolution_series"]) > 2
        assert isj["n_particles"] > 0 and isj["wall_s"] > 0 and isj["revolutions"] > 0
        ph = json.loads((res / case / "phase.json").read_text())
        if c.wet:
            assert ph["phase"] in ("M", "E") and {"Re1", "Re2", "Bo11", "Bo22", "Bo12"} <= set(ph)
            ck = json.loads((res / case / "check.json").read_text())
            # every smoke scene is below the resolution floor: simulated as plumbing, judged unresolved
            assert ck["verdict"] == "unresolved" and ck["verdict_if_resolved"] in verdict.VERDICTS
            assert {"change_pct", "change_sem", "predicted_phase"} <= set(ck)
        else:
            assert ph["phase"] is None
    # 7a/7b/7c reuse 4c/4i/5a: no simulation of their own
    sims = sorted(p.name for p in (res / "sims" / "smoke" / "lammps").iterdir())
    assert sims == sorted(cfg.sims()) and "7a" not in sims
    rows = (res / "summary.csv").read_text().strip().splitlines()
    assert len(rows) == 1 + len(cfg.cases)
    # the report: every figure present, non-empty, embedded in one self-contained page
    from granmix import report
    page = (res / "report.html").read_text()
    for name in report.FIGURES:
        png = res / "figures" / name
        assert png.stat().st_size > 10_000, name
        assert f'alt="{name}" src="data:image/png;base64,' in page
    assert page.split("<h2>Provenance")[0].count("<tr>") == 1 + len(cfg.cases)
    # smoke is marked plumbing-only: the page says so first; every number says what made it
    assert page.index("checks the plumbing only") < page.index("<h1>")
    pv = json.loads((res / "4i" / "is.json").read_text())["provenance"]
    assert pv["engine"] == "lammps" and pv["engine_version"].startswith("2025.7.22")
    assert len(pv["granmix_commit"]) == 40 and pv["granmix_dirty"] in (True, False)
    assert pv["engine_build"].startswith("granmix plugin sha256:") and pv["profile"] == "smoke"
    assert pv["deck_digest"] and pv["analysis_digest"] and pv["analysis_commit"] == pv["granmix_commit"]
    # the side-by-side table of the closing notes: every wet case, both protocols, the counts
    out = subprocess.run([sys.executable, "-m", "granmix", "protocols", "--config", str(smoke_all / "config.yaml"),
                          "--fidelity", "smoke", "--results", str(res), "--csv", str(tmp_path / "p.csv")],
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stderr[-2000:]
    table = list(csv.DictReader((tmp_path / "p.csv").open()))
    assert [r["case"] for r in table] == cfg.wet_cases()
    assert all(r["verdict"] == "unresolved" and r["old_verdict"] in verdict.VERDICTS for r in table)
    assert all(r["regime_dry_wet"].count("/") == 1 and float(r["wall_s"]) > 0 for r in table)
    counts = dict(line.split(": ", 1) for line in out.stdout.splitlines()[-2:])
    assert counts["now"].startswith("0 agree") and f"{len(table)} unresolved" in counts["now"]


def test_remeasure_rebuilds_a_trees_verdicts_from_its_runs_alone(smoke_all, tmp_path):
    """`granmix remeasure` on a copy of the smoke `all`'s results with every analysis output
    gone (kept runs of other code): the same is.json numbers, checks and summary rows as the
    DAG's, from the runs alone; a tree with an unfinished run is refused in one line."""
    tree = tmp_path / "results"
    shutil.copytree(smoke_all / "results", tree, ignore=shutil.ignore_patterns("figures", "report.html"))
    for f in [*tree.glob("*/is.json"), *tree.glob("*/check.json"), *tree.glob("sims/*/*/*/is.json"),
              tree / "summary.csv"]:
        f.unlink()
    cmd = [sys.executable, "-m", "granmix", "remeasure", "--config", str(smoke_all / "config.yaml"),
           "--fidelity", "smoke", "--results", str(tree)]
    out = subprocess.run(cmd, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr[-2000:]
    cfg = config.load(smoke_all / "config.yaml", "smoke")
    for case in cfg.cases:
        a, b = (json.loads((r / case / "is.json").read_text()) for r in (smoke_all / "results", tree))
        assert b["IS_cells_corr"]["mean"] == a["IS_cells_corr"]["mean"] and b["flow"] == a["flow"], case
        assert [r["flow"] for r in b["replicates"]] == [r["flow"] for r in a["replicates"]]
    for case in cfg.wet_cases():
        a, b = (json.loads((r / case / "check.json").read_text()) for r in (smoke_all / "results", tree))
        assert (b["verdict"], b["change_pct"], b["regime"]) == (a["verdict"], a["change_pct"], a["regime"]), case
    assert (tree / "summary.csv").read_text() == (smoke_all / "results" / "summary.csv").read_text()
    assert (tree / "report.html").stat().st_size > 10_000
    (tree / "sims" / "smoke" / "lammps" / "4i" / "run.json").unlink()
    out = subprocess.run(cmd, capture_output=True, text=True)
    assert out.returncode == 2 and "4i: not a finished run" in out.stderr and len(out.stderr.splitlines()) == 1


def test_plugin_loads_from_a_path_with_spaces(tmp_path):
    """The deck quotes the plugin path: a checkout under a folder with a space still loads it."""
    from granmix.engines.lammps import deck
    from granmix.engines.lammps import plugin
    spaced = tmp_path / "my checkout"
    spaced.mkdir()
    so = spaced / "granmix_bridge.so"
    shutil.copy(plugin.build(), so)
    (tmp_path / "in.lammps").write_text(f"plugin load {deck.quoted_path(so)}\nplugin list\n")
    lammps.run(tmp_path / "in.lammps", tmp_path, label="spaced plugin path")
    assert "granmix/bridge" in (tmp_path / "log.lammps").read_text()


def test_a_simulation_folder_names_no_path_outside_itself_and_runs_after_a_move(tmp_path, raw_config):
    """Decks load the plugin copied beside them (./granmix_bridge.so) and read their own files
    only: a prepared folder moved elsewhere (another disk, another machine) runs as it is."""
    cfg = config.parse(raw_config, "smoke")
    before = tmp_path / "before"
    pipeline.prepare(cfg, "4i", before)
    for deck_name in ("in.lammps", "resume.lammps"):
        text = (before / deck_name).read_text()
        assert 'plugin          load "./granmix_bridge.so"' in text
        assert str(ROOT) not in text and str(tmp_path) not in text and not re.search(r'"/|\s/\w', text)
    moved = tmp_path / "elsewhere" / "4i"
    moved.parent.mkdir()
    shutil.move(before, moved)
    pipeline.simulate(moved, "moved")
    assert pipeline.dump.steps(moved / pipeline.DUMP) == pipeline.expected_steps(
        json.loads((moved / "scene.json").read_text()))
