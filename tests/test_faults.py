"""Faults injected on purpose into real smoke-scale runs: every one ends in a complete result
(IS within 3 sigma of the uninterrupted run, or identical where nothing had to be redone) or
in one clear line naming the file and what to do; never in a wrong result or a lost run."""
import gzip
import json
import math
import shutil
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest

from granmix import config, dump, pipeline
from granmix.scene import derive
from granmix.engines import lammps
from conftest import dump_text, run_and_kill

pytestmark = pytest.mark.engine


def smoke(raw, **contact):
    """The smoke profile with 8 checkpoints per revolution (4 in its half revolution)."""
    raw = json.loads(json.dumps(raw))
    raw["guards"]["checkpoints_per_revolution"] = 8
    raw["contact"].update(contact)
    return config.parse(raw, "smoke")


def finish(cfg, d: Path, label="resumed") -> dict:
    pipeline.simulate(d, label)
    pipeline.measure(cfg, d, d / "is.json")
    return json.loads((d / "is.json").read_text())


@pytest.fixture(scope="module")
def reference(tmp_path_factory, raw_config):
    """Uninterrupted smoke runs of a dry (4c) and a wet (4i) case: what every fault must give."""
    out = {}
    for case in ("4c", "4i"):
        cfg = smoke(raw_config)
        d = tmp_path_factory.mktemp(f"ref{case}")
        pipeline.prepare(cfg, case, d)
        out[case] = (finish(cfg, d, "uninterrupted"), dump_text(d))
    return out


def within_3_sigma(a: dict, b: dict, key="IS_radial") -> bool:
    ma, mb = a[key]["mean"], b[key]["mean"]
    return abs(ma - mb) <= 3 * math.hypot(a[key]["sem"], b[key]["sem"]) + 1e-12


@pytest.mark.parametrize("case", ["4c", "4i"])
def test_sigkill_mid_run_resumes_to_the_same_result(tmp_path, raw_config, reference, case):
    cfg = smoke(raw_config)
    pipeline.prepare(cfg, case, tmp_path)
    run_and_kill(tmp_path, "mid_run")
    assert (tmp_path / "checkpoint.a").exists() and not (tmp_path / "run.json").exists()
    res = finish(cfg, tmp_path)
    run = json.loads((tmp_path / "run.json").read_text())
    assert run["resumed"] and "log" in run["resumed"][-1]
    outcomes = [a["outcome"] for a in run["engine_calls"]]
    # a kill in the middle of a checkpoint write tears that file: its resume fails to read it
    # and the older checkpoint is taken (recorded as unreadable, not as a result)
    torn = [r for r in run["resumed"] if "unreadable" in r]
    assert outcomes == ["killed"] + ["failed"] * len(torn) + ["ok"], outcomes
    assert all("read_restart" in r["unreadable"] or "restart" in r["unreadable"].lower() for r in torn)
    # wall time counts both engine calls, the killed one up to its last log line
    assert run["wall_s"] == pytest.approx(sum(a["wall_s"] for a in run["engine_calls"]))
    assert run["engine_calls"][0]["wall_s"] > 0
    ref, _ = reference[case]
    assert len(res["IS_radial"]["series"]) == len(ref["IS_radial"]["series"])
    assert within_3_sigma(res, ref), (res["IS_radial"]["mean"], ref["IS_radial"]["mean"])
    assert not any((tmp_path / f).exists() for f in ("checkpoint.a", "checkpoint.b", "frames.part"))
    # what remains is what rebuilds the result: the frames' second link and the record
    assert (tmp_path / pipeline.FINISHED).stat().st_ino == (tmp_path / pipeline.DUMP).stat().st_ino
    assert json.loads((tmp_path / "progress.json").read_text())["finished"]["digest"] == run["digest"]


@pytest.mark.parametrize("case,when", [("4c", "settling"), ("4i", "after_dump_rename"),
                                       ("4c", "after_run_json")])
