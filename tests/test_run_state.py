"""Run state without the engine: which engine errors may discard checkpoints (none but a
failed read_restart)."""
import json

import pytest

from granmix import config, pipeline


def test_a_failed_checkpoint_write_keeps_the_run_state(raw, tmp_path, monkeypatch):
    """Only a failure of read_restart means 'this checkpoint is unreadable, try the older one,
    else start over'. Any other engine error of a resume (a full disk failing a restart write,
    say) fails the rule and keeps every checkpoint and frame for the next try."""
    from granmix.engines import lammps
    cfg = config.parse(raw, "smoke")
    pipeline.prepare(cfg, "4c", tmp_path)
    sc = json.loads((tmp_path / "scene.json").read_text())
    frame = (f"ITEM: TIMESTEP\n{sc['settle_steps']}\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS ff ff pp\n"
             "0 1\n0 1\n0 1\nITEM: ATOMS id type radius x y z vx vy\n1 1 0.001 0 0 0 0 0\n")
    (tmp_path / "frames.part").write_text(frame)
    for ck in pipeline.CHECKPOINTS:
        (tmp_path / ck).write_bytes(b"restart")
    (tmp_path / "progress.json").write_text(json.dumps({"digest": sc["digest"], "attempts": []}))

    def full_disk(*args, **kw):
        raise lammps.EngineError("LAMMPS failed (exit 1): ERROR: Cannot open restart file checkpoint.a: "
                                 "No space left on device | Last command: run 21765 upto")
    monkeypatch.setattr(lammps, "run", full_disk)
    with pytest.raises(lammps.EngineError, match="No space left"):
        pipeline.simulate(tmp_path, "resume on a full disk")
    assert all((tmp_path / f).exists() for f in (*pipeline.CHECKPOINTS, "frames.part", "progress.json"))
    calls = json.loads((tmp_path / "progress.json").read_text())["attempts"]
    assert [c["deck"] for c in calls] == ["resume.lammps"] and calls[0]["outcome"] == "failed"


def test_guard_trace_counts_each_check_once_and_only_this_runs_steps(tmp_path):
    """A resume re-runs the steps after its checkpoint (their lines come twice: the latest
    counts), and a longer continuation that was abandoned left steps past this run's end."""
    from granmix.engines import lammps, liggghts
    header = "# Time-averaged data for fix guard_trace\n# TimeStep v_g_overlap1 v_g_overlap2\n"
    (tmp_path / "guard_trace.txt").write_text(
        header + "0 -1e15 -1e15\n100 0.02 0.01\n200 0.05 0.03\n300 0.0"   # the fresh call, killed mid-line
        + header + "100 0.02 0.01\n200 0.04 0.03\n300 0.11 0.02\n400 0.01 0.09\n"   # resumed from step 100
        + header + "500 0.24 0.20\n")                                      # a continuation past 400, abandoned
    trace = lammps.guard_trace(tmp_path, 400)
    assert trace["checks"] == 5                                  # steps 0, 100, 200, 300, 400
    assert trace["overlap_type1"] == {"max": 0.11, "step": 300}
    assert trace["overlap_type2"] == {"max": 0.09, "step": 400}
    assert lammps.guard_trace(tmp_path, 0)["overlap_type1"]["max"] == 0.0   # no overlap yet: 0, not -1e15
    assert lammps.guard_trace(tmp_path / "none", 400) is None and liggghts.guard_trace(tmp_path, 400) is None
