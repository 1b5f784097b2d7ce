"""The steps the Snakefile calls, one function per rule; all file I/O of the workflow."""
from __future__ import annotations

import csv
import hashlib
import json
import math
import os
import shutil
import time
from dataclasses import asdict, is_dataclass
from pathlib import Path

import numpy as np

from . import compare, contacts, deck, dump, flow, mixing, phase, stats
from .config import Config
from .engine import lammps
from .scene import derive


class ResultError(RuntimeError):
    """A file of results/ that cannot be used, named with what to do about it (one line)."""


def _fsync_dir(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def write_text(path, text: str) -> None:
    """Write new, fsync, rename: at every instant the old file or the complete new one exists."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    try:
        with open(tmp, "w") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    _fsync_dir(path.parent)


def write_json(path, obj) -> None:
    write_text(path, json.dumps(obj, indent=1, default=float) + "\n")


def write_csv(rows: list[dict], path, columns: list[str] | None = None) -> None:
    """Rows as CSV, floats to 6 significant digits, missing cells empty."""
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as fh:
        wr = csv.DictWriter(fh, columns or list(rows[0]), restval="")
        wr.writeheader()
        for r in rows:
            wr.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})


def read_json(path) -> dict:
    """A JSON result, or one line naming the file that is unreadable and what to do."""
    path = Path(path)
    try:
        obj = json.loads(path.read_text())
    except FileNotFoundError:
        raise ResultError(f"{path}: missing (rerun snakemake to make it)") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise ResultError(f"{path}: not valid JSON ({e}); it is damaged: delete it and rerun snakemake "
                          "to make it again") from None
    if not isinstance(obj, dict):
        raise ResultError(f"{path}: holds {type(obj).__name__}, not an object; delete it and rerun snakemake")
    return obj


def sims_root(results, profile: str) -> Path:
    """Simulation folders of one profile: results/sims/{profile}/{sim}. Profiles never share one."""
    return Path(results) / "sims" / profile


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
    checkpoint and partial frame of the old one worthless: they go first."""
    s = derive(cfg, sim)
    discard_run_state(outdir)
    counts = deck.write(s, outdir)
    write_json(Path(outdir) / "scene.json", s.as_dict() | counts | {"digest": s.digest()})


CHECKPOINTS = ("checkpoint.a", "checkpoint.b")
PROGRESS = "progress.json"       # the digest the run state belongs to, and every engine call so far


def discard_run_state(sim_dir) -> None:
    """Checkpoints, partial frames, resume logs and the progress record of a run."""
    sim_dir = Path(sim_dir)
    for name in (*CHECKPOINTS, "frames.part", "frames.tmp"):
        (sim_dir / name).unlink(missing_ok=True)
    for log in sim_dir.glob("log.resume*.lammps"):
        log.unlink()
    (sim_dir / PROGRESS).unlink(missing_ok=True)        # last: it vouches for the rest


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
    """dump.txt and run.json of this very deck exist and are complete: a finished run."""
    try:
        run = read_json(sim_dir / "run.json")
        if run.get("digest") != scene["digest"] or "failed" in run:
            return False
        check_frames(list(dump.blocks_by_step((sim_dir / "dump.txt").read_text())), scene, "dump.txt")
    except (ResultError, OSError, ValueError):
        return False
    return True


def _progress(sim_dir: Path, digest: str) -> dict:
    """The record of engine calls for this digest. Run state without one, or of another deck
    (the config changed after a kill), is discarded: it would mix two physics in one result."""
    try:
        prog = read_json(sim_dir / PROGRESS)
    except ResultError:
        prog = {}
    if prog.get("digest") != digest:
        discard_run_state(sim_dir)
        prog = {"digest": digest, "attempts": []}
    for a in prog["attempts"]:               # a call the kill interrupted: up to its last log write
        if a.get("wall_s") is None:
            log = sim_dir / a["log"]
            a["wall_s"] = max(0.0, log.stat().st_mtime - a["started"]) if log.exists() else 0.0
            a["outcome"] = "killed"
    return prog


def _engine(sim_dir: Path, prog: dict, deck_name: str, log_name: str, label: str, ranks: int,
            variables: dict | None = None) -> float:
    """One engine call, recorded in progress.json before it starts and after it ends."""
    attempt = {"deck": deck_name, "log": log_name, "ranks": ranks, "started": time.time(),
               "wall_s": None} | ({"checkpoint": variables["checkpoint"]} if variables else {})
    prog["attempts"].append(attempt)
    write_json(sim_dir / PROGRESS, prog)
    t0 = time.perf_counter()
    try:
        wall = lammps.run(sim_dir / deck_name, sim_dir, log_name=log_name, label=label, ranks=ranks,
                          variables=variables)
        attempt |= {"wall_s": wall, "outcome": "ok"}
        return wall
    except lammps.EngineError as err:
        attempt |= {"wall_s": time.perf_counter() - t0, "outcome": "failed", "error": str(err)}
        raise
    finally:
        write_json(sim_dir / PROGRESS, prog)


def simulate(sim_dir, label: str, ranks: int | None = None) -> None:
    """Run the engine; dump.txt and run.json appear only after a complete, successful run.

    A killed run left its frames in frames.part, checkpoints and progress.json behind: the
    next call resumes from the newest readable checkpoint of the same deck digest (or only
    collects the frames when they are all there). A finished run is never redone or lost.
    ranks: MPI ranks to run on (the cores Snakemake granted); default the scene's.
    """
    sim_dir = Path(sim_dir)
    scene = read_json(sim_dir / "scene.json")
    ranks = ranks or scene.get("mpi_ranks", 1)
    if _finished(sim_dir, scene):
        discard_run_state(sim_dir)
        return
    for stale in ("dump.txt", "run.json"):
        (sim_dir / stale).unlink(missing_ok=True)
    prog = _progress(sim_dir, scene["digest"])
    expected = expected_steps(scene)
    part = sim_dir / "frames.part"
    kept = dump.keep_complete_frames(part) if part.exists() else 0
    done = kept and list(dump.blocks_by_step(part.read_text())) == expected
    resumed = []
    for ck in [] if done or not kept else _checkpoints_newest_first(sim_dir):
        log_name = f"log.resume{sum(1 for a in prog['attempts'] if a['deck'] == 'resume.lammps') + 1}.lammps"
        try:
            _engine(sim_dir, prog, "resume.lammps", log_name, label, ranks, {"checkpoint": ck.name})
            resumed.append({"checkpoint": ck.name, "frames_kept": kept, "log": log_name})
            done = True
            break
        except lammps.EngineError as err:
            if "read_restart" not in str(err) and "restart file" not in str(err).lower():
                raise                                  # the resumed run itself failed
            resumed.append({"checkpoint": ck.name, "unreadable": str(err)})
    if not done:                                       # nothing to resume from: start over
        for leftover in (*CHECKPOINTS, "frames.part"):
            (sim_dir / leftover).unlink(missing_ok=True)
        _engine(sim_dir, prog, "in.lammps", "log.lammps", label, ranks)
    blocks = dump.blocks_by_step(part.read_text())
    try:
        check_frames(list(blocks), scene, f"{label}: {part}")
    except ResultError as err:                         # the engine does not check its writes
        free = shutil.disk_usage(sim_dir).free
        raise lammps.EngineError(f"{err} ({free / 1e6:.1f} MB free on the disk of {sim_dir}; "
                                 "a full disk cuts frames short)") from None
    # order matters: dump.txt, then run.json, and only then the run state that could rebuild them
    write_text(sim_dir / "dump.txt", dump.join_blocks(blocks.values()))
    steps = scene["settle_steps"] + scene["rotate_steps"]
    last_log = next((a["log"] for a in reversed(prog["attempts"]) if a.get("outcome") == "ok"), "log.lammps")
    thermo = lammps.last_thermo((sim_dir / last_log).read_text()) if (sim_dir / last_log).exists() else {}
    wall = sum(a["wall_s"] for a in prog["attempts"])
    write_json(sim_dir / "run.json", {
        "final_thermo": thermo,
        "sim": scene["sim"], "profile": scene["profile"], "engine": f"lammps {lammps.version()}",
        "wall_s": wall, "mpi_ranks": ranks, "steps": steps, "n_particles": scene["n_particles"],
        "us_per_atom_step": wall / (steps * scene["n_particles"]) * 1e6,
        "timestep": scene["timestep"], "timestep_limit": scene["timestep_limit"],
        "timestep_limits": scene["timestep_limits"],
        "revolutions": scene["revolutions"], "digest": scene["digest"],
        "resumed": resumed, "engine_calls": prog["attempts"]})
    discard_run_state(sim_dir)


def measure(cfg: Config, sim_dir, out) -> None:
    """Per-frame IS, surface angle and wall drag; asymptotic IS with its sem."""
    sim_dir = Path(sim_dir)
    scene = read_json(sim_dir / "scene.json")
    run = read_json(sim_dir / "run.json")
    if run.get("digest") != scene["digest"]:
        raise ResultError(f"{sim_dir / 'run.json'}: made by deck {run.get('digest')}, the folder's deck is "
                          f"{scene['digest']}: delete run.json and rerun snakemake")
    path = sim_dir / "dump.txt"
    try:
        frames = dump.read(path)
    except (ValueError, IndexError) as err:
        raise ResultError(f"{path}: unreadable ({err}): delete it and rerun snakemake") from None
    check_frames([f.step for f in frames], scene, str(path))
    a = cfg.analysis
    R, omega = scene["drum_radius"], scene["omega"]
    shell = 3.0 * max(scene["radius"])
    series = {k: [] for k in ("IS_radial", "IS_sector", "IS_polar")}
    cells = {k: [] for k in series}
    revs, angles, follow, ovl = [], [], [], []
    bound = cfg.guards.max_overlap_fraction
    for k, f in enumerate(frames):
        # the exact overlap guard: every pair of every frame (the deck's guard sees like pairs only)
        pos = np.column_stack([f["x"], f["y"], f["z"]])
        ovl.append(contacts.overlaps(pos, f["radius"], scene["slab_depth"], 1.05 * R))
        if ovl[-1].size and ovl[-1].max() > bound:
            raise lammps.GuardTripped(
                f"simulation {scene['sim']}: guard max_overlap tripped at step {f.step}: a pair overlaps "
                f"{ovl[-1].max():.1%} of its smaller radius > guards.max_overlap_fraction {bound:g} "
                "(stiffen the particles, lower timestep_fraction, or raise the bound knowingly)")
        revs.append((f.step - scene["settle_steps"]) * scene["timestep"] * omega / (2 * math.pi))
        res = mixing.frame_is(f["x"], f["y"], f["radius"], f["type"], R, a.radial_bins,
                              a.sector_bins, a.min_cell_particles)
        for k, (v, n) in res.items():
            series[k].append(v if math.isfinite(v) else None)
            cells[k].append(n)
        angles.append(flow.surface_angle(f["x"], f["y"], f["radius"], R))
        follow.append(flow.wall_following(f["x"], f["y"], f["vx"], f["vy"], R, omega, shell))
    tail = slice(len(frames) - max(1, int(round(a.average_last_fraction * len(frames)))), None)
    out_d = {k: stats.asymptotic(v, a.average_last_fraction) | {"series": v, "useful_cells": cells[k]}
             for k, v in series.items()}
    out_d |= {
        "sim": scene["sim"], "profile": scene["profile"], "n_particles": scene["n_particles"],
        "revolutions": scene["revolutions"], "wall_s": run["wall_s"],
        "capillary": scene["capillary"], "final_thermo": run.get("final_thermo", {}),
        "revolution_series": revs, "surface_angle_deg": angles, "wall_following": follow,
        "flow": flow.regime(angles[tail]) | {
            "wall_following_mean": float(np.nanmean(follow[tail])) if len(follow) else None},
        "contacts": contacts.overlap_summary(ovl),
        "grid": {"radial_bins": a.radial_bins, "sector_bins": a.sector_bins,
                 "min_cell_particles": a.min_cell_particles,
                 "average_last_fraction": a.average_last_fraction},
    }
    write_json(out, out_d)


def case_is(cfg: Config, case: str, sim_is, out) -> None:
    write_json(out, read_json(sim_is) | {"case": case, "shares_simulation_of": cfg.sim_of[case]})


def phase_json(cfg: Config, case: str, out) -> None:
    c = cfg.cases[case]
    if not c.wet:
        write_json(out, {"case": case, "phase": None, "reason": "dry case: no liquid, no phase"})
        return
    cl = phase.classify_case(c)
    write_json(out, {"case": case, "liquid": c.liquid.name, "gamma": c.liquid.surface_tension}
                | cl.as_dict())


def check(cfg: Config, case: str, wet_is, dry_is, phase_file, out) -> None:
    key = cfg.analysis.verdict_measure
    w, d, ph = read_json(wet_is), read_json(dry_is), read_json(phase_file)
    res = {"case": case, "dry_partner": cfg.cases[case].dry_partner, "measure": key}
    if w[key]["mean"] is None or d[key]["mean"] is None or d[key]["mean"] == 0:
        res |= {"change_pct": None, "change_sem": None, "predicted_phase": ph["phase"],
                "verdict": "inconclusive", "reason": f"{key} undefined (too few useful cells)"}
    else:
        res |= compare.verdict(d[key]["mean"], d[key]["sem"], w[key]["mean"], w[key]["sem"],
                               ph["phase"], cfg.analysis.verdict_sigma)
    res["all_measures"] = {
        k: dict(zip(("change_pct", "change_sem"),
                    compare.change_pct(d[k]["mean"], d[k]["sem"], w[k]["mean"], w[k]["sem"])))
        for k in ("IS_radial", "IS_sector", "IS_polar")
        if d[k]["mean"] and w[k]["mean"] is not None}
    res["regime"] = {"dry": d["flow"]["regime"], "wet": w["flow"]["regime"]}
    write_json(out, res)


SUMMARY_COLUMNS = ["case", "sim", "wet", "dry_partner", "alpha", "beta", "lambda", "Re1", "Re2",
                   "predicted_phase", "IS_mean", "IS_sem", "IS_dry", "IS_dry_sem", "change_pct",
                   "change_sem", "verdict", "regime", "surface_angle_deg", "n_particles",
                   "revolutions", "wall_s", "profile"]


def summary(cfg: Config, results: Path, out) -> None:
    key = cfg.analysis.verdict_measure
    rows = []
    for case, c in cfg.cases.items():
        isj = read_json(results / case / "is.json")
        ph = read_json(results / case / "phase.json")
        row = {"case": case, "sim": cfg.sim_of[case], "wet": c.wet, "dry_partner": c.dry_partner or "",
               "IS_mean": isj[key]["mean"], "IS_sem": isj[key]["sem"], "regime": isj["flow"]["regime"],
               "surface_angle_deg": isj["flow"]["angle_mean_deg"], "n_particles": isj["n_particles"],
               "revolutions": isj["revolutions"], "wall_s": isj["wall_s"], "profile": isj["profile"]}
        if c.wet:
            ck = read_json(results / case / "check.json")
            dry = read_json(results / c.dry_partner / "is.json")
            row |= {k: ph[k] for k in ("alpha", "beta", "lambda", "Re1", "Re2")}
            row |= {"predicted_phase": ph["phase"], "IS_dry": dry[key]["mean"], "IS_dry_sem": dry[key]["sem"],
                    "change_pct": ck["change_pct"], "change_sem": ck["change_sem"], "verdict": ck["verdict"]}
        rows.append(row)
    write_csv(rows, out, SUMMARY_COLUMNS)
