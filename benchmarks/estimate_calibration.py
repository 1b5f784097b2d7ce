"""How well `estimate` predicts what the workflow's simulations really took (#12 item 3).

Every kept run of the workflow (docs/results/<tree>/sims/[<point>/]<run>/run.json, or
<tree>/<point>/sims/<run>/ for the studies kept in the results layout, with its is.json) gives its measured engine wall time, its steps, particle count and mixture;
granmix/cost.py's model predicts N x steps x us(contact_style, wet) x factor(mixture).
What an atom-step costs (`us_cost`) is its wall time times the CPU share the run had of its
core where that is known (run.json's `cpu_fraction`, or the tree's cpu_use.csv read from the
logs by benchmarks/cpu_use.py), else its wall time: a run beside a third busy process takes
longer than it costs (stop 20's long_bond runs: shares 0.65-1.00), and the model prices cost.

The fit, in two steps, both medians:
- factor(mixture) = the median over every kept run of that mixture (any style, wall, dry or
  wet) of its us_cost over the median of its group (style, wet, drum wall, pair-loop generation): what one
  mixture costs relative to the others, learned across every style;
- us(style, wet) = the median of us_cost / factor(mixture) over the runs of the style and wall the
  decks use today (pair granular on the region wall; granmix/contact's pair-loop generation
  cost.PRICED_KERNEL on fix granmix/drum, from which a newer one is priced by cost.KERNEL_RATIO).
A tree's paused.json names the engine calls that were stopped (SIGSTOP) while a CI ran and for
how long: that time is taken off the wall time of those runs whose CPU share is not known (a
known share already leaves it out). Pair granular's costs come from runs made before their CPU share was recorded: they are wall
times of a shared machine, as are the runs without a known share in the factor groups.
`--holdout TREE ...` learns factors and style costs without those trees' runs and reports each
tree's runs against them (out of sample). Writes every run's measured /
estimated ratio to docs/benchmarks/estimate_calibration.{csv,md}; `--fit` prints the numbers
granmix/cost.py should hold. No simulation is run: it reads kept JSON only.

    .venv/bin/python benchmarks/estimate_calibration.py [--fit] [--holdout TREE ...]
"""
from __future__ import annotations

import argparse
import csv
import json
import statistics
from collections import defaultdict
from pathlib import Path

from _common import ROOT, kept_run, write

from granmix import cost

TREES = ROOT / "docs" / "results"
# the accuracy study's points change the stiffness, the slab and the timestep (its neighbour
# counts and list rebuilds): its runs would teach the mixture factors what is not the mixture
# stop 17's lengthened `all` continued two_pass_kernel's runs (their first 5 revolutions are that
# tree's engine calls again), and two of its calls (4k, 4k+r2) include a 12-minute SIGSTOP while
# the CI ran (docs/results/lengthened/paused.json): kept for its verdicts, not for the prices
# overnight_4a4d (stop 24) holds one run of the 4:1 mixture, in a group (pair-loop generation 4,
# dry) whose other runs are the cheap mixtures: its factor over that median (1.50) would price
# the 4:1 beds at 0.29 us per atom-step where it measured 0.228 (wall less its pauses) and 0.211
# (its completed call's CPU). It waits for its own group's spread (the wet 4:1 runs)
OUTSIDE_THE_MODEL = {"accuracy", "lengthened", "overnight_4a4d"}


def cpu_fractions() -> dict[Path, float]:
    """Each kept run's CPU share of its cores (its run.json's `cpu_fraction`, or for runs made
    before run.json held it, its tree's cpu_use.csv read from the logs: benchmarks/cpu_use.py)."""
    out = {}
    for table in TREES.glob("*/cpu_use.csv"):
        with open(table) as fh:
            for row in csv.DictReader(fh):
                if row["cpu_fraction"]:          # cpu_use.py judged it by pipeline.cpu_share's rule
                    out[(table.parent / row["run"] / "run.json").resolve()] = float(row["cpu_fraction"])
    return out


def paused_seconds() -> dict[tuple[str, str], float]:
    """(tree, run) -> seconds its engine calls were stopped (SIGSTOP while a CI ran) by the
    tree's paused.json (`run`: the run's path under the tree's sims/, or its last parts where
    they are unique): wall time the run did not cost."""
    out: dict[tuple[str, str], float] = defaultdict(float)
    for table in TREES.glob("*/paused.json"):
        spans = json.loads(table.read_text())
        for span in spans if isinstance(spans, list) else [spans]:
            for call in span["calls_that_include_it"]:
                out[(table.parent.name, call["run"])] += span["paused_s"]
    return out


