"""The steps the Snakefile calls, one function per rule; all file I/O of the workflow."""
from __future__ import annotations

import contextlib
import hashlib
import json
import math
import os
import shutil
import sys
import threading
import time
from dataclasses import asdict, is_dataclass
from pathlib import Path

import numpy as np

from . import dump, engines, flow, mixing, overlaps, phase, provenance, stats, verdict
from .config import IS_MEASURES, Config
from .records import ResultError, read_json, write_csv, write_json, write_text, write_with
from .engines import EngineError, GuardTripped
from .scene import derive, not_simulated


class _ThreadStreams:
    """sys.stdout / sys.stderr while step logs are open. The workflow profile runs jobs as
    threads of the one Snakemake process (force-use-threads: a spawned job would re-import
    Snakemake and re-parse the workflow, about 3-12 s each), so a process-wide redirect would
    send one job's output into another's log: each thread writes to its own step's log, every
    other thread to the stream that was there before."""

    def __init__(self, before):
        self.before = before
        self.local = threading.local()

    def _target(self):
        return getattr(self.local, "fh", None) or self.before

    def write(self, text):
        return self._target().write(text)

    def __getattr__(self, name):          # flush, fileno, isatty, encoding ... of the target
        return getattr(self._target(), name)


_STREAMS_LOCK = threading.Lock()
_STREAMS: dict = {"open": 0}


@contextlib.contextmanager
def _thread_output_to(fh):
    """Route this thread's sys.stdout and sys.stderr to fh; the streams are swapped in while any
    step log is open and put back when the last closes."""
    with _STREAMS_LOCK:
        if _STREAMS["open"] == 0:
            _STREAMS["out"], _STREAMS["err"] = _ThreadStreams(sys.stdout), _ThreadStreams(sys.stderr)
            sys.stdout, sys.stderr = _STREAMS["out"], _STREAMS["err"]
        _STREAMS["open"] += 1
        out, err = _STREAMS["out"], _STREAMS["err"]
    before = getattr(out.local, "fh", None), getattr(err.local, "fh", None)
    out.local.fh = err.local.fh = fh
    try:
        yield
    finally:
        out.local.fh, err.local.fh = before
        with _STREAMS_LOCK:
            _STREAMS["open"] -= 1
            if _STREAMS["open"] == 0:
                sys.stdout, sys.stderr = out.before, err.before


