"""The steps the Snakefile calls, one function per rule; all file I/O of the workflow."""
from __future__ import annotations

import csv
import json
import math
import os
from pathlib import Path

import numpy as np

from . import compare, contacts, deck, dump, flow, mixing, phase, stats
from .config import Config
from .engine import lammps
from .scene import derive


def write_json(path, obj) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(json.dumps(obj, indent=1, default=float) + "\n")
    os.replace(tmp, path)


def write_csv(rows: list[dict], path, columns: list[str] | None = None) -> None:
    """Rows as CSV, floats to 6 significant digits, missing cells empty."""
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as fh:
        wr = csv.DictWriter(fh, columns or list(rows[0]), restval="")
        wr.writeheader()
        for r in rows:
            wr.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})


def read_json(path) -> dict:
    return json.loads(Path(path).read_text())


def prepare(cfg: Config, sim: str, outdir) -> None:
    """Deck, initial data, tables and scene.json for one simulation."""
    s = derive(cfg, sim)
    counts = deck.write(s, outdir)
    write_json(Path(outdir) / "scene.json", s.as_dict() | counts | {"digest": s.digest()})


CHECKPOINTS = ("checkpoint.a", "checkpoint.b")


def _checkpoints_newest_first(sim_dir: Path) -> list[Path]:
    found = [sim_dir / c for c in CHECKPOINTS if (sim_dir / c).exists()]
    return sorted(found, key=lambda p: p.stat().st_mtime, reverse=True)


def simulate(sim_dir, label: str) -> None:
    """Run the engine; dump.txt and run.json appear only after a complete, successful run.

    A run that was killed left its frames in frames.part and checkpoints behind: the
    next call resumes from the newest readable checkpoint instead of starting over.
    """
    sim_dir = Path(sim_dir)
    scene = read_json(sim_dir / "scene.json")
    for stale in ("dump.txt", "run.json"):
        (sim_dir / stale).unlink(missing_ok=True)
    wall, resumed = None, []
    ranks = scene.get("mpi_ranks", 1)
    points = _checkpoints_newest_first(sim_dir) if (sim_dir / "frames.part").exists() else []
    kept = dump.keep_complete_frames(sim_dir / "frames.part") if points else 0
    for ck in points if kept else []:
        log_name = f"log.resume{len(resumed) + 1}.lammps"
        try:
            wall = lammps.run(sim_dir / "resume.lammps", sim_dir, log_name=log_name, label=label,
                              ranks=ranks, variables={"checkpoint": ck.name})
            resumed.append({"checkpoint": ck.name, "frames_kept": kept, "log": log_name})
            break
        except lammps.EngineError as err:
            if "read_restart" not in str(err) and "restart file" not in str(err).lower():
                raise                                  # the resumed run itself failed
            resumed.append({"checkpoint": ck.name, "unreadable": str(err)})
    if wall is None:                                   # nothing to resume from: start over
        for leftover in (*CHECKPOINTS, "frames.part"):
            (sim_dir / leftover).unlink(missing_ok=True)
        wall = lammps.run(sim_dir / "in.lammps", sim_dir, label=label, ranks=ranks)
    blocks = dump.blocks_by_step((sim_dir / "frames.part").read_text())
    expected = list(range(scene["settle_steps"], scene["settle_steps"] + scene["rotate_steps"] + 1,
                          scene["dump_every"]))
    if list(blocks) != expected:
        raise lammps.EngineError(f"{label}: dump has {len(blocks)} distinct frames, expected "
                                 f"{len(expected)} (steps {expected[0]}..{expected[-1]})")
    # the frames, one per step, become dump.txt in one rename
    tmp = sim_dir / "dump.txt.tmp"
    tmp.write_text(dump.join_blocks(blocks.values()))
    os.replace(tmp, sim_dir / "dump.txt")
    for leftover in (*CHECKPOINTS, "frames.part"):
        (sim_dir / leftover).unlink(missing_ok=True)
    steps = scene["settle_steps"] + scene["rotate_steps"]
    log_file = sim_dir / (resumed[-1]["log"] if resumed and "log" in resumed[-1] else "log.lammps")
    thermo = lammps.last_thermo(log_file.read_text())
    write_json(sim_dir / "run.json", {
        "final_thermo": thermo,
        "sim": scene["sim"], "profile": scene["profile"], "engine": f"lammps {lammps.version()}",
        "wall_s": wall, "mpi_ranks": ranks, "steps": steps, "n_particles": scene["n_particles"],
        "us_per_atom_step": wall / (steps * scene["n_particles"]) * 1e6,
        "timestep": scene["timestep"], "timestep_limit": scene["timestep_limit"],
        "timestep_limits": scene["timestep_limits"],
        "revolutions": scene["revolutions"], "digest": scene["digest"],
        "resumed": resumed})


def measure(cfg: Config, sim_dir, out) -> None:
    """Per-frame IS, surface angle and wall drag; asymptotic IS with its sem."""
    sim_dir = Path(sim_dir)
    scene = read_json(sim_dir / "scene.json")
    run = read_json(sim_dir / "run.json")
    frames = dump.read(sim_dir / "dump.txt")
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