def _paused(paused: dict, tree: str, run: str) -> float:
    return sum(s for (t, name), s in paused.items() if t == tree and (run == name or run.endswith("/" + name)))


def runs() -> list[dict]:
    """Every kept run with its measured core-seconds, group and mixture."""
    shares = cpu_fractions()
    paused = paused_seconds()
    out = []
    # both layouts of kept trees: <tree>/sims/[<point>/]<run> (all, older studies) and
    # <tree>/<point>/sims/<run> (the studies' results layout), except the trees whose points
    # change what an atom-step costs for reasons the model does not describe
    found = set(TREES.glob("*/sims/**/run.json")) | set(TREES.glob("*/*/sims/*/run.json"))
    for run_json in sorted(found):
        if run_json.relative_to(TREES).parts[0] in OUTSIDE_THE_MODEL:
            continue
        if not (run_json.parent / "is.json").is_file():
            continue
        tree = run_json.relative_to(TREES).parts[0]
        k = kept_run(run_json, tree)
        r = k["record"]
        n, steps, ranks = r["n_particles"], r["steps"], r.get("mpi_ranks", 1)
        small, large = cost.mixture_key(k["radii"])
        parts = run_json.parent.relative_to(TREES).parts
        run = "/".join(parts[2:] if parts[1] == "sims" else (parts[1], *parts[3:]))
        share = r.get("cpu_fraction") or shares.get(run_json.resolve())
        # a known CPU share already leaves a pause out (a stopped process uses no CPU): never twice
        wall = r["wall_s"] - (0.0 if share else _paused(paused, tree, run))
        out.append({"tree": tree, "run": run,
                    "contact_style": k["contact_style"], "wet": k["wet"], "drum_wall": k["drum_wall"],
                    "kernel": k["kernel"] or "",
                    "priced": k["priced"], "mixture": f"{small:g}/{large:g}", "n_particles": n, "steps": steps,
                    # core-seconds and core-us per atom-step: wall x ranks
                    "mpi_ranks": ranks, "measured_s": wall * ranks,
                    "us_per_atom_step": wall * ranks / (n * steps) * 1e6,
                    "cpu_fraction": share})
        # what an atom-step cost: its wall time times the CPU share the run had, where known
        out[-1]["us_cost"] = out[-1]["us_per_atom_step"] * (out[-1]["cpu_fraction"] or 1.0)
    return out


def group(r: dict) -> tuple:
    return r["contact_style"], r["wet"], r["drum_wall"], r["kernel"]


def fit(rows: list[dict], holdout: tuple[str, ...] = ()) -> tuple[dict, dict]:
    """(factor per mixture, us per (style, wet) of the priced groups), as the docstring says;
    holdout: trees none of whose runs teaches either."""
    rows = [r for r in rows if r["tree"] not in holdout]
    by_group = defaultdict(list)
    for r in rows:
        by_group[group(r)].append(r["us_cost"])
    med = {g: statistics.median(v) for g, v in by_group.items()}
    rel = defaultdict(list)
    for r in rows:
        rel[r["mixture"]].append(r["us_cost"] / med[group(r)])
    factor = {m: statistics.median(v) for m, v in rel.items()}
    scaled = defaultdict(list)
    for r in rows:
        if r["priced"]:
            scaled[(r["contact_style"], r["wet"])].append(r["us_cost"] / factor.get(r["mixture"], 1.0))
    return factor, {k: statistics.median(v) for k, v in scaled.items()}


def estimate(rows: list[dict], factor: dict, us: dict) -> None:
    """Each run's estimate as granmix/cost.py makes it: its style's cost (times the benchmark's
    ratio for a newer pair-loop generation than the fitted one) times its mixture's factor."""
    for r in rows:
        r["estimated_s"] = (r["n_particles"] * r["steps"] * us.get((r["contact_style"], r["wet"]), float("nan"))
                            * cost.kernel_ratio(r["contact_style"], r["wet"], r["kernel"] or None)
                            * factor.get(r["mixture"], 1.0) * 1e-6)
        r["ratio"] = r["measured_s"] / r["estimated_s"]
        # what the run would have taken with its core to itself: wall x its CPU share
        r["ratio_cpu"] = r["ratio"] * r["cpu_fraction"] if r.get("cpu_fraction") else None


