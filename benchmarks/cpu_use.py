"""Did a kept run have its core? The CPU share of its engine calls, read from their logs.

Kept runs (docs/results/<tree>/sims/...) keep run.json, not the engine's logs; runs made before
run.json recorded `cpu_fraction` (granmix/pipeline.py) say nothing of the load they ran under.
Their logs survive in the run folder they were made in (a worktree's results/...): this reads,
for every kept run, the log of each engine call its run.json counts (pipeline.result_calls, as
wall_s does) that ran to its end, takes the loops' wall and CPU core-seconds as LAMMPS reported
them (pipeline.loop_record, as each call records them now), and judges them by the rule run.json's own `cpu_fraction` follows
(pipeline.cpu_share: no share unless the calls read hold 90 % of the wall time). A raw folder
whose progress.json does not hold the kept run's calls (another run in the same place) is
skipped and named. Writes <tree>/cpu_use.csv; benchmarks/estimate_calibration.py reads it. No
simulation is run.

    .venv/bin/python benchmarks/cpu_use.py --tree docs/results/long_bond_k4 --runs .runs/s24/results

--runs is the folder the tree is a copy of (a run kept at <tree>/X/run.json was made in <runs>/X).
"""
from __future__ import annotations

import argparse
import csv
import json
import sys
from pathlib import Path

from granmix import engines, pipeline

FIELDS = ["run", "calls", "calls_read", "loop_core_s", "loop_cpu_core_s", "cpu_fraction"]


def one(kept: Path, raw: Path) -> dict | None:
    """The row of one kept run, or None when the raw folder holds another run."""
    r = json.loads(kept.read_text())
    try:
        made = {a["started"] for a in json.loads((raw / pipeline.PROGRESS).read_text())["attempts"]}
    except (OSError, ValueError, KeyError):
        made = set()
    engine = engines.get(r.get("engine", "lammps").split()[0])
    calls = [dict(a) for a in pipeline.result_calls(r.get("engine_calls", []), engine.FRESH_DECK)]
    if not calls or any(a["started"] not in made for a in calls):
        return None
    for a in calls:
        if a.get("outcome") == "ok":         # as pipeline._engine records a call that ran to its end
            a |= pipeline.loop_record(raw / a["log"])
    read = [a for a in calls if a.get("loop_core_s")]
    share = pipeline.cpu_share(calls)
    return {"calls": len(calls), "calls_read": len(read),
            "loop_core_s": round(sum(a["loop_core_s"] for a in read), 2),
            "loop_cpu_core_s": round(sum(a["loop_cpu_core_s"] for a in read), 2),
            "cpu_fraction": "" if share is None else round(share, 4)}


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--tree", required=True, help="a kept tree under docs/results")
    ap.add_argument("--runs", required=True, help="the folder the tree is a copy of (a worktree's results/)")
    args = ap.parse_args()
    tree, runs = Path(args.tree), Path(args.runs)
    rows, other = [], []
    kept_runs = sorted(tree.glob("**/sims/**/run.json"))
    for kept in kept_runs:
        rel = kept.parent.relative_to(tree)
        if not (runs / rel).is_dir():
            continue
        row = one(kept, runs / rel)
        if row is None:
            other.append(str(rel))
        else:
            rows.append({"run": str(rel)} | row)
    if not rows:
        print(f"cpu_use: no kept run of {tree} has its calls in {runs}; {tree / 'cpu_use.csv'} left as it was",
              file=sys.stderr)
        return 2
    with open(tree / "cpu_use.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, FIELDS)
        w.writeheader()
        w.writerows(rows)
    fr = sorted(x["cpu_fraction"] for x in rows if x["cpu_fraction"] != "")
    print(f"{tree / 'cpu_use.csv'}: {len(rows)} of {len(kept_runs)} kept runs found in {runs}, {len(fr)} with a "
          f"share" + (f" ({fr[0]:.2f}-{fr[-1]:.2f}, median {fr[len(fr) // 2]:.2f})" if fr else "")
          + (f"; another run in the folder of {', '.join(other)}" if other else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
