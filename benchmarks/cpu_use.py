"""Did a kept run have its core? The CPU share of its engine calls, read from their logs.

Kept runs (docs/results/<tree>/sims/...) keep run.json, not the engine's logs; runs made before
run.json recorded `cpu_fraction` (granmix/pipeline.py) say nothing of the load they ran under.
Their logs survive in the run folder they were made in (a worktree's results/sims/...): this
reads, for every kept run, the logs of the engine calls its run.json counts (from the last fresh
start on, as wall_s does) and writes <tree>/cpu_use.csv: per run the loops' wall and CPU
core-seconds as LAMMPS reports them (engines.loop_cpu) and their ratio. A call without its log
(or a killed one, whose loop never ended) is left out and counted. benchmarks/estimate_calibration.py
reads the file. No simulation is run.

    .venv/bin/python benchmarks/cpu_use.py --tree docs/results/long_bond_k4 --runs .runs/s24/results

--runs is the folder the tree is a copy of (a run kept at <tree>/X/run.json was made in <runs>/X).
"""
from __future__ import annotations

import argparse
import csv
import json
from pathlib import Path

from granmix import engines

FIELDS = ["run", "calls", "calls_read", "loop_core_s", "loop_cpu_core_s", "cpu_fraction"]


def one(kept: Path, raw: Path) -> dict:
    r = json.loads(kept.read_text())
    calls = r.get("engine_calls", [])
    fresh_deck = engines.get(r.get("engine", "lammps").split()[0]).FRESH_DECK
    fresh = max((k for k, a in enumerate(calls) if a["deck"] == fresh_deck), default=0)
    wall = cpu = 0.0
    read = 0
    for a in calls[fresh:]:
        log = raw / a["log"]
        loops = engines.loop_cpu(log.read_text(errors="replace")) if log.is_file() else None
        if loops:
            wall, cpu, read = wall + loops[0], cpu + loops[1], read + 1
    return {"calls": len(calls) - fresh, "calls_read": read, "loop_core_s": round(wall, 2),
            "loop_cpu_core_s": round(cpu, 2), "cpu_fraction": round(cpu / wall, 4) if wall else ""}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--tree", required=True, help="a kept tree under docs/results")
    ap.add_argument("--runs", required=True, help="the folder the tree is a copy of (a worktree's results/)")
    args = ap.parse_args()
    tree, runs = Path(args.tree), Path(args.runs)
    rows = []
    for kept in sorted(tree.glob("**/sims/**/run.json")):
        rel = kept.parent.relative_to(tree)
        raw = runs / rel
        if raw.is_dir():
            rows.append({"run": str(rel)} | one(kept, raw))
    with open(tree / "cpu_use.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, FIELDS)
        w.writeheader()
        w.writerows(rows)
    full = [x for x in rows if x["calls_read"] == x["calls"]]
    fr = sorted(x["cpu_fraction"] for x in rows if x["cpu_fraction"] != "")
    print(f"{tree / 'cpu_use.csv'}: {len(rows)} runs, {len(full)} with every call's log; "
          f"cpu_fraction {fr[0]:.2f}-{fr[-1]:.2f}, median {fr[len(fr) // 2]:.2f}" if fr else "no loop read")


if __name__ == "__main__":
    main()