def summary(rows: list[dict], key: str = "ratio") -> str:
    ratios = [r[key] for r in rows if r.get(key) is not None]
    if not ratios:
        return "no run"
    within = sum(abs(x - 1) <= 0.2 for x in ratios)
    return (f"{within} of {len(ratios)} runs within 20 % of their estimate; measured / estimated: median "
            f"{statistics.median(ratios):.2f}, range {min(ratios):.2f}-{max(ratios):.2f}")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--fit", action="store_true", help="print the numbers granmix/cost.py should hold")
    ap.add_argument("--holdout", nargs="+", default=[],
                    help="trees whose runs neither the factors nor the style costs are learned from")
    args = ap.parse_args()
    rows = runs()
    factor, us = fit(rows)
    if args.fit:
        for m, f in sorted(factor.items()):
            print(f"mixture {m} mm: factor {f:.3f} over {sum(r['mixture'] == m for r in rows)} runs")
        for k, v in sorted(us.items()):
            print(f"{k}: {v:.3f} us per atom-step over {sum((r['contact_style'], r['wet']) == k and r['priced'] for r in rows)} runs")
    holdout_line = ""
    held_trees = tuple(args.holdout)
    held: list[dict] = []
    held_factor, held_us = fit(rows, held_trees)
    for tree in held_trees:
        these = [dict(r) for r in rows if r["tree"] == tree]
        flat = [dict(r) for r in these]
        estimate(these, held_factor, held_us)
        estimate(flat, {}, held_us)
        holdout_line += (f"Out of sample, `{tree}` against factors and style costs learned without "
                         f"{' and '.join(f'`{t}`' for t in held_trees)}: {summary(these)}; without any mixture "
                         f"factor: {summary(flat)}.\n\n")
        held += these
    estimate(rows, factor, us)
    priced = [r for r in rows if r["priced"]]
    totals = defaultdict(lambda: [0.0, 0.0])
    for r in priced:
        totals[r["tree"]][0] += r["measured_s"]
        totals[r["tree"]][1] += r["estimated_s"]
    lines = [f"- {t}: measured {m / 60:.0f} core-min, estimated {e / 60:.0f} core-min (x{m / e:.2f})"
             for t, (m, e) in sorted(totals.items())]
    intro = ("# `estimate` against the kept runs\n\n"
             "Every kept run of the workflow (docs/results/*/sims): its engine wall time against "
             "granmix/cost.py's N x steps x us(contact style, dry/wet) x factor(mixture). Factors and costs are "
             "medians of these same runs (the script's docstring): in sample. The runs priced are those of "
             "today's decks (pair granular on the region wall; granmix/contact's pair-loop generation "
             f"{cost.PRICED_KERNEL!r} (run.json `kernel`) on fix granmix/drum, a newer one priced from it by "
             "cost.KERNEL_RATIO); "
             f"granmix/contact's runs on the region wall or with an earlier pair loop ({len(rows) - len(priced)}) only "
             "teach the factors.\n\n"
             f"In sample: {summary(priced)}.\n\n" + holdout_line +
             "On CPU time (wall x the run's CPU share of its core, from LAMMPS's own \"% CPU use\": the "
             "runs whose share is known, `cpu_fraction` in run.json or the tree's cpu_use.csv): "
             f"{summary(priced, 'ratio_cpu')}"
             + "".join(f"; `{t}` out of sample: {summary([r for r in held if r['tree'] == t], 'ratio_cpu')}"
                       for t in held_trees)
             + ". A run that shared its core with a third process takes longer than it costs; the "
             "model prices cost.\n\n" +
             "Factors: " + ", ".join(f"{m} mm x{f:.2f}" for m, f in sorted(factor.items())) + ".\n\n"
             "Per tree (what a DAG's total would be predicted as):\n\n" + "\n".join(lines) +
             "\n\nMade by `.venv/bin/python benchmarks/estimate_calibration.py"
             + (f" --holdout {' '.join(held_trees)}" if held_trees else "") + "`.")
    write(rows, "estimate_calibration", intro,
          ["tree", "run", "style", "wall", "wet", "mixture (mm)", "N", "steps", "measured (s)", "estimated (s)", "ratio",
           "CPU share", "ratio on CPU"],
          lambda r: (f"| {r['tree']} | {r['run']} | {r['contact_style']} | {r['drum_wall']} | "
                     f"{'wet' if r['wet'] else 'dry'} | {r['mixture']} | {r['n_particles']} | {r['steps']} | "
                     f"{r['measured_s']:.0f} | {r['estimated_s']:.0f} | {r['ratio']:.2f} | "
                     + (f"{r['cpu_fraction']:.2f} | {r['ratio_cpu']:.2f} |" if r.get("cpu_fraction") else " | |")))
    print(intro)


if __name__ == "__main__":
    main()