def test_sigkill_where_nothing_needs_redoing_gives_the_identical_result(tmp_path, raw_config, reference,
                                                                       case, when):
    """Killed while settling (no checkpoint yet: a fresh start, deterministic), or after the
    frames were complete: the result is the uninterrupted one to the last digit."""
    cfg = smoke(raw_config)
    pipeline.prepare(cfg, case, tmp_path)
    run_and_kill(tmp_path, when)
    if when == "after_dump_rename":
        assert (tmp_path / pipeline.DUMP).exists() and not (tmp_path / "run.json").exists()
        assert (tmp_path / "frames.part").exists()          # what rebuilds it is still there
    res = finish(cfg, tmp_path)
    ref, ref_dump = reference[case]
    assert dump_text(tmp_path) == ref_dump
    assert res["IS_radial"]["mean"] == ref["IS_radial"]["mean"]
    run = json.loads((tmp_path / "run.json").read_text())
    if when != "settling":                 # the finished engine run is not redone
        assert [a["outcome"] for a in run["engine_calls"]] == ["ok"]


def test_config_change_after_a_kill_discards_the_old_run(tmp_path, raw_config):
    """Kill 4i mid-run, change friction, prepare again: nothing of the old physics survives.
    The result is the one of an uninterrupted run with the new friction, to the last digit."""
    cfg = smoke(raw_config)
    pipeline.prepare(cfg, "4i", tmp_path)
    run_and_kill(tmp_path, "mid_run")
    new = smoke(raw_config, friction=0.3)
    pipeline.prepare(new, "4i", tmp_path)
    res = finish(new, tmp_path)
    run = json.loads((tmp_path / "run.json").read_text())
    assert run["resumed"] == [] and [a["outcome"] for a in run["engine_calls"]] == ["ok"]
    clean = tmp_path.parent / (tmp_path.name + "-clean")
    pipeline.prepare(new, "4i", clean)
    ref = finish(new, clean)
    assert dump_text(tmp_path) == dump_text(clean)
    assert res["IS_radial"]["mean"] == ref["IS_radial"]["mean"]


def test_run_state_of_another_deck_is_never_resumed(tmp_path, raw_config):
    """Second wall: checkpoints whose progress record names another deck digest are discarded
    by simulate itself, even when nothing re-prepared the folder."""
    cfg = smoke(raw_config)
    pipeline.prepare(cfg, "4c", tmp_path)
    run_and_kill(tmp_path, "mid_run")
    prog = json.loads((tmp_path / "progress.json").read_text())
    prog["digest"] = "0123456789abcdef"
    (tmp_path / "progress.json").write_text(json.dumps(prog))
    pipeline.simulate(tmp_path, "after foreign state")
    run = json.loads((tmp_path / "run.json").read_text())
    assert run["resumed"] == [] and len(run["engine_calls"]) == 1


def test_truncated_partial_frames_are_cut_and_resumed(tmp_path, raw_config, reference):
    """A kill in the middle of a frame write: the torn frame is dropped, the run resumes."""
    cfg = smoke(raw_config)
    pipeline.prepare(cfg, "4c", tmp_path)
    run_and_kill(tmp_path, "mid_run")
    part = tmp_path / "frames.part"
    text = part.read_text()
    part.write_text(text[: len(text) - 777])                 # tear the last frame
    res = finish(cfg, tmp_path)
    assert within_3_sigma(res, reference["4c"][0])


