"""The stopping rule (README: Run length), without the engine: a run whose verdict measure
fails the plateau test is lengthened by revolutions_step up to revolutions_cap, and no
further; the lengths are whole frames; the scenes of every length share one lineage."""
import json
import math

import pytest

from granmix import config, pipeline
from granmix.scene import derive


def capped(raw, revolutions=1.0, cap=2.0, step=0.5, **profile):
    raw = json.loads(json.dumps(raw))
    raw["profiles"]["smoke"].update(revolutions=revolutions, revolutions_cap=cap, revolutions_step=step, **profile)
    return config.parse(raw, "smoke")


def test_the_lengths_run_from_revolutions_by_whole_steps_to_the_cap(raw):
    s = derive(capped(raw, 1.0, 2.2, 0.5), "4c")
    per_rev = s.period / s.timestep
    frames = lambda revs: math.ceil(revs * per_rev / s.dump_every) * s.dump_every
    assert (s.rotate_steps, s.step_rotate_steps, s.cap_rotate_steps) == (frames(1.0), frames(0.5), frames(2.2))
    lengths = [s.rotate_steps]
    while (nxt := derive(capped(raw, 1.0, 2.2, 0.5), "4c", rotate_steps=lengths[-1]).longer_rotate_steps()):
        lengths.append(nxt)
    assert lengths == [frames(1.0), frames(1.0) + frames(0.5), frames(1.0) + 2 * frames(0.5), frames(2.2)]
    assert all(n % s.dump_every == 0 for n in lengths)
    scenes = [derive(capped(raw, 1.0, 2.2, 0.5), "4c", rotate_steps=n) for n in lengths]
    assert len({x.lineage() for x in scenes}) == 1 and len({x.digest() for x in scenes}) == len(lengths)
    # a raised cap or another step is the same lineage: a longer run continues the finished one
    assert derive(capped(raw, 1.0, 4.0, 1.0), "4c").lineage() == s.lineage()
    # with no cap a run has one length
    fixed = derive(config.parse(raw, "smoke"), "4c")
    assert fixed.cap_rotate_steps == fixed.rotate_steps and fixed.longer_rotate_steps() is None


def test_a_length_off_the_frames_or_past_the_cap_is_refused(raw):
    cfg = capped(raw)
    s = derive(cfg, "4c")
    for bad in (s.rotate_steps + 1, s.cap_rotate_steps + s.dump_every, s.rotate_steps - s.dump_every):
        with pytest.raises(ValueError, match="rotating steps"):
            derive(cfg, "4c", rotate_steps=bad)


@pytest.mark.parametrize("profile, message", [
    ({"revolutions_cap": 0.25}, r"profile smoke: revolutions_cap = 0.25: must be 0 .* or at least revolutions \(0.5\)"),
    ({"revolutions_cap": 2.0}, r"profile smoke: revolutions_step: must be > 0 with revolutions_cap \(2\)"),
    ({"revolutions_cap": -1.0}, r"revolutions_cap = -1.0: must be >= 0"),
])
def test_a_cap_below_the_length_or_without_a_step_is_refused(raw, profile, message):
    raw = json.loads(json.dumps(raw))
    raw["profiles"]["smoke"].update(profile)
    with pytest.raises(config.ConfigError, match=message):
        config.parse(raw, "smoke")


def test_liggghts_runs_are_not_lengthened(raw):
    """granmix continues no LIGGGHTS run, so a capped profile on LIGGGHTS is refused up front."""
    cfg = capped(raw, engine="liggghts", bridge_volume="pair")
    with pytest.raises(config.ConfigError, match="case 4c: .*engine = 'liggghts': .*revolutions_cap: 0"):
        derive(cfg, "4c")


def _run_without_engine(monkeypatch, stationary_from: int | None):
    """simulate's runs replaced by a record of their lengths; the plateau test passes from the
    stationary_from-th finished length on (None: never)."""
    lengths = []

    def one_run(sim_dir, label, ranks):
        lengths.append(json.loads((sim_dir / "scene.json").read_text())["rotate_steps"])

    def measured(cfg, sim_dir):
        ok = stationary_from is not None and len(lengths) >= stationary_from
        return {"IS_cells": {"stationary": ok, "reason": "plateau" if ok else "not levelled off: test"}}

    monkeypatch.setattr(pipeline, "_simulate_scene", one_run)
    monkeypatch.setattr(pipeline, "measurement", measured)
    return lengths


