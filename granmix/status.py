"""What each case of the workflow is doing: done, running (with progress), waiting, stopped or failed.

Reads only results/ of the configured profile (results/sims/{profile}/{engine}/...) and never crashes on
a damaged file: it names the file instead.
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

from . import cost, engines
from .config import Config, ConfigError
from .pipeline import sim_dir
from .scene import derive, not_simulated
from .records import ResultError, read_json

RUNNING_WITHIN_S = 120      # a log written this recently belongs to a live engine (at least)


def quiet_limit(scene: dict) -> float:
    """Seconds without a log line after which a run counts as stopped: RUNNING_WITHIN_S, or three
    of its expected intervals between thermo lines (thermo_every steps of N atoms at the cost
    model's speed, over its ranks) when those are longer, as for a large cluster scene."""
    try:
        style = cost.style_of(scene.get("engine", engines.DEFAULT), scene.get("contact_style", "granular"))
        interval = cost.atom_step_seconds(scene["n_particles"], scene["thermo_every"], style, bool(scene.get("wet")),
                                          scene.get("radius")) / max(1, scene.get("mpi_ranks", 1))
        return max(RUNNING_WITHIN_S, 3 * interval)
    except (KeyError, ValueError, TypeError):
        return RUNNING_WITHIN_S


def newest_log(sim_dir: Path, engine) -> Path | None:
    """The engine log being written: a resumed run writes its own log, not the fresh run's."""
    logs = [p for p in sim_dir.glob(engine.LOGS) if p.is_file()]
    return max(logs, key=lambda p: p.stat().st_mtime) if logs else None


def sim_state(sim_dir: Path, now: float, engine) -> dict:
    if (sim_dir / "run.json").exists():
        try:
            run = read_json(sim_dir / "run.json")
        except ResultError as err:
            return {"state": "damaged", "detail": str(err)}
        if "failed" in run:
            return {"state": "failed", "detail": run["failed"]}
        return {"state": "simulated", "detail": f"{run['wall_s']:.0f} s, {run['n_particles']} particles"}
    log = newest_log(sim_dir, engine)
    if log is None:
        return {"state": "waiting", "detail": ""}
    text = log.read_text(errors="replace")
    err = engine.error_from_log(text)
    if err:
        return {"state": "failed", "detail": f"{log.name}: {err}"}
    try:
        scene = read_json(sim_dir / "scene.json")
    except ResultError:
        scene = {}
    if now - log.stat().st_mtime > quiet_limit(scene):
        return {"state": "stopped", "detail": f"{log.name} not written for a while: killed or interrupted; "
                "`make all` (or snakemake --unlock, then snakemake -j2 all) "
                + ("resumes it" if engine.RESUME_DECK else f"runs it again from the start ({engine.NAME} runs are not resumed)")}
    row = engine.last_thermo(text)
    total = scene.get("revolutions")
    rev, left = row.get("v_rev", 0.0), row.get("CPULeft")
    settling = rev == 0.0
    detail = "settling" if settling else f"{rev:.2f} of {total:.3g} revolutions" if total else f"{rev:.2f} rev"
    if left is not None and not settling:
        detail += f", ETA {left / 60:.1f} min"
    if log.name != engine.LOG:
        detail += f" (resumed, {log.name})"
    last = scene.get("settle_steps", 0) + scene.get("rotate_steps", sys.maxsize)   # this run's steps only
    trace = engine.guard_trace(sim_dir, last)
    if trace and "max_overlap_fraction" in scene:   # how close the run has come to its overlap guard
        worst = max(v["max"] for k, v in trace.items() if k.startswith("overlap_type"))
        detail += f", overlap guard at most {worst:.3g} of {scene['max_overlap_fraction']:g} so far"
    if scene.get("lengthened"):              # pipeline.lengthen: why this run is longer than the profile's
        detail += f", lengthened from {scene['lengthened']['from_revolutions']:.3g}: no plateau there"
    return {"state": "running", "detail": detail}


def _case_done(cfg: Config, results: Path, case: str) -> dict | None:
    """The case's results, if they are this profile's; None when not (yet) made for it."""
    path = results / case / "is.json"
    if not path.exists():
        return None
    try:
        isj = read_json(path)
    except ResultError as err:
        return {"state": "damaged", "detail": str(err)}
    if isj.get("profile") != cfg.fidelity:
        return None                                        # another profile's view: not done here
    if isj.get("unresolved") and not isj.get("replicates"):
        return {"state": "unresolved", "detail": f"not simulated: {isj['unresolved']}"}
    key = cfg.analysis.verdict_measure
    m = isj.get(key) or {}
    mean, sem = m.get("mean"), m.get("sem")
    detail = f"{key} " + ("undefined" if mean is None else f"{mean:.3f} +- {sem if sem is not None else float('nan'):.3f}")
    ck = results / case / "check.json"
    if ck.exists():
        try:
            detail += f", {read_json(ck).get('verdict')}"
        except ResultError as err:
            return {"state": "damaged", "detail": str(err)}
    return {"state": "done", "detail": detail}


def _never_built(cfg: Config, sim: str) -> dict | None:
    """A case this profile never simulates (unresolved, beyond what it affords): not `waiting`,
    before its case files say so too."""
    try:
        s = derive(cfg, sim)
    except ConfigError as err:           # refused before any simulation: the line says why
        return {"state": "refused", "detail": str(err)}
    if not not_simulated(cfg, s):
        return None
    return {"state": "unresolved", "detail": f"not simulated under profile {cfg.fidelity}: {s.unresolved}; "
            "`granmix estimate` says what resolving it costs (README: Profiles)"}


def table(cfg: Config, results: Path = Path("results")) -> list[dict]:
    now = time.time()
    rows = []
    for case in cfg.cases:
        sim = cfg.sim_of[case]
        done = _case_done(cfg, results, case) or _never_built(cfg, sim)
        if done:
            rows.append({"case": case, "sim": sim} | done)
            continue
        for run in cfg.replicates(sim):          # a case waits on every seed's run: each gets its row
            rows.append({"case": case, "sim": run}
                        | sim_state(sim_dir(results, cfg, run), now, engines.get(cfg.engine_of(run))))
    return rows


def nothing_found(cfg: Config, results: Path) -> str | None:
    """One line when the tree holds nothing of this profile: a wrong --results or --fidelity
    otherwise reads as every case `waiting`."""
    if any(r.exists() for r in (results / "sims" / cfg.fidelity).glob("*")):
        return None
    others = sorted(p.name for p in (results / "sims").glob("*") if p.is_dir()) if (results / "sims").is_dir() else []
    where = f"{results} holds no run of profile {cfg.fidelity}"
    if not results.is_dir():
        return f"{where}: there is no {results} (nothing has run here yet, or another --results)"
    return where + (f"; it holds runs of {', '.join(others)} (--fidelity {others[0]})" if others else
                    ": nothing has run under it yet")


def render(rows: list[dict], profile: str | None = None) -> str:
    lines = [f"profile {profile}"] if profile else []
    lines += [f"{'case':<6}{'run':<7}{'state':<11}detail"]
    lines += [f"{r['case']:<6}{r['sim']:<7}{r['state']:<11}{r['detail']}" for r in rows]
    return "\n".join(lines)