@pytest.mark.parametrize("cut", ["frame_boundary", "mid_frame"])
def test_truncated_dump_is_refused_by_measure(tmp_path, raw_config, reference, cut):
    cfg = smoke(raw_config)
    pipeline.prepare(cfg, "4c", tmp_path)
    _, ref_dump = reference["4c"]
    pipeline.simulate(tmp_path, "complete")
    half = ref_dump.index("ITEM: TIME\n", len(ref_dump) // 2)       # a snapshot starts with its time
    cut_text = ref_dump[:half] if cut == "frame_boundary" else ref_dump[:half - 50]
    (tmp_path / pipeline.DUMP).write_bytes(gzip.compress(cut_text.encode()))
    with pytest.raises(pipeline.ResultError) as err:
        pipeline.measure(cfg, tmp_path, tmp_path / "is.json")
    msg = str(err.value)
    assert str(tmp_path / pipeline.DUMP) in msg and "\n" not in msg and "rerun snakemake" in msg
    if cut == "frame_boundary":
        assert "frames, the scene has" in msg
    assert not (tmp_path / "is.json").exists()


@pytest.fixture
def small_disk(tmp_path):
    """A 250 kB tmpfs: smaller than one smoke run's frames and checkpoints."""
    mnt = tmp_path / "disk"
    mnt.mkdir()
    proc = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=250k", "tmpfs", str(mnt)],
                          capture_output=True, text=True)
    if proc.returncode != 0:
        pytest.skip(f"cannot mount a small tmpfs here: {proc.stderr.strip()}")
    yield mnt
    subprocess.run(["umount", "-l", str(mnt)], check=False)


def test_disk_full_fails_clearly_then_resumes(small_disk, raw_config, reference):
    """The disk fills up mid-run: LAMMPS does not notice its failed writes, granmix does (the
    frames are incomplete) and fails with one line naming the file and the free space; no
    result appears. Once there is room again, the next run completes."""
    cfg = smoke(raw_config)
    d = small_disk / "4c"
    pipeline.prepare(cfg, "4c", d)
    with pytest.raises((lammps.EngineError, OSError)) as err:
        pipeline.simulate(d, "disk full")
    msg = str(err.value)
    assert "\n" not in msg and ("free" in msg or "No space" in msg), msg
    assert not (d / "run.json").exists() and not (d / pipeline.DUMP).exists()
    subprocess.run(["mount", "-o", "remount,size=20m", str(small_disk)], check=True)
    res = finish(cfg, d)
    run = json.loads((d / "run.json").read_text())
    assert run["engine_calls"][0]["outcome"] == "failed" or len(run["engine_calls"]) >= 2
    assert within_3_sigma(res, reference["4c"][0])


def test_finished_run_survives_snakemake_deleting_its_outputs(tmp_path, raw_config, reference):
    """Snakemake removes a job's outputs before it reruns it (a kill after the run finished
    but before Snakemake noted it, or a changed rule): the result comes back, no engine call."""
    cfg = smoke(raw_config)
    pipeline.prepare(cfg, "4c", tmp_path)
    pipeline.simulate(tmp_path, "first")
    before = json.loads((tmp_path / "run.json").read_text())
    for out in (pipeline.DUMP, "run.json"):                 # what Snakemake does before the rerun
        (tmp_path / out).unlink()
    t0 = time.perf_counter()
    pipeline.simulate(tmp_path, "rerun")
    assert time.perf_counter() - t0 < 1.0
    after = json.loads((tmp_path / "run.json").read_text())
    assert after.pop("restored") is True and after == before
    assert dump_text(tmp_path) == reference["4c"][1]
    # a new deck (prepare) leaves nothing of it behind
    pipeline.prepare(smoke(raw_config, friction=0.3), "4c", tmp_path)
    assert not (tmp_path / pipeline.FINISHED).exists() and not (tmp_path / "progress.json").exists()


def test_finished_run_is_kept_when_snakemake_reruns_its_job(tmp_path, raw_config, reference):
    """A rerun of simulate over a complete result of the same deck (e.g. --rerun-incomplete
    after a kill in the job's last instant) keeps it instead of deleting it."""
    cfg = smoke(raw_config)
    pipeline.prepare(cfg, "4c", tmp_path)
    pipeline.simulate(tmp_path, "first")
    before = (tmp_path / "run.json").read_text()
    t0 = time.perf_counter()
    pipeline.simulate(tmp_path, "again")
    assert time.perf_counter() - t0 < 1.0
    assert (tmp_path / "run.json").read_text() == before
    assert dump_text(tmp_path) == reference["4c"][1]