@contextlib.contextmanager
def step_log(path, what: str):
    """A rule's log (Snakemake's `log:`): when the step ran, what it printed, how long it took
    and, if it failed, the error Snakemake also shows. The engine's own log stays beside its run."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    t0 = time.time()
    with open(path, "a") as fh:
        fh.write(f"{time.strftime('%Y-%m-%dT%H:%M:%S')} {what}: started\n")
        fh.flush()
        try:
            with _thread_output_to(fh):
                yield
        except BaseException as err:
            fh.write(f"{what}: failed after {time.time() - t0:.1f} s: {err}\n")
            raise
        fh.write(f"{what}: done in {time.time() - t0:.1f} s\n")


def sims_root(results, profile: str, engine: str) -> Path:
    """Simulation folders of one profile and engine: results/sims/{profile}/{engine}/{sim}.
    Neither two profiles nor two engines ever share one."""
    return Path(results) / "sims" / profile / engine


def sim_dir(results, cfg: Config, sim: str) -> Path:
    """The folder of one simulation (or replicate) of the configured profile, under its engine."""
    return sims_root(results, cfg.fidelity, cfg.engine_of(sim)) / sim


def settings_digest(*settings) -> str:
    """Short digest of the settings an output is computed with (dataclasses or plain values)."""
    blob = json.dumps([asdict(s) if is_dataclass(s) else s for s in settings], sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def freeze_config(raw: dict, folder) -> Path:
    """The validated raw config of one workflow invocation, named by its digest."""
    text = json.dumps(raw, sort_keys=True, default=str)
    path = Path(folder) / f"config-{hashlib.sha256(text.encode()).hexdigest()[:16]}.json"
    if not path.exists():
        write_text(path, text)
    return path.resolve()


def prepare(cfg: Config, sim: str, outdir) -> None:
    """Deck, initial data, tables and scene.json for one simulation. A new deck makes every
    checkpoint and partial frame of the old one worthless: they go first, unless the old deck
    finished and the new one only runs longer (same lineage): that run is continued. A run
    already lengthened toward its plateau (up to the cap) keeps its length: never shortened."""
    s = derive(cfg, sim)
    prog = _continuable(Path(outdir), s.lineage(), s.cap_rotate_steps)
    if prog is None:
        _say_what_is_discarded(Path(outdir))
        discard_run_state(outdir)
    elif _base_run(prog)["rotate_steps"] > s.rotate_steps:
        s = derive(cfg, sim, rotate_steps=_base_run(prog)["rotate_steps"])
    _write_scene(s, sim, outdir)


def _say_what_is_discarded(sim_dir: Path) -> None:
    """One line in the step's log when a finished run is thrown away (another physics, or a run
    longer than this config allows): its cost is then spent again."""
    try:
        fin = _base_run(read_json(sim_dir / PROGRESS))
    except ResultError:
        return
    if fin.get("revolutions") is not None:
        print(f"{sim_dir}: discarding a finished run of {fin['revolutions']:.3g} revolutions "
              f"({sum(a.get('wall_s') or 0 for a in fin.get('engine_calls', [])) / 60:.0f} engine min): another "
              "physics, or a length this config does not continue (revolutions, revolutions_cap)")


def _write_scene(s, run: str, outdir, lengthened: dict | None = None) -> None:
    """The deck and scene.json of run `run` (a simulation or one replicate of it)."""
    counts = engines.get(s.engine).write(s, outdir)
    write_json(Path(outdir) / "scene.json", s.as_dict() | counts | {"run": run, "digest": s.digest(),
                                                                     "lineage": s.lineage()}
               | ({"lengthened": lengthened} if lengthened else {}))


CHECKPOINTS = ("checkpoint.a", "checkpoint.b")
FINAL = "final.restart"          # the state at the last step of a finished run: a longer run of the
                                 # same lineage (more revolutions, nothing else) continues from it
FINAL_NEW = "final.restart.new"  # what the engine writes; renamed to FINAL once the call has ended
PROGRESS = "progress.json"       # the digest the run state belongs to, and every engine call so far
DUMP = "dump.txt.gz"             # a finished run's frames: LAMMPS text dump frames, gzip-compressed
FINISHED = "frames.done.gz"      # a hard link to dump.txt.gz: Snakemake deletes a job's outputs before
                                 # it reruns it (a kill before it noted the job done, a code change),
                                 # and this (with progress.json's record) rebuilds them, no engine run


def _discard_checkpoints(sim_dir: Path) -> None:
    for name in (*CHECKPOINTS, "frames.part", "frames.tmp"):
        (sim_dir / name).unlink(missing_ok=True)


def discard_run_state(sim_dir) -> None:
    """Checkpoints, partial frames, the finished frames' link and the progress record: all
    that belongs to one deck (prepare calls this before it writes a new one)."""
    sim_dir = Path(sim_dir)
    _discard_checkpoints(sim_dir)
    (sim_dir / FINAL).unlink(missing_ok=True)
    (sim_dir / FINAL_NEW).unlink(missing_ok=True)
    (sim_dir / FINISHED).unlink(missing_ok=True)
    (sim_dir / engines.GUARD_TRACE).unlink(missing_ok=True)
    (sim_dir / PROGRESS).unlink(missing_ok=True)        # last: it vouches for the rest


def _continuable(sim_dir: Path, lineage: str, rotate_steps: int) -> dict | None:
    """The progress record of a finished run that a run of this lineage and length continues
    (or is: same length), with its final state and frames on disk; None otherwise."""
    try:
        prog = read_json(sim_dir / PROGRESS)
    except ResultError:
        return None
    fin = _base_run(prog)
    if (prog.get("lineage") != lineage or fin.get("rotate_steps") is None or fin["rotate_steps"] > rotate_steps
            or not (sim_dir / FINISHED).exists()):
        return None
    if engines.get(prog.get("engine", engines.DEFAULT)).RESUME_DECK is None:
        # an engine granmix does not resume: the finished run of this length is kept, no longer
        # one continues it
        return prog if fin["rotate_steps"] == rotate_steps else None
    return prog if (sim_dir / FINAL).exists() else None


def _base_run(prog: dict) -> dict:
    """The record of the finished run that frames.done and final.restart hold: the finished
    run itself, or the one an unfinished continuation started from (kept until it finishes)."""
    return prog.get("finished") or prog.get("base") or {}


def _continue_finished(sim_dir: Path, scene: dict) -> None:
    """A finished run of the same lineage, shorter than the scene: its frames become the
    partial frames of the longer run, which resumes from final.restart (simulate). frames.done,
    final.restart and its record (`base`) stay until the longer run finishes, so a continuation
    that is killed, fails or is asked for another length never loses the finished run. Its
    engine calls stay in the record: the cost is cumulative. Asked for the finished length
    again, the finished run is restored as it was."""
    prog = _continuable(sim_dir, scene.get("lineage"), scene["rotate_steps"])
    if prog is None or prog.get("digest") == scene["digest"]:
        return
    base = _base_run(prog)
    (sim_dir / FINAL_NEW).unlink(missing_ok=True)
    _discard_checkpoints(sim_dir)            # another length's checkpoints: frames would not join up
    if base["rotate_steps"] == scene["rotate_steps"]:
        # the same run under this deck's name: another profile's, or another cap (lineage: the same physics)
        write_json(sim_dir / PROGRESS, {"digest": scene["digest"], "lineage": scene["lineage"],
                                        "engine": prog.get("engine", engines.DEFAULT), "attempts": base["engine_calls"], "continued": base.get("continued", []),
                                        "finished": base | {"digest": scene["digest"], "profile": scene["profile"]}})
        return
    write_with(sim_dir / "frames.part", lambda fh: dump.copy_frames(sim_dir / FINISHED, fh))  # decompressed
    cont = base.get("continued", []) + [{"from_revolutions": base["revolutions"], "from_step": base["steps"],
                                         "to_revolutions": scene["revolutions"]}
                                        | ({"because": scene["lengthened"]} if "lengthened" in scene else {})]
    write_json(sim_dir / PROGRESS, {"digest": scene["digest"], "lineage": scene["lineage"],
                                    "engine": prog.get("engine", engines.DEFAULT), "attempts": prog["attempts"],
                                    "continued": cont, "base": base})


def _settle_final(sim_dir: Path, prog: dict, engine_ok: bool, engine) -> None:
    """The engine writes the final state to final.restart.new; it becomes final.restart only
    once the call that wrote it is known to have ended (its log's last line), never torn."""
    new, final = sim_dir / FINAL_NEW, sim_dir / FINAL
    if not new.exists():
        # a final state older than the last engine call is a shorter run's: not this one's end
        if final.exists() and prog.get("attempts") and final.stat().st_mtime < prog["attempts"][-1]["started"]:
            final.unlink()
        return
    last = prog["attempts"][-1]["log"] if prog.get("attempts") else None
    if not engine_ok and last and not engine.call_completed((sim_dir / last).read_text(errors="replace")):
        new.unlink()                         # killed while writing it, or before: no state to continue
        final.unlink(missing_ok=True)
        return
    os.replace(new, final)


def expected_steps(scene: dict) -> list[int]:
    first = scene["settle_steps"]
    return list(range(first, first + scene["rotate_steps"] + 1, scene["dump_every"]))


def check_frames(steps: list[int], scene: dict, where: str) -> None:
    """The frames of a run are exactly the scene's: count, first and last step, spacing."""
    expected = expected_steps(scene)
    if steps != expected:
        missing = sorted(set(expected) - set(steps))
        extra = sorted(set(steps) - set(expected))
        detail = (f"missing steps {missing[:3]}{'...' if len(missing) > 3 else ''}" if missing else
                  f"unexpected steps {extra[:3]}")
        raise ResultError(f"{where}: {len(steps)} frames, the scene has {len(expected)} (steps "
                          f"{expected[0]}..{expected[-1]} every {scene['dump_every']}): {detail}; "
                          "the file is incomplete or from another run: delete it and rerun snakemake")


def _checkpoints_newest_first(sim_dir: Path) -> list[Path]:
    found = [sim_dir / c for c in CHECKPOINTS if (sim_dir / c).exists()]
    return sorted(found, key=lambda p: p.stat().st_mtime, reverse=True)


def _finished(sim_dir: Path, scene: dict) -> bool:
    """dump.txt.gz and run.json of this very deck exist and are complete: a finished run."""
    try:
        run = read_json(sim_dir / "run.json")
        if run.get("digest") != scene["digest"] or "failed" in run:
            return False
        check_frames(dump.steps(sim_dir / DUMP), scene, DUMP)
    except (ResultError, OSError, ValueError):
        return False
    return True


def _progress(sim_dir: Path, digest: str, lineage: str | None, engine: str) -> dict:
    """The record of engine calls for this digest. Run state without one, or of another deck
    (the config changed after a kill), is discarded: it would mix two physics in one result."""
    try:
        prog = read_json(sim_dir / PROGRESS)
    except ResultError:
        prog = {}
    if prog.get("digest") != digest:
        discard_run_state(sim_dir)
        prog = {"digest": digest, "lineage": lineage, "engine": engine, "attempts": []}
    for a in prog["attempts"]:               # a call the kill interrupted: up to its last log write
        if a.get("wall_s") is None:
            log = sim_dir / a["log"]
            a["wall_s"] = max(0.0, log.stat().st_mtime - a["started"]) if log.exists() else 0.0
            a["outcome"] = "killed"
    return prog


def _engine(engine, sim_dir: Path, prog: dict, deck_name: str, log_name: str, label: str, ranks: int,
            variables: dict | None = None) -> float:
    """One engine call, recorded in progress.json before it starts and after it ends."""
    attempt = {"deck": deck_name, "log": log_name, "ranks": ranks, "started": time.time(),
               "wall_s": None} | ({"checkpoint": variables["checkpoint"]} if variables else {})
    prog["attempts"].append(attempt)
    write_json(sim_dir / PROGRESS, prog)
    t0 = time.perf_counter()
    try:
        wall = engine.run(sim_dir / deck_name, sim_dir, log_name=log_name, label=label, ranks=ranks,
                          variables=variables)
        attempt |= {"wall_s": wall, "outcome": "ok"} | loop_record(sim_dir / log_name)
        return wall
    except EngineError as err:
        attempt |= {"wall_s": time.perf_counter() - t0, "outcome": "failed", "error": str(err)}
        raise
    finally:
        write_json(sim_dir / PROGRESS, prog)


def loop_record(log: Path) -> dict:
    """What a finished engine call's log says of its loops, for the call's record: their wall and
    CPU core-seconds (engines.loop_cpu), whether the engine had its cores (cpu_share); {} when
    the log reports none."""
    loops = engines.loop_cpu(log.read_text(errors="replace")) if log.is_file() else None
    return {"loop_core_s": loops[0], "loop_cpu_core_s": loops[1]} if loops else {}


def result_calls(attempts: list[dict], fresh_deck: str) -> list[dict]:
    """The engine calls whose frames make a run's result: from its last fresh start on (a killed
    run of an engine that starts over, or with nothing to resume from, cost time but made no
    frame of it). wall_s is their sum."""
    fresh = max((k for k, a in enumerate(attempts) if a["deck"] == fresh_deck), default=0)
    return attempts[fresh:]


CPU_SHARE_COVERAGE = 0.9     # the calls that report their loops must hold this much of the wall time


def cpu_share(calls: list[dict]) -> float | None:
    """The share of its cores a run had: the CPU over the wall core-seconds of the loops of its
    calls that ran to their end and reported them (engines.loop_cpu; `loop_core_s`,
    `loop_cpu_core_s`). None when those calls hold under CPU_SHARE_COVERAGE of the calls' wall
    time: a killed or failed call never reports, and an engine without the report (LIGGGHTS)
    none at all."""
    timed = [a for a in calls if a.get("outcome") == "ok" and a.get("loop_core_s")]
    total = sum(a.get("wall_s") or 0.0 for a in calls)
    if not timed or sum(a["wall_s"] for a in timed) < CPU_SHARE_COVERAGE * total:
        return None
    return sum(a["loop_cpu_core_s"] for a in timed) / sum(a["loop_core_s"] for a in timed)


def simulate(sim_dir, label: str, ranks: int | None = None, cfg: Config | None = None) -> None:
    """Run the engine; dump.txt.gz and run.json appear only after a complete, successful run.

    A killed run left its frames in frames.part, checkpoints and progress.json behind: the
    next call resumes from the newest readable checkpoint of the same deck digest (or only
    collects the frames when they are all there). A finished run is never redone or lost.
    ranks: MPI ranks to run on (the cores Snakemake granted); default the scene's.
    cfg: the config of the run, to lengthen it toward its plateau (lengthen) when its profile
    sets a revolutions_cap; without it the run is as long as its scene.
    """
    _simulate_scene(Path(sim_dir), label, ranks)
    while cfg is not None and lengthen(cfg, Path(sim_dir)):
        _simulate_scene(Path(sim_dir), label, ranks)


def lengthen(cfg: Config, sim_dir: Path) -> bool:
    """The protocol's stopping rule (README: Run length), fixed before any verdict: a finished
    run whose verdict measure fails the plateau test (stats.asymptotic_stationary, the test
    `measure` applies) gets revolutions_step more, up to revolutions_cap. Its deck and scene
    become the longer run's, which continues the finished one (_continue_finished): True.
    False when the run has its plateau or its cap. The decision reads only the run's own
    series, never its dry or wet partner's, nor the verdict."""
    scene = read_json(sim_dir / "scene.json")
    run = scene.get("run", sim_dir.name)
    if derive(cfg, run).cap_rotate_steps <= scene["rotate_steps"]:
        return False                    # a fixed length, or at (or past: a lowered) cap: never shortened
    current = derive(cfg, run, rotate_steps=scene["rotate_steps"])
    if current.digest() != scene["digest"]:
        raise ResultError(f"{sim_dir / 'scene.json'}: not the scene this config gives (deck {scene['digest']}, "
                          f"config {current.digest()}): rerun snakemake")
    key = _raw_of(cfg.analysis.verdict_measure)
    try:
        raw = measurement(cfg, sim_dir)[key]
    except GuardTripped:
        return False                    # measure names the guard; a broken run is not run longer
    if raw["stationary"]:
        return False
    _write_scene(derive(cfg, run, rotate_steps=current.longer_rotate_steps()), run, sim_dir,
                 lengthened={"from_revolutions": scene["revolutions"], "measure": key, "reason": raw["reason"]})
    return True


def stopping_digest(cfg: Config) -> str:
    """What the stopping rule (lengthen) decides by: the cap and step, and the settings of the
    verdict measure's series and plateau test. A change of it reruns `simulate` (Snakefile)."""
    a, p = cfg.analysis, cfg.profile
    return settings_digest(p.revolutions_cap, p.revolutions_step, a.verdict_measure, a.min_window_frames,
                           a.min_window_fraction, a.cell_size_in_large_d, a.min_cell_particles, a.radial_bins,
                           a.sector_bins, a.floor_shuffles, cfg.guards.max_overlap_fraction)


def _simulate_scene(sim_dir: Path, label: str, ranks: int | None) -> None:
    """One run to its scene's length (simulate)."""
    scene = read_json(sim_dir / "scene.json")
    ranks = ranks or scene.get("mpi_ranks", 1)
    engine = engines.get(scene.get("engine", engines.DEFAULT))
    if _finished(sim_dir, scene):
        _repair_finished(sim_dir, scene, engine)
        _discard_checkpoints(sim_dir)
        return
    for stale in (DUMP, "run.json"):
        (sim_dir / stale).unlink(missing_ok=True)
    _continue_finished(sim_dir, scene)
    prog = _progress(sim_dir, scene["digest"], scene.get("lineage"), engine.NAME)
    if _restore_finished(sim_dir, scene, prog):
        return
    expected = expected_steps(scene)
    part = sim_dir / "frames.part"
    kept = dump.keep_complete_frames(part) if part.exists() else 0
    done = kept and dump.steps(part) == expected
    resumed = []
    # newest checkpoint first; a continued run's final.restart (older than its checkpoints) last
    starts = _checkpoints_newest_first(sim_dir) + ([sim_dir / FINAL] if (sim_dir / FINAL).exists() else [])
    for ck in [] if done or not kept or engine.RESUME_DECK is None else starts:
        log_name = engine.resume_log(sum(1 for a in prog['attempts'] if a['deck'] == engine.RESUME_DECK) + 1)
        try:
            _engine(engine, sim_dir, prog, engine.RESUME_DECK, log_name, label, ranks, {"checkpoint": ck.name})
            resumed.append({"checkpoint": ck.name, "frames_kept": kept, "log": log_name})
            done = True
            break
        except EngineError as err:
            if not engine.checkpoint_unreadable(str(err)):
                raise              # the resumed run itself failed (a write error too: keep the state)
            resumed.append({"checkpoint": ck.name, "unreadable": str(err)})
    engine_ok = bool(resumed) and "log" in resumed[-1]
    if not done:                                       # nothing to resume from: start over
        for leftover in (*CHECKPOINTS, FINAL, FINAL_NEW, "frames.part", engines.GUARD_TRACE):
            (sim_dir / leftover).unlink(missing_ok=True)
        _engine(engine, sim_dir, prog, engine.FRESH_DECK, engine.LOG, label, ranks)
        engine_ok = True
    _settle_final(sim_dir, prog, engine_ok, engine)
    try:
        check_frames(dump.steps(part), scene, f"{label}: {part}")
    except ResultError as err:                         # the engine does not check its writes
        free = shutil.disk_usage(sim_dir).free
        raise EngineError(f"{err} ({free / 1e6:.1f} MB free on the disk of {sim_dir}; "
                                 "a full disk cuts frames short)") from None
    # order matters: dump.txt.gz, then run.json, and only then the run state that could rebuild them
    write_with(sim_dir / DUMP, lambda fh: dump.write_compressed(part, fh))     # streamed
    steps = scene["settle_steps"] + scene["rotate_steps"]
    last_log = next((a["log"] for a in reversed(prog["attempts"]) if a.get("outcome") == "ok"), engine.LOG)
    thermo = engine.last_thermo((sim_dir / last_log).read_text()) if (sim_dir / last_log).exists() else {}
    calls = result_calls(prog["attempts"], engine.FRESH_DECK)
    wall = sum(a["wall_s"] for a in calls)
    wall_all = sum(a["wall_s"] for a in prog["attempts"])
    record = {
        "final_thermo": thermo,
        "sim": scene["sim"], "profile": scene["profile"], "engine": f"{engine.NAME} {engine.version()}",
        # what the cost model (granmix/cost.py) is calibrated by
        "contact_style": scene.get("contact_style", "granular"), "wet": bool(scene.get("wet")),
        "cost_style": engine.cost_style(scene.get("contact_style", "granular")),
        "drum_wall": engine.drum_wall(scene), "kernel": engine.kernel(scene),
        "radius_m": list(scene["radius"]),
        "wall_s": wall, "wall_s_all_calls": wall_all, "mpi_ranks": ranks, "steps": steps, "n_particles": scene["n_particles"],
        "us_per_atom_step": wall / (steps * scene["n_particles"]) * 1e6,
        # under 1 when the run shared its cores with other processes, which lengthens wall_s but
        # not what the run costs (granmix/cost.py); None when unknown (cpu_share)
        "cpu_fraction": cpu_share(calls),
        "timestep": scene["timestep"], "timestep_limit": scene["timestep_limit"],
        "timestep_limits": scene["timestep_limits"],
        "revolutions": scene["revolutions"], "rotate_steps": scene["rotate_steps"], "digest": scene["digest"],
        # the in-run overlap guards' largest measure between frames (None: the deck has none)
        "deck_overlap": engine.guard_trace(sim_dir, steps),
        "resumed": resumed, "continued": prog.get("continued", []), "engine_calls": prog["attempts"],
        "provenance": provenance.block(engine, scene)}
    write_json(sim_dir / "run.json", record)
    # what rebuilds both outputs should Snakemake delete them before a rerun: the frames (a
    # second link, no second copy) and the record, then the run state that is no longer needed
    _link_or_copy(sim_dir / DUMP, sim_dir / FINISHED)
    write_json(sim_dir / PROGRESS, prog | {"finished": record})
    _discard_checkpoints(sim_dir)


def _repair_finished(sim_dir: Path, scene: dict, engine) -> None:
    """A run killed after run.json but before its record: the record and the frames' second
    link (what restores or continues it later) are made from the finished outputs."""
    try:
        prog = read_json(sim_dir / PROGRESS)
    except ResultError:
        return
    if prog.get("digest") != scene["digest"] or prog.get("finished"):
        return
    _settle_final(sim_dir, prog, engine_ok=False, engine=engine)
    _link_or_copy(sim_dir / DUMP, sim_dir / FINISHED)
    write_json(sim_dir / PROGRESS, prog | {"finished": read_json(sim_dir / "run.json")})


def _link_or_copy(src: Path, dst: Path) -> None:
    """A second name for the same frames (a hard link: no second copy), or a copy where the
    filesystem has no hard links."""
    dst.unlink(missing_ok=True)
    try:
        os.link(src, dst)
    except OSError:
        _copy(src, dst)


def _copy(src: Path, dst: Path) -> None:
    """A dump copied as write_with writes (old or new file, never half), streamed."""
    with open(src, "rb") as fh:
        write_with(dst, lambda out: shutil.copyfileobj(fh, out, 1 << 20))


def _restore_finished(sim_dir: Path, scene: dict, prog: dict) -> bool:
    """dump.txt.gz and run.json of a finished run of this deck again, from frames.done.gz and the
    progress record, when Snakemake deleted them to rerun the job: no engine call."""
    done = sim_dir / FINISHED
    if not (prog.get("finished") and done.exists()):
        return False
    try:
        check_frames(dump.steps(done), scene, str(done))
    except ResultError:
        return False
    _link_or_copy(done, sim_dir / DUMP)
    write_json(sim_dir / "run.json", prog["finished"] | {"restored": True})
    return True


def measure(cfg: Config, sim_dir, out) -> None:
    """Per-frame IS, surface angle and wall drag; asymptotic IS with its sem."""
    write_json(out, measurement(cfg, sim_dir))


def measurement(cfg: Config, sim_dir) -> dict:
    """What measure writes of a finished run (also the plateau test of lengthen)."""
    sim_dir = Path(sim_dir)
    scene = read_json(sim_dir / "scene.json")
    run = read_json(sim_dir / "run.json")
    if run.get("digest") != scene["digest"]:
        raise ResultError(f"{sim_dir / 'run.json'}: made by deck {run.get('digest')}, the folder's deck is "
                          f"{scene['digest']}: delete run.json and rerun snakemake")
    path = sim_dir / DUMP
    snapshots = dump.index(path)[0]                       # one scan; frames are read one at a time below
    check_frames([s for s, _, _ in dump.latest_per_step(snapshots)], scene, str(path))
    a = cfg.analysis
    R, omega = scene["drum_radius"], scene["omega"]
    shell = 3.0 * max(scene["radius"])
    names = mixing.measure_names(cells=True, floor=True)
    series = {k: [] for k in names}
    cells = {k: [] for k in names}
    cell_size = a.cell_size_in_large_d * 2.0 * max(scene["radius"])
    revs, angles, follow, flowing, ovl = [], [], [], [], overlaps.OverlapStats()
    bound = cfg.guards.max_overlap_fraction
    for k, f in enumerate(_readable_frames(path, snapshots)):
        # the exact overlap guard: every pair of every frame (the deck's guard sees like pairs only)
        pos = np.column_stack([f["x"], f["y"], f["z"]])
        frame_ovl = overlaps.overlaps(pos, f["radius"], scene["slab_depth"], 1.05 * R)
        ovl.add(frame_ovl)
        if frame_ovl.size and frame_ovl.max() > bound:
            raise GuardTripped(
                f"simulation {scene['sim']}: guard max_overlap tripped at step {f.step}: a pair overlaps "
                f"{frame_ovl.max():.1%} of its smaller radius > guards.max_overlap_fraction {bound:g} "
                "(stiffen the particles, lower timestep_fraction, or raise the bound knowingly)")
        revs.append((f.step - scene["settle_steps"]) * scene["timestep"] * omega / (2 * math.pi))
        res = mixing.frame_is(f["x"], f["y"], f["radius"], f["type"], R, a.radial_bins,
                              a.sector_bins, a.min_cell_particles, cell_size=cell_size,
                              n_shuffles=a.floor_shuffles, seed=k)
        for name, (v, n) in res.items():
            series[name].append(v if math.isfinite(v) else None)
            cells[name].append(n)
        angles.append(flow.surface_angle(f["x"], f["y"], f["radius"], R))
        follow.append(flow.wall_following(f["x"], f["y"], f["vx"], f["vy"], R, omega, shell))
        flowing.append(flow.flowing_fraction(f["x"], f["y"], f["vx"], f["vy"], f["radius"], omega))
    out_d = {k: v | {"useful_cells": cells[k]} for k, v in window_statistics(series, a).items()}
    # the flow regime over the verdict measure's averaging window
    t0 = out_d[_raw_of(a.verdict_measure)].get("t0")
    tail = slice(t0 or 0, None)
    out_d |= {
        # where the verdict measure's plateau window starts (None: no plateau found)
        "plateau_revolution": revs[t0] if t0 is not None and t0 < len(revs) else None,
        "sim": scene["sim"], "run": sim_dir.name, "seed": scene["seed"], "profile": scene["profile"],
        "n_particles": scene["n_particles"], "revolutions": scene["revolutions"], "wall_s": run["wall_s"],
        "capillary": scene["capillary"], "final_thermo": run.get("final_thermo", {}),
        "unresolved": scene.get("unresolved", ""),
        "revolution_series": revs, "surface_angle_deg": angles, "wall_following": follow,
        "flowing_fraction": flowing,
        # the bed's regime: frames resting with the drum, and the surface angle's spread
        "flow": flow.regime(angles[tail], flowing[tail]) | {
            "wall_following_mean": float(np.nanmean(follow[tail])) if len(follow) else None},
        "contacts": ovl.summary(),
        "grid": {"radial_bins": a.radial_bins, "sector_bins": a.sector_bins,
                 "min_cell_particles": a.min_cell_particles, "cell_size": cell_size,
                 "cell_size_in_large_d": a.cell_size_in_large_d, "floor_shuffles": a.floor_shuffles,
                 "min_window_frames": a.min_window_frames, "min_window_fraction": a.min_window_fraction},
        # the simulation's provenance, and the analysis': its code and its settings
        "provenance": run.get("provenance", {}) | {
            "analysis_commit": provenance.code_state()["commit"], "analysis_dirty": provenance.code_state()["dirty"],
            "analysis_digest": settings_digest(cfg.analysis, cfg.guards, cfg.fidelity)},
    }
    return out_d


def _readable_frames(path: Path, snapshots=None):
    """dump.frames, with a damaged frame named as a result to delete (one line)."""
    try:
        yield from dump.frames(path, snapshots)
    except (ValueError, IndexError, *dump.GZIP_DAMAGE) as err:
        raise ResultError(f"{path}: unreadable ({err}): delete it and rerun snakemake") from None


def _raw_of(name: str) -> str:
    """IS_cells_corr -> IS_cells: the raw measure whose series sets the window."""
    return name.removesuffix("_corr").removesuffix("_floor")


def window_statistics(series: dict[str, list], a) -> dict[str, dict]:
    """Per measure: the mean over the plateau window and its sem (protocol, README: IS).

    Raw measures: the window starts where the series reached its plateau (Chodera's
    equilibration detection) and must pass the plateau test, else `stationary` is False and
    no verdict is drawn from it. A floor is averaged over its raw measure's window; the
    corrected measure is sqrt(<IS^2 - floor^2>) over that window, with the raw's stationarity."""
    out = {}
    for name, values in series.items():
        if name == _raw_of(name):
            out[name] = stats.asymptotic_stationary(values, a.min_window_frames, a.min_window_fraction)
    for name, values in series.items():
        raw = out[_raw_of(name)]
        if name.endswith("_floor"):
            out[name] = stats.asymptotic(values[raw["t0"] or 0:], 1.0)
        elif name.endswith("_corr"):
            floor = series[_raw_of(name) + "_floor"]
            out[name] = stats.asymptotic_corrected(series[_raw_of(name)], floor, raw["t0"] or 0)
        else:
            continue
        out[name] |= {"t0": raw["t0"], "stationary": raw["stationary"], "reason": raw["reason"]}
    return {k: v | {"series": series[k]} for k, v in out.items()}


def case_is(cfg: Config, case: str, run_is: list, out, unresolved: str = "") -> None:
    """A case's is.json: replicate 1's measurement in full (series, flow, for the report),
    and every replicate's summary under `replicates` (seed order), which the verdict pairs.
    A case below the resolution floor that was not simulated records only why."""
    if not run_is:
        s = derive(cfg, cfg.sim_of[case])
        write_json(out, {"case": case, "sim": cfg.sim_of[case], "profile": cfg.fidelity, "unresolved": unresolved,
                         "n_particles": None, "drum_in_large_d": s.drum_radius / max(s.radius),
                         "replicates": [], "wall_s": 0.0})
        return
    reps = [read_json(f) for f in run_is]
    summary = [replicate_summary(r) for r in reps]
    write_json(out, reps[0] | {"case": case, "shares_simulation_of": cfg.sim_of[case], "replicates": summary,
                               "wall_s_all_replicates": sum(r["wall_s"] for r in reps),
                               "unresolved": unresolved})


def replicate_summary(r: dict) -> dict:
    """What a verdict needs of one run's is.json: its window statistics per measure and its regime."""
    return ({"run": r.get("run", r["sim"]), "seed": r.get("seed"), "n_particles": r["n_particles"],
             "wall_s": r["wall_s"], "revolutions": r.get("revolutions"),
             "plateau_revolution": r.get("plateau_revolution"),
             "flow": flow.regime_of(r["flow"])}
            | {m: {k: r[m].get(k) for k in ("mean", "sem", "stationary", "reason")}
               for m in IS_MEASURES if m in r})


def phase_json(cfg: Config, case: str, out) -> None:
    c = cfg.cases[case]
    if not c.wet:
        write_json(out, {"case": case, "phase": None, "reason": "dry case: no liquid, no phase"})
        return
    cl = phase.classify_case(c)
    write_json(out, {"case": case, "liquid": c.liquid.name, "gamma": c.liquid.surface_tension}
                | cl.as_dict())


# what check.json's verdict rule is; the check rule reruns when it changes (kept verdicts re-judged)
JUDGE_RULE = ("stop 19: a dry bed within verdict_sigma sems of 0 is judged on IS_dry - IS_wet; "
              "stop 20: regimes compared by flow.bed_regime (rest fraction, angle test as a veto)")
# what is.json's measurement is; the measure rules rerun when it changes (kept runs re-measured)
MEASURE_RULE = "stop 20: flow.regime = bed_regime of the rest fraction and the angle test"


def judge(analysis, dry_reps: list[dict], wet_reps: list[dict], phase_predicted: str | None) -> dict:
    """The verdict of one wet/dry pair from its replicate summaries (replicate_summary), paired
    by seed: no verdict off the plateau (not_stationary) or across flow regimes
    (regime_mismatch); otherwise the paired change % and its uncertainty decide. Every
    measure's paired change is kept under all_measures, verdict or not. Shared by `check`
    and the studies (accuracy.build), so both judge by one rule."""
    key = analysis.verdict_measure
    wr, dr = wet_reps, dry_reps
    res = {"replicates": min(len(wr), len(dr))}
    pairs = list(zip(dr, wr))
    moving = [f"{side} replicate {k + 1}: {j[key].get('reason')}"
              for k, pr in enumerate(pairs) for side, j in zip(("dry", "wet"), pr)
              if not j[key].get("stationary", True)]
    regimes = [(_regime(a), _regime(b)) for a, b in pairs]
    mismatch = [k + 1 for k, rg in enumerate(regimes) if verdict.regimes_differ(*rg)]
    missing = [k + 1 for k, (a, b) in enumerate(pairs) if a[key]["mean"] is None or b[key]["mean"] is None]
    # the change is relative to the dry IS: a ratio over noise where the dry bed cannot be told
    # from a mixed one (_unmixed_seeds); there the verdict is taken on the paired difference
    # IS_dry - IS_wet, which has the change's sign wherever both exist (fixed by this
    # statistical rule, before any such pair was judged)
    unmixed = [] if missing else _unmixed_seeds(*_paired_means(pairs, key)[::2], analysis.verdict_sigma)
    if moving:
        res |= {"change_pct": None, "change_sem": None, "verdict": "not_stationary", "reason": "; ".join(moving)}
    elif missing:
        res |= {"change_pct": None, "change_sem": None, "verdict": "inconclusive",
                "reason": f"{key} undefined (too few useful cells) in replicates {missing}"}
    elif mismatch:
        a, b = regimes[mismatch[0] - 1]
        res |= {"change_pct": None, "change_sem": None, "verdict": "regime_mismatch",
                "reason": f"replicates {mismatch}: the dry bed is {a}, the wet one {b}"}
    else:
        means = _paired_means(pairs, key)
        if unmixed:
            pc = stats.paired_difference(*means)
            value, value_sem, what = pc["difference"], pc["difference_sem"], f"|{key} dry - wet|"
        else:
            pc = stats.paired_change(*means)
            value, value_sem, what = pc["change_pct"], pc["change_sem"], "|change %|"
        # the seeds' spread has K - 1 degrees of freedom (Student's t); the verdict must clear
        # both its threshold and the in-run sem's (verdict.decisive_term)
        sem, dof = verdict.decisive_term(pc["replicate_spread"], pc["n_replicates"] - 1, pc["propagated_sem"],
                                         analysis.verdict_sigma)
        decided = verdict.verdict_from_change(value, value_sem, phase_predicted, analysis.verdict_sigma, dof, sem,
                                              what=what)
        res |= decided | {"sem_source": pc["sem_source"], "replicate_spread": pc["replicate_spread"]}
        if unmixed:
            res |= {"change_pct": None, "change_sem": None, "difference": value, "difference_sem": value_sem,
                    "per_seed_difference": pc["per_seed_difference"],
                    "judged_on": f"the difference {key} dry - wet: the dry bed is within "
                                 f"{analysis.verdict_sigma:g} sems of 0 (does not segregate) in replicates {unmixed}"}
            res["threshold_difference"] = res.pop("threshold_pct")
        else:
            res["per_seed_change_pct"] = pc["per_seed_change_pct"]
    res["all_measures"] = {}
    for m in IS_MEASURES:
        try:
            means = _paired_means(pairs, m)
            pd = stats.paired_difference(*means)
        except (KeyError, ValueError, TypeError):
            continue                               # undefined for this measure
        entry = {"difference": pd["difference"], "difference_sem": pd["difference_sem"],
                 # a dry seed within verdict_sigma sems of 0: its change % is a ratio over noise
                 "dry_unmixed": bool(_unmixed_seeds(means[0], means[2], analysis.verdict_sigma))}
        try:
            pc = stats.paired_change(*means)
            entry |= {"change_pct": pc["change_pct"], "change_sem": pc["change_sem"]}
        except ValueError:                         # a dry mean of exactly 0
            entry |= {"change_pct": None, "change_sem": None}
        res["all_measures"][m] = entry
    res["regime"] = {"dry": _regime(dr[0]), "wet": _regime(wr[0]), "per_replicate": [list(rg) for rg in regimes]}
    return res


def _regime(run: dict) -> str:
    """A replicate summary's bed regime (flow.regime_of: a kept record of before stop 20 too)."""
    return flow.regime_of(run["flow"])["regime"]


def _paired_means(pairs, m: str) -> tuple[list, list, list, list]:
    """Measure m's (dry means, wet means, dry sems, wet sems) over the seed-paired replicates."""
    return ([a[m]["mean"] for a, _ in pairs], [b[m]["mean"] for _, b in pairs],
            [a[m]["sem"] for a, _ in pairs], [b[m]["sem"] for _, b in pairs])


def _unmixed_seeds(dry_means, dry_sems, n_sigma: float) -> list[int]:
    """Replicates (from 1) whose dry IS is within n_sigma of its in-run sems of 0: a dry bed that
    cannot be told from a mixed one, over which a relative change is a ratio over noise."""
    return [k + 1 for k, (v, s) in enumerate(zip(dry_means, dry_sems)) if abs(v) <= n_sigma * (s or 0.0)]


def check(cfg: Config, case: str, wet_is, dry_is, phase_file, out) -> None:
    """check.json of a wet case against its dry partner (check_result)."""
    write_json(out, check_result(cfg, case, read_json(wet_is), read_json(dry_is), read_json(phase_file)["phase"]))


def check_result(cfg: Config, case: str, w: dict, d: dict, predicted: str | None) -> dict:
    """The verdict of a wet case (its case is.json w) against its dry partner's (d) and the
    predicted phase (judge), or why it has none (unresolved: below the resolution floor)."""
    key = cfg.analysis.verdict_measure
    res = {"case": case, "dry_partner": cfg.cases[case].dry_partner, "measure": key, "predicted_phase": predicted}
    small = [f"{side}: {j['unresolved']}" for side, j in (("dry", d), ("wet", w)) if j.get("unresolved")]
    if small and not (w.get("replicates") and d.get("replicates")):      # not simulated at all
        return res | {"replicates": 0, "change_pct": None, "change_sem": None,
                      "verdict": "unresolved", "reason": "; ".join(small)}
    wr, dr = w.get("replicates") or [w], d.get("replicates") or [d]
    res |= judge(cfg.analysis, dr, wr, predicted)
    if small:                     # simulated as plumbing below the floor: numbers, no verdict
        res |= {"verdict_if_resolved": res["verdict"], "verdict": "unresolved", "reason": "; ".join(small)}
    return res


def unjudged_change(ck: dict, measure: str) -> tuple[float | None, float | None]:
    """The paired change of a check.json without a verdict (not_stationary, regime_mismatch), to
    be shown beside it and never as one; (None, None) when the case has a verdict's change."""
    if ck.get("change_pct") is not None or ck.get("difference") is not None:
        return None, None
    un = (ck.get("all_measures") or {}).get(measure, {})
    if un.get("dry_unmixed"):                      # a ratio over noise is not a number (judge)
        return None, None
    return un.get("change_pct"), un.get("change_sem")


def unjudged_difference(ck: dict, measure: str) -> tuple[float | None, float | None]:
    """IS dry - wet of a check.json without a verdict whose dry bed does not segregate (where
    unjudged_change gives no %): shown beside it, never as one; (None, None) otherwise."""
    if ck.get("change_pct") is not None or ck.get("difference") is not None:
        return None, None
    un = (ck.get("all_measures") or {}).get(measure, {})
    return (un.get("difference"), un.get("difference_sem")) if un.get("dry_unmixed") else (None, None)


SUMMARY_COLUMNS = ["case", "sim", "wet", "dry_partner", "alpha", "beta", "lambda", "Re1", "Re2",
                   "predicted_phase", "replicates", "IS_mean", "IS_sem", "IS_dry", "IS_dry_sem", "change_pct",
                   "change_sem", "difference", "difference_sem", "threshold", "verdict", "unjudged_change_pct", "unjudged_change_sem",
                   "unjudged_difference", "unjudged_difference_sem", "regime", "surface_angle_deg", "n_particles",
                   "revolutions", "cohesion_scale", "youngs_modulus_Pa", "wall_s", "profile", "unresolved",
                   # per replicate in seed order (';'): each run ends at its own length (lengthen)
                   "revolutions_each", "plateau_revolution_each", "regime_each", "rest_fraction_each", "wall_s_all_replicates"]


def replicate_mean(isj: dict, key: str) -> tuple[float | None, float | None]:
    """A case's IS over its replicates: the mean, with the larger of the between-seed standard
    error and the propagated in-run sem (as the verdict's stats.paired_change)."""
    reps = [r[key] for r in isj.get("replicates") or [isj] if r.get(key, {}).get("mean") is not None]
    if not reps:
        return None, None
    return stats.replicate_mean([r["mean"] for r in reps], [r["sem"] for r in reps])


def _scene_of(cfg: Config, results: Path, case: str, isj: dict) -> dict:
    """The scene the case's runs were made with (their scene.json), or, for a case not
    simulated (or kept without it), the one its profile would give."""
    reps = isj.get("replicates") or []
    scene_json = sim_dir(results, cfg, reps[0]["run"]) / "scene.json" if reps and reps[0].get("run") else None
    if scene_json is not None and scene_json.is_file():
        return read_json(scene_json)
    return derive(cfg, cfg.sim_of[case]).as_dict()


def _fmt_or_dash(value, fmt: str) -> str:
    return "-" if value is None else fmt.format(value)


def remeasure(cfg: Config, results, say=print) -> None:
    """A results tree's finished runs analysed again by this code without simulating, then each
    case's is.json, phase and check and the summary, as the DAG would write them. For runs the
    DAG would simulate again because their deck came from other code (an earlier contact kernel
    shown equivalent at drum level): each is.json's provenance keeps the commit that simulated
    the run beside the one that measured it. A case's runs are those its case is.json was made
    of (a tree run with more replicates than the profile's), else the profile's. Every run is
    measured before anything is written, so a run that is not finished or trips a guard stops
    it in one line with the tree untouched; a run the DAG would lengthen (no plateau, shorter
    than today's cap) is measured as it is and named."""
    results = Path(results)
    scenes = {sim: derive(cfg, sim) for sim in cfg.sims()}
    runs_of = {sim: runs_in_tree(cfg, results, sim) for sim, s in scenes.items() if not not_simulated(cfg, s)}
    measured = {}
    for sim, runs in runs_of.items():
        for run in runs:
            d = sim_dir(results, cfg, run)
            if not ((d / DUMP).is_file() and (d / "run.json").is_file()):
                raise ResultError(f"{d}: not a finished run (no {DUMP} or run.json): simulate it first")
            try:
                measured[run] = measurement(cfg, d)
            except EngineError as err:
                raise ResultError(f"{d}: {err}") from None
            m = measured[run][_raw_of(cfg.analysis.verdict_measure)]
            cap = scenes[sim].cap_rotate_steps          # a profile's cap: the same for every seed
            if not m.get("stationary") and read_json(d / "run.json").get("rotate_steps", cap) < cap:
                say(f"{run}: no plateau at {measured[run]['revolutions']:.1f} revolutions, below the profile's cap: "
                    "the DAG would lengthen it; measured as it is")
    for run, out_d in measured.items():
        write_json(sim_dir(results, cfg, run) / "is.json", out_d)
        say(f"measured {run}")
    for case in cfg.cases:
        sim = cfg.sim_of[case]
        run_is = [sim_dir(results, cfg, run) / "is.json" for run in runs_of.get(sim, [])]
        case_is(cfg, case, run_is, results / case / "is.json", scenes[sim].unresolved)
        phase_json(cfg, case, results / case / "phase.json")
    for case in cfg.wet_cases():
        check(cfg, case, results / case / "is.json", results / cfg.cases[case].dry_partner / "is.json",
              results / case / "phase.json", results / case / "check.json")
    summary(cfg, results, results / "summary.csv")


def runs_in_tree(cfg: Config, results: Path, sim: str) -> list[str]:
    """The runs of a simulation a tree's case is.json was made of, else the profile's replicates."""
    for case in cfg.cases:
        f = results / case / "is.json"
        if cfg.sim_of[case] == sim and f.is_file():
            made_of = [r.get("run") for r in read_json(f).get("replicates") or []]
            if made_of and all(made_of):
                return made_of
    return cfg.replicates(sim)


def summary(cfg: Config, results: Path, out, rejudge: bool = False) -> None:
    """summary.csv: one row per case (summary_row)."""
    write_csv(summary_rows(cfg, results, rejudge), out, SUMMARY_COLUMNS)


def summary_rows(cfg: Config, results: Path, rejudge: bool = False) -> list[dict]:
    """One row per case of a results tree (summary_row)."""
    return [summary_row(cfg, results, case, rejudge) for case in cfg.cases]


def summary_row(cfg: Config, results: Path, case: str, rejudge: bool = False) -> dict:
    """A case's row: classifier numbers, IS dry and wet, change, verdict, regime, cost (cfg: the
    profile the tree was made with); ResultError when the tree lacks one of its files. rejudge:
    the verdict judged again by this code from the kept case is.json (check_result, in memory:
    the tree's check.json stays the record of the code that wrote it)."""
    key = cfg.analysis.verdict_measure
    c = cfg.cases[case]
    isj = read_json(results / case / "is.json")
    is_mean, is_sem = replicate_mean(isj, key)
    flow_d = isj.get("flow") or {}
    scn = _scene_of(cfg, results, case, isj)
    row = {"case": case, "sim": cfg.sim_of[case], "wet": c.wet, "dry_partner": c.dry_partner or "",
           "IS_mean": is_mean, "IS_sem": is_sem, "replicates": len(isj.get("replicates") or []),
           "regime": flow.regime_of(flow_d)["regime"] if flow_d else None,
           "surface_angle_deg": flow_d.get("angle_mean_deg"),
           "n_particles": isj.get("n_particles"), "revolutions": isj.get("revolutions"),
           "wall_s": isj.get("wall_s"), "profile": isj["profile"], "unresolved": isj.get("unresolved", ""),
           # surface tension x this (1: the paper's material; a scaling rule makes it smaller)
           "cohesion_scale": scn["cohesion_scale"] if c.wet else None,
           # the particles' E: youngs_modulus_rule bed_load raises it for large-on-small beds
           "youngs_modulus_Pa": scn["youngs_modulus"],
           "wall_s_all_replicates": isj.get("wall_s_all_replicates")}
    reps = isj.get("replicates") or []
    row |= {"revolutions_each": ";".join(_fmt_or_dash(r.get("revolutions"), "{:.2f}") for r in reps),
            "plateau_revolution_each": ";".join(_fmt_or_dash(r.get("plateau_revolution"), "{:.2f}") for r in reps),
            "regime_each": ";".join(_regime(r) for r in reps),
            "rest_fraction_each": ";".join(flow.rest_label(r["flow"].get("rest_fraction")) for r in reps)}
    if c.wet:
        ph = (read_json(results / case / "phase.json") if (results / case / "phase.json").is_file() or not rejudge
              else phase.classify_case(c).as_dict())
        dry = read_json(results / c.dry_partner / "is.json")
        ck = (check_result(cfg, case, isj, dry, ph["phase"]) if rejudge
              else read_json(results / case / "check.json"))
        row |= {k: ph[k] for k in ("alpha", "beta", "lambda", "Re1", "Re2")}
        is_dry, is_dry_sem = replicate_mean(dry, key)
        row |= {"predicted_phase": ph["phase"], "IS_dry": is_dry, "IS_dry_sem": is_dry_sem,
                "change_pct": ck["change_pct"], "change_sem": ck["change_sem"], "verdict": ck["verdict"],
                # judged on IS_dry - IS_wet where the dry bed does not segregate (judge)
                "difference": ck.get("difference"), "difference_sem": ck.get("difference_sem"),
                # what |change %| or |IS dry - wet| had to exceed (verdict.verdict_from_change)
                "threshold": ck.get("threshold_pct", ck.get("threshold_difference"))}
        un_pct, un_sem = unjudged_change(ck, key)
        un_d, un_d_sem = unjudged_difference(ck, key)
        row |= {"unjudged_change_pct": un_pct, "unjudged_change_sem": un_sem,
                "unjudged_difference": un_d, "unjudged_difference_sem": un_d_sem}
    return row
