"""How well `estimate` predicts what the workflow's simulations really took (#12 item 3).

Every kept run of the workflow (docs/results/<tree>/sims/<point>/<run>/run.json with its
is.json) gives its measured engine wall time, its steps and particle count; granmix/cost.py's
model predicts N x steps x us(contact_style, wet). This script prints the medians that model
should hold (`--fit`: the calibration), and writes every run's measured / estimated ratio to
docs/benchmarks/estimate_calibration.{csv,md}, with the share of runs within 20 % and each
tree's total. No simulation is run: it reads kept JSON only.

    .venv/bin/python benchmarks/estimate_calibration.py [--fit]
"""
from __future__ import annotations

import argparse
import statistics
from collections import defaultdict

from _common import ROOT, kept_run, write

TREES = ROOT / "docs" / "results"


def runs() -> list[dict]:
    """Every kept run with its measured and estimated core-seconds."""
    out = []
    for run_json in sorted(TREES.glob("*/sims/**/run.json")):
        if not (run_json.parent / "is.json").is_file():
            continue
        k = kept_run(run_json)
        r, style, wet, est = k["record"], k["contact_style"], k["wet"], k["estimated_s"]
        n, steps, ranks = r["n_particles"], r["steps"], r.get("mpi_ranks", 1)
        out.append({"tree": run_json.relative_to(TREES).parts[0],
                    "run": "/".join(run_json.parent.relative_to(TREES).parts[2:]),
                    "contact_style": style, "wet": wet, "n_particles": n, "steps": steps,
                    # core-seconds and core-us per atom-step: wall x ranks
                    "mpi_ranks": ranks, "measured_s": r["wall_s"] * ranks, "estimated_s": est,
                    "ratio": r["wall_s"] * ranks / est, "us_per_atom_step": r["us_per_atom_step"] * ranks})
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--fit", action="store_true", help="print the medians granmix/cost.py should hold")
    args = ap.parse_args()
    rows = runs()
    by = defaultdict(list)
    for r in rows:
        by[(r["contact_style"], r["wet"])].append(r["us_per_atom_step"])
    if args.fit:
        for key, v in sorted(by.items()):
            print(f"{key}: median {statistics.median(v):.3f} us per atom-step over {len(v)} runs "
                  f"(range {min(v):.3f}-{max(v):.3f})")
    within = sum(abs(r["ratio"] - 1) <= 0.2 for r in rows)
    totals = defaultdict(lambda: [0.0, 0.0])
    for r in rows:
        totals[r["tree"]][0] += r["measured_s"]
        totals[r["tree"]][1] += r["estimated_s"]
    lines = [f"- {t}: measured {m / 60:.0f} core-min, estimated {e / 60:.0f} core-min (x{m / e:.2f})"
             for t, (m, e) in sorted(totals.items())]
    ratios = [r["ratio"] for r in rows]
    intro = ("# `estimate` against the kept runs\n\n"
             "Every kept run of the workflow (docs/results/*/sims): its engine wall time against "
             "granmix/cost.py's N x steps x us(contact style, dry/wet). The costs are the medians of "
             "these same runs: this is the in-sample fit; the runs of a later study, estimated "
             "before they ran, are its out-of-sample check (README: Estimate).\n\n"
             f"{within} of {len(rows)} runs within 20 % of their estimate; measured / estimated: "
             f"median {statistics.median(ratios):.2f}, range {min(ratios):.2f}-{max(ratios):.2f}.\n\n"
             "Per tree (what a DAG's total would be predicted as):\n\n" + "\n".join(lines) +
             "\n\nMade by `.venv/bin/python benchmarks/estimate_calibration.py`.")
    write(rows, "estimate_calibration", intro,
          ["tree", "run", "style", "wet", "N", "steps", "measured (s)", "estimated (s)", "ratio"],
          lambda r: (f"| {r['tree']} | {r['run']} | {r['contact_style']} | {'wet' if r['wet'] else 'dry'} | "
                     f"{r['n_particles']} | {r['steps']} | {r['measured_s']:.0f} | {r['estimated_s']:.0f} | "
                     f"{r['ratio']:.2f} |"))
    print(intro)


if __name__ == "__main__":
    main()