def _smoke_revolutions(raw, revolutions, **profile):
    raw = json.loads(json.dumps(raw))
    raw["guards"]["checkpoints_per_revolution"] = 8
    raw["profiles"]["smoke"].update(revolutions=revolutions, **profile)
    return config.parse(raw, "smoke")


@pytest.mark.parametrize("case", ["4c", "4i"])
def test_raising_revolutions_continues_the_finished_run(tmp_path, raw_config, reference, case):
    """A finished quarter revolution, then the profile asks for half a revolution: prepare keeps
    the finished run, simulate continues it from final.restart (one more engine call, the first
    frames untouched), and the result is the uninterrupted half revolution's within 3 sigma."""
    short = _smoke_revolutions(raw_config, 0.25)
    pipeline.prepare(short, case, tmp_path)
    pipeline.simulate(tmp_path, "quarter")
    first = dump_text(tmp_path)
    first_scene = json.loads((tmp_path / "scene.json").read_text())
    assert (tmp_path / "final.restart").exists()             # every run ends with its state
    for out in (pipeline.DUMP, "run.json"):                      # what Snakemake does before the rerun
        (tmp_path / out).unlink()
    full = _smoke_revolutions(raw_config, 0.5)
    pipeline.prepare(full, case, tmp_path)                    # new deck, same lineage: nothing discarded
    scene = json.loads((tmp_path / "scene.json").read_text())
    assert scene["lineage"] == first_scene["lineage"] and scene["digest"] != first_scene["digest"]
    assert (tmp_path / pipeline.FINISHED).exists() and (tmp_path / "final.restart").exists()
    res = finish(full, tmp_path, "half")
    run = json.loads((tmp_path / "run.json").read_text())
    assert [(a["deck"], a.get("checkpoint"), a["outcome"]) for a in run["engine_calls"]] == [
        ("in.lammps", None, "ok"), ("resume.lammps", "final.restart", "ok")]
    assert run["continued"] == [{"from_revolutions": first_scene["revolutions"],
                                 "from_step": first_scene["settle_steps"] + first_scene["rotate_steps"],
                                 "to_revolutions": scene["revolutions"]}]
    assert run["wall_s"] == pytest.approx(sum(a["wall_s"] for a in run["engine_calls"]))
    # the guards' trace of the whole half revolution: the quarter's checks, then the continuation's
    assert run["deck_overlap"]["checks"] == (scene["settle_steps"] + scene["rotate_steps"]) // scene["guard_every"] + 1
    # the quarter revolution's frames are the first frames of the half, unchanged
    old = dump.blocks_by_step(first)
    new = dump.blocks_by_step(dump_text(tmp_path))
    assert list(new) == pipeline.expected_steps(scene)
    last = max(old)
    assert all(new[k] == old[k] for k in old if k != last)
    a, b = dump.parse_text(old[last])[0], dump.parse_text(new[last])[0]
    for col in ("x", "y", "z", "vx", "vy"):                   # the restart's state, re-dumped at setup
        np.testing.assert_allclose(b[col], a[col], rtol=1e-6, atol=1e-12)
    ref, _ = reference[case]
    assert len(res["IS_radial"]["series"]) == len(ref["IS_radial"]["series"])
    assert within_3_sigma(res, ref), (res["IS_radial"]["mean"], ref["IS_radial"]["mean"])
    # and a later raise continues again, from the half revolution's final state
    assert json.loads((tmp_path / "progress.json").read_text())["finished"]["rotate_steps"] == scene["rotate_steps"]


