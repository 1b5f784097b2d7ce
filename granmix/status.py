"""What each case of the workflow is doing: done, running (with progress), waiting or failed."""
from __future__ import annotations

import json
import time
from pathlib import Path

from .config import Config
from .engine.lammps import error_from_log, last_thermo

RUNNING_WITHIN_S = 120      # a log written this recently belongs to a live engine


def sim_state(sim_dir: Path, now: float) -> dict:
    log = sim_dir / "log.lammps"
    if (sim_dir / "run.json").exists():
        run = json.loads((sim_dir / "run.json").read_text())
        return {"state": "simulated", "detail": f"{run['wall_s']:.0f} s, {run['n_particles']} particles"}
    if not log.exists():
        return {"state": "waiting", "detail": ""}
    text = log.read_text(errors="replace")
    err = error_from_log(text)
    if err:
        return {"state": "failed", "detail": err}
    if now - log.stat().st_mtime > RUNNING_WITHIN_S:
        return {"state": "stopped", "detail": "log not written for a while: killed or interrupted"}
    row = last_thermo(text)
    total = None
    if (sim_dir / "scene.json").exists():
        total = json.loads((sim_dir / "scene.json").read_text())["revolutions"]
    rev, left = row.get("v_rev", 0.0), row.get("CPULeft")
    settling = rev == 0.0
    detail = "settling" if settling else f"{rev:.2f} of {total:.3g} revolutions" if total else f"{rev:.2f} rev"
    if left is not None and not settling:
        detail += f", ETA {left / 60:.1f} min"
    return {"state": "running", "detail": detail}


def table(cfg: Config, results: Path = Path("results")) -> list[dict]:
    now = time.time()
    rows = []
    for case in cfg.cases:
        sim = cfg.sim_of[case]
        if (results / case / "is.json").exists():
            isj = json.loads((results / case / "is.json").read_text())
            m = isj[cfg.analysis.verdict_measure]
            detail = f"{cfg.analysis.verdict_measure} {m['mean']:.3f} +- {m['sem'] or float('nan'):.3f}"
            ck = results / case / "check.json"
            if ck.exists():
                detail += f", {json.loads(ck.read_text())['verdict']}"
            rows.append({"case": case, "sim": sim, "state": "done", "detail": detail})
        else:
            rows.append({"case": case, "sim": sim} | sim_state(results / "sims" / sim, now))
    return rows


def render(rows: list[dict]) -> str:
    lines = [f"{'case':<6}{'sim':<6}{'state':<11}detail"]
    lines += [f"{r['case']:<6}{r['sim']:<6}{r['state']:<11}{r['detail']}" for r in rows]
    return "\n".join(lines)