@pytest.mark.parametrize("stationary_from, runs", [(1, 1), (2, 2), (None, 4)])
def test_a_run_is_lengthened_until_its_plateau_or_its_cap(raw, tmp_path, monkeypatch, stationary_from, runs):
    cfg = capped(raw, 1.0, 2.2, 0.5)
    pipeline.prepare(cfg, "4c", tmp_path)
    s = derive(cfg, "4c")
    lengths = _run_without_engine(monkeypatch, stationary_from)
    pipeline.simulate(tmp_path, "capped", cfg=cfg)
    assert len(lengths) == runs
    assert lengths == [s.rotate_steps + k * s.step_rotate_steps for k in range(runs - 1)] + (
        [s.cap_rotate_steps] if stationary_from is None else [s.rotate_steps + (runs - 1) * s.step_rotate_steps])
    scene = json.loads((tmp_path / "scene.json").read_text())
    assert scene["rotate_steps"] == lengths[-1]
    if runs > 1:                           # why it was lengthened, kept with the scene (and run.json)
        assert scene["lengthened"]["measure"] == "IS_cells"
        assert scene["lengthened"]["reason"].startswith("not levelled off")


def test_without_its_config_or_cap_a_run_keeps_its_length(raw, tmp_path, monkeypatch):
    lengths = _run_without_engine(monkeypatch, None)
    cfg = capped(raw, 1.0, 2.2, 0.5)
    pipeline.prepare(cfg, "4c", tmp_path)
    pipeline.simulate(tmp_path, "no config")                     # studies' and tests' calls
    fixed = config.parse(raw, "smoke")
    pipeline.prepare(fixed, "4c", tmp_path)
    pipeline.simulate(tmp_path, "no cap", cfg=fixed)
    assert lengths == [derive(cfg, "4c").rotate_steps, derive(fixed, "4c").rotate_steps]


def test_the_cap_is_not_part_of_the_deck_but_of_the_stopping_rule(raw):
    """A cap or step never reaches the engine: the deck digest ignores them (no prepare rerun,
    no killed run thrown away for it); simulate's stopping trigger sees them, and the plateau
    test's settings, not the verdict's threshold."""
    a, b = capped(raw, 1.0, 2.0, 0.5), capped(raw, 1.0, 4.0, 1.0)
    assert derive(a, "4c").digest() == derive(b, "4c").digest() == derive(capped(raw, 1.0, 0.0, 0.0), "4c").digest()
    assert pipeline.stopping_digest(a) != pipeline.stopping_digest(b)
    r2 = json.loads(json.dumps(raw))
    r2["analysis"]["min_window_frames"] = 12
    assert pipeline.stopping_digest(capped(r2, 1.0, 2.0, 0.5)) != pipeline.stopping_digest(a)
    r3 = json.loads(json.dumps(raw))
    r3["analysis"]["verdict_sigma"] = 3.0
    assert pipeline.stopping_digest(capped(r3, 1.0, 2.0, 0.5)) == pipeline.stopping_digest(a)


def test_a_lowered_cap_keeps_a_longer_run(raw, tmp_path, monkeypatch):
    cfg = capped(raw, 1.0, 2.2, 0.5)
    pipeline.prepare(cfg, "4c", tmp_path)
    lengths = _run_without_engine(monkeypatch, None)
    pipeline.simulate(tmp_path, "to the cap", cfg=cfg)
    lower = capped(raw, 1.0, 1.5, 0.5)
    pipeline.simulate(tmp_path, "lowered cap", cfg=lower)      # the stopping trigger reruns simulate
    assert lengths[-1] == lengths[-2] == derive(cfg, "4c").cap_rotate_steps


def test_python_code_changed_while_the_workflow_runs_is_refused(tmp_path):
    """Jobs are threads of one process: the code it imported writes the decks, so a digest must
    not hash an edited source as if it had (scene._input_bytes)."""
    from granmix import scene
    src = tmp_path / "packing_like.py"
    src.write_text("X = 1\n")
    assert scene._input_bytes(src) == b"X = 1\n"
    assert scene._input_bytes(src) == b"X = 1\n"
    src.write_text("X = 2\n")
    with pytest.raises(config.ConfigError, match="changed while this workflow runs"):
        scene._input_bytes(src)
    tpl = tmp_path / "drum.lammps.j2"                 # templates are read when rendered: hashed as they are
    tpl.write_text("a")
    scene._input_bytes(tpl)
    tpl.write_text("b")
    assert scene._input_bytes(tpl) == b"b"