def test_a_run_without_a_plateau_is_lengthened_to_its_cap_and_kept_there(tmp_path, raw_config, reference):
    """revolutions 0.25, lengthened by 0.125 up to the cap 0.5 while the plateau test fails (here
    it cannot pass: min_window_frames above the run's frames). Each lengthening continues the
    finished run (one resume call each); the result has the half revolution's frames; a rerun
    of prepare (a code change, say) keeps the lengthened run; a raised cap continues it again."""
    raw = json.loads(json.dumps(raw_config))
    raw["analysis"]["min_window_frames"] = 1000
    cfg = _smoke_revolutions(raw, 0.25, revolutions_cap=0.5, revolutions_step=0.125)
    pipeline.prepare(cfg, "4c", tmp_path)
    pipeline.simulate(tmp_path, "capped", cfg=cfg)
    run = json.loads((tmp_path / "run.json").read_text())
    scene = json.loads((tmp_path / "scene.json").read_text())
    assert [a["deck"] for a in run["engine_calls"]] == ["in.lammps", "resume.lammps", "resume.lammps"]
    assert [c["because"]["reason"].split(":")[0] for c in run["continued"]] == ["too short"] * 2
    assert scene["rotate_steps"] == scene["cap_rotate_steps"] == derive(cfg, "4c").cap_rotate_steps
    ref = dump.blocks_by_step(reference["4c"][1])             # the uninterrupted half revolution
    assert dump.steps(tmp_path / pipeline.DUMP) == list(ref) == pipeline.expected_steps(scene)
    assert run["wall_s"] == pytest.approx(sum(a["wall_s"] for a in run["engine_calls"]))
    for out in (pipeline.DUMP, "run.json"):                      # Snakemake reruns prepare and simulate
        (tmp_path / out).unlink()
    pipeline.prepare(cfg, "4c", tmp_path)
    assert json.loads((tmp_path / "scene.json").read_text())["rotate_steps"] == scene["rotate_steps"]
    t0 = time.perf_counter()
    pipeline.simulate(tmp_path, "rerun", cfg=cfg)
    assert time.perf_counter() - t0 < 5.0
    assert len(json.loads((tmp_path / "run.json").read_text())["engine_calls"]) == 3
    more = _smoke_revolutions(raw, 0.25, revolutions_cap=0.625, revolutions_step=0.125)
    pipeline.prepare(more, "4c", tmp_path)
    pipeline.simulate(tmp_path, "raised cap", cfg=more)
    run = json.loads((tmp_path / "run.json").read_text())
    assert [a["deck"] for a in run["engine_calls"]][-1] == "resume.lammps" and len(run["engine_calls"]) == 4
    assert run["rotate_steps"] == derive(more, "4c").cap_rotate_steps > scene["rotate_steps"]


def test_fewer_revolutions_or_other_physics_start_over(tmp_path, raw_config):
    """Only a longer run of the same lineage continues: a shorter one, or a longer one with any
    other change (here the friction), discards the finished run and starts from the packing."""
    pipeline.prepare(_smoke_revolutions(raw_config, 0.25), "4c", tmp_path)
    pipeline.simulate(tmp_path, "quarter")
    pipeline.prepare(_smoke_revolutions(raw_config, 0.125), "4c", tmp_path)
    assert not any((tmp_path / f).exists() for f in ("final.restart", pipeline.FINISHED, "progress.json"))
    pipeline.simulate(tmp_path, "eighth")
    raw = json.loads(json.dumps(raw_config))
    raw["contact"]["friction"] = 0.3
    pipeline.prepare(_smoke_revolutions(raw, 0.25), "4c", tmp_path)
    assert not (tmp_path / "final.restart").exists() and not (tmp_path / "progress.json").exists()
    pipeline.simulate(tmp_path, "other friction")
    run = json.loads((tmp_path / "run.json").read_text())
    assert [a["deck"] for a in run["engine_calls"]] == ["in.lammps"] and run["continued"] == []


def test_a_continued_run_killed_midway_resumes_from_its_own_checkpoint(tmp_path, raw_config, reference):
    """Kill the continuation between its checkpoints: the next call resumes from the newest
    checkpoint (not from final.restart again) and the frames come out complete."""
    pipeline.prepare(_smoke_revolutions(raw_config, 0.25), "4c", tmp_path)
    pipeline.simulate(tmp_path, "quarter")
    full = _smoke_revolutions(raw_config, 0.5)
    pipeline.prepare(full, "4c", tmp_path)
    run_and_kill(tmp_path, 1)                                 # simulate continues; killed at its first checkpoint
    assert (tmp_path / "checkpoint.a").exists() and not (tmp_path / "run.json").exists()
    res = finish(full, tmp_path, "after the kill")
    run = json.loads((tmp_path / "run.json").read_text())
    assert run["resumed"][-1]["checkpoint"] in ("checkpoint.a", "checkpoint.b")
    ref, _ = reference["4c"]
    assert within_3_sigma(res, ref)
    assert (tmp_path / "final.restart").exists() and not (tmp_path / "final.restart.new").exists()


def test_an_unfinished_continuation_never_loses_the_finished_run(tmp_path, raw_config):
    """Killed while continuing, the user goes back to the shorter run: it is restored as it
    was (no engine call), and asking for the longer run again still continues it."""
    short = _smoke_revolutions(raw_config, 0.25)
    pipeline.prepare(short, "4c", tmp_path)
    pipeline.simulate(tmp_path, "quarter")
    quarter, record = dump_text(tmp_path), json.loads((tmp_path / "run.json").read_text())
    pipeline.prepare(_smoke_revolutions(raw_config, 0.5), "4c", tmp_path)
    run_and_kill(tmp_path, 1)                                 # the continuation dies at its first checkpoint
    pipeline.prepare(short, "4c", tmp_path)                   # back to a quarter revolution
    t0 = time.perf_counter()
    pipeline.simulate(tmp_path, "quarter again")
    assert time.perf_counter() - t0 < 1.0
    assert dump_text(tmp_path) == quarter
    again = json.loads((tmp_path / "run.json").read_text())
    assert again.pop("restored") is True and again == record
    pipeline.prepare(_smoke_revolutions(raw_config, 0.5), "4c", tmp_path)
    pipeline.simulate(tmp_path, "half")
    run = json.loads((tmp_path / "run.json").read_text())
    assert [a["deck"] for a in run["engine_calls"]] == ["in.lammps", "resume.lammps"]
    assert run["engine_calls"][-1]["checkpoint"] == "final.restart"


def test_a_final_state_torn_by_a_kill_is_never_continued(tmp_path, raw_config):
    """final.restart.new of a call that did not end (no last log line) is dropped: the run's
    frames are collected, but raising its revolutions starts over instead of reading a torn state."""
    pipeline.prepare(_smoke_revolutions(raw_config, 0.25), "4c", tmp_path)
    pipeline.simulate(tmp_path, "quarter")
    # rebuild the moment after the engine wrote every frame and half its final state, killed
    prog = json.loads((tmp_path / "progress.json").read_text())
    prog.pop("finished")
    prog["attempts"][-1].update(wall_s=None, outcome=None)
    (tmp_path / "progress.json").write_text(json.dumps(prog))
    (tmp_path / "frames.part").write_text(dump_text(tmp_path))
    for out in (pipeline.DUMP, "run.json", pipeline.FINISHED):
        (tmp_path / out).unlink()
    state = (tmp_path / "final.restart").read_bytes()
    (tmp_path / "final.restart").unlink()
    (tmp_path / "final.restart.new").write_bytes(state[: len(state) // 2])
    log = (tmp_path / "log.lammps").read_text()
    (tmp_path / "log.lammps").write_text(log[: log.rindex("Total wall time")])
    pipeline.simulate(tmp_path, "collect")                    # every frame there: no engine call
    run = json.loads((tmp_path / "run.json").read_text())
    assert [a["outcome"] for a in run["engine_calls"]] == ["killed"]
    assert not (tmp_path / "final.restart").exists() and not (tmp_path / "final.restart.new").exists()
    pipeline.prepare(_smoke_revolutions(raw_config, 0.5), "4c", tmp_path)
    assert not (tmp_path / pipeline.FINISHED).exists()            # nothing to continue from: discarded
    pipeline.simulate(tmp_path, "half")
    run = json.loads((tmp_path / "run.json").read_text())
    assert [a["deck"] for a in run["engine_calls"]] == ["in.lammps"] and run["continued"] == []


def _stop_with_forces(deck: Path, out: Path, stop: str) -> None:
    """Test instrumentation: the deck stops at step `stop` (a checkpoint step), then a `run 0`
    dumps every atom's force from that state at full precision."""
    text = deck.read_text()
    last = [ln for ln in text.splitlines() if ln.startswith("run ") and ln.endswith(" upto")][-1]
    out.write_text(text.replace(last + "\n", f"run {stop} upto\n"
                                "dump forces all custom 1 forces.txt id x y fx fy fz\n"
                                "dump_modify forces sort id first yes format float %.15g\n"
                                "run 0 post no\n", 1))


@pytest.mark.parametrize("case,capillary,ranks,contact_style", [
    ("4c", None, 1, "granular"), ("4c", None, 2, "granular"), ("4i", "bridge", 1, "granular"),
    ("4i", "bridge", 2, "granular"), ("4i", "table", 1, "granular"),
    ("4c", None, 1, "granmix"), ("4i", "bridge", 2, "granmix")])
def test_resumed_run_has_the_force_field_of_the_uninterrupted_one(tmp_path, raw_config, case, capillary,
                                                                  ranks, contact_style):
    """From the same checkpoint state, the resumed deck must compute the forces the running one
    does: contacts with their tangential history, bridges with their partners, the same cutoffs
    (a dry restart once ran with a zero cutoff: no contacts at all, overlaps to 200 %). Both
    sides evaluate the forces in a run setup (same velocities, history not advanced). Atoms
    touching the drum wall are left out: a rotating region has no speed in the setup of a
    run that starts from a restart (LAMMPS), for that one force evaluation."""
    raw = json.loads(json.dumps(raw_config))
    if capillary:
        raw["profiles"]["smoke"]["capillary"] = capillary
    raw["profiles"]["smoke"]["contact_style"] = contact_style     # granmix: the fused plugin kernel
    cfg = smoke(raw)
    full, res = tmp_path / "full", tmp_path / "resumed"
    pipeline.prepare(cfg, case, full)
    scene = json.loads((full / "scene.json").read_text())
    every = scene["checkpoint_every"]
    stop = (scene["settle_steps"] // every + 2) * every
    _stop_with_forces(full / "in.lammps", full / "in.forces", str(stop))
    lammps.run(full / "in.forces", full, ranks=ranks)
    ck = max(full.glob("checkpoint.*"), key=lambda p: p.stat().st_mtime)     # written at `stop`
    shutil.copytree(full, res, ignore=shutil.ignore_patterns("checkpoint.*", "*.txt", "frames.part", "log*"))
    shutil.copy(ck, res / "ck")
    _stop_with_forces(full / "resume.lammps", res / "resume.forces", str(stop))
    lammps.run(res / "resume.forces", res, ranks=ranks, variables={"checkpoint": "ck"})
    (ref,) = dump.parse_text((full / "forces.txt").read_text())
    (at,) = dump.parse_text((res / "forces.txt").read_text())
    assert at.step == ref.step == stop
    assert np.array_equal(at["x"], ref["x"])                          # the same state
    reach = scene["drum_radius"] - max(scene["radius"]) * (1 + scene["size_spread"]) * 1.01
    inner = np.hypot(ref["x"], ref["y"]) < reach
    assert inner.sum() > 0.7 * len(inner)
    f_ref = np.column_stack([ref[k] for k in ("fx", "fy", "fz")])[inner]
    f_res = np.column_stack([at[k] for k in ("fx", "fy", "fz")])[inner]
    scale = np.abs(f_ref).max()
    # only the summation order may differ; a missing contact, history or bridge is O(1)
    assert np.abs(f_res - f_ref).max() <= 1e-9 * scale, np.abs(f_res - f_ref).max() / scale
